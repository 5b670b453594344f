"""``expnet sweep --study``: a study of one's own, of a few lines, over seeds on Dask."""

import json
from pathlib import Path

import pytest

from expnet.core.errors import ExpnetError
from expnet.studies.engine import Call
from expnet.studies.setup import Budget
from expnet.sweep.studies import load_study, study_sweep

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "first_run.py"
REF = f"{EXAMPLE}:FirstRun"
TINY = Budget(runs=1, random_trials=1, trials=1, duration_s=5.0, run_limit_s=12.0)


def test_each_seed_runs_the_studys_parts_and_the_summary_is_their_mean(tmp_path):
    from distributed import Client

    from expnet.core.params import Params
    from expnet.studies.engine import Checkpoint
    from expnet.studies.workers import run_parts

    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None) as client:
        summary = study_sweep([2, 3], tmp_path, REF, budget=TINY, client=client)
    assert summary["seeds"] == [2, 3] and not summary["failed"]
    rows = [json.loads((tmp_path / f"seed-00{s}" / "results.json").read_text())["headlines"] for s in (2, 3)]
    first = summary["headlines"]["first run (s)"]
    assert first["n"] == 2 and first["mean"] == pytest.approx(
        (rows[0]["first run (s)"] + rows[1]["first run (s)"]) / 2
    )
    # the same numbers as the study's parts run here, with no sweep
    study = load_study(REF)(TINY)
    here = run_parts(study, Call(2, Params(), TINY), Checkpoint(None, "test", {}))
    assert study.headlines(here) == rows[0]
    assert not (tmp_path / "seed-002" / "checkpoint.json").exists()  # removed once the seed is written
    assert "| first run (s) | 2 |" in (tmp_path / "study.md").read_text()


@pytest.mark.parametrize(
    ("ref", "fragment"),
    [
        ("first_run.py", "expected FILE.py:NAME"),
        ("no/such/file.py:Study", "no such file"),
        (f"{EXAMPLE}:Missing", "has no study 'Missing'"),
        ("expnet.no_such_module:Study", "No module named"),
    ],
)
def test_a_bad_study_reference_is_refused_in_one_line(ref, fragment):
    with pytest.raises(ExpnetError, match=fragment) as err:
        load_study(ref)
    assert "\n" not in str(err.value)
