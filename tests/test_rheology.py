"""Herschel-Bulkley rheology, the wall-mirrored strain rate and the implicit viscous step."""
import math

import numpy as np
import pytest

from conftest import interior, lattice_points, neighbors_for
from mpsimplicit import cases
from mpsimplicit import operators as ops
from mpsimplicit.parameters import ConfigError
from mpsimplicit.physics import rheology, viscosity
from mpsimplicit.weights import get_weight, lattice_constants

HB = dict(rho=1200.0, consistency=0.02, index=0.6, yield_stress=3.0, friction_angle=0.0,
          regularisation=500.0, viscosity_max=1e9)


def _mu(g, p=0.0, **kw):
    """The regularised law written out in NumPy (the reference for the kernel)."""
    c = {**HB, **kw}
    ty = c["yield_stress"] + max(p, 0.0) * math.tan(math.radians(c["friction_angle"]))
    mu = c["consistency"] * g ** (c["index"] - 1) + ty * (1 - np.exp(-c["regularisation"] * g)) / g
    return np.minimum(mu, c["viscosity_max"]) / c["rho"]


@pytest.mark.parametrize("dim,jitter", [(2, 0.0), (2, 0.2), (3, 0.2)])
def test_apparent_viscosity_of_simple_shear(dim, jitter):
    """u = (G y, 0[, 0]): gdot = G from the corrected gradient, so the apparent viscosity
    at interior particles is the Herschel-Bulkley-Papanastasiou law at G to 1e-10."""
    w = get_weight("koshizuka")
    l0, G, n = 0.01, 2.3, 16 if dim == 2 else 10
    x = lattice_points(dim, n) * l0
    if jitter:
        x = x + np.random.default_rng(7).uniform(-jitter, jitter, x.shape) * l0
    c = lattice_constants(w, 3.0 * l0, l0, dim)
    g = ops.Geometry.of(x, neighbors_for(x, 3.0 * l0))
    rows = interior(x, 4 * l0)
    u = np.zeros_like(x)
    u[:, 0] = G * x[:, 1]
    gdot = ops.strain_rate(g, u, w, c, rows=rows)
    out = np.full(len(x), -1.0)
    rheology.apparent_viscosity(gdot, np.zeros(len(x)), rows, out, **HB)
    ref = _mu(G)
    assert np.max(np.abs(out[rows] - ref)) < 1e-10 * ref
    others = np.setdiff1d(np.arange(len(x)), rows)
    assert np.all(out[others] == -1.0)             # rows only


def test_apparent_viscosity_limits_cap_and_mohr_coulomb():
    g = np.array([0.0, 1e-9, 5.0, 40.0, 5.0, 5.0])
    p = np.array([0.0, 0.0, 0.0, 0.0, 2.0, -2.0])
    rows = np.arange(g.size)
    kw = dict(HB, friction_angle=30.0, viscosity_max=5.0)
    out = np.empty(g.size)
    rheology.apparent_viscosity(g, p, rows, out, **kw)
    assert out[0] == 5.0 / HB["rho"]                 # n < 1: unbounded at rest -> the cap
    assert out[1] == 5.0 / HB["rho"]
    for i in (2, 3, 4, 5):
        assert out[i] == pytest.approx(float(_mu(g[i], p[i], **kw)), rel=1e-12)
    assert out[4] > out[2] and out[5] == out[2]      # yield grows with p > 0 only
    # n = 1 at rest: the finite limit tau_y m + k (Bingham); n > 1: tau_y m
    for index, extra in ((1.0, HB["consistency"]), (1.5, 0.0)):
        rheology.apparent_viscosity(np.zeros(1), np.zeros(1), [0], out[:1],
                                    **dict(HB, index=index))
        assert out[0] == pytest.approx((HB["yield_stress"] * HB["regularisation"] + extra)
                                       / HB["rho"], rel=1e-14)
    # tau_y = 0, n = 1: a Newtonian fluid of viscosity k
    rheology.apparent_viscosity(g[1:4], np.zeros(3), [0, 1, 2], out[:3],
                                **dict(HB, index=1.0, yield_stress=0.0))
    assert np.allclose(out[:3], HB["consistency"] / HB["rho"], rtol=1e-14)


def test_plane_poiseuille_solution():
    """Newtonian limit, the plug, and no flow below the yield stress."""
    L, F, rho, mu = 1e-3, 2e-4, 1000.0, 1e-3
    y = np.linspace(0, L, 101)
    newton = rheology.plane_poiseuille(y, F, rho, L, mu, 1.0, 0.0)
    assert np.allclose(newton, F * rho / (2 * mu) * y * (L - y), rtol=1e-12, atol=0)
    tau_y = 0.4 * rho * F * L / 2
    u = rheology.plane_poiseuille(y, F, rho, L, 1e-3, 0.7, tau_y)
    s0 = tau_y / (rho * F)
    plug = np.abs(y - L / 2) <= s0
    assert np.ptp(u[plug]) == 0 and u[plug][0] == u.max()
    assert u[0] == 0 and u[-1] == pytest.approx(0, abs=1e-20)
    # the wall shear rate ((tau_w - tau_y) / k)^(1/n), by finite difference
    gw = ((rho * F * L / 2 - tau_y) / 1e-3) ** (1 / 0.7)
    h = 1e-9
    du = rheology.plane_poiseuille(np.array([h]), F, rho, L, 1e-3, 0.7, tau_y)[0] / h
    assert du == pytest.approx(gw, rel=1e-5)
    assert not rheology.plane_poiseuille(y, F, rho, L, 1e-3, 0.7, rho * F * L / 2).any()
    assert np.allclose(rheology.plane_poiseuille(y, -F, rho, L, 1e-3, 0.7, tau_y), -u)


def _plates(n=20, **kw):
    model, config = cases.build("poiseuille", l0=1e-3 / n, **kw)
    model.update_neighbors()
    return model, config


def test_strain_rate_mirrors_the_wall_velocity():
    """A linear shear u = G y above the wall y = 0: with the no-slip extension the strain
    rate is G to 1e-10 down to the first fluid layer; with wall particles at rest the
    first layer sees about 2/3 of it."""
    model, _ = _plates()
    s = model.state
    fluid = model.fluid_rows
    G = 3.0
    s.u[:] = 0.0
    s.u[fluid, 0] = G * s.x[fluid, 1]
    near = fluid[s.x[fluid, 1] < 0.4e-3]      # the lower wall's side, gradient radius clear
    mirror = viscosity.wall_mirror(s.x, s.kind, model.walls, "no_slip", 0.5 * model.l0)
    g = ops.strain_rate(model.geometry(), s.u, model.weight, model.c_gradient, rows=near,
                        wall_mirror=mirror)
    assert np.max(np.abs(g[near] - G)) < 1e-10 * G
    g0 = ops.strain_rate(model.geometry(), s.u, model.weight, model.c_gradient, rows=near)
    first = near[s.x[near, 1] < model.l0]
    assert np.all(g0[first] < 0.8 * G)
    assert viscosity.wall_mirror(s.x, s.kind, model.walls, "zero", 0.0) is None


@pytest.mark.parametrize("variable", [False, True])
def test_implicit_viscous_step_is_spd_and_tends_to_the_explicit_one(variable):
    """The backward-Euler matrix is symmetric with a dominant positive diagonal, and for a
    small dt its acceleration equals the explicit one's to O(dt)."""

    model, _ = _plates(re_laplacian=3.0)
    s = model.state
    fluid = model.fluid_rows
    rng = np.random.default_rng(3)
    s.u[fluid] = rng.normal(size=(fluid.size, 2)) * 1e-3
    nu = (1e-6 * (1 + rng.uniform(0, 9, s.n))) if variable else 1e-6
    f = np.array([2e-4, 0.0])
    explicit = np.zeros_like(s.u)
    viscosity.acceleration(model.geometry(), s.u, nu, model.weight, model.c_laplacian, fluid,
                           explicit, kind=s.kind, walls=model.walls, wall_velocity="no_slip",
                           d_min=0.5 * model.l0)
    explicit[fluid] += f
    scale = np.abs(explicit[fluid]).max()
    errs = []
    for dt in (1e-6, 1e-7):
        out = np.zeros_like(s.u)
        viscosity.implicit_acceleration(model.geometry(), s.u, nu, model.weight,
                                        model.c_laplacian, fluid, s.kind, model.walls, dt, f,
                                        out, d_min=0.5 * model.l0, rtol=1e-13)
        errs.append(np.abs(out[fluid] - explicit[fluid]).max() / scale)
    assert errs[1] < 2e-3 and errs[0] / errs[1] > 8       # first order in dt
    # the matrix
    a, _ = viscosity.implicit_system(model.geometry(), s.u, nu, model.weight,
                                     model.c_laplacian, fluid, s.kind, model.walls, 1e-3, f,
                                     d_min=0.5 * model.l0)
    assert abs(a - a.T).max() <= 1e-14 * abs(a).max()
    diag = a.diagonal()
    off = np.asarray(abs(a).sum(axis=1)).ravel() - diag
    assert np.all(diag > off) and np.all(a.data[a.indices != np.repeat(
        np.arange(a.shape[0]), np.diff(a.indptr))] <= 0)


def test_rheology_configuration_errors():
    with pytest.raises(ConfigError, match="viscosity_max"):
        cases.build("poiseuille", rheology="herschel_bulkley")
    with pytest.raises(ConfigError, match="viscous_integration"):
        cases.build("poiseuille", viscous_integration="implicit", wall_friction="log_law")
    with pytest.raises(ConfigError, match="friction_angle"):
        cases.build("poiseuille", friction_angle=95.0)
    model, _ = cases.build("poiseuille", rheology="herschel_bulkley", viscosity_max=0.05)
    assert model.viscous.implicit and model.time_step() == model.time_options.dt_max
    explicit, _ = cases.build("poiseuille", rheology="herschel_bulkley", viscosity_max=0.05,
                              viscous_integration="explicit")
    l0 = explicit.l0
    assert explicit.time_step() == pytest.approx(0.2 * l0**2 * 1000.0 / 0.05, rel=1e-12)


def test_herschel_bulkley_channel_reaches_its_plug_flow(tmp_path):
    """From rest to the steady Herschel-Bulkley profile at L/20 (the validation case's
    fluid; 0.4 s, 400 steps): RRMSE 0.049 measured at 1 s, and the apparent viscosity is
    written to the output frames."""
    import mpsimplicit
    from mpsimplicit.cases import poiseuille
    from validation.viscoplastic import FLUID_SETTINGS

    res = mpsimplicit.run("poiseuille", out=tmp_path, t_end=0.4, output_interval=0.1,
                          **FLUID_SETTINGS)
    m = poiseuille.compare(res)
    print(m)
    assert m["final_rrmse"] < 0.06
    fr = res[-1]
    nu = fr.fields["nu_app"][fr.kind == 0]
    assert nu.max() == pytest.approx(FLUID_SETTINGS["viscosity_max"] / 1000.0)
    assert nu.min() < 0.2 * nu.max()


def test_viscoplastic_restart_is_bitwise_identical(tmp_path):
    """The apparent viscosity is recomputed from the state at every step, so a restart of
    a Herschel-Bulkley run (implicit viscous term) repeats it bit for bit, its output
    field included."""
    from conftest import run_and_restart
    from validation.viscoplastic import FLUID_SETTINGS

    fa, fb = run_and_restart(tmp_path, "poiseuille", 0.2, 0.05, l0=1e-3 / 12,
                             **FLUID_SETTINGS)
    for k in ("x", "u", "p"):
        assert np.array_equal(getattr(fa, k), getattr(fb, k)), k
    assert np.array_equal(fa.fields["nu_app"], fb.fields["nu_app"])


def test_wall_mirror_and_implicit_step_in_3d():
    """3D: a shear u = (G z, 0, 0) above the tank floor has strain rate G to 1e-10 at the
    particles clear of the side walls, and the implicit viscous step (three components in
    step) agrees with the explicit one to O(dt) on a random field."""
    model, _ = cases.build("hydrostatic", dim=3, l0=0.02, water_depth=0.16, tank_width=0.24,
                           tank_depth=0.24, tank_height=0.2)
    model.update_neighbors()
    s = model.state
    fluid = model.fluid_rows
    G = 2.0
    s.u[:] = 0.0
    s.u[fluid, 0] = G * s.x[fluid, 2]
    x = s.x[fluid]
    clear = fluid[np.all((x[:, :2] > 3.5 * model.l0) & (x[:, :2] < 0.24 - 3.5 * model.l0),
                         axis=1) & (x[:, 2] < 0.16 - 3.5 * model.l0)]
    assert clear.size > 50
    mirror = viscosity.wall_mirror(s.x, s.kind, model.walls, "no_slip", 0.5 * model.l0)
    g = ops.strain_rate(model.geometry(), s.u, model.weight, model.c_gradient, rows=clear,
                        wall_mirror=mirror)
    assert np.max(np.abs(g[clear] - G)) < 1e-10 * G
    rng = np.random.default_rng(5)
    s.u[fluid] = rng.normal(size=(fluid.size, 3)) * 1e-2
    # no body force: backward Euler's wall drag on the body force's own increment is
    # O(dt) too, but not small beside a viscous term this weak
    f = np.zeros(3)
    explicit = np.zeros_like(s.u)
    viscosity.acceleration(model.geometry(), s.u, 1e-6, model.weight, model.c_laplacian,
                           fluid, explicit, kind=s.kind, walls=model.walls,
                           wall_velocity="no_slip", d_min=0.5 * model.l0)
    explicit[fluid] += f
    errs = []
    for dt in (1e-2, 1e-3):
        out = np.zeros_like(s.u)
        viscosity.implicit_acceleration(model.geometry(), s.u, 1e-6, model.weight,
                                        model.c_laplacian, fluid, s.kind, model.walls, dt, f,
                                        out, d_min=0.5 * model.l0, rtol=1e-13)
        errs.append(np.abs(out[fluid] - explicit[fluid]).max()
                    / np.abs(explicit[fluid]).max())
    assert errs[1] < 1e-3 and errs[0] / errs[1] > 8


def test_viscoplastic_dam_break_with_sps_runs(tmp_path):
    """A Bingham column with SPS-LES on top: both viscosities are written, the apparent
    one lies between the Bingham law's sheared values and the cap, and a yield stress of
    half the column's base pressure holds the column (it spreads much less than water)."""
    import mpsimplicit

    kw = dict(l0=0.146 / 15, t_end=0.3, output_interval=0.1, turbulence="sps")
    mud = mpsimplicit.run("dam-break", out=tmp_path / "mud", rheology="herschel_bulkley",
                          hb_index=1.0, hb_consistency=1.0, yield_stress=1400.0,
                          viscosity_max=500.0, **kw)
    water = mpsimplicit.run("dam-break", out=tmp_path / "water", **kw)
    fr = mud[-1]
    f = fr.kind == 0
    assert set(fr.fields) >= {"nu_t", "nu_app"}
    nu = fr.fields["nu_app"][f]
    assert np.all(np.isfinite(nu)) and nu.min() >= 1.0 / 1000.0 and nu.max() <= 0.5 + 1e-12
    spread = lambda r: r[-1].x[r[-1].kind == 0, 0].max()                 # noqa: E731
    assert spread(mud) < 0.146 + 0.5 * (spread(water) - 0.146)
    assert mud.status == "finished"


def test_newtonian_poiseuille_with_the_implicit_viscous_step(tmp_path):
    """A Newtonian run may take the implicit step too: the transient Poiseuille flow at
    L/20 to t = 0.1 s in 100 steps (dt_max, no viscous limit), against the series
    solution. Measured: RRMSE 0.0078 (explicit: 0.0099 in 200 steps)."""
    import mpsimplicit
    from mpsimplicit.cases import poiseuille

    res = mpsimplicit.run("poiseuille", out=tmp_path, t_end=0.1, output_interval=0.05,
                          viscous_integration="implicit")
    m = poiseuille.compare(res)
    print(m)
    assert m["final_rrmse"] < 0.02
    assert len(res.diagnostics["cg_iterations"]) == 100


def test_an_unconverged_viscous_solve_stops_the_run_with_a_diagnostic():
    from mpsimplicit.errors import BlowUpError

    model, _ = _plates()
    s = model.state
    s.u[model.fluid_rows] = np.random.default_rng(1).normal(size=(model.fluid_rows.size, 2))
    with pytest.raises(BlowUpError, match="implicit viscous solve"):
        viscosity.implicit_acceleration(model.geometry(), s.u, 1.0, model.weight,
                                        model.c_laplacian, model.fluid_rows, s.kind,
                                        model.walls, 1.0, np.zeros(2), np.zeros_like(s.u),
                                        d_min=0.5 * model.l0, maxiter=2)


def test_inclined_layer_solution():
    """The film on an incline: the Newtonian film (Nusselt), the plug of a Bingham layer,
    the Mohr-Coulomb yield as a reduced slope, and no flow at or below the friction angle."""
    h, rho, g, th = 0.05, 1000.0, 9.81, 10.0
    y = np.linspace(0, h, 101)
    s = math.sin(math.radians(th))
    newton = rheology.inclined_layer(y, h, rho, g, th, 1.0, 1.0, 0.0)
    assert np.allclose(newton, rho * g * s / 1.0 * (h * y - y**2 / 2), rtol=1e-12, atol=0)
    u = rheology.inclined_layer(y, h, rho, g, th, 10.0, 1.0, 20.0)
    plug = y >= h - 20.0 / (rho * g * s)
    assert np.ptp(u[plug]) < 1e-15 and u[0] == 0 and u.max() == u[plug][0]
    # a friction angle acts as a smaller effective slope with the same cohesion (n = 1)
    mc = rheology.inclined_layer(y, h, rho, g, th, 10.0, 1.0, 10.0, 5.0)
    gp = rho * g * (s - math.cos(math.radians(th)) * math.tan(math.radians(5.0)))
    excess = np.maximum(gp * (h - y) - 10.0, 0.0)
    assert np.allclose(mc, ((gp * h - 10.0) ** 2 - excess**2) / (2 * gp * 10.0),
                       rtol=1e-12, atol=1e-15)
    assert not rheology.inclined_layer(y, h, rho, g, th, 10.0, 1.0, 0.0, th).any()
