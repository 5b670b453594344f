"""Files written atomically and JSON read strictly: what every writer and loader of expnet shares."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Any

from expnet.core.errors import ExpnetError
from expnet.core.validate import strict_json


def write_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` so that a crash leaves either the old file or the new one, whole.

    The text goes to a temporary file in the same folder, is flushed to disk, then renamed over the
    target (``os.replace`` is atomic on POSIX and Windows).
    """
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    except OSError as err:
        raise ExpnetError(f"cannot write {path}: {err.strerror or err}") from None
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # the permissions of a plainly created file, not mkstemp's 0600
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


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
