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
from expnet.io.fingerprint import code_fingerprint

F = Fields(ExpnetError)


def test_the_record_names_python_the_packages_installed_and_the_code():
    env = environment()
    assert env["code"] == code_fingerprint()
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
