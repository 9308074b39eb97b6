"""Physics checks with the metric asserted (seconds to a minute each)."""
import numpy as np
import pytest

import mpsimplicit
from mpsimplicit.cases import dam_break, hydrostatic
from mpsimplicit.particles import FLUID


@pytest.fixture(scope="module")
def hydro(tmp_path_factory):
    out = tmp_path_factory.mktemp("hydro")
    return mpsimplicit.run("hydrostatic", out=out, t_end=1.0, output_interval=0.02)


def test_hydrostatic_bottom_pressure(hydro):
    m = hydrostatic.compare(hydro, t_from=0.5)
    print(m)
    assert m["bottom_relative_error"] < 0.05


def test_hydrostatic_no_particle_crosses_a_wall(hydro):
    W = hydro.config["tank_width"]
    for fr in hydro:
        xf = fr.x[fr.kind == FLUID]
        assert xf[:, 0].min() >= 0 and xf[:, 0].max() <= W and xf[:, 1].min() >= 0


def test_hydrostatic_3d_floor_pressure():
    """3D still tank (l0 = 0.04 m, H = 0.2 m) at t = 0.1 s: the floor's wall particles,
    l0/2 below the bed, carry rho g (H + l0/2) on average to 2% (measured 0.4%, 0.06% at
    0.2 s; 5% at 0.05 s, still settling), spread under 6% of rho g H (measured 4.3%)."""
    sim = mpsimplicit.run("hydrostatic", dim=3, l0=0.04, water_depth=0.2, tank_width=0.32,
                          tank_depth=0.32, tank_height=0.3, t_end=0.1)
    s = sim.model.state
    assert s.dim == 3 and sim.steps >= 100 and sim.unconverged == 0
    floor = (s.kind == 1) & (np.abs(s.x[:, 2] + 0.02) < 1e-9)
    rho_g = 1000 * 9.81
    assert abs(s.p[floor].mean() / (rho_g * (0.2 + 0.02)) - 1.0) < 0.02
    assert s.p[floor].std() / (rho_g * 0.2) < 0.06


@pytest.fixture(scope="module")
def dam_front(tmp_path_factory):
    """The default dam break to 1 s, its front against both references for T <= 2.7."""
    res = mpsimplicit.run("dam-break", out=tmp_path_factory.mktemp("dam"), t_end=1.0,
                          output_interval=0.01)
    m = dam_break.compare(res, T_max=2.7)
    print({k: v for k, v in m.items() if not isinstance(v, list)})
    return m


@pytest.mark.slow
def test_dam_break_front_against_the_experiment(dam_front):
    """Physics: the front against the Koshizuka et al. (1995) experiment."""
    assert dam_front["experiment_mean_abs_deviation"] <= 0.12


@pytest.mark.slow
def test_regression_guard_dam_break_front_as_koshizuka_oka_mps(dam_front):
    """A regression guard, not physics: the front stays within 5% on average of Koshizuka
    & Oka's (1996) MPS computation, a numerical result of the same method."""
    assert abs(dam_front["mps_mean_deviation"]) <= 0.05


def test_periodic_channel_runs_and_wraps(tmp_path):
    """Body-force driven flow between plates, periodic in x: particles cross the seam,
    the profile is symmetric, and the error against Morris et al. (1997) is small.

    Measured: RRMSE 0.0099 at t = 0.1 s (L/l0 = 20) with the no-slip wall velocity of
    Morris et al.; 0.142 with wall particles at rest (wall_velocity = "zero")."""
    from mpsimplicit.cases import poiseuille

    res = mpsimplicit.run("poiseuille", out=tmp_path, t_end=0.1, output_interval=0.05)
    m = poiseuille.compare(res)
    print(m)
    assert m["final_rrmse"] < 0.02
    fr = res[-1]
    f = fr.kind == FLUID
    L = res.config["gap"]
    assert fr.x[f, 0].min() >= 0 and fr.x[f, 0].max() < res.config["length"] + 1e-12
    y, u = fr.x[f, 1], fr.u[f, 0]
    lower, upper = u[y < 0.5 * L].mean(), u[y > 0.5 * L].mean()
    assert abs(lower - upper) < 0.02 * max(lower, upper)
    assert u.max() > 0


def test_no_slip_wall_velocity_extends_linear_shear():
    """Morris et al. (1997) wall velocity: a linear shear u = G y above a wall at y = 0 is
    extended exactly through the wall layers, so its Laplacian vanishes at every fluid
    particle (to round-off); with wall particles at rest it does not."""
    import numpy as np

    from mpsimplicit import cases
    from mpsimplicit.physics import viscosity

    model, _ = cases.build("poiseuille", l0=1e-3 / 20)
    s = model.state
    fluid = model.fluid_rows
    G = 3.0
    s.u[:] = 0.0
    s.u[fluid, 0] = G * s.x[fluid, 1]
    model.update_neighbors()
    near = fluid[s.x[fluid, 1] < 0.5e-3]        # the lower half sees only the lower wall
    out = np.zeros_like(s.u)
    viscosity.acceleration(model.geometry(), s.u, 1.0, model.weight, model.c_laplacian,
                           near, out, kind=s.kind, walls=model.walls,
                           wall_velocity="no_slip", d_min=0.5 * model.l0)
    scale = G / model.l0
    assert np.abs(out[near]).max() < 1e-9 * scale
    out0 = np.zeros_like(s.u)
    viscosity.acceleration(model.geometry(), s.u, 1.0, model.weight, model.c_laplacian,
                           near, out0, wall_velocity="zero")
    assert np.abs(out0[near]).max() > 0.1 * scale


def test_log_law_wall_viscosity_meets_the_law_of_the_wall():
    """Launder & Spalding wall function: in the log layer ``u_tau = sqrt(nu_w u_t / y)``
    satisfies ``u_t / u_tau = ln(E y+) / kappa`` to 1e-10; in the viscous sublayer the wall
    viscosity is ``nu`` itself; just above the switch it is within 1% of ``nu``."""
    from mpsimplicit.physics._jit import E_SMOOTH, KAPPA, Y_PLUS_SUBLAYER, log_law_viscosity

    nu = 1e-6
    for ut, y in ((1.7, 0.0018), (0.5, 0.01), (3.0, 1e-3), (0.05, 0.02)):
        nw = log_law_viscosity(ut, y, nu)
        us = np.sqrt(nw * ut / y)
        assert us * y / nu > Y_PLUS_SUBLAYER
        assert abs(us / KAPPA * np.log(E_SMOOTH * y * us / nu) - ut) < 1e-10 * ut
        assert nw > 2 * nu
    assert log_law_viscosity(1e-5, 1e-4, nu) == nu            # y+ = 0.03
    assert log_law_viscosity(0.0, 1e-3, nu) == nu
    y = 1e-3                                                 # y+ = 11.6 laminar estimate
    ut = (11.6 * nu / y) ** 2 * y / nu
    assert nu <= log_law_viscosity(ut, y, nu) < 1.01 * nu


def test_log_law_wall_friction_scales_the_wall_terms():
    """``wall_friction = log_law``: over a flat bed in a uniform stream the viscous
    acceleration comes from the wall terms alone, and it is the laminar one times
    ``nu_w / nu`` of each particle (its own distance to the bed); at creeping speed it is
    the laminar one."""
    from mpsimplicit import cases
    from mpsimplicit.physics import viscosity
    from mpsimplicit.physics._jit import log_law_viscosity

    model, config = cases.build("hydrostatic", l0=0.01)
    s = model.state
    fluid = model.fluid_rows
    model.update_neighbors()
    xf = s.x[fluid]
    # the rows the bed's wall particles reach: the first wall layer lies l0/2 below the bed
    reach = (config["re_laplacian"] - 0.5) * model.l0
    rows = fluid[(np.abs(xf[:, 0] - 0.3) < 0.1) & (xf[:, 1] < reach - 0.25 * model.l0)]
    assert len(np.unique(np.round(s.x[rows, 1] / model.l0))) >= 2
    for speed in (1.0, 1e-6):
        s.u[:] = 0.0
        s.u[fluid, 0] = speed
        acc = {}
        for friction in ("laminar", "log_law"):
            out = np.zeros_like(s.u)
            viscosity.acceleration(model.geometry(), s.u, model.nu, model.weight,
                                   model.c_laplacian, rows, out, kind=s.kind,
                                   walls=model.walls, wall_velocity="no_slip",
                                   d_min=0.5 * model.l0, wall_friction=friction)
            acc[friction] = out[rows, 0]
        assert np.all(acc["laminar"] < 0)
        ratio = np.array([log_law_viscosity(speed, max(y, 0.5 * model.l0), model.nu)
                          for y in s.x[rows, 1]]) / model.nu
        assert np.allclose(acc["log_law"], acc["laminar"] * ratio, rtol=1e-12)
        if speed == 1.0:
            assert ratio.min() > 5
        else:
            assert np.all(ratio == 1.0)


def test_log_law_needs_no_slip_walls():
    from mpsimplicit import cases
    from mpsimplicit.parameters import ConfigError

    with pytest.raises(ConfigError, match="wall_friction"):
        cases.build("hydrostatic", wall_friction="log_law", wall_velocity="zero")


@pytest.mark.parametrize("dim", [2, 3])
def test_shifting_moves_a_displaced_particle_back_and_spares_the_surface(dim):
    """Fickian shifting: on a lattice, a particle pushed 0.2 l0 off its site (along the
    last axis) is moved back towards it (and its lattice neighbours barely move);
    surface-region particles stay."""
    import numpy as np

    from mpsimplicit import operators as ops
    from mpsimplicit.neighbors import NeighborList
    from mpsimplicit.particles import fluid_block
    from mpsimplicit.physics import shifting
    from mpsimplicit.weights import get_weight, lattice_constants

    l0 = 0.01
    s = fluid_block([0.2, 0.2] if dim == 2 else [0.1] * 3, l0)
    w = get_weight("koshizuka")
    c = lattice_constants(w, 2.1 * l0, l0, dim)
    centre = int(np.argmin(np.linalg.norm(s.x - (0.105 if dim == 2 else 0.055), axis=1)))
    site = s.x[centre].copy()
    s.x[centre, dim - 1] += 0.2 * l0
    nl = NeighborList(c.re, 0.0, np.zeros(dim))
    nl.build(s.x)
    g = ops.Geometry.of(s.x, nl)
    n = ops.number_density(g, w, c.re)
    rows = np.arange(s.n, dtype=np.int64)
    dr = np.zeros_like(s.x)
    shifting.displacement(g, w, c, rows, n, 0.01, 0.98, l0, dr)
    moved = dr[centre]
    assert moved[-1] < 0 and np.abs(moved[:-1]).max() < 1e-12   # back towards its site
    assert np.linalg.norm(s.x[centre] + moved - site) < 0.2 * l0
    edge = n < 0.98 * c.n0                                  # the block's outer layers
    assert edge.any() and np.all(dr[edge] == 0.0)
    assert np.abs(dr).max() <= 0.1 * l0 + 1e-15


def test_compiled_max_speed_equals_numpy_bit_for_bit(rng):
    """The time step's largest fluid speed, compiled, is NumPy's value to the bit (2D and
    3D), and 0 without fluid rows; the CFL limit follows it."""
    from mpsimplicit.time_integration import timestep

    for d in (2, 3):
        u = rng.normal(size=(1000, d))
        rows = np.flatnonzero(rng.random(1000) < 0.7).astype(np.uint32)
        want = float(np.sqrt((u[rows] ** 2).sum(axis=1).max()))
        assert timestep.max_speed(u, rows) == want
        assert timestep.stable_dt(u[rows], 0.01, 1e-6, 0.2, 0.2, 1.0) == \
            timestep.stable_dt(None, 0.01, 1e-6, 0.2, 0.2, 1.0, umax=want)
    assert timestep.max_speed(u, rows[:0]) == 0.0


def test_a_rebuild_after_the_prediction_stores_particles_in_cell_order(monkeypatch):
    """Once particles move about a skin in a step, the list is rebuilt after the
    prediction, and that build too stores the particles in cell order (carrying the
    step's own arrays, u* among them). The step then equals the same step without that
    reorder, particle by particle (matched by id), to the pressure solve's tolerance."""
    import copy

    from mpsimplicit import cases
    from mpsimplicit.model import Model

    monkeypatch.setattr(Model, "REORDER_BREAKS", 0.0)     # reorder at every build
    a, _ = cases.build("dam-break", l0=0.146 / 15)
    plain = Model.update_neighbors
    calls = []

    def spy(self, reorder=False, carry=()):
        calls.append((reorder, self.neighbors.needs_rebuild(self.state.x)))
        return plain(self, reorder and allow_reorder, carry)

    Model.update_neighbors = spy
    try:
        for _ in range(200):            # to a step whose only rebuild follows the prediction
            b = copy.deepcopy(a)
            calls.clear()
            allow_reorder = True
            a.step(a.time_step())
            if [c[1] for c in calls] == [False, True]:
                break
        else:
            raise AssertionError("no step rebuilt only after the prediction")
        assert calls == [(True, False), (True, True)]
        allow_reorder = False
        b.step(b.time_step())
    finally:
        Model.update_neighbors = plain
    n = a.state.n
    assert np.array_equal(a.neighbors.cell_order(a.neighbors.x_ref), np.arange(n))
    assert not np.array_equal(a.state.id, b.state.id)        # a was reordered, b not
    ia, ib = np.argsort(a.state.id), np.argsort(b.state.id)
    scale = np.abs(b.state.p).max()
    assert np.abs(a.state.p[ia] - b.state.p[ib]).max() <= 1e-6 * scale
    assert np.abs(a.state.u[ia] - b.state.u[ib]).max() <= 1e-6 * np.abs(b.state.u).max()
    assert np.abs(a.state.x[ia] - b.state.x[ib]).max() <= 1e-9


def test_builds_reorder_once_the_stored_order_has_decayed():
    """With the default threshold the builds leave the particles as stored while cell
    order breaks their runs at few places, and reorder them once it breaks them at more
    than ``REORDER_BREAKS`` of the places: at every build the order the list was built
    on is within that bound, and both kinds of build happen in a collapsing dam break."""
    from mpsimplicit import cases
    from mpsimplicit.model import Model

    m, _ = cases.build("dam-break", l0=0.146 / 25)
    n = m.state.n
    kinds = set()
    for _ in range(120):
        ids = m.state.id.copy()
        builds = m.neighbors.builds
        m.step(m.time_step())
        if m.neighbors.builds == builds or m.boundaries.removed:
            continue
        _, binning = m.neighbors.cell_order(m.neighbors.x_ref, binned=True)
        assert binning.run_breaks() <= Model.REORDER_BREAKS * n
        kinds.add(bool(np.array_equal(ids, m.state.id)))
    assert kinds == {True, False}
