"""The two-object study: its senses, goals, separation measure, results file and command."""

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from expnet.cli import app
from expnet.core.behaviour import Behaviour
from expnet.core.params import Params
from expnet.robot.agent import Agent
from expnet.sim.pioneer import SimPioneer
from expnet.studies import two_objects
from expnet.studies.results import ResultsFileError, read_results
from expnet.studies.two_objects_results import check_two_objects

P = Params()


def sensation(bx=None, by=100.0, rx=None, ry=100.0, haptic=False):
    return {
        "blue_detected": bx is not None, "blue_x": math.nan if bx is None else bx, "blue_y": by,
        "red_detected": rx is not None, "red_x": math.nan if rx is None else rx, "red_y": ry,
        "haptic": haptic,
    }  # fmt: skip


def test_the_spec_is_two_blobs_and_the_beam_with_the_papers_variance():
    spec = two_objects.sensor_spec(P)
    assert spec.flags == ("blue_detected", "red_detected", "haptic")
    assert [(c.name, c.gate) for c in spec.continuous] == [
        ("blue_x", "blue_detected"), ("blue_y", "blue_detected"),
        ("red_x", "red_detected"), ("red_y", "red_detected"),
    ]  # fmt: skip
    assert (spec.variances == 2000.0).all()  # Table 4's σ² of position


def test_the_agent_senses_both_hues():
    robot = SimPioneer("two_objects", rng=np.random.default_rng(0))
    robot.reset(marker=(0.8, 0.2))
    robot.world.set_object("drum", 1.0, -0.3)  # right of the marker (the robot faces +x)
    net = two_objects.empty_network(P)
    agent = Agent(robot, net, Behaviour(net, None, np.random.default_rng(0), P), two_objects.vision(P))
    seen = agent.perceive().sensation
    assert set(seen) == {"blue_detected", "blue_x", "blue_y", "red_detected", "red_x", "red_y", "haptic"}
    assert seen["blue_detected"] and seen["red_detected"] and seen["red_x"] > seen["blue_x"]
    robot.world.set_object("drum", -1.0, 0.0)  # behind the robot
    again = agent.perceive().sensation
    assert again["blue_detected"] and not again["red_detected"] and math.isnan(again["red_x"])


def tasks():
    return {t.name: t for t in two_objects.transfer_tasks(P)}


def test_red_touched_is_the_drum_at_least_touch_y_low():
    y = two_objects.touch_y(P)
    touched = tasks()["red-touched"]
    assert touched.watch == "red_detected"
    assert touched.goal(sensation(rx=160.0, ry=y)) and touched.goal(sensation(bx=10.0, rx=160.0, ry=y + 20))
    assert not touched.goal(sensation(rx=160.0, ry=y - 0.5)) and not touched.goal(
        sensation(bx=160.0, by=239.0)
    )


def test_blue_alone_is_the_beam_with_no_drum_in_view():
    alone = tasks()["blue-alone"]
    assert alone.watch == "blue_detected"
    assert alone.goal(sensation(bx=160.0, by=190.0, haptic=True))
    assert not alone.goal(sensation(bx=160.0, by=190.0, rx=20.0, haptic=True))
    assert not alone.goal(sensation(bx=160.0, by=190.0))


def test_blue_middle_red_left_needs_all_three_conditions():
    middle = tasks()["blue-middle-red-left"]
    assert middle.goal(sensation(bx=175.0, by=105.0, rx=174.9))  # on the box's corner, red just left
    assert not middle.goal(sensation(bx=175.0, by=105.0, rx=175.0))  # not left of it
    assert not middle.goal(sensation(bx=175.1, by=120.0, rx=20.0))  # outside the box
    assert not middle.goal(sensation(bx=160.0, by=120.0))  # no drum


@pytest.mark.parametrize("name", ["red-touched", "blue-alone", "blue-middle-red-left"])
def test_each_goals_mask_is_its_predicate_row_by_row(name):
    """Property: over random experiences (gated-off values NaN), the vectorised form agrees."""
    goal = tasks()[name].goal
    rng = np.random.default_rng(7)
    rows = []
    for _ in range(400):
        b, r = rng.random() < 0.8, rng.random() < 0.7
        rows.append(sensation(
            bx=float(rng.uniform(100, 220)) if b else None, by=float(rng.uniform(90, 240)),
            rx=float(rng.uniform(0, 320)) if r else None, ry=float(rng.uniform(100, 240)),
            haptic=bool(rng.random() < 0.3),
        ))  # fmt: skip
    for row in rows:  # gated-off rows carry NaN, as the network's columns do
        for hue in ("blue", "red"):
            if not row[f"{hue}_detected"]:
                row[f"{hue}_y"] = math.nan
    columns = {k: np.array([row[k] for row in rows]) for k in rows[0]}
    assert goal.mask(columns).tolist() == [goal(row) for row in rows]
    assert 0 < goal.mask(columns).sum() < len(rows)


def test_separation_counts_same_flag_pairs_within_the_threshold():
    """Means 100 and 140 px apart are two experiences (40 > r = √(2000 ln 1.8) = 34.3 px); sensing
    130 and 120 consolidates the second to 130 (Eq. 2), 30 px from the first: 0.9 · e^(−900/2000) =
    0.574 ≥ E_t = 0.5, a close pair. A third flag set is never paired with them."""
    net = two_objects.empty_network(P)
    for x in (100.0, 140.0, 130.0, 120.0):
        net.observe(sensation(bx=x), (0.0, 0.0))
    assert two_objects.separation(net) == {
        "experiences": 2, "links": 1, "close_pairs": 1, "flag_sets": {"blue_detected": 2}
    }  # fmt: skip
    net.observe(sensation(bx=100.0, rx=100.0), (0.0, 0.0))
    sep = two_objects.separation(net)
    assert sep["close_pairs"] == 1 and sep["flag_sets"] == {
        "blue_detected": 2,
        "blue_detected,red_detected": 1,
    }


@pytest.fixture(scope="module")
def quick_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("two")
    result = CliRunner().invoke(
        app, ["study", "two-objects", "--runs", "2", "--time-limit", "40", "--seed", "3", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    return out


def test_the_joint_view_is_counted_from_the_flag_combinations():
    """Seed 0's network: 376 + 7 of its 438 experiences see both blobs, 33 + 2 the marker alone;
    the drum alone (19) and nothing (1) count in neither."""
    from expnet.sweep.two_objects import _views

    sets = {"none": 1, "red_detected": 19, "blue_detected": 33, "blue_detected,haptic": 2,
            "blue_detected,red_detected": 376, "blue_detected,red_detected,haptic": 7}  # fmt: skip
    views = _views({"experiences": 438, "flag_sets": sets})
    assert views == {"joint_view_share": pytest.approx(383 / 438), "marker_alone_experiences": 35.0}


def test_each_seeds_table_shows_its_growth_transfer_and_dqn_counts():
    """One seed by hand: 37 → 438 experiences is 11.8 times; 0.55 of 20 runs reached is 55%; the
    DQN's within-limit shares of its 10 runs as counts (0.7 → 7)."""
    from expnet.sweep.two_objects import GOALS, seed_lines

    row = {
        "seed": 3, "experiences_one": 37.0, "experiences_two": 438.0, "links_one": 181.0, "links_two": 1724.0,
        "one_robot_min": 14.2, "learn_robot_min": 65.9, "one_last5_s": 21.2, "learn_last5_s": 81.1,
        "joint_view_share": 0.874, "marker_alone_experiences": 35.0, "close_share_one": 0.73, "close_share_two": 0.49,
        "gcdqn_runs": 10.0, "gcdqn_limit_s": 120.0, "gcdqn_learn_runs": 8.0, "gcdqn_learn_reached": 0.5,
    }  # fmt: skip
    for g in GOALS:
        row |= {f"{g}_pre_reached": 0.55, f"{g}_fresh_reached": 0.7, f"{g}_fresh_over_pre": 0.857}
        row |= {f"{g}_en_pre_within": 0.7, f"{g}_gcdqn_zero_within": 0.1, f"{g}_gcdqn_tuned_within": 1.0}
    text = "\n".join(seed_lines({"per_seed": [row]}))
    assert (
        "| 3 | 37 → 438 (11.8×) | 181 → 1724 (9.5×) | 14.2 → 65.9 (4.6×) | 21.2 → 81.1 (3.8×) | 87 | 35 |"
        in text
    )
    assert "| 3 | 55 / 70 | 0.86 | 55 / 70 | 0.86 | 55 / 70 | 0.86 |" in text
    assert "| 3 | 4 of 8 | 7 / 1 / 10 | 7 / 1 / 10 | 7 / 1 / 10 |" in text


def test_the_command_writes_a_valid_results_file_a_report_and_figures(quick_study):
    data = read_results(quick_study / "results.json")
    section = data["two_objects"]
    assert data["study"] == "two-objects" and set(section["transfer"]) == set(tasks())
    for part in section["transfer"].values():
        assert len(part["pregrounded"]["runs"]) == len(part["fresh"]["runs"]) == 2
    assert section["learning"]["separation"]["experiences"] == section["learning"]["runs"][-1]["experiences"]
    report = (quick_study / "report.md").read_text()
    assert "red-touched" in report and "close pairs" in report
    for name in ("growth", *tasks()):
        assert (quick_study / f"fig_two_objects_{name}.png").stat().st_size > 10_000


def test_a_section_that_disagrees_with_itself_is_refused(quick_study):
    section = json.loads((quick_study / "results.json").read_text())["two_objects"]
    broken = json.loads(json.dumps(section))
    broken["learning"]["separation"]["flag_sets"]["none"] = 1000
    with pytest.raises(ResultsFileError, match="flag_sets"):
        check_two_objects(broken, "two_objects")
    broken = json.loads(json.dumps(section))
    broken["transfer"]["blue-alone"]["fresh"]["runs"].pop()
    with pytest.raises(ResultsFileError, match="1 runs, but learning has 2"):
        check_two_objects(broken, "two_objects")


def test_the_sweep_gives_each_headline_over_seeds_and_keeps_finished_seeds(tmp_path):
    """Two seeds on Dask: per-seed results files, a summary whose headlines have n = 2 and whose
    mean is the two seeds' mean; a second sweep re-reads the finished seeds (same summary).
    While a seed runs, the sweep hears each of its runs and parts, before the seed's "done"."""
    from distributed import Client

    from expnet.studies.setup import Budget
    from expnet.sweep.two_objects import two_objects_sweep

    budget = Budget(runs=1, run_limit_s=20.0)
    heard: list[tuple[int, object]] = []
    totals = set()

    def on_event(seed, fields):  # on Dask's event thread: record, check after
        heard.append((seed, fields.get("line", fields.get("advance"))))
        totals.add(fields.get("total"))

    def progress(seed, status):
        heard.append((seed, status))

    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None) as client:
        summary = two_objects_sweep(
            [1, 2], tmp_path, budget=budget, client=client, on_event=on_event, progress=progress
        )
        stamp = (tmp_path / "seed-001" / "two-objects" / "results.json").stat().st_mtime_ns
        told = len(heard)
        again = two_objects_sweep([1, 2], tmp_path, budget=budget, client=client, on_event=on_event)
    names = [p.name for p in two_objects.TwoObjects(budget).parts()]
    for seed in (1, 2):
        mine = [what for s, what in heard[:told] if s == seed]
        assert mine[0] == 0  # nothing done yet, then a run and a part at a time, then the seed
        assert [w for w in mine if isinstance(w, str)] == [
            *(f"{name} done ({i} of 8 parts)" for i, name in enumerate(names, 1)),
            "done",
        ]
        assert sum(w for w in mine if isinstance(w, int)) == 8
    assert totals == {None, 8}  # the runs' events say 8 (1 run a part, 8 parts), the parts' none
    assert len(heard) == told  # finished seeds are read, not run: nothing to hear
    assert summary["seeds"] == [1, 2] and not summary["failed"]
    rows = summary["per_seed"]
    for key in ("experiences_two", "red-touched_pre_first10_s", "blue-alone_fresh_reached"):
        assert summary["headlines"][key]["n"] == 2
        assert summary["headlines"][key]["mean"] == pytest.approx((rows[0][key] + rows[1][key]) / 2)
    assert (tmp_path / "seed-001" / "two-objects" / "results.json").stat().st_mtime_ns == stamp
    assert again["headlines"] == summary["headlines"]
    assert {"two-objects.json", "two-objects.md", "two-objects.png"} <= {p.name for p in tmp_path.iterdir()}
    assert "| red-touched |" in (tmp_path / "two-objects.md").read_text()


def test_the_dqn_is_added_to_a_finished_seed_without_running_the_en_again(tmp_path):
    """A seed finished without the goal-conditioned DQN gets its section on a sweep that asks for
    it; the EN's part is the finished one, untouched; the section is validated on reading."""
    from distributed import Client

    from expnet.studies.setup import Budget
    from expnet.sweep.two_objects import two_objects_sweep

    budget, arm = (
        Budget(runs=1, run_limit_s=20.0),
        two_objects.PeerArm(learn_hours=0.01, runs=2, limit_s=10.0),
    )
    path = tmp_path / "seed-004" / "two-objects" / "results.json"
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None) as client:
        two_objects_sweep([4], tmp_path, budget=budget, client=client)
        before = read_results(path)["two_objects"]
        summary = two_objects_sweep([4], tmp_path, budget=budget, client=client, peers=arm)
    after = read_results(path)["two_objects"]
    assert {k: v for k, v in after.items() if k != "gcdqn"} == before
    g = after["gcdqn"]
    assert g["budget"] == {"learn_hours": 0.01, "runs": 2, "limit_s": 10.0}
    assert sum(r["time_s"] for r in g["learning"]["runs"]) == pytest.approx(36.0)  # 0.01 h of robot time
    for kind in ("zero_shot", "fine_tuned"):
        assert all(len(runs) == 2 and all(r["time_s"] <= 10.0 for r in runs) for runs in g[kind].values())
    assert summary["headlines"]["red-touched_gcdqn_zero_within"]["n"] == 1
    broken = json.loads(json.dumps(after))
    broken["gcdqn"]["zero_shot"]["blue-alone"].pop()
    with pytest.raises(ResultsFileError, match="must have 2 runs"):
        check_two_objects(broken, "two_objects")


def test_the_parts_are_learning_study_1_and_each_goal_twice_and_the_dqn_when_asked():
    from expnet.studies.setup import Budget

    goals = ("red-touched", "blue-alone", "blue-middle-red-left")
    eight = ["learning", "one_object", *(f"{g}-{side}" for g in goals for side in ("pregrounded", "fresh"))]
    budget = Budget(runs=3)
    assert [p.name for p in two_objects.TwoObjects(budget).parts()] == eight
    nine = two_objects.TwoObjects(budget, two_objects.PeerArm(runs=4)).parts()
    assert [p.name for p in nine] == [*eight, "gcdqn"]
    assert [p.needs for p in nine if p.needs] == [("learning",)] * 3  # each pre-grounded part
    assert two_objects.TwoObjects(budget, two_objects.PeerArm(runs=4)).steps() == 8 * 3 + 2 * 3 * 4


def test_a_study_stopped_between_parts_resumes_to_the_same_results(tmp_path):
    """Stopped after its third part, the study resumes from its checkpoint to the section an
    uninterrupted run gives, running only the parts left; so does the command, from the checkpoint
    it finds in --out, which it removes when done. A checkpoint of another seed is refused in one
    line, not replaced."""
    from expnet.studies.engine import CheckpointError
    from expnet.studies.setup import Budget

    budget = Budget(runs=1, run_limit_s=15.0)
    whole, _ = two_objects.run_two_objects(tmp_path / "whole", 5, P, budget)
    assert not (tmp_path / "whole" / "checkpoint.json").exists()

    class Stop(Exception):
        pass

    class StopAfter3:
        def __init__(self):
            self.ended_parts = []

        def started(self, part, steps):
            pass

        def advanced(self, part, n):
            pass

        def ended(self, part, line):
            self.ended_parts.append(part)
            if len(self.ended_parts) == 3:
                raise Stop

    with pytest.raises(Stop):
        two_objects.run_two_objects(tmp_path, 5, P, budget, progress=StopAfter3())
    saved = json.loads((tmp_path / "checkpoint.json").read_text())
    assert list(saved["parts"]) == ["learning", "one_object", "red-touched-pregrounded"]
    assert saved["command"] == "expnet study two-objects" and saved["settings"]["seed"] == 5
    text = (tmp_path / "checkpoint.json").read_text()
    args = [
        "study",
        "two-objects",
        "--runs",
        "1",
        "--time-limit",
        "15",
        "--seed",
        "6",
        "--out",
        str(tmp_path),
    ]
    result = CliRunner().invoke(app, args)  # another seed: refused, the checkpoint kept
    assert result.exit_code != 0 and isinstance(result.exception, CheckpointError)
    assert "unfinished run of other settings (seed)" in str(result.exception)
    assert (tmp_path / "checkpoint.json").read_text() == text
    ran = []
    original = two_objects.run_goal
    try:
        two_objects.run_goal = lambda setup, *a: (ran.append(setup.name), original(setup, *a))[1]
        args[args.index("6")] = "5"
        result = CliRunner().invoke(app, args)
    finally:
        two_objects.run_goal = original
    assert result.exit_code == 0, result.output
    left = ["red-touched-fresh", "blue-alone-pregrounded", "blue-alone-fresh", "blue-middle-red-left-pregrounded",
            "blue-middle-red-left-fresh"]  # fmt: skip
    assert ran == [f"two-objects-{name}" for name in left]  # only the parts left are run
    # off a terminal, a line as each part is done
    assert sum(1 for line in result.output.splitlines() if line.startswith("done ")) == 8
    assert read_results(tmp_path / "results.json")["two_objects"] == json.loads(json.dumps(whole))
    assert not (tmp_path / "checkpoint.json").exists()
