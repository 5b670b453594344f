"""The peers over seeds, worked out by hand: a criterion met on some seeds, zero-shot shares, the
ratio, the table's cells, and the figure drawn."""

import math

from expnet.sweep.peers import learning_curves, peers_table, seed_row, summarise_peers

BUDGET = {"hours": 1.0, "hold": 2, "run_limit_s": 600.0, "zero_shot_runs": 2, "zero_shot_limit_s": 120.0,
          "trials": 1, "duration_s": 300.0}  # fmt: skip


def learned(times):
    """A learning part's runs, all reached, against a bound of 10 s (the criterion: 15 s); the
    criterion's robot time is recomputed from them, not read."""
    runs, spent = [], 0.0
    for t in times:
        spent += t
        runs.append({"time_s": t, "reached": True, "robot_s": spent})
    return {"runs": runs, "criterion_robot_s": None, "robot_s": spent, "bound_s": 10.0}


# study 1's windows of 5 first within 15 s at run 6 (20 + 4 × 10 = 60 / 5 = 12) and again at run 7:
# held for 2 (the budget's hold) from run 6, at 100 s of robot time
MET_AT_100 = [40.0, 20.0, 10.0, 10.0, 10.0, 10.0, 10.0]
MET_AT_210 = [
    100.0,
    60.0,
    10.0,
    10.0,
    10.0,
    10.0,
    10.0,
    10.0,
    10.0,
]  # from run 7 (runs 3–7 all 10 s), at 210 s
NEVER = [50.0, 70.0]


def doc(seed, times, reached, ratio):
    zero = {"box": [1.0, 2.0, 3.0], "runs": [{"time_s": 5.0, "reached": r} for r in reached],
            "reached": sum(reached)}  # fmt: skip
    return {
        "seed": seed, "budget": BUDGET, "bounds": {"study1": 10.0, "study2": 12.0},
        "learners": {
            "gcdqn": {"parts": {"study 1": learned(times), "study 2": learned([30.0, 30.0]),
                                "study 2, zero-shot, frozen": zero, "held-out, frozen": {"boxes": [zero, zero, zero]},
                                "held-out, learning": {"boxes": [zero, zero, zero | {"reached": 0}]}}},
            "q": {"parts": {"study 1": learned(NEVER), "study 3": {"ratio": ratio}}},
        },
    }  # fmt: skip


def test_one_seed_row_by_hand():
    row = seed_row(doc(0, MET_AT_100, [True, False], 0.5), "gcdqn")
    assert row == {"study1_criterion_s": 100.0, "study1_last5_s": 10.0, "study2_criterion_s": None,
                   "study2_zero_shot_frozen": 0.5, "held_out_frozen": 0.5,
                   "held_out_learning": 2 / 6}  # fmt: skip
    assert seed_row(doc(0, MET_AT_100, [True], 0.5), "q") == {
        "study1_criterion_s": None, "study1_last5_s": None, "study3_ratio": 0.5,  # fewer than 5 reached
    }  # fmt: skip


def test_over_seeds_a_criterion_counts_the_seeds_that_met_it(tmp_path):
    docs = [
        doc(0, MET_AT_100, [True, True], 0.5),
        doc(1, NEVER, [False, False], 1.5),
        doc(2, MET_AT_210, [True, False], 1.0),
    ]
    stats = summarise_peers(docs)
    crit = stats["learners"]["gcdqn"]["study1_criterion_s"]
    assert (crit["met"], crit["seeds"], crit["mean"]) == (2, 3, 155.0)
    assert stats["learners"]["gcdqn"]["held_out_frozen"]["mean"] == 0.5
    assert math.isclose(stats["learners"]["q"]["study3_ratio"]["mean"], 1.0)
    table = peers_table(stats)  # one row per number, one column per learner
    assert table[0] == "| | goal-conditioned DQN + HER | Q-learning |"
    cells = {row.split(" | ")[0].removeprefix("| "): row.split(" | ")[1:] for row in table[2:]}
    assert cells["study 1: robot time to criterion (min)"][0] == "2.6 [1.7, 3.5]".join(["2/3 met: ", ""])
    assert cells["study 1: robot time to criterion (min)"][1] == "0/3 met |"
    assert cells["study 2's box, from study 1 (min)"] == ["0/3 met", "– |"]
    assert cells["3 held-out boxes, zero-shot, frozen: reached"][0].startswith("50%")
    assert cells["study 3: time in view ÷ wander's"][0] == "–" and cells["study 3: time in view ÷ wander's"][
        1
    ].startswith("1 [")
    assert learning_curves(docs, tmp_path / "curves.png").read_bytes()[:4] == b"\x89PNG"
