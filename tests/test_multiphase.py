"""Two fluids (particle fractions), the variable-density PPE, surface tension, slip walls."""
import numpy as np
import pytest

from mpsimplicit import cases, operators as ops
from mpsimplicit.boundaries import Boundaries
from mpsimplicit.model import Model
from mpsimplicit.neighbors import NeighborList
from mpsimplicit.parameters import ConfigError
from mpsimplicit.particles import FLUID, WALL, ParticleState, box, fluid_block, layers_needed
from mpsimplicit.physics import surface_tension
from mpsimplicit.physics.interface import StepContext
from mpsimplicit.physics.multiphase import properties, two_layer_poiseuille
from mpsimplicit.pressure.implicit import assemble
from mpsimplicit.weights import get_weight, lattice_constants


def _lattice(n, l0=1.0):
    g = (np.arange(n) - (n - 1) / 2) * l0
    X, Y = np.meshgrid(g, g, indexing="ij")
    return np.column_stack([X.ravel(), Y.ravel()])


def _geometry(x, re):
    d = x.shape[1]
    nl = NeighborList(re, 0.0, np.zeros(d), np.zeros(d), spacing=1.0)
    nl.build(x)
    return ops.Geometry.of(x, nl)


def _weighted_curvature(x, phase, rows):
    """The curvature's mean over the band weighted by |grad C| (what the surface force
    integrates), ``re_interface = 3`` on unit spacing."""
    geom = _geometry(x, 3.0)
    p = _properties(geom, x, phase)
    w = get_weight("koshizuka")
    c = lattice_constants(w, 3.0, 1.0, x.shape[1])
    kappa, grad, _ = surface_tension.curvature(geom, p.fraction, w, c, rows)
    g = np.linalg.norm(grad, axis=1)
    return np.sum((kappa * g)[rows]) / np.sum(g[rows])


def _properties(geom, x, phase):
    """The fractions, densities and viscosities of two fluids (rho 1000 and 1, nu 1e-6 and
    1e-5) with ``re_interface = 3`` on unit spacing."""
    rho = np.array([1000.0, 1.0])
    return properties(geom, _state(x, phase), rho, rho * np.array([1e-6, 1e-5]), 3.0)


def _state(x, phase):
    n = x.shape[0]
    return ParticleState(x, np.zeros_like(x), np.zeros(n), np.full(n, FLUID),
                         np.arange(n), phase=phase)


def test_fraction_of_a_flat_interface_is_antisymmetric():
    """Across a flat interface midway between two rows, C(y) + C(-y) = 1 for mirrored
    particles (exactly, by symmetry), C = 1 and 0 beyond the radius, 1/2 < C < 1 on the
    first fluid's side."""
    x = _lattice(24)
    phase = (x[:, 1] > 0).astype(np.int8)          # first fluid below y = 0
    geom = _geometry(x, 3.0)
    p = _properties(geom, x, phase)
    inner = np.abs(x[:, 0]) < 6
    mirror = {(round(a, 6), round(b, 6)): i for i, (a, b) in enumerate(x)}
    j = np.array([mirror[(round(a, 6), round(-b, 6))] for a, b in x])
    assert np.allclose((p.fraction + p.fraction[j])[inner], 1.0, atol=1e-12)
    assert np.all(p.fraction[inner & (x[:, 1] < -3.5)] == 1.0)
    assert np.all(p.fraction[inner & (x[:, 1] > 3.5)] == 0.0)
    near = inner & (x[:, 1] == -0.5)
    assert np.all((p.fraction[near] > 0.5) & (p.fraction[near] < 1.0))
    assert np.allclose(p.rho, 1.0 + p.fraction * 999.0)
    assert np.allclose(p.mu, 1e-5 + p.fraction * (1e-3 - 1e-5))


def test_density_weighted_ppe_is_symmetric_and_reduces_to_one_fluid():
    rng = np.random.default_rng(3)
    x = _lattice(16) + rng.uniform(-0.1, 0.1, (256, 2))
    geom = _geometry(x, 4.0)
    w = get_weight("koshizuka")
    c = lattice_constants(w, 4.0, 1.0, 2)
    kind = np.full(256, FLUID, dtype=np.int8)
    surface = np.linalg.norm(x, axis=1) > 6.5
    one = assemble(x, geom.neighbors, kind, surface, w, c).A.toarray()
    same = assemble(x, geom.neighbors, kind, surface, w, c,
                    density_ratio=np.full(256, 4.0)).A.toarray()
    assert np.allclose(same, one / 4.0, rtol=1e-13, atol=0)
    ratio = np.where(x[:, 0] > 0.3, 1.0, 1e-3)
    A = assemble(x, geom.neighbors, kind, surface, w, c, density_ratio=ratio).A
    assert abs(A - A.T).max() <= 1e-12 * abs(A).max()
    assert np.linalg.eigvalsh(A.toarray()).min() > 0
    # a pair across the jump takes the mean mobility: (1 + 1e3) / 2 of the one-fluid entry
    B = A.toarray()
    rows = np.flatnonzero(~surface)
    i, j = next((a, b) for a in range(rows.size) for b in range(rows.size)
                if ratio[rows[a]] == 1.0 and ratio[rows[b]] < 1 and one[a, b] != 0)
    assert B[i, j] == pytest.approx(one[i, j] * (1 + 1e3) / 2, rel=1e-13)


def test_flat_interface_has_no_curvature():
    x = _lattice(24)
    phase = (x[:, 1] > 0).astype(np.int8)
    geom = _geometry(x, 3.0)
    p = _properties(geom, x, phase)
    w = get_weight("koshizuka")
    c = lattice_constants(w, 3.0, 1.0, 2)
    inner = np.flatnonzero(np.abs(x[:, 0]) < 6)
    kappa, grad, band = surface_tension.curvature(geom, p.fraction, w, c, inner)
    assert band[inner].sum() >= 4 * 12          # two rows on each side
    assert np.abs(kappa[inner]).max() < 1e-10
    assert np.abs(grad[inner, 0]).max() < 1e-10


@pytest.mark.parametrize("radius, tol", [(8.0, 0.06), (16.0, 0.04)])
@pytest.mark.parametrize("drop", [True, False])
def test_disc_curvature(radius, tol, drop):
    """A disc of the first fluid (a drop) has curvature +1/R, of the second (a bubble)
    -1/R: the mean over the band weighted by |grad C| (what the surface force integrates),
    on the lattice and on a jittered one."""
    n = int(2 * radius + 16)
    rng = np.random.default_rng(7)
    for jitter in (0.0, 0.1):
        x = _lattice(n) + rng.uniform(-jitter, jitter, (n * n, 2))
        inside = np.linalg.norm(x, axis=1) < radius
        phase = (~inside if drop else inside).astype(np.int8)
        rows = np.flatnonzero(np.linalg.norm(x, axis=1) < radius + 6)
        mean = _weighted_curvature(x, phase, rows)
        sign = 1.0 if drop else -1.0
        assert sign * mean * radius == pytest.approx(1.0, abs=tol), (jitter, mean * radius)


def test_two_layer_profile_is_continuous_with_its_stress():
    H, h = 1e-3, 0.4e-3
    rho, mu = (1000.0, 500.0), (1e-3, 4e-3)
    eps = 1e-12
    u = lambda y: two_layer_poiseuille(np.array([y]), 2e-4, rho, mu, H, h)[0]  # noqa: E731
    assert u(0.0) == 0.0 and abs(u(H)) < 1e-18
    assert u(h - eps) == pytest.approx(u(h + eps), rel=1e-8)
    d = 1e-9
    s1 = mu[0] * (u(h) - u(h - d)) / d
    s2 = mu[1] * (u(h + d + d) - u(h + d)) / d
    assert s1 == pytest.approx(s2, rel=1e-4)
    one = two_layer_poiseuille(np.linspace(0, H, 11), 2e-4, (1e3, 1e3), (1e-3, 1e-3), H, h)
    y = np.linspace(0, H, 11)
    assert np.allclose(one, 2e-4 / 1e-6 / 2 * y * (H - y), rtol=1e-12, atol=1e-20)


def test_configuration_errors():
    with pytest.raises(ConfigError, match="surface_tension > 0 needs two fluids"):
        cases.build("hydrostatic", surface_tension=0.07)
    with pytest.raises(ConfigError, match="weakly_compressible.*is not built"):
        cases.build("rising_bubble", l0=0.05, pressure="weakly_compressible")
    with pytest.raises(ConfigError, match="multiphase = 'none'"):
        cases.build("rising_bubble", l0=0.05, multiphase="none", surface_tension=0.0)
    with pytest.raises(ConfigError, match="interface_height > 0"):
        cases.build("poiseuille", interface_height=5e-4)
    with pytest.raises(ConfigError, match="inside the box"):
        cases.build("rising_bubble", l0=0.05, bubble_centre=[0.1, 0.5])


def test_slip_wall_leaves_a_tangential_flow_alone():
    """A uniform flow along a free-slip wall feels no viscous force; along a no-slip wall
    the first layers are braked. The wall-normal part is still extended."""
    l0 = 0.1
    nl = layers_needed(4.0 * l0, l0)
    for slip, braked in ((True, False), (False, True)):
        # floor and lid free-slip (or not); the side walls, which the flow runs into, are
        # left out of the check
        walls, planes = box([2.0, 2.0], l0, nl, slip_axes=(1,) if slip else ())
        water = fluid_block([2.0, 2.0], l0)
        water.u[:, 0] = 1.0
        state = ParticleState.concatenate([walls, water])
        model = Model(state, Boundaries(planes, np.full(2, -1.0), np.full(2, 3.0)),
                      {"l0": l0, "nu": 1e-2, "body_force": [0.0, 0.0]})
        model.update_neighbors()
        acc, _ = model.viscous.acceleration(StepContext(model, 1e-3))
        f = model.state.kind == FLUID
        middle = f & (np.abs(model.state.x[:, 0] - 1) < 0.5)
        near_floor = middle & (model.state.x[:, 1] < 0.3)
        if braked:
            assert np.all(acc[near_floor, 0] < -1e-3)
        else:
            assert np.abs(acc[middle]).max() < 1e-10


def test_still_two_layer_tank_is_hydrostatic():
    """A light layer (rho_2 = 500) over water in an open tank stays at rest, and the floor
    carries g (rho_1 h_1 + rho_2 h_2) to 1% (one density for both would be 32% off)."""
    from mpsimplicit.particles import tank

    l0, W, H = 0.015, 0.3, 0.3
    nl = layers_needed(4.0 * l0, l0)
    walls, planes = tank([W], 0.45, l0, nl)
    water = fluid_block([W, H], l0)
    water.phase[:] = (water.x[:, 1] > H / 2).astype(np.int8)
    state = ParticleState.concatenate([walls, water])
    model = Model(state, Boundaries(planes, np.full(2, -0.2), np.array([0.5, 1.0])),
                  {"l0": l0, "multiphase": "particle_fraction", "rho_2": 500.0,
                   "nu_2": 1e-6}, velocity_scale=2.4)
    floor = []
    for k in range(240):
        model.step(model.time_step())
        s = model.state
        if k >= 160:
            sel = ((s.kind == WALL) & (np.abs(s.x[:, 1] + 0.5 * l0) < 0.1 * l0)
                   & (s.x[:, 0] > 3 * l0) & (s.x[:, 0] < W - 3 * l0))
            floor.append(s.p[sel].mean())
    s = model.state
    f = s.kind == FLUID
    assert np.abs(s.u[f]).max() < 0.05
    # the floor's wall particles sit l0/2 below the fluid
    expected = 9.81 * (1000.0 * (H / 2 + l0 / 2) + 500.0 * H / 2)
    assert np.mean(floor) == pytest.approx(expected, rel=0.01)
    assert set(model.output_fields()) >= {"phase", "fraction", "density"}


def test_two_fluid_restart_is_bitwise_identical(tmp_path):
    """The phases are in the checkpoint, the fractions recomputed at every step: a
    restarted rising bubble repeats the run bit for bit."""
    from conftest import run_and_restart

    fa, fb = run_and_restart(tmp_path, "rising_bubble", 0.2, 0.05, l0=0.05)
    for k in ("x", "u", "p"):
        assert np.array_equal(getattr(fa, k), getattr(fb, k)), k
    for k in ("phase", "fraction", "density"):
        assert np.array_equal(fa.fields[k], fb.fields[k]), k
    b = (fa.kind == FLUID) & (fa.fields["phase"] == 1)
    assert fa.u[b, 1].mean() > 0.01          # the bubble is rising


def test_density_ratio_beyond_the_validation_warns():
    with pytest.warns(RuntimeWarning, match="density ratio of 1e"):
        cases.build("rising_bubble", l0=0.05, rho_2=1.0)


def test_sphere_curvature_3d():
    """3D: a ball of the first fluid has curvature -div n = 2/R (the |grad C|-weighted
    mean over the band, as the surface force integrates it)."""
    R, n = 6.0, 22
    g = np.arange(n) - (n - 1) / 2
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    x = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    phase = (np.linalg.norm(x, axis=1) >= R).astype(np.int8)
    rows = np.flatnonzero(np.linalg.norm(x, axis=1) < R + 4)
    mean = _weighted_curvature(x, phase, rows)
    assert mean * R == pytest.approx(2.0, abs=0.1), mean * R          # 2.017 measured
