"""The rule for changes that move results, on summaries whose verdicts are worked out by hand."""

import json
import math
from pathlib import Path

import pytest

from expnet.sweep.equivalence import compare, compare_sweeps, conclusion, inside, summaries, verdict


def s(mean: float, low: float, high: float) -> dict[str, float]:
    return {"n": 30, "mean": mean, "median": mean, "ci_low": low, "ci_high": high}


def test_a_mean_on_the_interval_s_edge_is_inside_and_a_nan_never():
    assert inside(2.0, s(1.5, 1.0, 2.0)) and inside(1.0, s(1.5, 1.0, 2.0))
    assert not inside(2.0001, s(1.5, 1.0, 2.0)) and not inside(math.nan, s(1.5, 1.0, 2.0))


def test_a_conclusion_is_the_side_of_the_reference_the_interval_lies_on():
    assert conclusion(s(14.4, 11.6, 17.4), 1.0) == "above 1"
    assert conclusion(s(0.5, 0.3, 0.8), 1.0) == "below 1"
    assert conclusion(s(1.05, 0.85, 1.26), 1.0) == "holds 1"
    assert conclusion(s(23.3, 14.5, 32.4), 0.0) == "above 0"
    assert conclusion(s(0.0, 0.0, 1.0), 0.0) == "holds 0"  # an edge on the reference holds it


def test_both_means_inside_both_intervals_and_the_same_conclusion_hold():
    # 19.3 s [16.1, 22.7] against 20.5 s [17.0, 24.1]: 20.5 is in the first, 19.3 in the second
    row = compare("study1_grounded_s", s(19.3, 16.1, 22.7), s(20.5, 17.0, 24.1))
    assert row.after_in_before and row.before_in_after and row.conclusion_before is None and row.holds


def test_one_mean_outside_the_other_s_interval_fails_even_if_the_other_way_holds():
    # a wide interval after: 19.3 is inside [15, 30], but 22.9 is outside [16.1, 22.7]
    row = compare("study1_grounded_s", s(19.3, 16.1, 22.7), s(22.9, 15.0, 30.0))
    assert row.before_in_after and not row.after_in_before and not row.holds


def test_an_effect_whose_interval_comes_to_hold_its_reference_changes_its_conclusion():
    # fresh − pre-grounded +23.3 [+14.5, +32.4] against +15 [−1, +31]: means inside each other's
    # intervals, but "above 0" became "holds 0"
    row = compare("study2_fresh_minus_pre_s", s(23.3, 14.5, 32.4), s(15.0, -1.0, 31.0))
    assert row.after_in_before and row.before_in_after
    assert (row.conclusion_before, row.conclusion_after) == ("above 0", "holds 0") and not row.holds
    assert verdict([row]) == "0 of 1 headlines hold; not: study2_fresh_minus_pre_s"


def golden() -> dict:
    return json.loads((Path(__file__).parents[1] / "golden" / "results-seed0.json").read_text())


def test_a_sweep_compared_with_itself_holds_every_headline():
    docs = [{**golden(), "seed": k} for k in range(3)]
    rows = compare_sweeps(docs, docs, list(summaries(docs)))
    assert all(r.holds for r in rows) and verdict(rows).startswith(f"all {len(rows)} headlines hold")


def test_sweeps_of_different_seeds_are_refused():
    a, b = [{**golden(), "seed": 0}], [{**golden(), "seed": 1}]
    with pytest.raises(ValueError, match="different seeds"):
        compare_sweeps(a, b, ["study1_random_s"])


def test_a_headline_undefined_on_every_seed_of_both_sweeps_holds_and_on_one_does_not():
    nothing = {"n": 0, "mean": math.nan, "median": math.nan, "ci_low": math.nan, "ci_high": math.nan}
    assert compare("study3_in_view_ratio", nothing, nothing).holds
    assert not compare("study3_in_view_ratio", nothing, s(1.0, 0.8, 1.2)).holds
