"""One Gauss–Seidel sweep of (I − P) x = v in a given order, compiled (numba).

Large plans precondition their Krylov solves by such a sweep (``expnet.core.solvers``). This
module needs numba, which ``expnet[sim]`` installs; ``solvers`` imports it when a plan first needs
a sparse solve, and factorises the triangle with SciPy's SuperLU without it.

The sweep reads the system in its own order: ``at[i]`` is experience i's place, and the lower
triangle is what each experience's row holds of the experiences before it. Both loops pass over
the entries once, in memory order (a sweep over P's rows in the permuted order would jump about
memory at every row: on the 10⁵-experience grid of ``bench/bench_core.py`` that cost 8 matrix
products a sweep, this costs about 1).

Examples:
    >>> import numpy as np
    >>> # P: 0 → 1 w.p. 0.5, 1 → 2 w.p. 0.5, 2 → 0 w.p. 0.5; the order 2, 1, 0
    >>> indptr, indices, data = np.array([0, 1, 2, 3]), np.array([1, 2, 0]), np.array([0.5, 0.5, 0.5])
    >>> at = np.array([2, 1, 0])
    >>> lower = lower_in_order(indptr, indices, data, at)
    >>> sweep(*lower, np.array([2, 1, 0]), np.array([1.0, 1.0, 1.0])).tolist()  # x2 = 1, x1 = 1 + x2/2, x0 = 1 + x1/2
    [1.75, 1.5, 1.0]
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

Lower = tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]
"""The lower triangle of I − P in an order: row starts, columns (places), −entries, diagonal."""


@njit(cache=True)
def _lower_in_order(indptr, indices, data, at):  # type: ignore[no-untyped-def]
    m = len(at)
    count = np.zeros(m + 1, dtype=np.int64)
    diagonal = np.ones(m)
    for i in range(m):
        k = at[i]
        for e in range(indptr[i], indptr[i + 1]):
            j = indices[e]
            if j == i:
                diagonal[k] -= data[e]
            elif at[j] < k:
                count[k + 1] += 1
    start = np.cumsum(count)
    fill = start[:-1].copy()
    places = np.empty(start[m], dtype=np.int64)
    values = np.empty(start[m])
    for i in range(m):
        k = at[i]
        for e in range(indptr[i], indptr[i + 1]):
            j = indices[e]
            if j != i and at[j] < k:
                places[fill[k]] = at[j]
                values[fill[k]] = data[e]
                fill[k] += 1
    return start, places, values, diagonal


@njit(cache=True)
def _sweep(start, places, values, diagonal, order, v):  # type: ignore[no-untyped-def]
    m = len(order)
    y = np.empty(m)
    for k in range(m):
        s = v[order[k]]
        for e in range(start[k], start[k + 1]):
            s += values[e] * y[places[e]]
        y[k] = s / diagonal[k]
    x = np.empty(m)
    for k in range(m):
        x[order[k]] = y[k]
    return x


def lower_in_order(
    indptr: NDArray[np.integer],
    indices: NDArray[np.integer],
    data: NDArray[np.float64],
    at: NDArray[np.int64],
) -> Lower:
    """The lower triangle of I − P, P given as CSR, with experience i at place ``at[i]``.

    Duplicate entries of P are summed, as in a sparse product; the diagonal is 1 − P_ii.
    """
    return _lower_in_order(indptr, indices, np.asarray(data, dtype=np.float64), at)  # type: ignore[no-any-return]


def sweep(
    start: NDArray[np.int64],
    places: NDArray[np.int64],
    values: NDArray[np.float64],
    diagonal: NDArray[np.float64],
    order: NDArray[np.int64],
    v: NDArray[np.float64],
) -> NDArray[np.float64]:
    """The x, in the experiences' own order, with (the lower triangle of I − P) x = v: experience
    ``order[k]`` at place k, each from those before it."""
    return _sweep(start, places, values, diagonal, order, np.ascontiguousarray(v, dtype=np.float64))  # type: ignore[no-any-return]
