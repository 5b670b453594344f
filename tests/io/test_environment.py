"""The environment record and the lock: what results files record, and what a run warns about."""

from pathlib import Path

import pytest

import expnet
from expnet.core.errors import ExpnetError
from expnet.core.validate import Fields
from expnet.io.environment import (
    RECORDED,
    check_environment,
    environment,
    lock_differences,
    lock_warning,
    locked_versions,
    parse_lock,
)
from expnet.io.fingerprint import code_fingerprint, simulator_fingerprint

F = Fields(ExpnetError)


def test_the_record_names_python_the_packages_installed_and_the_code():
    env = environment()
    assert env["code"] == code_fingerprint()
    assert env["simulator"] == simulator_fingerprint() != env["code"]
    assert env["python"].count(".") == 2
    assert {"numpy", "mujoco", "scipy"} <= set(env["packages"]) <= set(RECORDED)
    assert check_environment(env, "env", F) == env


def test_the_shipped_lock_pins_every_recorded_package_and_the_test_tools():
    locked = locked_versions()
    assert set(RECORDED) - {"opencv-python-headless"} <= set(locked)
    assert "opencv-python-headless" in locked and "pytest" in locked


def test_a_version_other_than_the_locks_is_named_once():
    assert lock_differences({"numpy": "2.0.0", "scipy": "1.0"}, {"numpy": "2.4.6", "scipy": "1.0"}) == [
        "numpy 2.0.0 (lock 2.4.6)"
    ]
    assert lock_differences({"jax": "0.1"}, {}) == []  # not in the lock: nothing to say


def test_the_warning_is_one_line_naming_the_differing_package(monkeypatch):
    import expnet.io.environment as environment_module

    monkeypatch.setattr(environment_module, "installed_versions", lambda: {"mujoco": "4.0.1"})
    monkeypatch.setattr(environment_module, "locked_versions", lambda: {"mujoco": "4.1.0"})
    line = lock_warning()
    assert line is not None and "\n" not in line and "mujoco 4.0.1 (lock 4.1.0)" in line
    monkeypatch.setattr(environment_module, "installed_versions", lambda: {"mujoco": "4.1.0"})
    assert lock_warning() is None


def test_the_lock_parser_takes_pins_and_ignores_comments_and_markers():
    text = "# header\nNumPy==2.4.6\n    # via scipy\nopencv_python_headless==5.1.0.95 ; sys_platform == 'linux'\n"
    assert parse_lock(text) == {"numpy": "2.4.6", "opencv-python-headless": "5.1.0.95"}


@pytest.mark.parametrize(
    "bad, message",
    [
        ({"python": "3.11.7"}, "missing field"),
        ({**environment(), "packages": {"numpy": 2}}, "numpy: must be a string"),
        ({**environment(), "packages": {"torch": "2.0"}}, "unknown field 'torch'"),
    ],
)
def test_a_damaged_record_is_refused_in_one_line(bad, message):
    with pytest.raises(ExpnetError, match=message):
        check_environment(bad, "env", F)


def test_the_version_is_the_running_trees_own(tmp_path):
    """A worktree first on PYTHONPATH reports its pyproject's version, not the installed one's."""
    from expnet.io.fingerprint import tree_version

    (tmp_path / "expnet").mkdir()
    assert tree_version(tmp_path / "expnet") is None  # no pyproject: the installed metadata decides
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "other"\nversion = "9.9.9"\n')
    assert tree_version(tmp_path / "expnet") is None  # another project's tree
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "expnet"\nversion = "0.9.0"\n')
    assert tree_version(tmp_path / "expnet") == "0.9.0"
    tree = Path(expnet.__file__).parent
    assert expnet.__version__ == tree_version(tree) is not None  # this checkout's own


def _package_copy(tmp_path):
    import shutil

    root = Path(expnet.__file__).parent
    copy = tmp_path / "expnet"
    shutil.copytree(root, copy, ignore=shutil.ignore_patterns("__pycache__"))
    return copy


def test_the_simulator_fingerprint_moves_with_the_simulator_alone(tmp_path, monkeypatch):
    """It hashes expnet/sim and expnet/robot and the versions that compute them: an edit to the
    drive or a new MuJoCo moves it; an edit to a learner or a report does not, though it moves the
    code's fingerprint."""
    import expnet.io.fingerprint as fp

    copy = _package_copy(tmp_path)

    def prints():
        fp.code_fingerprint.cache_clear()
        fp.simulator_fingerprint.cache_clear()
        with monkeypatch.context() as m:
            m.setattr(expnet, "__file__", str(copy / "__init__.py"))
            return fp.code_fingerprint(), fp.simulator_fingerprint()

    try:
        code, sim = prints()
        assert sim == simulator_fingerprint()  # the copy is the package, file for file
        (copy / "peers" / "dqn.py").write_text(
            (copy / "peers" / "dqn.py").read_text() + "\n# a learner's edit\n"
        )
        assert prints()[0] != code and prints()[1] == sim
        (copy / "robot" / "control.py").write_text(
            (copy / "robot" / "control.py").read_text() + "\n# the drive\n"
        )
        assert prints()[1] != sim
        real = fp.metadata.version
        monkeypatch.setattr(fp.metadata, "version", lambda name: "4.2.0" if name == "mujoco" else real(name))
        moved = prints()[1]
        monkeypatch.setattr(fp.metadata, "version", real)
        assert moved != prints()[1]
    finally:
        fp.code_fingerprint.cache_clear()
        fp.simulator_fingerprint.cache_clear()
