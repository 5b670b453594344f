"""Every benchmark and analysis script starts: its imports resolve and it prints its usage."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCH = sorted(p.name for p in (ROOT / "bench").glob("*.py"))
ANALYSES = sorted(
    p.stem for p in (ROOT / "analyses").glob("*.py") if p.stem not in ("__init__", "study3_cell")
)


def _usage(args):
    done = subprocess.run(
        [sys.executable, *args, "--help"], cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert "usage:" in done.stdout


@pytest.mark.parametrize("name", BENCH)
def test_a_benchmark_prints_its_usage(name):
    _usage([f"bench/{name}"])


@pytest.mark.parametrize("name", ANALYSES)
def test_an_analysis_prints_its_usage(name):
    _usage(["-m", f"analyses.{name}"])


def test_the_factorial_cell_is_a_study_the_sweep_loads():
    from expnet.studies.setup import Budget
    from expnet.sweep.studies import load_study

    cell = load_study(str(ROOT / "analyses" / "study3_cell.py") + ":Cell")(Budget.quick())
    assert [p.name for p in cell.parts()][:2] == ["study 1", "study 2, pre-grounded"]
