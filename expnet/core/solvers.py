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
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The x with (I − P) x = c for the m×m sparse P given as CSR (data, indices, indptr); and the
    residual.

    BiCGSTAB from ``guess``, unpreconditioned, to a relative residual of ``rtol``: P is
    substochastic and, with unseen outcomes kept, leaks at every experience, so it converges in a
    few dozen products (47 on the 10⁵-experience grid of ``bench/bench_core.py``, 0.12 s, against
    0.22 s for an incomplete LU alone; one run). Should it fail, restarted GMRES, which goes first
    when the right-hand side is zero at most experiences (Eq. 8's, nonzero next to the goal only),
    where BiCGSTAB breaks down; then BiCGSTAB preconditioned by an incomplete LU (drop tolerance
    10⁻⁵); then SuperLU's direct solve.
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
