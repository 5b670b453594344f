"""Each study end to end on a tiny budget: the results schema (docs/design.md) and sane values."""

import json

import pytest

from expnet import ExperienceNetwork, Params, load
from expnet.studies.engine import Call
from expnet.studies.protocol import count_onsets
from expnet.studies.results import ResultsFileError, read_results
from expnet.studies.setup import Budget
from expnet.studies.study1 import run_study1

TINY = Budget(runs=2, random_trials=1, trials=1, duration_s=8.0, run_limit_s=40.0)  # conftest's
RUN_KEYS = {"run", "time_s", "explore_s", "follow_s", "reached", "experiences", "links",
            "loops", "loop_s", "loop_follow_s", "lost_episodes", "lost_s", "approach_s"}  # fmt: skip


@pytest.fixture(scope="module")
def tiny(reference):
    ref = reference(3)
    return ref.out, ref.results


def check_runs(runs, n):
    assert [r["run"] for r in runs] == list(range(1, n + 1))
    for r in runs:
        assert set(r) == RUN_KEYS
        assert 0 <= r["time_s"] <= TINY.run_limit_s
        assert r["explore_s"] + r["follow_s"] == pytest.approx(r["time_s"])
        assert r["reached"] or r["time_s"] == TINY.run_limit_s
        assert r["experiences"] >= 1 and r["links"] >= 0
        assert 0 <= r["loop_follow_s"] <= r["loop_s"] <= r["time_s"] and r["lost_s"] <= r["time_s"]
        assert r["approach_s"] is None or (r["reached"] and r["approach_s"] <= r["time_s"])


def test_results_follow_the_schema(tiny):
    out, results = tiny
    assert json.loads((out / "results.json").read_text()) == results
    assert results["schema"] == "expnet/results-v1" and results["seed"] == 3 and results["quick"] is True
    assert results["params"] == Params().to_dict()
    s1 = results["study1"]
    check_runs(s1["runs"], 2)
    assert s1["grounded_time_s"] == pytest.approx(sum(r["time_s"] for r in s1["runs"]) / 2)
    assert len(s1["random"]["trials"]) == 1 and set(s1["random"]["trials"][0]) == {"time_s", "reached"}
    s2 = results["study2"]
    assert s2["goal_box"] == [50.0, 80.0, 15.0]
    check_runs(s2["pregrounded"]["runs"], 2)
    check_runs(s2["fresh"]["runs"], 2)
    g = s2["pregrounded"]
    assert g["experiences_before"] == s1["runs"][-1]["experiences"] <= g["experiences_after"]
    assert g["links_before"] == s1["runs"][-1]["links"] <= g["links_after"]
    s3 = results["study3"]
    assert s3["duration_s"] == 8.0
    for side in ("en", "wander"):
        (trial,) = s3[side]["trials"]
        assert 0 <= trial["time_in_view_s"] <= 8.0 and trial["collisions"] >= 0
        assert 0 <= trial["steered_in_view_s"] <= trial["time_in_view_s"]
    assert s3["wander"]["trials"][0]["steered_in_view_s"] == 0.0  # nothing steers the wander alone


def test_networks_figures_and_report_are_written(tiny):
    out, results = tiny
    assert (
        load(out / "networks" / "study1.json").n_experiences == results["study1"]["runs"][-1]["experiences"]
    )
    assert load(out / "networks" / "study2.json").n_links == results["study2"]["pregrounded"]["links_after"]
    assert {p.name for p in (out / "networks").glob("study1_run*.json")} == {
        "study1_run01.json",
        "study1_run02.json",
    }
    for name in (
        "fig5_networks",
        "fig6_study1",
        "fig7_study2_pregrounded",
        "fig8_study2_fresh",
        "fig9_time_in_view",
        "fig10_collisions",
    ):
        assert (out / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (out / "report.md").read_text()
    assert "| Study 1: random exploration, mean time to goal | ≈147 s |" in report
    assert "![Figure 5" in report and "`failure_time`" in report
    assert "Figure 5: the study-1 network after runs 1 and 2]" in report  # the runs this budget drew
    assert read_results(out / "results.json") == results


def test_same_seed_same_study():
    a, *_ = run_study1(Call(5, Params(), TINY))
    b, *_ = run_study1(Call(5, Params(), TINY))
    c, *_ = run_study1(Call(6, Params(), TINY))
    assert a == b and a != c


def test_read_results_refuses_other_files(tmp_path):
    (tmp_path / "r.json").write_text('{"schema": "other"}')
    with pytest.raises(ResultsFileError, match="not an expnet/results-v1 or expnet/study-v1 file"):
        read_results(tmp_path / "r.json")


@pytest.mark.parametrize(
    ("flags", "gap", "expected"),
    [
        ([False, True, True, False, False, True], 1, 2),  # two contacts two frames apart
        ([False, True, True, False, False, True], 3, 1),  # ... one collision when merged within 3
        ([True] * 50, 10, 1),  # a long push is one collision
        ([False] * 5, 10, 0),
    ],
)
def test_collisions_are_contact_onsets(flags, gap, expected):
    assert count_onsets(flags, gap) == expected


def test_a_chained_trial_grounds_no_link_across_the_placement_between_trials():
    """The EN's network carried from one study-3 trial to the next in memory (the peers, the
    bench) gives the same trial as the network passed through its file (reproduce's parts): the
    robot is placed anew, so no link joins the last trial's last experience to the next one's first."""
    from expnet.io.network_file import network_from_dict, network_to_dict
    from expnet.studies import study3

    params = Params()
    in_memory = ExperienceNetwork.pioneer(params)
    in_memory.observe(
        {"detected": True, "x": 5.0, "y": 5.0, "haptic": False}, (0.0, 0.0)
    )  # where a trial ended
    through_file = network_from_dict(network_to_dict(in_memory))
    a = study3.run_trial(5, study3.trial_name(1), params, 20.0, in_memory)
    b = study3.run_trial(5, study3.trial_name(1), params, 20.0, through_file)
    assert a == b
    assert network_to_dict(in_memory) == network_to_dict(through_file)
    assert 0 not in in_memory.arrays()["source"].tolist()  # nothing leads from the corner experience


def test_expnet_study_n_runs_reproduces_parts_of_study_n(reference, tmp_path):
    """``expnet study 1``, then ``study 2`` from its network, then ``study 3`` from study 2's, give
    the sections of a reproduce run of the same seed and budget: they run the same parts."""
    from typer.testing import CliRunner

    from expnet.cli import app

    ref = reference(3).results
    budget = ["--runs", "2", "--trials", "1", "--time-limit", "40", "--seed", "3"]
    runner = CliRunner()
    steps = [
        ("1", [], "n1.json"),
        ("2", ["--network", str(tmp_path / "n1.json")], "n2.json"),
        ("3", ["--network", str(tmp_path / "n2.json"), "--duration", "8"], None),
    ]
    for number, start, saved in steps:
        out = tmp_path / f"s{number}"
        args = ["study", number, *budget, *start, "--out", str(out)]
        result = runner.invoke(app, args + (["--save-network", str(tmp_path / saved)] if saved else []))
        assert result.exit_code == 0, result.output
        section = json.loads((out / "results.json").read_text())[f"study{number}"]
        assert section == ref[f"study{number}"], f"study {number}"
        assert not (out / "checkpoint.json").exists()


def test_a_trials_attribution_splits_its_time_and_collisions_by_who_drove():
    """Ten frames at 10 Hz: in view on frames 0–5; a front contact on frames 2–3 (the EN following,
    head-on) and 7–8 (the hold, a side contact). Merged within 10 frames they are one collision,
    head-on, its onset the EN's; within 2 frames, two: one the EN's, head-on, one the hold's, a
    side contact."""
    from expnet.studies.protocol import attribution

    seen = [True] * 6 + [False] * 4
    contacts = [False, False, True, True, False, False, False, True, True, False]
    head_on = [False, False, True, False, False, False, False, False, False, False]
    drivers = ["follow"] * 4 + ["avoid"] * 2 + ["hold"] * 2 + ["wander"] * 2
    merged = attribution(seen, contacts, head_on, drivers, 10, 10.0)
    assert merged["in_view_s"] == {"follow": 0.4, "explore": 0.0, "avoid": 0.2, "hold": 0.0, "wander": 0.0}
    assert merged["collisions"] == {"follow": 1, "explore": 0, "avoid": 0, "hold": 0, "wander": 0}
    assert (merged["head_on_collisions"], merged["side_collisions"]) == (1, 0)
    assert merged["contact_in_view_s"] == 0.2  # frames 2 and 3
    apart = attribution(seen, contacts, head_on, drivers, 2, 10.0)  # a 2-frame gap: two collisions
    assert apart["collisions"] == {"follow": 1, "explore": 0, "avoid": 0, "hold": 1, "wander": 0}
    assert (apart["head_on_collisions"], apart["side_collisions"]) == (1, 1)
