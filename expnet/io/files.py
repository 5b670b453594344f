"""Files written atomically and JSON read strictly: what every writer and loader of expnet shares."""

from __future__ import annotations

import contextlib
import os
import secrets
from pathlib import Path
from typing import Any

from expnet.core.errors import ExpnetError
from expnet.core.validate import strict_json


def write_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` so that a crash leaves either the old file or the new one, whole.

    The text goes to a temporary file in the same folder (created with mode 0666 less the umask,
    as a plain ``open`` would; the process's umask is never changed), is flushed to disk, then
    renamed over the target (``os.replace`` is atomic on POSIX and Windows), and the folder is
    flushed too, so that the rename itself survives a power loss.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    for _ in range(100):  # a name nobody else holds (O_EXCL), as mkstemp finds one
        tmp = folder / f".{path.name}.{secrets.token_hex(4)}.tmp"
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            break
        except FileExistsError:
            continue
        except OSError as err:
            raise ExpnetError(f"cannot write {path}: {err.strerror or err}") from None
    else:
        raise ExpnetError(f"cannot write {path}: no free temporary name in {folder}")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    _fsync_folder(folder)


def _fsync_folder(folder: Path) -> None:
    """Flush a folder's entries (the rename) to disk, where the platform allows it (POSIX)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return  # Windows opens no folders; the rename is already durable there
    try:
        with contextlib.suppress(OSError):
            os.fsync(fd)
    finally:
        os.close(fd)


PARTIAL = (".*.tmp", ".*.tmp.png")  # what write_atomic and the figures write before their rename


def remove_partial_writes(*folders: Path) -> list[Path]:
    """Delete the temporary files that writers killed mid-write (SIGKILL, power loss) left in
    ``folders`` (not below them); returns them. Call it only on folders this process owns, when it
    resumes a run there: a writer still at work would lose its file."""
    left = sorted({p for f in folders for pattern in PARTIAL for p in f.glob(pattern) if p.is_file()})
    for p in left:
        with contextlib.suppress(FileNotFoundError):
            p.unlink()
    return left


def read_json(path: Path, error: type[Exception], *, missing: str, unreadable: str) -> Any:
    """A strict-JSON file's content; ``error(missing)`` when there is no file, ``error(unreadable
    (reason))`` when it cannot be read or parsed."""
    try:
        return strict_json(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise error(missing) from None
    except (OSError, UnicodeDecodeError, ValueError) as err:
        raise error(f"{unreadable} ({err})") from None
