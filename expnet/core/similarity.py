"""The paper's Gaussian similarity measures as pure functions (Eq. 1 and Eq. 3).

Both compare elements with exp(−(a − b)² · ν) where ν = 1/σ² is the reciprocal of Table 4's variance
(no factor 2; docs/design.md §2).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray


def squared_distance(a: ArrayLike, b: ArrayLike, variances: ArrayLike) -> NDArray[np.float64]:
    """Σ_g (a_g − b_g)² / σ²_g over the last axis, broadcasting a against b."""
    return weighted_squared_distance(a, b, np.divide(1.0, variances))


def weighted_squared_distance(
    a: ArrayLike, b: ArrayLike, weights: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Σ_g ν_g (a_g − b_g)² over the last axis, with ν_g = 1/σ²_g given (a per-frame caller's)."""
    diff = np.subtract(a, b, dtype=np.float64)
    return np.asarray((diff * diff) @ weights)


def link_similarity(a: ArrayLike, b: ArrayLike, variances: ArrayLike) -> NDArray[np.float64]:
    """Eq. 3: P(l_i = l_j) = Π_k exp(−(k_i − k_j)² / σ²_k), broadcasting over leading axes.

    Examples:
        >>> link_similarity([100.0, 0.0], [[100.0, 0.0], [-100.0, 0.0]], [750.0, 10.0]).round(4)
        array([1., 0.])
    """
    return np.exp(-squared_distance(a, b, variances))


def recognition_score(
    sensation: ArrayLike, experiences: ArrayLike, variances: ArrayLike, prior: float
) -> NDArray[np.float64]:
    """Eq. 1: P(e_i = e_j) = prior · Π_g exp(−(g_i − g_j)² / σ²_g) for each row of ``experiences``.

    Args:
        sensation: the compared continuous elements of the new sensation, shape (G,).
        experiences: the same elements of each candidate experience, shape (N, G).
        variances: σ²_g, shape (G,).
        prior: P(e_j, t | e_i, t − 1), the same for every candidate (Table 4: 0.9).

    Examples:
        >>> recognition_score([100.0, 100.0], [[100.0, 100.0], [110.0, 100.0]], [1000.0, 1000.0], 0.9).round(4)
        array([0.9   , 0.8144])
    """
    return prior * np.exp(-squared_distance(experiences, sensation, variances))


def recognition_radius(variance: float, prior: float, threshold: float) -> float:
    """Distance along one element at which Eq. 1's score falls to the threshold E_t.

    prior · exp(−r²/σ²) = E_t  ⇒  r = sqrt(σ² · ln(prior / E_t)); 34.3 px for Table 4's values.
    Returns 0 when the prior is already at or below the threshold (nothing is ever recognised).

    Examples:
        >>> round(recognition_radius(1000.0, 0.9, 0.5), 1)  # sqrt(1000 · ln(0.9 / 0.5)) px
        24.2
    """
    if prior <= threshold:
        return 0.0
    if threshold <= 0.0:
        return math.inf
    return math.sqrt(variance * math.log(prior / threshold))
