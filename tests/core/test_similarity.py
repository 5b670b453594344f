import math

import numpy as np
import pytest

from expnet import Params, link_similarity, recognition_radius, recognition_score


def test_recognition_radius_is_34_3_px_for_table_4():
    # prior · exp(−r²/σ²) = E_t  ⇒  r = sqrt(2000 · ln(0.9 / 0.5)) = sqrt(1175.57) = 34.287
    assert recognition_radius(2000.0, 0.9, 0.5) == pytest.approx(34.2866, abs=1e-4)


def test_recognition_radius_edges():
    assert recognition_radius(2000.0, 0.5, 0.5) == 0.0
    assert recognition_radius(2000.0, 0.9, 0.0) == math.inf


def test_recognition_score_eq1_by_hand():
    # 0.9 · exp(−(30² + 40²) / 2000) = 0.9 · exp(−1.25) = 0.25786
    score = recognition_score([130.0, 140.0], [[100.0, 100.0], [130.0, 140.0]], [2000.0, 2000.0], 0.9)
    np.testing.assert_allclose(score, [0.9 * math.exp(-1.25), 0.9])


def test_link_similarity_eq3_forward_vs_backward_and_close_speeds():
    var = [750.0, 1.5]
    # (100 − (−100))² / 750 = 53.3 → e^−53.3 ≈ 7e−24: two different actions
    assert link_similarity([100.0, 0.0], [-100.0, 0.0], var) < 1e-20
    # (110 − 100)² / 750 = 0.1333 → 0.8752 > L_t = 0.5: the same action
    assert link_similarity([100.0, 0.0], [110.0, 0.0], var) == pytest.approx(math.exp(-100 / 750))
    # left vs right at 5 deg/s: 10² / 1.5 = 66.7 → distinct
    assert link_similarity([0.0, 5.0], [0.0, -5.0], var) < 1e-28


def test_paper_speeds_would_merge_forward_and_backward():
    # docs/design.md §3: at Table 3's printed 10 mm/s, exp(−20²/750) = 0.587 > L_t: why we use 100 mm/s
    assert link_similarity([10.0, 0.0], [-10.0, 0.0], [750.0, 1.5]) > Params().link_threshold
