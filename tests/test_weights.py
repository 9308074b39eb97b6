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
