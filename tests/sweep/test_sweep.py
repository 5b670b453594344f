"""The sweep on Dask: the same results as serial runs on a real LocalCluster; failures retried once
and reported, never dropped."""

import json

import pytest
from distributed import Client, LocalCluster

from expnet.studies.baseline import run_baseline
from expnet.sweep.run import sweep

_tries: dict[int, int] = {}
_results: dict[str, object] = {}


def flaky_task(seed, out, quick, params, budget, baseline, *peers):
    """Seed 1 crashes on its first try, seed 2 on every try; the others return a real results file."""
    _tries[seed] = _tries.get(seed, 0) + 1  # the in-process cluster shares this module
    if seed == 2 or (seed == 1 and _tries[seed] == 1):
        raise RuntimeError(f"simulated crash of seed {seed}, try {_tries[seed]}\nsecond line")
    return {"seed": seed, "results": {**_results, "seed": seed}, "baseline": None}


def test_a_failed_seed_is_retried_once_and_then_reported(reference, tmp_path):
    _tries.clear()
    _results.update(reference(3).results)
    statuses = []
    with Client(processes=False, n_workers=1, threads_per_worker=2, dashboard_address=None) as client:
        summary = sweep(
            [0, 1, 2], tmp_path, quick=True, client=client, task=flaky_task,
            progress=lambda seed, status: statuses.append((seed, status)),
        )  # fmt: skip
    assert _tries == {0: 1, 1: 2, 2: 2}
    assert summary["seeds"] == [0, 1] and summary["retried"] == [1, 2]
    assert summary["failed"] == [
        {"seed": 2, "error": "RuntimeError: simulated crash of seed 2, try 2 second line"}
    ]
    assert sorted(statuses) == [(0, "done"), (1, "done"), (1, "retrying"), (2, "failed"), (2, "retrying")]
    assert json.loads((tmp_path / "sweep.json").read_text())["failed"][0]["seed"] == 2
    report = (tmp_path / "sweep.md").read_text()
    assert "seed 2: RuntimeError" in report and "Seeds retried once: 1, 2" in report
    assert summary["headlines"]["study1_grounded_s"]["n"] == 2


def test_dask_gives_the_serial_results(reference, tiny_budget, tmp_path):
    """Two seeds on a real LocalCluster of two worker processes: each seed's results.json equals the
    serial run's, and the Q-learner's baseline.json equals a serial run_baseline."""
    with (
        LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        Client(cluster) as client,
    ):
        summary = sweep([3, 4], tmp_path, quick=True, budget=tiny_budget, client=client)
    assert summary["failed"] == [] and summary["seeds"] == [3, 4]
    for seed in (3, 4):
        got = json.loads((tmp_path / f"seed-{seed:03d}" / "results.json").read_text())
        assert got == reference(seed).results, f"seed {seed}"
    params = reference(4).results["params"]
    from expnet import Params

    serial = run_baseline(4, Params.from_dict(params), tiny_budget)
    assert json.loads((tmp_path / "seed-004" / "baseline.json").read_text()) == serial
    assert (tmp_path / "sweep_study1.png").read_bytes()[:4] == b"\x89PNG"


def test_a_killed_sweep_resumes_its_seeds(reference, tiny_budget, tmp_path, monkeypatch):
    """A seed folder left finished by an earlier sweep is re-read, not run again, and gives the
    same results."""
    from expnet.sim.pioneer import SimPioneer

    folder = tmp_path / "seed-003"
    folder.mkdir()
    (folder / "checkpoint.json").write_text(reference(3).checkpoints[-1])

    def must_not_run(*args, **kwargs):
        raise AssertionError("the robot moved: a finished seed ran again")

    monkeypatch.setattr(SimPioneer, "act", must_not_run)
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None) as client:
        summary = sweep([3], tmp_path, quick=True, budget=tiny_budget, baseline=False, client=client)
    assert summary["per_seed"][0]["study1_grounded_s"] == reference(3).results["study1"]["grounded_time_s"]


@pytest.mark.parametrize(
    ("args", "fragment"), [(("--seeds", "5-3"), "runs backwards"), (("--workers", 0), "--workers")]
)
def test_bad_sweep_arguments(args, fragment, tmp_path):
    from typer.testing import CliRunner

    from expnet.cli import app

    result = CliRunner().invoke(app, ["sweep", "--out", str(tmp_path), *map(str, args)])
    assert result.exit_code != 0
    assert fragment in result.output + str(result.exception)


def test_a_resumed_sweep_keeps_a_finished_baseline(tiny_budget, tmp_path, monkeypatch):
    """The second run of the same seed re-reads its finished results and baseline.json, and never
    runs the Q-learner again; other settings run it afresh."""
    from expnet import Params
    from expnet.studies import baseline
    from expnet.sweep.run import run_seed

    first = run_seed(3, str(tmp_path), True, Params().to_dict(), tiny_budget.to_dict(), True)

    def must_not_run(*args, **kwargs):
        raise AssertionError("the Q-learner ran again")

    monkeypatch.setattr(baseline, "run_baseline", must_not_run)
    again = run_seed(3, str(tmp_path), True, Params().to_dict(), tiny_budget.to_dict(), True)
    assert again["baseline"] == first["baseline"]
    other = Params(q_alpha=0.5).to_dict()
    with pytest.raises(AssertionError, match="ran again"):
        run_seed(3, str(tmp_path), True, other, tiny_budget.to_dict(), True)


def test_a_seeds_peers_resume_and_an_unfinished_run_of_other_settings_is_refused(tiny_budget, tmp_path):
    """The learners' part of a seed's task re-reads a finished run of the same settings, replaces a
    finished one of others, and refuses (keeps) an unfinished one of others."""
    pytest.importorskip("skrl")
    from expnet import Params
    from expnet.studies.peer_runs import CHECKPOINT, PeersFileError
    from expnet.studies.peers import PeerBudget
    from expnet.sweep.run import run_seed

    tiny = PeerBudget(hours=20 / 3600, later_hours=20 / 3600, hold=1, run_limit_s=10.0, zero_shot_runs=1, zero_shot_limit_s=4.0,
                      trials=1, duration_s=4.0).to_dict()  # fmt: skip
    args = (3, str(tmp_path), True, Params().to_dict(), tiny_budget.to_dict(), False)
    first = run_seed(*args, ["q"], tiny)
    where = tmp_path / "seed-003" / "peers"
    assert first["peers"]["learners"]["q"]["parts"]["study 1"]["runs"]
    again = run_seed(*args, ["q"], tiny)
    assert again["peers"]["learners"]["q"] == first["peers"]["learners"]["q"]  # re-read: the wall times too
    other = dict(tiny, hold=2)
    replaced = run_seed(*args, ["q"], other)  # the finished run of other settings gives way
    assert json.loads((where / CHECKPOINT).read_text())["settings"]["budget"]["hold"] == 2
    state = json.loads((where / CHECKPOINT).read_text())
    state["complete"] = False
    del state["parts"]["q: study 3"]
    (where / CHECKPOINT).write_text(json.dumps(state))
    with pytest.raises(PeersFileError, match="unfinished peers run"):
        run_seed(*args, ["q"], tiny)
    assert json.loads((where / CHECKPOINT).read_text()) == state, "the unfinished run was overwritten"
    assert replaced["peers"]["learners"]["q"]["parts"]["study 1"]


def test_a_sweep_logged_to_a_file_says_when_each_seed_is_done(tmp_path, monkeypatch):
    # no live bar off a terminal: a line a finished seed, with the time and the count
    from typer.testing import CliRunner

    import expnet.sweep.run
    from expnet.cli import app

    def fake(seeds, out, progress=None, **kw):
        for seed in seeds:
            progress(seed, "done")
        return {"headlines": {}, "seeds": list(seeds), "failed": []}

    monkeypatch.setattr(expnet.sweep.run, "sweep", fake)
    result = CliRunner().invoke(app, ["sweep", "--seeds", "3-4", "--out", str(tmp_path / "s")])
    assert result.exit_code == 0, result.output
    lines = [line for line in result.output.splitlines() if ": done (" in line]
    assert [line.split(" ", 1)[1] for line in lines] == ["seed 3: done (1 of 2)", "seed 4: done (2 of 2)"]
    assert all(len(line.split(" ", 1)[0]) == 8 for line in lines)  # HH:MM:SS
