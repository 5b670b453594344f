"""The sparse linear solves of large plans (SciPy), and the sizes from which they are used.

Policy evaluation (Eq. 5 and Eq. 8 under a fixed policy) is one linear system (I − P) x = c with P
the policy's rows of Eq. 6. Small systems are solved densely (numpy); from ``DENSE_LIMIT``
plannable experiences, sparsely, by the Krylov solvers below.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

DENSE_LIMIT = 100
"""Policy evaluation solves a dense system up to this many plannable experiences, a sparse one
(SciPy) beyond."""
SPARSE_FROM = 2048
"""From this many experiences the hops to the goal are found by SciPy's ``csgraph``, and from this
many links Eq. 5's sums are a sparse product."""
SPARSE = True
"""Solve large networks by policy iteration with sparse evaluation (needs SciPy); ``False``, or no
SciPy: value iteration, as before 0.3."""


COMPILED = True
"""Precondition large plans by the compiled sweep when numba is installed; ``False``: by SuperLU's
factorised triangle, as without numba."""


def _compiled() -> Any:
    """``expnet.core.triangle`` (the compiled Gauss–Seidel sweep), or ``None`` without numba or
    with ``COMPILED`` off."""
    if not COMPILED:
        return None
    try:
        from expnet.core import triangle
    except ImportError:
        return None
    return triangle


def sparse_available() -> bool:
    """Whether SciPy's sparse solvers can be imported (large plans need them)."""
    try:
        import scipy.sparse.linalg  # noqa: F401
    except ImportError:
        return False
    return True


EXACT, ROUGH = 1e-12, 1e-6  # relative residuals of an exact and of a rough sparse evaluation


def sparse_solve(
    csr: tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]],
    c: NDArray[np.float64],
    guess: NDArray[np.float64] | None = None,
    rtol: float = EXACT,
    order: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The x with (I − P) x = c for the m×m sparse P given as CSR (data, indices, indptr); and the
    residual.

    With ``order`` (an estimate of x: the last policy's times, or the hops to the goal), first
    Krylov preconditioned by one Gauss–Seidel sweep in that order: with the experiences sorted by
    it, a policy's steps mostly go to lower values, so the lower triangle of I − P holds most of
    the system and one triangular solve nearly inverts it. Over the outcomes seen nothing leaks and
    the unpreconditioned solvers need hundreds of products (the 10⁵-experience grid of
    ``bench/bench_core.py``); preconditioned, a few dozen (``docs/performance.md``).

    Then (or without ``order``) BiCGSTAB from ``guess``, unpreconditioned, to a relative residual of
    ``rtol``: P is substochastic and, with unseen outcomes kept, leaks at every experience, so it
    converges in a few dozen products (47 on that grid, 0.12 s, against 0.22 s for an incomplete
    LU alone; one run). Should it fail, restarted GMRES, which goes first when the right-hand side
    is zero at most experiences (Eq. 8's, nonzero next to the goal only), where BiCGSTAB breaks
    down; then BiCGSTAB preconditioned by an incomplete LU (drop tolerance 10⁻⁵); then SuperLU's
    direct solve.
    """
    import warnings

    import scipy.sparse as sparse
    from scipy.sparse.linalg import (
        LinearOperator,
        MatrixRankWarning,
        bicgstab,
        gmres,
        spilu,
        spsolve,
    )

    m = len(c)
    P = sparse.csr_matrix(csr, shape=(m, m))
    scale = 1.0 + float(np.abs(c).max())
    operator = LinearOperator((m, m), matvec=lambda v: v - P @ v, dtype=np.float64)

    limit = max(1e-9, 1e3 * rtol) * scale

    def accepted(x: NDArray[np.float64], info: int) -> NDArray[np.float64] | None:
        residual = np.abs(x - P @ x - c)
        ok = info == 0 and np.all(np.isfinite(x)) and residual.max() <= limit
        return residual if ok else None

    krylov: list[tuple[Any, dict[str, int]]] = [
        (bicgstab, {"maxiter": 400}),
        (gmres, {"restart": 30, "maxiter": 20}),
    ]
    if np.count_nonzero(c) < m // 2:
        krylov.reverse()  # zero at most experiences (Eq. 8's, near the goal): BiCGSTAB breaks down
    if order is not None:
        x = _gauss_seidel_krylov(P, operator, c, guess, rtol, scale, order, krylov[0])
        if x is not None and (residual := accepted(x, 0)) is not None:
            return x, residual
    for method, options in krylov:
        x, info = method(operator, c, x0=guess, rtol=rtol, atol=rtol * scale, **options)
        if (residual := accepted(x, info)) is not None:
            return np.asarray(x, dtype=np.float64), residual
    A = (sparse.identity(m, format="csr") - P).tocsc()
    with warnings.catch_warnings():
        warnings.simplefilter("error", MatrixRankWarning)
        try:
            ilu = spilu(A, drop_tol=1e-5)
            M = LinearOperator(A.shape, ilu.solve)
            x, info = bicgstab(A, c, x0=guess, rtol=1e-12, atol=1e-12 * scale, M=M, maxiter=100)
            if (residual := accepted(x, info)) is not None:
                return np.asarray(x, dtype=np.float64), residual
        except (MatrixRankWarning, RuntimeError, ValueError):
            pass
        try:
            x = np.asarray(spsolve(A, c), dtype=np.float64)
        except (MatrixRankWarning, RuntimeError, ValueError):
            return np.full(m, np.nan), np.full(m, np.inf)
    return x, np.abs(A @ x - c)


def _gauss_seidel_krylov(
    P: Any,
    operator: Any,
    c: NDArray[np.float64],
    guess: NDArray[np.float64] | None,
    rtol: float,
    scale: float,
    order: NDArray[np.float64],
    krylov: tuple[Any, dict[str, int]],
) -> NDArray[np.float64] | None:
    """``sparse_solve``'s first try: ``krylov`` on (I − P) x = c with the experiences sorted by
    ``order``, preconditioned by the lower triangle (a Gauss–Seidel sweep); ``None`` if it fails.

    With numba the sweep is compiled (``expnet.core.triangle``) and the Krylov solver works on the
    system as it stands, the sweep reading it in the order; without, SuperLU factorises the
    permuted triangle and the solver works on the permuted system. The two are the same solve in
    exact arithmetic and agree to the solver's tolerance (a test); at 10⁵ experiences SuperLU's
    factorisation took half a plan's time, and on the two-object study's networks of hundreds of
    experiences the compiled sweep's plans take 0.6–0.9 of the time, with the same actions
    (docs/performance.md).

    Keeping one policy's triangle for the next policies' solves was tried: the stale sweep needs so
    many more products that plans at 10⁵ took three times as long.
    """
    import scipy.sparse as sparse
    from scipy.sparse.linalg import LinearOperator, splu

    m = len(c)
    perm = np.argsort(np.where(np.isfinite(order), order, np.inf), kind="stable")
    at = np.empty(m, dtype=np.int64)
    at[perm] = np.arange(m)  # each experience's place in the order
    if (triangle := _compiled()) is not None:
        start, places, values, diagonal = triangle.lower_in_order(P.indptr, P.indices, P.data, at)
        if np.any(diagonal <= 0.0):
            return None  # a step that stays with certainty: no sweep can divide by it
        M = LinearOperator(
            (m, m),
            lambda v: triangle.sweep(start, places, values, diagonal, perm, v.ravel()),
            dtype=np.float64,
        )
        return _preconditioned(krylov, operator, c, guess, rtol, scale, M)

    coo = P.tocoo()
    diagonal = np.arange(m)
    rows, cols = np.r_[at[coo.row], diagonal], np.r_[at[coo.col], diagonal]
    data = np.r_[-coo.data, np.ones(m)]  # I − P, permuted, duplicates summed below
    A = sparse.csr_matrix((data, (rows, cols)), shape=(m, m))
    below = rows >= cols
    lower = sparse.csc_matrix((data[below], (rows[below], cols[below])), shape=(m, m))
    if np.any(lower.diagonal() <= 0.0):
        return None  # a step that stays with certainty: no sweep can divide by it
    try:  # the triangle factorised as it stands (no reordering, no pivoting): no fill, one pass
        factor = splu(lower, permc_spec="NATURAL", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    except RuntimeError:
        return None
    M = LinearOperator((m, m), lambda v: np.asarray(factor.solve(v), dtype=np.float64), dtype=np.float64)
    y = _preconditioned(krylov, A, c[perm], None if guess is None else guess[perm], rtol, scale, M)
    return None if y is None else y[at]


def _preconditioned(
    krylov: tuple[Any, dict[str, int]],
    A: Any,
    c: NDArray[np.float64],
    start: NDArray[np.float64] | None,
    rtol: float,
    scale: float,
    M: Any,
) -> NDArray[np.float64] | None:
    """``krylov`` on A x = c from ``start``, preconditioned by M; ``None`` if it fails."""
    import warnings

    method, options = krylov
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a breakdown shows in ``info``; the caller checks the residual
        try:
            x, info = method(A, c, x0=start, rtol=rtol, atol=rtol * scale, M=M, **options)
        except (RuntimeError, ValueError, np.linalg.LinAlgError):
            return None
    if info != 0 or not np.all(np.isfinite(x)):
        return None
    return np.asarray(x, dtype=np.float64)
