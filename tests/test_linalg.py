"""The one conjugate-gradient solve (linalg/cg.py): its stopping rule and result, with
Jacobi and with the AMG cycle, one right-hand side or several."""
import numpy as np
import pytest
import scipy.sparse as sp

from mpsimplicit.linalg import CGResult, Jacobi, cg
from mpsimplicit.pressure.implicit.hierarchy import CyclePreconditioner, Hierarchy


def _laplacian(n=40, shift=0.01):
    """The 2D five-point Laplacian plus a small shift (SPD), n^2 rows."""
    e = np.ones(n)
    t = sp.diags([-e[:-1], 2 * e, -e[:-1]], [-1, 0, 1])
    A = sp.kronsum(t, t) + shift * sp.eye(n * n)
    return sp.csr_matrix(A)


def test_stops_by_the_relative_tolerance_and_solves():
    A = _laplacian()
    b = np.random.default_rng(0).random(A.shape[0])
    x, res = cg(A, b, rtol=1e-8, maxiter=2000)
    assert isinstance(res, CGResult) and res.converged and res.iterations > 10
    r = np.linalg.norm(b - A @ x)
    assert r <= 1.001e-8 * np.linalg.norm(b)
    assert res.residual <= 1e-8
    # one iteration fewer does not meet the rule: the count is the first that does
    x1, r1 = cg(A, b, rtol=1e-8, maxiter=res.iterations - 1)
    assert not r1.converged and np.linalg.norm(b - A @ x1) > 1e-8 * np.linalg.norm(b)


def test_absolute_tolerance_wins_when_larger():
    A = _laplacian()
    b = np.random.default_rng(1).random(A.shape[0])
    nb = np.linalg.norm(b)
    _, loose = cg(A, b, rtol=1e-12, atol=1e-3 * nb, maxiter=2000)
    _, tight = cg(A, b, rtol=1e-12, atol=0.0, maxiter=2000)
    assert loose.converged and tight.converged
    assert loose.iterations < tight.iterations
    assert loose.residual <= 1e-3


def test_columns_in_step_equal_separate_solves_bit_for_bit():
    """Three right-hand sides solved in step give each column's separate solve exactly
    (the same operations in the same order); a zero column is solved by zero."""
    A = _laplacian(30)
    rng = np.random.default_rng(2)
    B = rng.random((A.shape[0], 3))
    B[:, 2] = 0.0
    X0 = rng.random(B.shape)
    X, res = cg(A, B, X0, rtol=1e-9, maxiter=2000)
    assert res.converged
    for c in range(2):
        xc, rc = cg(A, B[:, c], X0[:, c], rtol=1e-9, maxiter=2000)
        assert np.array_equal(X[:, c], xc)
    assert np.all(X[:, 2] == 0.0)
    assert res.iterations == max(cg(A, B[:, c], X0[:, c], rtol=1e-9, maxiter=2000)[1]
                                 .iterations for c in range(2))


def test_amg_cycle_and_jacobi_reach_the_same_solution():
    A = _laplacian(60)
    b = np.random.default_rng(3).random(A.shape[0])
    hier = Hierarchy(A)
    xa, ra = cg(A, b, rtol=1e-10, maxiter=2000, M=CyclePreconditioner(hier, hier._none))
    xj, rj = cg(A, b, rtol=1e-10, maxiter=2000, M=Jacobi(A.diagonal()))
    assert ra.converged and rj.converged and ra.iterations < rj.iterations / 3
    np.testing.assert_allclose(xa, xj, rtol=0, atol=1e-8 * np.abs(xj).max())


def test_failure_is_flagged_not_silent():
    A = _laplacian()
    b = np.ones(A.shape[0])
    _, res = cg(A, b, rtol=1e-12, maxiter=3)
    assert not res.converged and res.iterations == 3 and res.residual > 1e-12
    with pytest.raises(ValueError, match="up to 3"):
        cg(A, np.ones((A.shape[0], 4)))
