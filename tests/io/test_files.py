"""Atomic writes, and the temporary files a killed writer leaves."""

from expnet.io.files import remove_partial_writes, write_atomic


def test_write_atomic_leaves_only_the_file(tmp_path):
    write_atomic(tmp_path / "a.json", "{}")
    write_atomic(tmp_path / "a.json", '{"x": 1}')
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"]
    assert (tmp_path / "a.json").read_text() == '{"x": 1}'


def test_only_the_writers_temporaries_are_removed_and_only_in_the_folders_named(tmp_path):
    sub, below = tmp_path / "networks", tmp_path / "other"
    sub.mkdir()
    below.mkdir()
    partial = [tmp_path / ".results.json.ab12cd34.tmp", tmp_path / ".fig5.png.tmp.png", sub / ".s.json.x.tmp"]
    kept = [tmp_path / "results.json", tmp_path / ".hidden", tmp_path / "notes.tmp", below / ".r.json.y.tmp"]
    for p in partial + kept:
        p.write_text("x")
    assert remove_partial_writes(tmp_path, sub) == sorted(partial)
    assert not any(p.exists() for p in partial)
    assert all(p.exists() for p in kept)
    assert remove_partial_writes(tmp_path, sub) == []


def test_write_atomic_never_changes_the_process_umask(tmp_path, monkeypatch):
    """Changing the umask for a moment races with other threads creating files; the temporary
    file gets 0666 less the umask from the kernel instead."""
    import os

    calls = []
    real = os.umask
    monkeypatch.setattr(os, "umask", lambda mask: calls.append(mask) or real(mask))
    write_atomic(tmp_path / "a.txt", "x")
    assert calls == []


def test_write_atomic_flushes_the_folder_after_the_rename(tmp_path, monkeypatch):
    import os

    synced = []
    real = os.fsync

    def fsync(fd):
        synced.append(os.path.isdir(f"/proc/self/fd/{fd}"))
        return real(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    write_atomic(tmp_path / "a.txt", "x")
    assert synced == [False, True]  # the file, then its folder
