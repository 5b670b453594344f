"""Checkpoints: a run killed anywhere and resumed ends with the uninterrupted run's results.json."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from expnet.core.errors import ExpnetError
from expnet.studies.engine import CheckpointError
from expnet.studies.reproduce import load_checkpoint, reproduce

RUN = """
import sys
from pathlib import Path
from expnet.studies.reproduce import reproduce
from expnet.studies.setup import Budget
reproduce(Path(sys.argv[1]), seed=int(sys.argv[2]), quick=True,
          budget=Budget(runs=2, random_trials=1, trials=1, duration_s=8.0, run_limit_s=40.0), workers=2)
"""


def results_of(out):
    return json.loads((out / "results.json").read_text())


def test_resuming_from_any_checkpoint_gives_the_same_results(reference, tmp_path):
    ref = reference(3)
    # the start, 2 + 1 runs, the two bounds, 2 + 2 runs, 2 trials, the finish
    assert len(ref.checkpoints) == 13
    # every part's boundary and mid-part point: after runs 1 and 2 of study 1, each bound, mid
    # study 2's parts, between the trials of study 3
    for k in (1, 2, 4, 5, 7, 9, 10):
        out = tmp_path / f"from{k}"
        out.mkdir()
        (out / "checkpoint.json").write_text(ref.checkpoints[k])
        assert reproduce(out, resume=True) == ref.results, f"resumed from checkpoint {k}"
        assert results_of(out) == ref.results


def test_a_finished_run_resumes_to_the_same_files_without_running(reference, tmp_path, monkeypatch):
    from expnet.studies import protocol, study3

    ref = reference(3)  # before anything is patched

    def never(*args, **kwargs):
        raise AssertionError("a finished stage was simulated again")

    for module, name in ((protocol, "run_to_goal"), (study3, "arena_trial")):
        monkeypatch.setattr(module, name, never)
    out = tmp_path / "done"
    out.mkdir()
    (out / "checkpoint.json").write_text(ref.checkpoints[-1])
    (out / "networks").mkdir()
    partial = [out / ".checkpoint.json.q1w2e3r4.tmp", out / "networks" / ".study1.json.a8s7d6f5.tmp"]
    for p in partial:  # what a SIGKILL mid-write leaves
        p.write_text('{"schema": "exp')
    assert reproduce(out, resume=True) == ref.results
    assert (out / "report.md").exists() and (out / "networks" / "study2.json").exists()
    assert not any(p.exists() for p in partial), "the resumed run left a killed write's temporary file"


def kill_at_random(out, seed, delay, python=sys.executable):
    """Start a tiny reproduce, SIGKILL it ``delay`` s after its first checkpoint; True if it was killed."""
    proc = subprocess.Popen([python, "-c", RUN, str(out), str(seed)], stderr=subprocess.PIPE)
    while not (out / "checkpoint.json").exists() and proc.poll() is None:
        time.sleep(0.02)
    time.sleep(delay)
    killed = proc.poll() is None
    if killed:
        os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    if not killed:
        assert proc.returncode == 0, proc.stderr.read().decode()
    return killed


@pytest.mark.parametrize("seed", [3, 4])
def test_sigkill_at_random_points_then_resume(reference, tmp_path, seed):
    ref = reference(seed)
    rng = np.random.default_rng(seed)
    out = tmp_path / "run"
    out.mkdir()
    assert kill_at_random(out, seed, delay=float(rng.uniform(0.5, 4.0)))
    # resume, and kill the resumed run too, at another random point
    resumed = subprocess.Popen(
        [sys.executable, "-m", "expnet.cli", "reproduce", "--resume", str(out)], stderr=subprocess.PIPE
    )
    time.sleep(float(rng.uniform(1.0, 3.0)))
    if resumed.poll() is None:
        os.kill(resumed.pid, signal.SIGKILL)
    resumed.wait()
    done = subprocess.run(
        [sys.executable, "-m", "expnet.cli", "reproduce", "--resume", str(out)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert results_of(out) == ref.results
    assert not list(out.glob(".*.tmp")), "a killed write left a temporary file behind"


def test_no_checkpoint_to_resume(tmp_path):
    with pytest.raises(CheckpointError, match=r"no checkpoint\.json to resume from"):
        reproduce(tmp_path, resume=True)


def test_an_unfinished_run_is_not_overwritten(reference, tmp_path):
    text = reference(3).checkpoints[2]
    (tmp_path / "checkpoint.json").write_text(text)
    with pytest.raises(CheckpointError, match=r"holds an unfinished run .* --resume"):
        reproduce(tmp_path, seed=1, quick=True)
    assert (tmp_path / "checkpoint.json").read_text() == text


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda d: d["settings"].pop("budget"), "missing field 'budget'"),
        (lambda d: d["settings"].update(seed=-1), "seed: must be an integer"),
        (lambda d: d["settings"]["budget"].update(runs=0), "budget: runs must be an integer >= 1"),
        (lambda d: d["settings"]["params"].update(turn_speed="fast"), "turn_speed"),
        (lambda d: d["parts"].update(extra={}), "unknown field 'extra'"),
        (
            lambda d: d["parts"]["study 1"]["live"]["robot"]["world"]["physics"].pop(),
            "physics: must have 93",  # MuJoCo's integration state; 93 with the wheel servos' 2 activations
        ),
        (lambda d: d["parts"]["study 1"]["live"]["agent"].pop("command"), "missing field 'command'"),
        (
            lambda d: d["parts"]["study 1"]["runs"][0].update(time_s=None),
            r"runs\[0\].time_s: must be a finite",
        ),
        (
            lambda d: d["parts"]["study 1"]["live"]["robot"]["rng"].update(bit_generator="MT19937"),
            "live.robot.rng: a 'MT19937' state cannot restore a PCG64",
        ),
        (lambda d: d["parts"]["study 1"]["live"]["network"].update(links=7), "links: must be a list"),
    ],
)
def test_a_damaged_checkpoint_is_refused_naming_the_field(reference, tmp_path, damage, message):
    data = json.loads(reference(3).checkpoints[1])
    damage(data)
    (tmp_path / "checkpoint.json").write_text(json.dumps(data))
    with pytest.raises(ExpnetError, match=message) as err:
        reproduce(tmp_path, resume=True)
    assert "\n" not in str(err.value)


def test_a_truncated_checkpoint_is_refused(reference, tmp_path):
    (tmp_path / "checkpoint.json").write_text(reference(3).checkpoints[3][:-100])
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        load_checkpoint(tmp_path)


def test_a_checkpoint_written_by_other_code_is_refused(reference, tmp_path, monkeypatch):
    """The checkpoint records a fingerprint of the code; under other code it cannot resume bit for bit."""
    from expnet.io import fingerprint
    from expnet.studies import engine

    data = json.loads(reference(3).checkpoints[1])
    assert data["code"] == fingerprint.code_fingerprint() and len(data["code"]) == 16
    (tmp_path / "checkpoint.json").write_text(json.dumps(data))
    monkeypatch.setattr(engine, "code_fingerprint", lambda: "0123456789abcdef")  # the code changed
    with pytest.raises(
        CheckpointError, match=r"written by other code .* cannot resume it bit for bit"
    ) as err:
        reproduce(tmp_path, resume=True)
    assert "\n" not in str(err.value)


def test_the_code_fingerprint_follows_the_source(tmp_path, monkeypatch):
    """Two trees that differ in one byte of one source file have different fingerprints."""
    import shutil

    import expnet
    from expnet.io import fingerprint

    tree = tmp_path / "expnet"
    shutil.copytree(os.path.dirname(expnet.__file__), tree, ignore=shutil.ignore_patterns("__pycache__"))

    def of(root):
        monkeypatch.setattr(fingerprint.expnet, "__file__", str(root / "__init__.py"))
        fingerprint.code_fingerprint.cache_clear()
        return fingerprint.code_fingerprint()

    try:
        before = of(tree)
        assert before == of(tree)
        (tree / "core" / "params.py").write_text((tree / "core" / "params.py").read_text() + "\n")
        assert of(tree) != before
    finally:
        fingerprint.code_fingerprint.cache_clear()
