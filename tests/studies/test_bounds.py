"""The hand-written controllers that bound what the robot can do with Table 3's actions."""

import math
from types import SimpleNamespace

import pytest

from expnet import Params
from expnet.studies.bounds import CentreThenForward, RowThenColumn, run_bounds
from expnet.studies.results import ResultsFileError, check_bounds
from expnet.studies.setup import Budget


def seen(x, y, haptic=False):
    return SimpleNamespace(sensation={"detected": True, "x": x, "y": y, "haptic": haptic})


def test_study_1s_controller_centres_the_column_then_drives_forward():
    c = CentreThenForward(Params())
    assert c.command(seen(200.0, 100.0)).motor == (0.0, -5.0)  # right of the middle: turn right
    assert c.command(seen(100.0, 100.0)).motor == (0.0, 5.0)
    assert c.command(seen(169.0, 100.0)).motor == (100.0, 0.0)  # within 10 px of 160: forward
    assert c.command(seen(151.0, 100.0)).motor == (100.0, 0.0)
    assert c.reached(seen(160.0, 220.0, haptic=True)) and not c.reached(seen(160.0, 220.0))


def test_study_2s_controller_fixes_the_row_then_the_column():
    c = RowThenColumn(Params(), (50.0, 80.0, 15.0))
    assert c.command(seen(200.0, 120.0)).motor == (-100.0, 0.0)  # too low in the image: back up
    assert c.command(seen(200.0, 60.0)).motor == (100.0, 0.0)  # too high: forward
    assert c.command(seen(200.0, 87.0)).motor == (0.0, -5.0)  # row within 8 px: turn the blob left
    assert c.command(seen(20.0, 75.0)).motor == (0.0, 5.0)
    assert c.reached(seen(60.0, 90.0)) and not c.reached(seen(70.0, 90.0))


def test_the_bounds_reach_every_goal_in_about_ten_seconds():
    bounds = run_bounds(5, Params(), Budget(runs=3, run_limit_s=120.0))
    for study in ("study1", "study2"):
        runs = bounds[study]["runs"]
        assert [r["run"] for r in runs] == [1, 2, 3] and all(r["reached"] for r in runs)
        assert 1.0 < bounds[study]["mean_time_s"] < 30.0
        assert bounds[study]["mean_time_s"] == pytest.approx(sum(r["time_s"] for r in runs) / 3)
    assert check_bounds(bounds, "bounds") == bounds
    assert run_bounds(5, Params(), Budget(runs=3, run_limit_s=120.0)) == bounds  # seeded


def test_a_bounds_section_whose_mean_disagrees_is_refused():
    runs = [{"run": 1, "time_s": 4.0, "reached": True}, {"run": 2, "time_s": 6.0, "reached": True}]
    good = {"study1": {"runs": runs, "mean_time_s": 5.0}, "study2": {"runs": runs, "mean_time_s": 5.0}}
    assert check_bounds(good, "b") == good
    with pytest.raises(ResultsFileError, match="mean_time_s"):
        check_bounds({**good, "study2": {"runs": runs, "mean_time_s": 7.0}}, "b")
    with pytest.raises(ResultsFileError, match="time_s"):
        check_bounds({**good, "study1": {"runs": [{**runs[0], "time_s": math.nan}], "mean_time_s": 4.0}}, "b")
