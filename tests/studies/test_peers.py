"""The peers' protocol: every learner end to end on a tiny budget, its robot time spent to the
frame, a run killed between parts resuming to the same peers.json, the tables and the weights
carried exactly, and the numbers over seeds worked out by hand."""

import json

import numpy as np
import pytest

pytest.importorskip("skrl")

from expnet.core.params import Params
from expnet.studies.criterion import Criterion
from expnet.studies.learners import METHODS
from expnet.studies.learners import steps as parts
from expnet.studies.peer_runs import (
    CHECKPOINT,
    FILE,
    PeersFileError,
    check_peers,
    parse_methods,
    read_peers,
    run_peers,
)
from expnet.studies.peers import PARTS, PeerBudget
from expnet.studies.policies import TablePolicy

TINY = PeerBudget(hours=30 / 3600, later_hours=30 / 3600, hold=1, run_limit_s=10.0, zero_shot_runs=1, zero_shot_limit_s=4.0,
                  trials=1, duration_s=4.0)  # fmt: skip


SET_UPS: list[tuple[str, str, str]] = []  # (learner, part, the name of each set-up the part made)


@pytest.fixture(scope="module")
def everyone(tmp_path_factory):
    """All five learners on seed 6, within half a robot minute a part; the set-ups' names recorded."""
    import expnet.studies.peers as peers_module

    out = tmp_path_factory.mktemp("peers")
    current = ["", ""]

    class Recorded(peers_module.Setup):
        def __init__(self, seed, name, params, *args, **kw):
            SET_UPS.append((current[0], current[1], name))
            super().__init__(seed, name, params, *args, **kw)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(peers_module, "Setup", Recorded)
        doc = run_peers(
            out,
            6,
            list(METHODS),
            Params(),
            TINY,
            started=lambda m, p: current.__setitem__(slice(None), [m, p]),
        )
    return out, doc


def run(t, reached=True, robot_s=0.0, outcome=None):
    entry = {"time_s": t, "reached": reached, "robot_s": robot_s}
    return entry if outcome is None else {**entry, "outcome": outcome}


def test_the_criterion_is_five_reached_runs_within_one_and_a_half_bounds():
    c = Criterion()
    assert c.window_met([run(9.0)] * 5, 6.0) and not c.window_met([run(9.0)] * 4, 6.0)
    assert not c.window_met([run(9.1)] * 5, 6.0)
    assert c.window_met([run(100.0), *[run(9.0)] * 5], 6.0)  # the last five count, not the first
    # 0.7 counted runs that never reached: the goal-conditioned DQN's seed 0, study 1, was "met" by
    # its last five (0.7's docs/data/peers/seed0.json), the last two cut off by the budget; bound 8.425 s
    times = [
        run(15.9),
        run(3.6),
        run(24.2),
        run(4.8, False, outcome="cut off"),
        run(0.1, False, outcome="cut off"),
    ]
    assert sum(r["time_s"] for r in times) / 5 <= 1.5 * 8.425 and not c.window_met(times, 8.425)
    assert not c.window_met([*times[:2], run(4.8, False, outcome="failed")] + [run(1.0)] * 4, 8.425)
    # a run the budget cut off is no evidence: the window is the five before it
    assert c.window_met([*[run(9.0)] * 5, run(0.1, False, outcome="cut off")], 6.0)


def test_the_criterion_holds_for_consecutive_runs_and_its_time_is_that_streaks_start():
    c = Criterion(window=1, factor=1.0, hold=3)
    runs = [
        run(1.0, robot_s=1.0),
        run(1.0, robot_s=2.0),
        run(5.0, robot_s=7.0),
    ]  # a transient hit, then a miss
    runs += [run(1.0, robot_s=8.0 + k) for k in range(3)]
    assert c.streak(runs[:5], 2.0) == (None, 2)  # held 2 + 2 runs: 4 in all, but never 3 in a row
    assert c.streak(runs, 2.0) == (8.0, 3)  # the streak that held began at 8 s, not at the first hit


def test_a_pre_0_8_file_tells_a_cut_off_run_by_the_budget():
    from expnet.studies.criterion import CUT_OFF, FAILED, outcome

    assert outcome({"time_s": 0.1, "reached": False, "robot_s": 3600.1, "budget_s": 3600.0}) == CUT_OFF
    assert outcome({"time_s": 120.0, "reached": False, "robot_s": 200.0, "budget_s": 3600.0}) == FAILED


def test_every_learner_meets_the_same_placements(everyone):
    """Each part's set-ups are named by the part alone: every learner that runs a part makes the
    same set-ups (0.8.0's goal-conditioned DQN met "peer-gc-study1"'s placements), and a zero-shot
    part's two readings meet the same ones."""
    by_part: dict[str, dict[str, set[str]]] = {}
    for learner, part, name in SET_UPS:
        if "-train-" not in name:  # study 3's training: only the learners that train in the arena
            by_part.setdefault(part, {}).setdefault(learner, set()).add(name)
    assert set(by_part) == set(PARTS)
    for part, learners in by_part.items():
        made = list(learners.values())
        assert all(m == made[0] for m in made), part
    assert by_part["study 1"]["gcdqn"] == {"peer-study1"}
    assert by_part["held-out, frozen"]["en"] == by_part["held-out, learning"]["gcdqn"] == {
        "peer-held-out-0", "peer-held-out-1", "peer-held-out-2"}  # fmt: skip
    assert by_part["study 2, zero-shot, frozen"]["en"] == {"peer-study2-zero-shot"}


def test_no_learner_draws_the_robots_sensor_noise():
    """0.7's DQN and Q-learner were seeded by their part's set-up name: their ε-greedy draws were
    the camera noise of the same part."""
    from expnet.core.seeds import generators
    from expnet.studies.learners import LEARNERS
    from expnet.studies.peers import Context

    c = Context(3, Params(), TINY, {"study1": 5.0, "study2": 5.0})
    noise = generators(3, "peer-study1", 3)[0].random(4).tolist()
    for method in ("q", "dyna", "dqn", "gcdqn"):
        learner = LEARNERS[method].fresh(c, PARTS["study 1"])
        rng = learner.dqn.rng if method == "gcdqn" else learner.rng
        assert rng.random(4).tolist() != noise, method


def test_the_goal_conditioned_dqn_says_which_her_strategy_it_uses():
    from expnet.studies.learners import learner

    assert "future strategy, k = 4" in learner("gcdqn").describe(Params())


def test_every_dqn_hyperparameter_is_in_the_peers_file_as_data(everyone):
    """peers.json records both DQNs' settings field by field, with the target's lag in frames,
    beside the sentence that describes them."""
    _, doc = everyone
    for method in ("dqn", "gcdqn"):
        settings = doc["learners"][method]["settings"]
        assert settings["target_lag_frames"] == 250.0 and settings["tau"] == 1.0
        assert (settings["batch_size"], settings["hidden"], settings["loss"]) == (128, [256, 256], "huber")
        assert "copied every 250 frames" in doc["learners"][method]["learner"]
    assert doc["learners"]["en"]["settings"] == {}


def test_every_learner_runs_every_part_and_spends_its_budget_to_the_frame(everyone):
    out, doc = everyone
    assert read_peers(out / FILE) == doc
    for method in METHODS:
        got = doc["learners"][method]["parts"]
        assert list(got) == [part.name for part in parts(method)]
        for name in ("study 1", "study 2", "study 2, fresh"):
            if name not in got:
                continue
            runs = got[name]["runs"]
            times = [r["time_s"] for r in runs]
            assert [r["robot_s"] for r in runs] == pytest.approx(np.cumsum(times).tolist())
            if got[name]["criterion_robot_s"] is None:  # never met: the whole budget, to the frame
                assert runs[-1]["robot_s"] == 30.0  # whole frames: 300, not 300 and a spare one
                assert all(r["time_s"] > 0 for r in runs)
        if "study 3" in got:
            s3 = got["study 3"]
            seen, alone = s3["trials"][0]["time_in_view_s"], s3["wander"][0]["time_in_view_s"]
            assert s3["ratio"] == (seen / alone if alone else None)
            if method != "en":
                assert s3["training"] == {"robot_s": pytest.approx(30.0), "trials": 8}  # 7 of 4 s, one of 2 s
    for method in ("en", "gcdqn"):
        for reading in ("frozen", "learning"):
            boxes = doc["learners"][method]["parts"][f"held-out, {reading}"]["boxes"]
            assert [b["box"] for b in boxes] == doc["held_out"] and all(len(b["runs"]) == 1 for b in boxes)


def test_a_run_killed_between_parts_resumes_to_the_same_file(everyone, tmp_path):
    _, whole = everyone

    class Killed(Exception):
        pass

    def kill_at(learner, part):
        if (learner, part) == ("q", "study 3"):
            raise Killed

    methods = ["en", "q"]
    with pytest.raises(Killed):
        run_peers(tmp_path, 6, methods, Params(), TINY, started=kill_at)
    state = json.loads((tmp_path / CHECKPOINT).read_text())
    assert [name for name in state["parts"] if name.startswith("q: ")] == [
        "q: study 1",
        "q: study 2",
        "q: study 2, fresh",
    ]
    with pytest.raises(PeersFileError, match="unfinished peers run"):
        run_peers(tmp_path, 6, methods, Params(), TINY)
    with pytest.raises(PeersFileError, match="seed is 6, but this run's is 7"):
        run_peers(tmp_path, 7, methods, Params(), TINY, resume=True)
    partial = tmp_path / f".{CHECKPOINT}.k3x9q2ab.tmp"  # what a SIGKILL mid-write leaves
    partial.write_text('{"schema": "expnet/checkp')
    ran = []
    resumed = run_peers(
        tmp_path, 6, methods, Params(), TINY, resume=True, started=lambda m, p: ran.append((m, p))
    )
    assert ran == [("q", "study 3")]
    assert not partial.exists(), "the resumed run left the killed write's temporary file"
    for m in methods:  # the same sections; only the wall times are the computer's
        assert resumed["learners"][m]["parts"] == whole["learners"][m]["parts"]
        assert set(resumed["learners"][m]["wall_s"]) == set(whole["learners"][m]["parts"])


def test_a_damaged_peers_file_is_refused_in_one_line(everyone, tmp_path):
    _, doc = everyone
    bad = json.loads(json.dumps(doc))
    bad["learners"]["dqn"]["parts"]["study 1"]["runs"][0]["robot_s"] += 1.0
    with pytest.raises(PeersFileError, match=r"learners\.dqn\.parts\.study 1\.runs\[0\]\.robot_s"):
        check_peers(bad)
    bad = json.loads(json.dumps(doc))
    del bad["learners"]["en"]["parts"]["held-out, frozen"]
    with pytest.raises(PeersFileError, match="missing field 'held-out, frozen'"):
        check_peers(bad)
    (tmp_path / FILE).write_text("{not json")
    with pytest.raises(PeersFileError, match="not a readable peers file"):
        read_peers(tmp_path / FILE)


def test_methods_are_checked():
    assert parse_methods("dqn, gcdqn") == ["dqn", "gcdqn"]
    for text, fragment in (("dqn,sac", "'sac' is not a learner"), ("q,q", "each learner once"), ("", "once")):
        with pytest.raises(Exception, match=fragment):
            parse_methods(text)


def test_a_table_and_a_dyna_model_are_carried_exactly():
    from expnet.studies.baseline import learner_for

    params = Params()
    dyna = learner_for(1, "a", params, "dyna")
    for s in (2, 5, 2, 9, 1):
        dyna.step(s)
    dyna.end(reached=True)
    copy = learner_for(1, "b", params, "dyna")
    copy.set_table(json.loads(json.dumps(dyna.get_table())))
    assert np.array_equal(copy.q, dyna.q) and copy.model == dyna.model and copy._pairs == dyna._pairs


def test_a_greedy_table_takes_the_first_best_action_and_learns_nothing():
    from expnet.studies.baseline import learner_for

    learner = learner_for(0, "g", Params(), "q")
    learner.q[0] = [-3.0, -1.0, -1.0, -2.0]
    greedy = TablePolicy(learner, 40, learning=False)
    before = learner.q.copy()
    assert greedy.act({"detected": False, "x": 0.0, "y": 0.0, "haptic": False}) == learner.actions[1]
    greedy.end({"detected": False, "x": 0.0, "y": 0.0, "haptic": False}, "reached")
    assert np.array_equal(learner.q, before)


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["peers", "--method", "dqn,sac"], "'sac' is not a learner"),
        (["peers", "--resume"], "no peers-checkpoint.json to resume from"),
        (["peers", "--quick", "--budget-hours", "3"], "drop --budget-hours"),
        (["peers", "--later-hours", "0"], "later_hours must be a number > 0"),
        (["peers", "--budget-hours", "-1"], "hours must be a number > 0"),
        (["sweep", "--peer-hours", "2"], "--peer-hours needs --peers"),
    ],
)
def test_bad_peers_arguments_are_one_line(args, fragment, tmp_path):
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-c", "from expnet.cli import main; main()", *args, "--out", str(tmp_path / "o")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2 and fragment in done.stderr and len(done.stderr.strip().splitlines()) == 1


def test_the_command_resumes_with_its_checkpoints_settings(tmp_path):
    """``expnet peers --resume`` takes seed, learners and budget from the checkpoint; a finished run
    resumed runs nothing and writes the same peers.json."""
    from typer.testing import CliRunner

    from expnet.cli import app

    runner = CliRunner()
    first = runner.invoke(app, ["peers", "--quick", "--method", "q", "--seed", "4", "--out", str(tmp_path)])
    assert first.exit_code == 0, first.output
    written = (tmp_path / FILE).read_text()
    assert "Q-learning" in first.output and "study 1: robot time to criterion" in first.output
    # off a terminal, a timed line as each of Q-learning's parts starts: study 1 first, at 0 robot h
    parts = [line.split(" ", 1)[1] for line in first.output.splitlines() if "robot h so far)" in line]
    assert parts[0] == "Q-learning: study 1 (0.00 robot h so far)" and len(parts) == 4
    again = runner.invoke(app, ["peers", "--resume", "--out", str(tmp_path)])
    assert again.exit_code == 0, again.output
    assert (tmp_path / FILE).read_text() == written
    refused = runner.invoke(app, ["peers", "--resume", "--seed", "4", "--out", str(tmp_path)])
    assert refused.exit_code != 0 and "drop --seed" in str(refused.exception)
