"""The golden seed: under the lock, ``expnet reproduce --seed 0`` (full protocol) gives exactly the
committed results, field by field (the version and the environment aside). A change that moves a
number must rewrite tests/golden/results-seed0.json (``python tools/golden.py --write``)."""

import json
import os
from pathlib import Path

import pytest

from expnet.io.environment import installed_versions, lock_differences, locked_versions
from expnet.studies.reproduce import reproduce
from expnet.studies.results import check_results, differences

GOLDEN = Path(__file__).resolve().parents[1] / "golden" / "results-seed0.json"


def test_the_golden_file_is_a_valid_results_document_of_the_full_protocol():
    golden = check_results(json.loads(GOLDEN.read_text(encoding="utf-8")), str(GOLDEN))
    assert golden["seed"] == 0 and golden["quick"] is False
    assert not lock_differences(golden["environment"]["packages"], locked_versions())


def test_seed_0_under_the_lock_gives_the_committed_results(tmp_path):
    differ = lock_differences(installed_versions(), locked_versions())
    if differ and os.environ.get("EXPNET_REQUIRE_LOCK") != "1":
        pytest.skip(f"not the lock's versions: {', '.join(differ)}")
    assert not differ, "CI installs with the lock: " + ", ".join(differ)
    results = reproduce(tmp_path, seed=0, figures=False, workers=2)
    golden = json.loads(GOLDEN.read_text(encoding="utf-8"))
    found = differences(golden, results)
    assert not found, f"{len(found)} differences from {GOLDEN.name} (first 20):\n" + "\n".join(found[:20])
