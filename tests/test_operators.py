import numpy as np
import pytest

from mpsimplicit import operators as ops
from mpsimplicit.weights import WEIGHTS, get_weight, lattice_constants

from conftest import interior, lattice_points, neighbors_for


@pytest.mark.parametrize("dim,n", [(2, 15), (3, 11)])
@pytest.mark.parametrize("wname", sorted(WEIGHTS))
@pytest.mark.parametrize("re", [2.1, 4.0])
def test_lattice_identities(dim, n, wname, re):
    """On the ideal lattice: n = n0, lap x^2 = 2, grad and div of linear fields exact."""
    w = get_weight(wname)
    x = lattice_points(dim, n)
    c = lattice_constants(w, re, 1.0, dim)
    nl = neighbors_for(x, re)
    g = ops.Geometry.of(x, nl)
    rows = interior(x, np.ceil(re))
    assert rows.size > 0
    nd = ops.number_density(g, w, re)
    assert np.allclose(nd[rows], c.n0, atol=1e-10)
    for k in range(dim):
        lap = ops.laplacian(g, x[:, k] ** 2, w, c)
        assert np.max(np.abs(lap[rows] - 2.0)) < 1e-10
    a = np.arange(1, dim + 1) * 0.7
    phi = x @ a + 3.0
    grad = ops.gradient(g, phi, w, c)
    assert np.max(np.abs(grad[rows] - a)) < 1e-10
    u = x * np.arange(1, dim + 1)          # div = 1 + 2 (+ 3)
    div = ops.divergence(g, u, w, c)
    assert np.max(np.abs(div[rows] - dim * (dim + 1) / 2)) < 1e-10


def test_minimum_gradient_is_repulsive_and_zero_for_constant():
    w = get_weight("koshizuka")
    x = lattice_points(2, 11)
    c = lattice_constants(w, 2.1, 1.0, 2)
    g = ops.Geometry.of(x, neighbors_for(x, 2.1))
    rows = interior(x, 3)
    assert np.allclose(ops.gradient(g, np.full(len(x), 5.0), w, c, minimum=True)[rows], 0)
    # a single high-pressure particle pushes its neighbours away from it
    p = np.zeros(len(x))
    centre = np.argmin(np.linalg.norm(x - x.mean(0), axis=1))
    p[centre] = 1.0
    grad = ops.gradient(g, p, w, c, minimum=True)
    d = x - x[centre]
    near = np.flatnonzero((np.linalg.norm(d, axis=1) < 2.1) & (np.arange(len(x)) != centre))
    assert np.all(np.einsum("ij,ij->i", grad[near], d[near]) < 0)  # -grad points outward


def test_laplacian_vector_columns():
    w = get_weight("koshizuka")
    x = lattice_points(2, 13)
    c = lattice_constants(w, 4.0, 1.0, 2)
    g = ops.Geometry.of(x, neighbors_for(x, 4.0))
    f = np.stack([x[:, 0] ** 2, x[:, 1] ** 2 + x[:, 0] ** 2], axis=1)
    lap = ops.laplacian(g, f, w, c)
    rows = interior(x, 4)
    assert np.allclose(lap[rows], [2.0, 4.0], atol=1e-10)


def test_rows_subset_leaves_others_zero():
    w = get_weight("koshizuka")
    x = lattice_points(2, 8)
    g = ops.Geometry.of(x, neighbors_for(x, 2.1))
    nd = ops.number_density(g, w, 2.1, rows=np.array([3, 5]))
    assert nd[3] > 0 and nd[5] > 0 and np.count_nonzero(nd) == 2


def _jittered_cloud(dim, n, periodic, seed):
    """A unit lattice of ``n^dim`` points jittered by up to 0.3, periodic on axis 0 or
    not: ``(rng, x, period)``."""
    rng = np.random.default_rng(seed)
    x = lattice_points(dim, n) + rng.uniform(-0.3, 0.3, (n**dim, dim))
    period = np.zeros(dim)
    if periodic:
        period[0] = float(n)
        x[:, 0] %= n
    return rng, x, period


@pytest.mark.parametrize("dim,n,periodic", [(2, 14, False), (2, 14, True), (3, 8, False)])
def test_fused_kernels_match_dense_reference(dim, n, periodic):
    """The one-pass kernels (number density with count; the minimum-pressure gradient)
    against direct dense formulas on a jittered cloud, periodic on axis 0 or not."""
    w = get_weight("koshizuka")
    re = 2.1
    rng, x, period = _jittered_cloud(dim, n, periodic, seed=3)
    c = lattice_constants(w, re, 1.0, dim)
    g = ops.Geometry.of(x, neighbors_for(x, re, period=period, skin=0.5))
    phi = rng.random(len(x))
    nd, cnt = ops.density_and_count(g, w, re)
    grad = ops.gradient(g, phi, w, c, minimum=True)
    r = x[None, :, :] - x[:, None, :]
    if periodic:
        r[..., 0] -= period[0] * np.floor(r[..., 0] / period[0] + 0.5)
    dist = np.linalg.norm(r, axis=2)
    near = (dist < re) & ~np.eye(len(x), dtype=bool)
    wij = np.where(near, w(np.where(near, dist, 1.0), re), 0.0)
    assert np.allclose(nd, wij.sum(1), rtol=1e-12)
    assert np.array_equal(cnt, near.sum(1))
    phat = np.minimum(phi, np.where(near, phi[None, :], np.inf).min(1))
    e = r * (wij / np.where(near, dist**2, 1.0))[..., None]
    ref = (dim / c.n0) * np.einsum("ij,ijk->ik", phi[None, :] - phat[:, None], e)
    assert np.allclose(grad, ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())


@pytest.mark.parametrize("dim,n,periodic", [(2, 14, False), (2, 14, True), (3, 8, False)])
def test_density_and_divergence_in_one_pass_equal_the_two_kernels(dim, n, periodic):
    """:func:`density_count_and_divergence` (the predicted state's pass) gives the bits of
    :func:`density_and_count` and :func:`divergence` (a larger radius), and leaves the
    divergence of the rows it is not asked for at zero."""
    w = get_weight("koshizuka")
    rng, x, period = _jittered_cloud(dim, n, periodic, seed=11)
    c = lattice_constants(w, 3.0, 1.0, dim)
    g = ops.Geometry.of(x, neighbors_for(x, 3.0, period=period, skin=0.5))
    u = rng.normal(size=x.shape)
    want = rng.random(len(x)) < 0.8
    nd, cnt, div = ops.density_count_and_divergence(g, u, w, 2.1, c, with_divergence=want)
    nd_ref, cnt_ref = ops.density_and_count(g, w, 2.1)
    div_ref = ops.divergence(g, u, w, c, rows=np.flatnonzero(want))
    assert np.array_equal(nd, nd_ref) and np.array_equal(cnt, cnt_ref)
    assert np.array_equal(div, div_ref) and np.count_nonzero(div[~want]) == 0
    assert np.count_nonzero(div[want]) == want.sum()
    _, _, every = ops.density_count_and_divergence(g, u, w, 2.1, c)
    assert np.array_equal(every, ops.divergence(g, u, w, c))
    with pytest.raises(ValueError, match="with_divergence has shape"):
        ops.density_count_and_divergence(g, u, w, 2.1, c, with_divergence=want[:-1])
