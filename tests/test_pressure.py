import numpy as np
import pytest
import scipy.sparse as sp

from mpsimplicit import cases
from mpsimplicit import operators as ops
from mpsimplicit.particles import DUMMY
from mpsimplicit.boundaries.free_surface import detect as detect_free_surface
from mpsimplicit.pressure.implicit import AMGCG, assemble


def surface_of(model):
    """The model's neighbour list built at its positions, and its free-surface flags."""
    s = model.state
    model.neighbors.build(s.x)
    g = model.geometry()
    n = ops.number_density(g, model.weight, model.c_density.re)
    cnt = ops.neighbor_count(g, model.c_density.re)
    return detect_free_surface(s.kind, n, cnt, model.c_density.n0, model.c_density.count,
                               model.surface.beta, model.surface.beta_count)


def tank_system(l0=0.02, **kw):
    model, _ = cases.build("hydrostatic", l0=l0, **kw)
    s = model.state
    surf = surface_of(model)
    return model, surf, assemble(s.x, model.neighbors, s.kind, surf, model.weight,
                                 model.c_laplacian)


def test_free_surface_is_top_row_and_dry_walls():
    model, surf, _ = tank_system()
    s = model.state
    fl = s.kind == 0
    top = fl & (s.x[:, 1] > 0.3 - 0.02)
    assert np.all(surf[top])
    assert not np.any(surf[fl & (s.x[:, 1] < 0.3 - 0.05)])
    assert not np.any(surf[s.kind == DUMMY])


def test_matrix_symmetric_positive_definite():
    _, _, system = tank_system()
    A = system.A
    assert sp.isspmatrix_csr(A) or A.format == "csr"
    assert abs(A - A.T).max() < 1e-12 * abs(A).max()
    eig_min = np.linalg.eigvalsh(A.toarray()).min()
    assert eig_min > 0
    assert np.all(A.diagonal() > 0)
    assert A.has_sorted_indices


def test_assembly_rows_hold_together_when_a_position_is_nan():
    """A non-finite position (a blow-up between two neighbour builds) reaches the
    assembly: its pairs count as beyond the radius in the row count and in the fill
    alike, so the CSR arrays stay well formed (no row runs into the next), the particle
    keeps only its diagonal, and every other row is the clean matrix's row without it."""
    model, surf, clean = tank_system()
    s = model.state
    x = s.x.copy()
    k = int(np.flatnonzero((s.kind == 0) & ~surf)[100])
    x[k] = np.nan
    bad = assemble(x, model.neighbors, s.kind, surf, model.weight, model.c_laplacian)
    A, ref = bad.A, clean.A
    A.check_format(full_check=True)
    r = int(bad.unknown[k])
    assert r >= 0 and list(A.indices[A.indptr[r]:A.indptr[r + 1]]) == [r]
    assert np.all(np.isfinite(A.data))
    keep = np.setdiff1d(np.arange(A.shape[0]), [r])
    off = ref[keep][:, keep] - A[keep][:, keep]
    assert abs(off - sp.diags(off.diagonal())).max() == 0       # the couplings all equal
    assert ref[r].nnz > 10


def test_assembly_matches_dense_reference():
    model, surf, system = tank_system()
    s = model.state
    A = system.A.toarray()
    rows, unk = system.rows, system.unknown
    w, c = model.weight, model.c_laplacian
    coef = 2 * 2 / (c.lam * c.n0)
    ref = np.zeros_like(A)
    for r, i in enumerate(rows):
        d = np.linalg.norm(s.x - s.x[i], axis=1)
        nb = np.flatnonzero((d < c.re) & (np.arange(s.n) != i) & (s.kind != DUMMY))
        a = coef * w(d[nb], c.re)
        ref[r, r] = a.sum()
        for j, aj in zip(nb, a):
            if unk[j] >= 0:
                ref[r, unk[j]] -= aj
    assert np.allclose(A, ref, rtol=1e-12, atol=1e-9)


def test_amg_cg_reaches_rtol_and_reports():
    _, _, system = tank_system()
    b = np.random.default_rng(1).random(system.A.shape[0])
    x, res = AMGCG(rtol=1e-8).solve(system.A, b)
    assert res.converged and res.iterations > 0
    assert np.linalg.norm(b - system.A @ x) <= 1e-8 * np.linalg.norm(b)
    assert res.residual <= 1e-8


def test_nonconvergence_is_reported():
    _, _, system = tank_system()
    b = np.random.default_rng(1).random(system.A.shape[0])
    _, res = AMGCG(rtol=1e-14, maxiter=1).solve(system.A, b)
    assert not res.converged and res.iterations == 1 and res.residual > 1e-14


def test_atol_stopping_rule():
    _, _, system = tank_system()
    b = np.random.default_rng(2).random(system.A.shape[0])
    nb = np.linalg.norm(b)
    x, res = AMGCG(rtol=1e-14, atol=1e-3 * nb).solve(system.A, b)
    assert res.converged
    assert np.linalg.norm(b - system.A @ x) <= 1e-3 * nb


def test_solve_reproducible_and_leaves_global_rng_alone():
    """pyamg draws random start vectors for its spectral-radius estimates; the solver seeds
    them, so the same system gives the same bits every time, and NumPy's global generator is
    left where the caller had it."""
    from mpsimplicit import cases
    from mpsimplicit.physics.interface import StepContext
    from mpsimplicit.time_integration.semi_implicit import dirichlet_rows

    m, _ = cases.build("hydrostatic", l0=0.03)
    m.update_neighbors()
    ctx = StepContext(m, 1e-3)
    m.pressure.prepare(ctx)
    density = m.pressure.predicted_density(ctx)
    system, _ = m.pressure.system(ctx, density, dirichlet_rows(ctx, density))
    b = np.random.default_rng(1).random(system.rows.size)
    np.random.seed(5)
    before = np.random.get_state()[1].copy()
    p1, _ = m.solver.solve(system.A, b)
    assert np.array_equal(np.random.get_state()[1], before)
    np.random.rand(7)                       # whatever the caller does in between
    p2, _ = m.solver.solve(system.A, b)
    assert np.array_equal(p1, p2)


def _moved_system(model, step=0.3):
    """The tank's PPE after every particle moved by a random ``step * l0`` (fixed seed)."""
    s = model.state
    rng = np.random.default_rng(7)
    x = s.x.copy()
    fl = s.kind == 0
    x[fl] += step * model.l0 * rng.uniform(-1, 1, (int(fl.sum()), 2))
    model.neighbors.build(x)
    g = ops.Geometry.of(x, model.neighbors)
    n = ops.number_density(g, model.weight, model.c_density.re)
    cnt = ops.neighbor_count(g, model.c_density.re)
    surf = detect_free_surface(s.kind, n, cnt, model.c_density.n0, model.c_density.count,
                               model.surface.beta, model.surface.beta_count)
    return assemble(x, model.neighbors, s.kind, surf, model.weight, model.c_laplacian)


def test_reused_hierarchy_is_spd_and_reaches_rtol_on_a_changed_system():
    """A hierarchy built on one configuration preconditions the PPE of moved, reordered
    particles with a different surface set: the operator stays symmetric, CG still meets
    the tolerance, and no rebuild happens."""
    model, _, first = tank_system(l0=0.005)          # several levels
    ids = model.state.id
    solver = AMGCG(rtol=1e-8, policy="reuse")
    b0 = np.random.default_rng(1).random(first.rows.size)
    _, r0 = solver.solve(first.A, b0, ids=ids[first.rows])
    assert r0.rebuilt and solver.rebuilds == 1 and len(solver.hierarchy.levels) >= 2
    moved = _moved_system(model)
    perm = np.random.default_rng(3).permutation(moved.rows.size)     # new particle order
    A = moved.A[perm][:, perm].tocsr()
    row_ids = ids[moved.rows][perm]
    assert not np.array_equal(row_ids, ids[first.rows])
    assert not set(row_ids) <= set(ids[first.rows])                  # and a new surface
    b = np.random.default_rng(2).random(A.shape[0])
    x, res = solver.solve(A, b, ids=row_ids)
    assert not res.rebuilt and solver.rebuilds == 1 and res.converged
    assert np.linalg.norm(b - A @ x) <= 1e-8 * np.linalg.norm(b)
    M = solver.preconditioner(A, row_ids)
    u, v = np.random.default_rng(4).random((2, A.shape[0]))
    assert abs(u @ M(v) - v @ M(u)) < 1e-10 * abs(u @ M(v))
    assert u @ M(u) > 0


def test_reuse_rule_rebuilds_after_extra_iterations_and_low_coverage():
    model, _, system = tank_system()
    ids = model.state.id[system.rows]
    b = np.random.default_rng(1).random(system.rows.size)
    solver = AMGCG(rtol=1e-8, policy="reuse", rebuild_iterations=3)
    solver.solve(system.A, b, ids=ids)
    solver.rule.extra_iterations = 4                      # as if stale solves had cost 4 more
    assert solver.solve(system.A, b, ids=ids)[1].rebuilt
    keep = np.arange(system.rows.size) % 10 != 0     # 10% of the unknowns new to it
    new_ids = ids.copy()
    new_ids[~keep] += ids.max() + 1
    assert solver.solve(system.A, b, ids=new_ids)[1].rebuilt
    assert solver.rebuilds == 3
    every = AMGCG(rtol=1e-8, policy="rebuild")
    for _ in range(2):
        every.solve(system.A, b, ids=ids)
    assert every.rebuilds == 2


def _reference_vcycle(levels, b, blocks=None):
    """The V-cycle written out level by level with pyamg's own smoothers and a dense
    coarse solve: what the compiled cycle must reproduce. With ``blocks[k] > 1`` level
    ``k`` is smoothed by block Gauss-Seidel instead, written with triangular solves:
    ``x = M^-1 b`` before the coarse correction and ``x += M^-T (b - A x)`` after it, ``M``
    the block-diagonal part of the lower triangle of ``A`` over ``blocks[k]`` equal,
    contiguous row blocks."""
    from pyamg.relaxation.relaxation import gauss_seidel
    from scipy.sparse.linalg import spsolve_triangular

    def bounds(n, nb):
        return [(q * n // nb, (q + 1) * n // nb) for q in range(nb)]

    def block_solve(A, rhs, nb, lower):
        out = np.empty_like(rhs)
        for lo, hi in bounds(A.shape[0], nb):
            Abb = A[lo:hi, lo:hi]
            T = sp.tril(Abb, format="csr") if lower else sp.triu(Abb, format="csr")
            out[lo:hi] = spsolve_triangular(T, rhs[lo:hi], lower=lower)
        return out

    def cycle(k, rhs):
        A = sp.csr_matrix(levels[k].A)
        if k == len(levels) - 1:
            return np.linalg.solve(A.toarray(), rhs)
        nb = 1 if blocks is None else int(blocks[k])
        if nb == 1:
            x = np.zeros_like(rhs)
            gauss_seidel(A, x, rhs, iterations=1, sweep="forward")
        else:
            x = block_solve(A, rhs, nb, lower=True)
        x += sp.csr_matrix(levels[k].P) @ cycle(k + 1, sp.csr_matrix(levels[k].R)
                                                @ (rhs - A @ x))
        if nb == 1:
            gauss_seidel(A, x, rhs, iterations=1, sweep="backward")
        else:
            x += block_solve(A, rhs - A @ x, nb, lower=False)
        return x

    return cycle(0, b)


@pytest.mark.parametrize("l0", [0.0025, 0.05])
def test_compiled_vcycle_equals_the_level_by_level_cycle(l0, monkeypatch):
    """The compiled V-cycle with serial sweeps (three levels at l0 = 0.0025 m, a single
    dense level at 0.05 m) gives pyamg's forward/backward Gauss-Seidel cycle to rounding,
    and is a symmetric positive definite operator."""
    from mpsimplicit.pressure.implicit.hierarchy import Hierarchy

    monkeypatch.setattr(Hierarchy, "MAX_BLOCKS", 1)
    _, _, system = tank_system(l0=l0)
    h = Hierarchy(system.A)
    assert (len(h.levels) >= 3) == (l0 == 0.0025) and (len(h.levels) == 1) == (l0 == 0.05)
    assert np.all(h.blocks == 1)
    rng = np.random.default_rng(11)
    b = rng.random(system.A.shape[0])
    ref = _reference_vcycle(h.levels, b)
    assert np.abs(h.apply(b) - ref).max() <= 1e-11 * np.abs(ref).max()
    u, v = rng.random((2, b.size))
    assert abs(u @ h.apply(v) - v @ h.apply(u)) <= 1e-11 * abs(u @ h.apply(v))
    assert u @ h.apply(u) > 0


def test_block_smoothed_vcycle_equals_its_reference_and_is_spd():
    """With parallel block Gauss-Seidel on the fine level (29k rows: 7 blocks) the
    compiled cycle equals the same cycle written with triangular block solves, is
    symmetric positive definite, and CG with it needs no more iterations than with the
    serial sweeps."""
    from mpsimplicit.pressure.implicit.hierarchy import Hierarchy

    _, _, system = tank_system(l0=0.0025)
    h = Hierarchy(system.A)
    assert h.blocks[0] == 7 and np.all(h.blocks[1:] == 1)
    rng = np.random.default_rng(12)
    b = rng.random(system.A.shape[0])
    ref = _reference_vcycle(h.levels, b, h.blocks)
    assert np.abs(h.apply(b) - ref).max() <= 1e-11 * np.abs(ref).max()
    u, v = rng.random((2, b.size))
    assert abs(u @ h.apply(v) - v @ h.apply(u)) <= 1e-11 * abs(u @ h.apply(v))
    assert u @ h.apply(u) > 0
    blocked = AMGCG(rtol=1e-8).solve(system.A, b)[1]
    serial_blocks = Hierarchy.MAX_BLOCKS
    try:
        Hierarchy.MAX_BLOCKS = 1
        serial = AMGCG(rtol=1e-8).solve(system.A, b)[1]
    finally:
        Hierarchy.MAX_BLOCKS = serial_blocks
    assert blocked.converged and serial.converged
    assert blocked.iterations <= serial.iterations


def test_compiled_cg_solution_equals_a_direct_solve():
    import scipy.sparse.linalg as spla

    _, _, system = tank_system(l0=0.01)
    A = system.A
    b = np.random.default_rng(5).random(A.shape[0])
    x, res = AMGCG(rtol=1e-10).solve(A, b, x0=np.ones(A.shape[0]))
    exact = spla.spsolve(A.tocsc(), b)
    assert res.converged
    assert np.abs(x - exact).max() <= 1e-6 * np.abs(exact).max()


def test_compiled_cg_does_not_depend_on_the_thread_count():
    """Row-parallel loops write each row from one thread in a fixed order, the smoother's
    blocks are set by the level sizes and the dot products are serial, so one thread and
    all threads give the same bits."""
    import numba

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs two threads")
    _, _, system = tank_system(l0=0.0025)    # 29k rows: the block smoother in use
    b = np.random.default_rng(8).random(system.A.shape[0])
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        x1, r1 = AMGCG(rtol=1e-10).solve(system.A, b)
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        x2, r2 = AMGCG(rtol=1e-10).solve(system.A, b)
    finally:
        numba.set_num_threads(before)
    assert r1.iterations == r2.iterations and np.array_equal(x1, x2)


def test_lanczos_spectral_radius_of_the_jacobi_operator():
    """``jacobi_spectral_radius`` on the 1D Laplacian, whose ``D^-1 A`` has the largest
    eigenvalue ``1 + cos(pi / (n + 1))``: a lower bound (a Ritz value), within 1%, and the
    same bits on every call (its own generator; NumPy's global state untouched)."""
    from mpsimplicit.pressure.implicit.hierarchy import jacobi_spectral_radius

    n = 400
    A = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1]).tocsr()
    exact = 1 + np.cos(np.pi / (n + 1))
    state = np.random.get_state()[1].copy()
    rho = jacobi_spectral_radius(A, A.diagonal())
    assert np.array_equal(np.random.get_state()[1], state)
    assert rho <= exact * (1 + 1e-12) and rho >= 0.99 * exact
    assert rho == jacobi_spectral_radius(A, A.diagonal())


def test_smoothed_aggregation_equals_pyamg_given_its_spectral_radius(monkeypatch):
    """With pyamg's own spectral-radius estimate swapped in, the levels assembled from
    pyamg's parts equal ``pyamg.smoothed_aggregation_solver``'s (its defaults for a
    symmetric matrix) to rounding: same sizes, prolongators and coarse matrices."""
    import pyamg
    from pyamg.util.linalg import approximate_spectral_radius

    from mpsimplicit.pressure.implicit import hierarchy as solver

    _, _, system = tank_system(l0=0.0025)
    A = sp.csr_matrix(system.A)

    def pyamg_rho(M, d, seed=0):
        DA = M.copy()
        DA.data /= np.repeat(d, np.diff(M.indptr))
        return approximate_spectral_radius(DA)

    monkeypatch.setattr(solver, "jacobi_spectral_radius", pyamg_rho)
    np.random.seed(5)              # pyamg draws its Arnoldi start vectors in this order
    mine = solver.smoothed_aggregation(A, max_coarse=500)
    np.random.seed(5)
    ref = pyamg.smoothed_aggregation_solver(A, symmetry="hermitian", max_coarse=500,
                                            improve_candidates=None).levels
    assert [lv.A.shape for lv in mine] == [lv.A.shape for lv in ref] and len(mine) >= 3
    for a, b in zip(mine[:-1], ref[:-1]):
        dp = sp.csr_matrix(a.P) - sp.csr_matrix(b.P)
        assert abs(dp).max() <= 1e-12 * abs(b.P).max()
    dc = sp.csr_matrix(mine[-1].A) - sp.csr_matrix(ref[-1].A)
    assert abs(dc).max() <= 1e-10 * abs(ref[-1].A).max()


def test_truncated_ppe_is_the_same_laplacian_on_the_short_pairs():
    """``truncated(A, coef K(r_t))`` keeps exactly the unknown pairs within ``r_t`` with
    their PPE entries, moves every dropped entry onto the diagonal (row sums unchanged),
    and stays symmetric positive definite."""
    from mpsimplicit.pressure.implicit import truncated
    from mpsimplicit.weights import laplacian_kernel

    model, surf, system = tank_system(l0=0.01)
    A = system.A.tocsr()
    rt = 2.1 * model.l0
    coef = 2.0 * 2 / (model.c_laplacian.lam * model.c_laplacian.n0)
    floor = coef * float(laplacian_kernel(model.weight, rt, model.c_laplacian.re, 0))
    H = truncated(A, floor)
    assert H.has_canonical_format and abs(H - H.T).max() <= 1e-12 * abs(H).max()
    x = model.state.x[system.rows]
    Hc, Ac = H.tocoo(), A.tocoo()
    off = Hc.row != Hc.col
    r = np.linalg.norm(x[Hc.row[off]] - x[Hc.col[off]], axis=1)
    assert r.max() < rt and np.allclose(Hc.data[off], A[Hc.row[off], Hc.col[off]].A1,
                                        rtol=0, atol=0)
    offa = Ac.row != Ac.col
    ra = np.linalg.norm(x[Ac.row[offa]] - x[Ac.col[offa]], axis=1)
    assert (ra < rt).sum() == off.sum()            # every short pair kept, no other
    np.testing.assert_allclose(H.sum(axis=1).A1, A.sum(axis=1).A1, rtol=1e-12,
                               atol=1e-9 * abs(A).max())
    assert np.linalg.eigvalsh(H.toarray()).min() > 0


def test_assembly_counts_the_truncated_rows_as_the_truncation_does():
    """The assembly's count of each row's entries under the AMG truncation
    (``amg_floor``, ``PPESystem.kept_nnz``) equals the truncation's own count of the
    filled matrix, on a moved cloud with a surface and at a floor between two lattice
    distances; the truncated matrix made from it equals the one made without it."""
    from mpsimplicit.pressure.implicit import truncated
    from mpsimplicit.pressure.implicit import _amg as _pcg
    from mpsimplicit.weights import laplacian_kernel

    model, _, _ = tank_system(l0=0.01)
    s = model.state
    rng = np.random.default_rng(3)
    s.x[s.kind == 0] += rng.normal(0.0, 0.1 * model.l0, size=(int((s.kind == 0).sum()), 2))
    surf = surface_of(model)
    coef = 2.0 * 2 / (model.c_laplacian.lam * model.c_laplacian.n0)
    floor = coef * float(laplacian_kernel(model.weight, 2.1 * model.l0, model.c_laplacian.re, 0))
    system = assemble(s.x, model.neighbors, s.kind, surf, model.weight, model.c_laplacian,
                      amg_floor=floor)
    A = system.A
    own = np.empty(A.shape[0], dtype=np.int64)
    _pcg.truncate_count(A.indptr, A.indices, A.data, floor, own)
    assert np.array_equal(system.kept_nnz, own)
    assert 1 < own.mean() < np.diff(A.indptr).mean()
    H0, H1 = truncated(A, floor), truncated(A, floor, system.kept_nnz.copy())
    assert np.array_equal(H0.indptr, H1.indptr) and np.array_equal(H0.indices, H1.indices)
    assert np.array_equal(H0.data, H1.data)
    with pytest.raises(ValueError, match="row lengths"):
        truncated(A, floor, system.kept_nnz[:-1])
    assert assemble(s.x, model.neighbors, s.kind, surf, model.weight,
                    model.c_laplacian).kept_nnz is None


def test_renewed_hierarchy_is_its_level_by_level_cycle_and_spd():
    """A hierarchy built on one configuration, its finest level renewed for moved,
    reordered particles with a new surface: the compiled cycle equals the level-by-level
    cycle of the renewed levels (the new matrix, the old prolongation rows carried over
    by particle, the old coarse levels), is symmetric positive definite, and renewing from
    ``A`` with a truncation floor gives the same cycle as from the truncated matrix."""
    from mpsimplicit.pressure.implicit import truncated
    from mpsimplicit.pressure.implicit.hierarchy import Hierarchy, Level

    model, _, first = tank_system(l0=0.005)
    ids = model.state.id
    floor = 0.3 * float(-first.A.data.min())
    base = Hierarchy(truncated(first.A, floor))
    assert len(base.levels) >= 3
    moved = _moved_system(model)
    perm = np.random.default_rng(3).permutation(moved.rows.size)
    A = moved.A[perm][:, perm].tocsr()
    row_ids = ids[moved.rows][perm]
    where = {int(i): k for k, i in enumerate(ids[first.rows])}
    slot = np.array([where.get(int(i), -1) for i in row_ids])
    assert (slot < 0).any() and (slot >= 0).mean() > 0.9
    H = truncated(A, floor)
    renewed = base.refreshed(slot, H=H)
    pick = sp.csr_matrix((np.ones(int((slot >= 0).sum())),
                          (np.flatnonzero(slot >= 0), slot[slot >= 0])),
                         shape=(A.shape[0], base.size))
    P = (pick @ base.levels[0].P).tocsr()
    levels = [Level(H, P, P.T.tocsr())] + base.levels[1:]
    rng = np.random.default_rng(13)
    b = rng.random(A.shape[0])
    ref = _reference_vcycle(levels, b, renewed.blocks)
    z = renewed.apply(b)
    assert np.abs(z - ref).max() <= 1e-11 * np.abs(ref).max()
    u, v = rng.random((2, b.size))
    assert abs(u @ renewed.apply(v) - v @ renewed.apply(u)) <= 1e-11 * abs(u @ renewed.apply(v))
    assert u @ renewed.apply(u) > 0
    assert np.array_equal(base.refreshed(slot, A=A, floor=floor).apply(b), z)
    with pytest.raises(ValueError, match="renew the hierarchy that was built"):
        renewed.refreshed(slot, H=H)


def test_refresh_policy_keeps_the_hierarchy_and_reaches_rtol_on_moved_systems():
    """Policy ``refresh`` with a truncation: the moved, reordered system is solved to the
    tolerance on the first hierarchy, no rebuild, and its preconditioner is symmetric
    positive definite."""
    from mpsimplicit.pressure.implicit import Truncation

    model, _, first = tank_system(l0=0.005)
    ids = model.state.id
    floor = Truncation(0.3 * float(-first.A.data.min()))
    solver = AMGCG(rtol=1e-8, policy="refresh")
    b0 = np.random.default_rng(1).random(first.rows.size)
    _, r0 = solver.solve(first.A, b0, ids=ids[first.rows], hierarchy_matrix=floor)
    assert r0.rebuilt and solver.rebuilds == 1
    moved = _moved_system(model)
    perm = np.random.default_rng(3).permutation(moved.rows.size)
    A = moved.A[perm][:, perm].tocsr()
    row_ids = ids[moved.rows][perm]
    b = np.random.default_rng(2).random(A.shape[0])
    x, res = solver.solve(A, b, ids=row_ids, hierarchy_matrix=floor)
    assert not res.rebuilt and solver.rebuilds == 1 and res.converged
    assert np.linalg.norm(b - A @ x) <= 1e-8 * np.linalg.norm(b)
    M = solver.preconditioner(A, row_ids, hierarchy_matrix=floor)
    u, v = np.random.default_rng(4).random((2, A.shape[0]))
    assert abs(u @ M(v) - v @ M(u)) < 1e-10 * abs(u @ M(v))
    assert u @ M(u) > 0


def test_hierarchy_build_holds_blas_to_one_thread_and_restores_it(monkeypatch):
    """The build's dense calls run with one BLAS thread (OpenBLAS's spinning threads
    otherwise slow the compiled kernels after it, mpsimplicit/pressure/implicit/blas.py);
    the user's setting is back afterwards."""
    from threadpoolctl import threadpool_info, threadpool_limits

    from mpsimplicit.pressure.implicit import hierarchy as solver

    def blas_threads():
        return [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]

    seen = []
    plain = solver.smoothed_aggregation

    def spy(*args, **kwargs):
        seen.append(blas_threads())
        return plain(*args, **kwargs)

    monkeypatch.setattr(solver, "smoothed_aggregation", spy)
    _, _, system = tank_system(l0=0.01)
    # as in a script that imported NumPy before the package (its OPENBLAS_NUM_THREADS=1
    # then comes too late): two BLAS threads
    with threadpool_limits(limits=2, user_api="blas"):
        before = blas_threads()
        assert before and all(t == 2 for t in before)     # NumPy's BLAS, seen
        solver.Hierarchy(system.A)
        assert blas_threads() == before
    assert seen and all(t == 1 for t in seen[0])


def test_coarse_inverse_cholesky_and_singular_fallback():
    """The coarsest level's inverse: Cholesky's for a definite matrix (equal to the
    inverse), the pseudo-inverse for a singular one (a closed domain's Laplacian, whose
    null space is the constant)."""
    import scipy.linalg

    from mpsimplicit.pressure.implicit.hierarchy import coarse_inverse

    rng = np.random.default_rng(2)
    b = rng.normal(size=(60, 60))
    spd = b @ b.T + 60 * np.eye(60)
    inv = coarse_inverse(spd)
    assert np.allclose(inv @ spd, np.eye(60), atol=1e-12) and np.array_equal(inv, inv.T)
    n = 40                                   # 1D Neumann Laplacian: singular, rank n - 1
    lap = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    lap[0, 0] = lap[-1, -1] = 1.0
    pinv = coarse_inverse(lap)
    assert np.allclose(pinv, scipy.linalg.pinvh(lap), atol=1e-10)
    assert np.abs(pinv @ np.ones(n)).max() < 1e-10
    assert coarse_inverse(np.zeros((0, 0))).shape == (0, 0)
