import numpy as np
import pytest

from mpsimplicit.weights import WEIGHTS, get_weight, lattice_constants


def test_koshizuka_lattice_constants_2d():
    c = lattice_constants(get_weight("koshizuka"), 2.1, 1.0, 2)
    assert abs(c.n0 - 6.5397) < 1e-4
    assert abs(c.lam - 1.3884) < 1e-4
    assert c.count == 12


def test_constants_scale_with_l0():
    w = get_weight("koshizuka")
    a = lattice_constants(w, 2.1, 1.0, 2)
    b = lattice_constants(w, 2.1 * 0.01, 0.01, 2)
    assert abs(a.n0 - b.n0) < 1e-9
    assert abs(a.lam * 0.01**2 - b.lam) < 1e-15


@pytest.mark.parametrize("name", sorted(WEIGHTS))
def test_weight_zero_outside_and_positive_inside(name):
    w = get_weight(name)
    r = np.linspace(0.01, 3.0, 300)
    v = w(r, 2.0)
    assert np.all(v[r >= 2.0] == 0.0)
    assert np.all(v[r < 2.0] > 0.0)
    assert np.all(np.diff(v[r < 2.0]) < 0)   # decreasing


def test_koshizuka_guard_at_zero():
    assert np.isfinite(get_weight("koshizuka")(np.array([0.0]), 2.0)[0])


def test_radius_not_above_l0_rejected():
    with pytest.raises(ValueError, match="must exceed l0"):
        lattice_constants(get_weight("koshizuka"), 1.0, 1.0, 2)


def test_unknown_weight():
    with pytest.raises(ValueError, match="koshizuka"):
        get_weight("gaussian")


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("dim", [2, 3])
def test_pair_laplacian_kernel_equals_the_scalar_kernel_bit_for_bit(rng, periodic, dim):
    """The vectorised per-pair pass gives every stored pair the scalar kernel's value of
    its distance (and -1 beyond re), to the bit, for every weight and Laplacian kernel."""
    from mpsimplicit.neighbors import NeighborList
    from mpsimplicit.neighbors._jit import dist2
    from mpsimplicit.weights._jit import laplacian_kernel, pair_laplacian_kernel

    box = np.ones(dim)
    x = rng.random((600 if dim == 2 else 900, dim)) * box
    re = 0.12
    nl = NeighborList(re, 0.03, box if periodic else np.zeros(dim))
    nl.build(x)
    rows = np.arange(x.shape[0], dtype=np.uint32)
    owner = np.repeat(np.arange(x.shape[0]), np.diff(nl.indptr))
    for wkind in (0, 1):
        for lkind in (0, 1):
            out = np.full(nl.n_pairs, np.nan)
            pair_laplacian_kernel(rows, x, nl.indptr, nl.indices, nl.period, re, wkind,
                                  lkind, out)
            for q in range(0, nl.n_pairs, 7):
                r2 = dist2(x, owner[q], nl.indices[q], nl.period)
                want = laplacian_kernel(np.sqrt(r2), re, wkind, lkind) if r2 < re * re \
                    else -1.0
                assert out[q] == want
            assert np.any(out < 0) and np.all((out >= 0) | (out == -1.0))
