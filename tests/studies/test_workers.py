"""Reproduce's parts side by side: the same results for any number of workers, failures named,
workers that die with their parent."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from expnet.core.errors import ExpnetError
from expnet.studies import parts as parts_module
from expnet.studies.parts import Paper
from expnet.studies.reproduce import reproduce
from expnet.studies.setup import Budget
from expnet.studies.workers import PartError


def test_every_part_comes_after_the_parts_it_needs_and_is_scheduled_once():
    budget = Budget(runs=3, random_trials=2, trials=4)
    paper = Paper(budget)
    listed = paper.parts()
    names = [p.name for p in listed]
    assert len(set(names)) == len(names) == 6 + 2 * 4
    for k, part in enumerate(listed):
        assert all(need in names[:k] for need in part.needs), part.name
    assert sorted(paper.priority()) == sorted(names)
    # the chain first: study 1, then study 2 pre-grounded, then every EN trial
    assert paper.priority()[:6] == ["study 1", "study 2, pre-grounded"] + [
        f"study 3, EN {k}" for k in range(1, 5)
    ]


def test_one_worker_and_two_write_the_same_results_byte_for_byte(tmp_path):
    """``expnet reproduce --quick`` with --workers 1 and 2: results.json, the networks and report's
    numbers are the same files."""
    written = {}
    for n in (1, 2):
        out = tmp_path / f"w{n}"
        done = subprocess.run(
            [sys.executable, "-m", "expnet.cli", "reproduce", "--quick", "--no-clips", "--seed", "5",
             "--out", str(out), "--workers", str(n)],
            capture_output=True, text=True,
        )  # fmt: skip
        assert done.returncode == 0, done.stderr
        assert done.stderr.count("done ") == len(Paper(Budget.quick()).parts()), (
            done.stderr
        )  # one line per part
        written[n] = {p.relative_to(out): p.read_bytes() for p in sorted(out.rglob("*.json"))}
    assert written[1].keys() == written[2].keys()
    for name in written[1]:
        if name != Path("checkpoint.json"):  # whose parts' states are written in another order
            assert written[1][name] == written[2][name], name
    one, two = (json.loads(written[n][Path("checkpoint.json")]) for n in (1, 2))
    assert one["parts"] == two["parts"] and one["complete"] and two["complete"]


def test_a_part_that_raises_ends_the_run_naming_it(tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("the motors overheated")

    monkeypatch.setattr(parts_module, "run_random_control", broken)
    budget = Budget(runs=1, random_trials=1, trials=1, duration_s=2.0, run_limit_s=20.0)
    with pytest.raises(PartError, match=r"^random control failed: RuntimeError: the motors overheated$"):
        reproduce(tmp_path, seed=2, budget=budget, figures=False)
    kept = json.loads((tmp_path / "checkpoint.json").read_text())
    assert set(kept["parts"]) == {"study 1"}  # the part before it is kept, and resumable


def test_a_part_that_fails_in_a_worker_is_named_and_the_others_kept(reference, tmp_path):
    """A damaged state of one part, resumed with two workers: the run ends with one line naming that
    part; the parts that finished stay in the checkpoint."""
    data = json.loads(reference(3).checkpoints[9])  # study 2's fresh part after its first run
    assert data["parts"]["study 2, fresh"]["runs"]
    data["parts"]["study 2, fresh"]["live"]["agent"].pop("command")
    (tmp_path / "checkpoint.json").write_text(json.dumps(data))
    with pytest.raises(ExpnetError, match=r"parts\.study 2, fresh: .*missing field 'command'") as err:
        reproduce(tmp_path, resume=True, workers=2)
    assert "\n" not in str(err.value)
    kept = json.loads((tmp_path / "checkpoint.json").read_text())
    for name in ("study 1", "random control", "bounds, study 1", "bounds, study 2", "study 2, pre-grounded"):
        assert kept["parts"][name] == data["parts"][name]


def _descendants(pid):
    """Every process whose chain of parents reaches ``pid``."""
    parent = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            parent[int(entry)] = int(stat.rsplit(")", 1)[1].split()[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {child for child, p in parent.items() if p in frontier} - found
        found |= frontier
    return found


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_workers_die_with_the_process_that_started_them(tmp_path):
    run = (
        "from pathlib import Path\nfrom expnet.studies.reproduce import reproduce\n"
        "from expnet.studies.setup import Budget\n"
        f"reproduce(Path({str(tmp_path)!r}), quick=True, budget=Budget(runs=5, random_trials=3, trials=2, "
        "duration_s=60.0, run_limit_s=120.0), workers=2, figures=False)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", run], stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    workers = set()
    while len(workers) < 2 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.2)
        workers = _descendants(proc.pid)
    assert len(workers) >= 2, "the pool's processes did not start"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(Path(f"/proc/{w}").exists() for w in workers):
        time.sleep(0.1)
    alive = [
        w
        for w in workers
        if Path(f"/proc/{w}").exists()
        and "Z" not in Path(f"/proc/{w}/stat").read_text().rsplit(")", 1)[1].split()[0]
    ]
    assert not alive, f"workers {alive} outlived their parent"
