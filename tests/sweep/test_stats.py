"""Statistics over seeds: bootstrap intervals on data whose answer is known."""

import math

import numpy as np
import pytest

from expnet.core.errors import ExpnetError
from expnet.sweep.run import parse_seeds
from expnet.sweep.stats import baseline_headlines, bootstrap_ci, headlines, paired, per_run_bands, summarise


def test_constant_data_has_a_zero_width_interval():
    assert bootstrap_ci([4.0] * 7, np.random.default_rng(0)) == (4.0, 4.0)


def test_two_values_resample_to_their_extremes():
    # resampled means of (0, 1) are 0, 0.5, 1 with probabilities 1/4, 1/2, 1/4: the 2.5% and 97.5%
    # percentiles are 0 and 1
    assert bootstrap_ci([0.0, 1.0], np.random.default_rng(0)) == (0.0, 1.0)


def test_normal_data_gives_the_textbook_interval():
    x = np.random.default_rng(1).normal(10.0, 2.0, size=400)
    low, high = bootstrap_ci(x, np.random.default_rng(2))
    half = 1.96 * x.std() / math.sqrt(len(x))  # 0.196 for σ = 2, n = 400
    assert low < x.mean() < high
    assert (high - low) / 2 == pytest.approx(half, rel=0.1)


def test_summary_drops_nan_seeds():
    s = summarise([1.0, math.nan, 3.0], np.random.default_rng(0))
    assert (s["n"], s["mean"], s["median"]) == (2, 2.0, 2.0)
    assert 1.0 <= s["ci_low"] <= s["ci_high"] <= 3.0
    assert summarise([math.nan], np.random.default_rng(0))["n"] == 0


def test_the_same_generator_seed_gives_the_same_interval():
    x = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0]
    assert bootstrap_ci(x, np.random.default_rng(7)) == bootstrap_ci(x, np.random.default_rng(7))


def test_per_run_bands():
    bands = per_run_bands([[1.0, 10.0], [3.0, 10.0]], np.random.default_rng(0))
    assert bands["mean"] == [2.0, 10.0]
    assert bands["ci_low"] == [1.0, 10.0] and bands["ci_high"] == [3.0, 10.0]


def test_headlines_of_a_results_file(reference):
    r = reference(3).results
    h = headlines(r)
    assert h["study1_speedup"] == pytest.approx(
        r["study1"]["random"]["mean_time_s"] / r["study1"]["grounded_time_s"]
    )
    assert h["study1_links"] == r["study1"]["runs"][-1]["links"]
    fresh = r["study2"]["fresh"]["runs"]
    assert h["study2_fresh_first10_s"] == pytest.approx(sum(x["time_s"] for x in fresh) / len(fresh))


def runs(times, **extra):
    return [{"time_s": float(t), "reached": True, "follow_s": 1.0, **extra} for t in times]


def test_headlines_take_the_first_ten_and_the_last_five_runs():
    # 14 fresh runs of 1..14 s: the first ten average 5.5 s (all of them, 7.5 s); a Q-learner's 12
    # study-1 runs of 1..12 s: the last five average 10 s
    trial = {"time_in_view_s": 10.0, "collisions": 1}
    results = {
        "study1": {"random": {"mean_time_s": 100.0}, "grounded_time_s": 10.0,
                   "runs": runs(range(1, 21), experiences=40, links=120)},
        "study2": {"pregrounded": {"runs": runs([12.0] * 20)}, "fresh": {"runs": runs(range(1, 15))}},
        "study3": {"en": {"trials": [trial] * 3}, "wander": {"trials": [trial] * 3}},
    }  # fmt: skip
    h = headlines(results)
    assert h["study2_fresh_first10_s"] == pytest.approx(5.5)
    assert h["study2_fresh_minus_pre_s"] == pytest.approx(5.5 - 12.0)
    assert h["study2_pre_over_study1"] == pytest.approx(1.2) and h["study1_speedup"] == pytest.approx(10.0)
    q = {
        "study1": {"runs": runs(range(1, 13))},
        "study2": {"switched": {"runs": runs([4.0])}, "fresh": {"runs": runs(range(1, 15))}},
        "study3": {"trials": [trial]},
    }
    b = baseline_headlines(q)
    assert b["q_study1_last5_s"] == pytest.approx(10.0) and b["q_study2_fresh_first10_s"] == pytest.approx(
        5.5
    )


def test_seed_lists():
    assert parse_seeds("0-2,5") == [0, 1, 2, 5]
    assert parse_seeds("4, 1,4") == [1, 4]
    for bad in ("3-1", "a", "1-", ""):
        with pytest.raises(ExpnetError, match="--seeds"):
            parse_seeds(bad)


def trial(in_view, carried, collisions):
    return {"time_in_view_s": in_view, "carried_in_view_s": carried, "collisions": collisions}


def test_paired_comparisons_and_health_by_hand():
    run = lambda t, follow=0.0: {"time_s": t, "follow_s": follow, "reached": True}  # noqa: E731
    results = {
        "study1": {
            "grounded_time_s": 20.0,
            "runs": [run(100.0, 130.0)] * 5 + [run(20.0), run(20.0, 121.0)],  # run 7 follows too long
            "diagnostics": {"short_link_share": 0.05},
        },
        "study2": {
            "pregrounded": {"runs": [run(30.0), run(50.0, 200.0)]},  # mean 40, one long follow
            "fresh": {"runs": [run(70.0)] * 10 + [run(1.0)]},  # first ten: 70
        },
        "study3": {
            "en": {
                "trials": [trial(10, 0, 3), trial(40, 20, 4), trial(5, 0, 1), trial(1, 0, 9)],
                "diagnostics": {"nearest_edge_share": 0.25},
            },
            "wander": {"trials": [trial(20, 0, 5), trial(10, 10, 6), trial(5, 0, 1), trial(4, 0, 0)]},
        },
    }
    p = paired(results)
    assert p["study2_pre_over_study1"] == 2.0  # 40 / 20
    assert p["study2_fresh_minus_pre_s"] == 30.0  # 70 − 40
    assert p["study3_collisions_en_minus_wander"] == -4.0  # pairs 1–3: (3 − 5) + (4 − 6) + (1 − 1)
    # pairs 1–3 in view: 0.5, 4, 1, geometric mean 2^(1/3); not carried: 10/20 and 5/5 (wander's 0 left out)
    assert p["study3_in_view_ratio"] == pytest.approx(2 ** (1 / 3))
    assert p["study3_not_carried_ratio"] == pytest.approx(math.sqrt(0.5))
    assert p["study3_later_in_view_ratio"] == pytest.approx(0.25)  # pair 4 alone
    assert p["grounded_runs_following_over_120s"] == 2.0  # runs 1–5 are not grounded yet
    assert (p["study1_short_link_share"], p["study3_nearest_edge_share"]) == (0.05, 0.25)
    del results["study1"]["diagnostics"], results["study3"]["en"]["diagnostics"]
    p = paired(results)
    assert math.isnan(p["study1_short_link_share"]) and math.isnan(p["study3_nearest_edge_share"])
