"""The gradient-corrected viscous Laplacian (``viscous_operator = "gradient_corrected"``,
Fatehi & Manzari 2011): exact for linear velocity fields on disordered particles, through
no-slip walls and across periodic boundaries; the pair sum kept beside the free surface;
the deferred correction of the implicit viscous step."""
import numpy as np
import pytest

from mpsimplicit import cases
from mpsimplicit.neighbors import NeighborList
from mpsimplicit.operators import Geometry, velocity_gradient
from mpsimplicit.parameters import ConfigError
from mpsimplicit.physics import viscosity
from mpsimplicit.weights import get_weight, lattice_constants

SIZE = 24


def _cloud(d, jitter, period=0.0, seed=3):
    ax = np.arange(SIZE, dtype=float)
    g = np.meshgrid(*([ax] * d), indexing="ij")
    x = np.stack([a.ravel() for a in g], axis=1)
    x += np.random.default_rng(seed).uniform(-jitter, jitter, x.shape)
    per = np.zeros(d)
    if period:
        per[0] = SIZE
        x[:, 0] %= SIZE
    re = 3.1 if d == 3 else 4.0
    nl = NeighborList(re, 0.0, per)
    nl.build(x)
    w = get_weight("koshizuka")
    c = lattice_constants(w, re, 1.0, d)
    margin = re + 1.0
    lo = np.all(x > margin, axis=1) if not period else np.all(x[:, 1:] > margin, axis=1)
    hi = (np.all(x < SIZE - 1 - margin, axis=1) if not period
          else np.all(x[:, 1:] < SIZE - 1 - margin, axis=1))
    return x, Geometry.of(x, nl), w, c, np.flatnonzero(lo & hi).astype(np.uint32)


def _acc(g, u, w, c, rows, op, **kw):
    out = np.zeros_like(u)
    viscosity.acceleration(g, u, 1.0, w, c, rows, out, operator=op, **kw)
    return out[rows]


@pytest.mark.parametrize("d, period", [(2, 0.0), (2, 1.0), (3, 0.0)])
def test_corrected_viscous_term_vanishes_for_linear_fields_on_a_jittered_cloud(d, period):
    """A linear velocity field has no Laplacian; the corrected sum finds it to round-off on
    particles moved off their lattice (fixed seed), across a periodic boundary too (a
    field periodic in x: linear in the other coordinates), where the pair sum does not."""
    x, g, w, c, rows = _cloud(d, 0.15, period)
    A = np.arange(1.0, 1.0 + d * d).reshape(d, d) * np.array([0.0 if period else 1.0]
                                                             + [1.0] * (d - 1))
    u = x @ A.T + 0.3
    plain = _acc(g, u, w, c, rows, "pair")
    corr = _acc(g, u, w, c, rows, "gradient_corrected")
    scale = np.abs(A).max()
    assert np.abs(corr).max() < 1e-10 * scale
    assert np.abs(plain).max() > 0.05 * scale
    grad = velocity_gradient(g, u, w, c, rows=rows)[rows]
    assert np.abs(grad - A).max() < 1e-10 * scale


def test_corrected_viscous_term_is_the_same_across_a_periodic_seam():
    """A periodic cloud and the same cloud moved by half its period (each particle with
    its velocity, which varies along the periodic axis): the pairs across the seam are
    taken at their wrapped displacement, so every particle gets the same corrected term
    (the first moment would otherwise be off by the period there)."""
    x, g, w, c, rows = _cloud(2, 0.15, period=1.0)
    k = 2 * np.pi / SIZE
    u = np.stack([np.sin(k * x[:, 0]) + 0.5 * x[:, 1], 0.3 * np.cos(k * x[:, 0])], axis=1)
    moved = x.copy()
    moved[:, 0] = (moved[:, 0] + 0.5 * SIZE) % SIZE
    nl = NeighborList(4.0, 0.0, np.array([SIZE, 0.0]))
    nl.build(moved)
    g2 = Geometry.of(moved, nl)
    seam = rows[np.minimum(x[rows, 0], SIZE - x[rows, 0]) < 4.0]
    assert seam.size
    a = _acc(g, u, w, c, rows, "gradient_corrected")
    b = _acc(g2, u, w, c, rows, "gradient_corrected")
    assert np.allclose(a, b, rtol=1e-9, atol=1e-12)
    assert np.abs(a - _acc(g, u, w, c, rows, "pair")).max() > 1e-3


def test_corrected_viscous_term_of_a_shear_flow_on_a_jittered_cloud():
    """The shear profile of a film 20 spacings deep, ``u = 20 y - y^2 / 2`` (Laplacian
    -1), on a lattice jittered by up to 0.1 spacing: the pair sum's error is the gradient
    times the neighbourhood's first moment, 0.12 RMS; the corrected sum leaves the
    second moment's, 0.010 (measured; guarded at 0.015 and 0.1)."""
    x, g, w, c, rows = _cloud(2, 0.1)
    u = np.zeros_like(x)
    u[:, 0] = 20.0 * x[:, 1] - 0.5 * x[:, 1] ** 2
    rms = {op: float(np.sqrt(np.mean((_acc(g, u, w, c, rows, op)[:, 0] + 1.0) ** 2)))
           for op in ("pair", "gradient_corrected")}
    assert rms["gradient_corrected"] < 0.015
    assert rms["pair"] > 0.1
    # the implicit step's deferred part: the correction alone
    corr = _acc(g, u, w, c, rows, "gradient_corrected", correction_only=True)
    diff = _acc(g, u, w, c, rows, "gradient_corrected") - _acc(g, u, w, c, rows, "pair")
    assert np.allclose(corr, diff, rtol=0, atol=1e-9)
    assert np.abs(corr).max() > 0.1


def test_corrected_viscous_term_through_no_slip_walls():
    """Poiseuille's walls with their fluid particles jittered (all but the first row,
    whose distance to the wall the extension would clamp at ``l0/2``): a linear shear
    ``u = G y`` through the lower wall's surface, extended into the wall layers (Morris et
    al. 1997), has a zero corrected Laplacian at every fluid particle of the lower half;
    the pair sum on the same particles does not."""
    model, _ = cases.build("poiseuille", l0=1e-3 / 20)
    s = model.state
    fluid = model.fluid_rows
    moved = fluid[(s.x[fluid, 1] > model.l0) & (s.x[fluid, 1] < 1e-3 - model.l0)]
    rng = np.random.default_rng(5)
    s.x[moved] += rng.uniform(-0.1, 0.1, (moved.size, 2)) * model.l0
    G = 3.0
    s.u[:] = 0.0
    s.u[fluid, 0] = G * s.x[fluid, 1]
    model.update_neighbors()
    near = fluid[s.x[fluid, 1] < 0.5e-3]
    res = {}
    for op in ("pair", "gradient_corrected"):
        out = np.zeros_like(s.u)
        viscosity.acceleration(model.geometry(), s.u, 1.0, model.weight, model.c_laplacian,
                               near, out, kind=s.kind, walls=model.walls,
                               wall_velocity="no_slip", d_min=0.5 * model.l0, operator=op)
        res[op] = np.abs(out[near]).max()
    scale = G / model.l0
    assert res["gradient_corrected"] < 1e-9 * scale
    assert res["pair"] > 0.01 * scale


def test_corrected_viscous_term_keeps_the_pair_sum_beside_the_free_surface():
    """Within the Laplacian's radius of a free-surface particle the corrected operator is
    the pair sum, bit for bit; further in it is not."""
    x, g, w, c, rows = _cloud(2, 0.1)
    u = np.zeros_like(x)
    u[:, 0] = 20.0 * x[:, 1] - 0.5 * x[:, 1] ** 2
    surface = np.zeros(x.shape[0], dtype=bool)
    top = x[:, 1] > 15.5
    surface[top] = True
    plain = _acc(g, u, w, c, rows, "pair")
    corr = _acc(g, u, w, c, rows, "gradient_corrected", surface=surface)
    beside = np.array([surface[g.indices[g.indptr[i]:g.indptr[i + 1]]].any() or surface[i]
                       for i in rows])
    assert beside.any() and (~beside).any()
    assert np.array_equal(corr[beside], plain[beside])
    assert np.all(corr[~beside, 0] != plain[~beside, 0])


def test_implicit_step_with_the_deferred_correction_keeps_a_linear_field():
    """Backward Euler with the correction taken at the old velocity: a linear field with
    no force stays as it is on a jittered cloud (the correction cancels the pair sum's
    first-order error); with the pair sum alone it does not."""
    x, g, w, c, rows = _cloud(2, 0.15)
    A = np.array([[1.0, 2.0], [-0.5, 0.7]])
    u = x @ A.T
    dt = 0.5
    for op, bound in (("gradient_corrected", 1e-9), ("pair", None)):
        out = np.zeros_like(u)
        viscosity.implicit_acceleration(g, u, 1.0, w, c, rows, np.zeros(x.shape[0], int),
                                        None, dt, np.zeros(2), out, wall_velocity="zero",
                                        operator=op)
        if bound is None:
            assert np.abs(out[rows]).max() > 0.05
        else:
            # the solve stops at rtol 1e-8 of the right-hand side
            assert np.abs(out[rows]).max() * dt < 1e-6 * np.abs(u[rows]).max()


def test_corrected_viscous_term_refuses_free_slip_walls():
    with pytest.raises(ConfigError, match="gradient_corrected"):
        cases.build("rising_bubble", l0=0.05, viscous_operator="gradient_corrected")
