"""The sparse solves of large plans: the compiled Gauss–Seidel sweep and SuperLU's agree."""

import numpy as np
import pytest
import scipy.sparse as sparse
from scipy.sparse.linalg import LinearOperator, bicgstab

from expnet.core import solvers, triangle


def substochastic(rng, m, per_row=4, leak=0.05):
    """A random P whose rows sum to 1 − leak, with duplicate entries and some self-steps."""
    rows = np.repeat(np.arange(m), per_row)
    cols = rng.integers(m, size=m * per_row)
    weights = rng.random(m * per_row)
    weights *= (1.0 - leak) / np.bincount(rows, weights=weights)[rows]
    P = sparse.csr_matrix((weights, cols, np.arange(0, m * per_row + 1, per_row)), shape=(m, m))
    return P


def test_the_gathered_triangle_is_the_permuted_matrixs_lower_triangle():
    rng = np.random.default_rng(0)
    m = 40
    P = substochastic(rng, m)
    perm = rng.permutation(m)
    at = np.empty(m, dtype=np.int64)
    at[perm] = np.arange(m)
    start, places, values, diagonal = triangle.lower_in_order(P.indptr, P.indices, P.data, at)
    permuted = (sparse.identity(m) - P).toarray()[np.ix_(perm, perm)]
    mine = np.diag(diagonal)
    for k in range(m):
        for e in range(start[k], start[k + 1]):
            mine[k, places[e]] -= values[e]
    np.testing.assert_allclose(mine, np.tril(permuted), atol=1e-15)
    v = rng.random(m)
    np.testing.assert_allclose(triangle.sweep(start, places, values, diagonal, perm, v)[perm],
                               np.linalg.solve(np.tril(permuted), v[perm]), rtol=1e-12)  # fmt: skip


@pytest.mark.parametrize("seed", range(4))
def test_the_compiled_sweep_and_superlu_solve_alike(seed, monkeypatch):
    rng = np.random.default_rng(seed)
    m = 300
    P = substochastic(rng, m, leak=0.02)
    c = rng.random(m) * 10
    order = rng.random(m)
    exact = np.linalg.solve(np.eye(m) - P.toarray(), c)
    operator = LinearOperator((m, m), matvec=lambda v: v - P @ v, dtype=np.float64)

    def first_try():  # sparse_solve's preconditioned Krylov, before any fallback
        return solvers._gauss_seidel_krylov(
            P, operator, c, None, 1e-12, 1 + c.max(), order, (bicgstab, {"maxiter": 400})
        )

    compiled = first_try()
    monkeypatch.setattr(solvers, "COMPILED", False)  # as without numba: SuperLU's factorised triangle
    factorised = first_try()
    np.testing.assert_allclose(factorised, exact, rtol=1e-9)
    np.testing.assert_allclose(compiled, exact, rtol=1e-9)
    np.testing.assert_allclose(compiled, factorised, rtol=1e-10)
