"""Porous zones: the Darcy-Forchheimer resistance, its exact solutions and runs."""
import numpy as np
import pytest

import mpsimplicit
from mpsimplicit import cases
from mpsimplicit.cases import hydrostatic
from mpsimplicit.parameters import ConfigError
from mpsimplicit.particles import FLUID
from mpsimplicit.options import Options
from mpsimplicit.physics.porous import (channel_over_porous_bed,
                                        ergun_forchheimer, forchheimer_velocity)

SEED = dict(depth=0.105, bed=0.055, porosity=0.4404, permeability=5.549e-7, force=1e-4,
            nu=1e-4)


@pytest.mark.parametrize("permeability", [5.549e-7, 1.1025e-5])
def test_channel_over_porous_bed_solves_its_problem(permeability):
    """The exact profile satisfies both layers' equations, the wall and surface
    conditions, and the continuity of u and u' at the bed's top (finite differences)."""
    c = {**SEED, "permeability": permeability}
    H, h, phi, K, f, nu = (c[k] for k in ("depth", "bed", "porosity", "permeability",
                                          "force", "nu"))

    def u(y):
        return channel_over_porous_bed(np.asarray(y, float), H, h, phi, K, f, nu)

    assert u([0.0])[0] == 0.0
    e = 1e-6
    assert abs(u([H])[0] - u([H - e])[0]) / e < 1e-4 * f * H / nu        # u' = 0 on top
    above = (u([h + e])[0] - u([h])[0]) / e
    below = (u([h])[0] - u([h - e])[0]) / e
    assert above == pytest.approx(f * (H - h) / nu, rel=1e-3)
    assert below == pytest.approx(above, rel=2e-3)
    for lo, hi, porous in ((h + 1e-3, H, False), (h - 5e-3, h - 1e-4, True)):
        y = np.linspace(lo, hi, 4001)
        d = y[1] - y[0]
        uu = u(y)
        upp = (uu[2:] - 2 * uu[1:-1] + uu[:-2]) / d**2
        res = nu * upp + (phi * f - nu * phi / K * uu[1:-1] if porous else f)
        assert np.max(np.abs(res)) < 1e-4 * phi * f
    # deep in the bed: Darcy's velocity; no bed: the half Poiseuille profile
    if h / 2 > 20 * np.sqrt(K / phi):                      # the seed's bed: 24 layers
        assert u([h / 2])[0] == pytest.approx(f * K / nu, rel=1e-8)
    y = np.linspace(0, H, 7)
    np.testing.assert_allclose(channel_over_porous_bed(y, H, 0.0, phi, 0.0, f, nu),
                               f * y * (2 * H - y) / (2 * nu), rtol=1e-12)


def test_forchheimer_law_and_ergun():
    K, nu, f, phi = 1e-6, 1e-6, 1.6e-3, 0.4
    c_f = ergun_forchheimer(phi)
    assert c_f == pytest.approx(1.75 / np.sqrt(150 * 0.064))
    u = forchheimer_velocity(f, nu, K, c_f)
    assert nu / K * u + c_f / np.sqrt(K) * u * u == pytest.approx(f, rel=1e-12)
    assert forchheimer_velocity(f, nu, K, 0.0) == pytest.approx(f * K / nu)


def _config(**kw):
    return cases.configure("porous_channel", kw)


def test_porous_coefficients_inside_and_outside():
    cfg = _config(porous="darcy_forchheimer", porous_zones=[[0, 0, 1, 0.5]],
                  porosity=0.4, permeability=1e-6, nu=1e-6)
    pm = Options.from_validated(cfg).porous.medium()
    x = np.array([[0.5, 0.25], [0.5, 0.75], [1.0, 0.25]])     # in, above, on the x edge
    u = np.array([[3e-3, 4e-3], [1.0, 0.0], [0.0, 0.0]])
    phi, drag, c = pm.coefficients(x, u, 0.1, 1e-6)
    np.testing.assert_array_equal(phi, [0.4, 1.0, 1.0])
    expect = 1e-6 * 0.4 / 1e-6 + ergun_forchheimer(0.4) * 0.4 * 5e-3 / 1e-3
    np.testing.assert_allclose(drag, [expect, 0.0, 0.0], rtol=1e-12)
    np.testing.assert_allclose(c, [0.4 / (1 + 0.1 * expect), 1.0, 1.0], rtol=1e-12)
    darcy = _config(porous="darcy", porous_zones=[[0, 0, 1, 0.5]], permeability=1e-6)
    assert np.all(Options.from_validated(darcy).porous.medium().forchheimer == 0.0)


def test_zones_with_their_own_properties():
    """Two zones (an armour layer over a core), each with its porosity and permeability;
    where zones overlap the first listed holds. The compiled pass and the NumPy
    reference agree."""
    cfg = _config(porous="darcy_forchheimer", nu=1e-6,
                  porous_zones=[[0, 0.5, 1, 1], [0, 0, 1, 0.75]],
                  zone_porosity=[0.5, 0.35], zone_permeability=[1e-6, 1e-8])
    pm = Options.from_validated(cfg).porous.medium()
    x = np.array([[0.5, 0.9], [0.5, 0.6], [0.5, 0.2], [0.5, 1.5]])
    u = np.full_like(x, 1e-3)
    phi, drag, c = pm.coefficients(x, u, 0.01, 1e-6)
    np.testing.assert_array_equal(phi, [0.5, 0.5, 0.35, 1.0])
    speed = np.sqrt(2) * 1e-3
    d_core = 1e-6 * 0.35 / 1e-8 + ergun_forchheimer(0.35) * 0.35 * speed / 1e-4
    d_armour = 1e-6 * 0.5 / 1e-6 + ergun_forchheimer(0.5) * 0.5 * speed / 1e-3
    np.testing.assert_allclose(drag, [d_armour, d_armour, d_core, 0.0], rtol=1e-12)
    z = np.array([0, 0, 1])                            # the zones of the first three
    ref = (1e-6 * pm.porosity[z] / pm.permeability[z] + pm.forchheimer[z] * pm.porosity[z]
           * np.linalg.norm(u[:3], axis=1) / np.sqrt(pm.permeability[z]))
    np.testing.assert_allclose(drag[:3], ref, rtol=1e-12)
    np.testing.assert_array_equal(phi, pm.porosity_at(x))
    np.testing.assert_allclose(c, phi / (1 + 0.01 * drag), rtol=1e-15)
    for kw, words in ((dict(zone_porosity=[0.5]), "1 values for 2 porous_zones"),
                      (dict(zone_porosity=[0.5, 1.5]), "every value needs"),
                      (dict(zone_permeability=[1e-6, 0.0]), "every value needs")):
        bad = _config(porous="darcy", porous_zones=[[0, 0, 1, 1], [0, 1, 1, 2]],
                      permeability=1e-6, **kw)
        with pytest.raises(ConfigError, match=words):
            Options.from_validated(bad)


@pytest.mark.parametrize("kw,words", [
    (dict(porous="darcy", porous_zones=[[0, 0, 1]]), "lists of 4 or 6 numbers"),
    (dict(porous="darcy", porous_zones=[[0, 0, 0, 1, 1, 1]]), "needs 4 numbers"),
    (dict(porous="darcy", porous_zones=[[0, 0, -1, 1]]), "upper corner"),
    (dict(porous="darcy", permeability=0.0), "permeability > 0"),
    (dict(porous="darcy", rheology="herschel_bulkley", viscosity_max=10.0), "not built"),
])
def test_porous_configuration_errors(kw, words):
    with pytest.raises(ConfigError, match=words):
        cases.build("porous_channel", **kw)


def test_porous_zones_needed_and_parsed():
    with pytest.raises(ConfigError, match="needs porous_zones"):
        cases.build("hydrostatic", porous="darcy", permeability=1e-6)
    cfg = cases.configure("hydrostatic", {"porous_zones": "0,0,0.6,0.1; 0,0.2,0.1,0.3"})
    assert cfg["porous_zones"] == [[0, 0, 0.6, 0.1], [0, 0.2, 0.1, 0.3]]
    with pytest.raises(ConfigError, match="porous_zones"):
        cases.configure("hydrostatic", {"porous_zones": "0,0,1"})


def test_still_tank_over_a_porous_bed_stays_hydrostatic(tmp_path):
    """A porous layer in the lower third of a still tank: phi scales both gravity and
    the pressure gradient, so the water stays hydrostatic through it, as in the plain
    tank (a bed that saw only one of them would carry (1 - phi) rho g of its weight in
    the pressure gradient: the floor pressure 20% off here)."""
    kw = dict(l0=0.02, t_end=1.0, output_interval=0.1)
    bed = dict(porous="darcy_forchheimer", porous_zones=[[-1.0, -1.0, 2.0, 0.1]],
               porosity=0.4, permeability=1e-8)
    got = {}
    for name, extra in (("plain", {}), ("bed", bed)):
        res = mpsimplicit.run("hydrostatic", out=tmp_path / name, **kw, **extra)
        got[name] = (hydrostatic.compare(res),
                     np.max(np.abs(res[-1].u[res[-1].kind == FLUID])))
    (plain, v_plain), (porous, v_porous) = got["plain"], got["bed"]
    # plain: floor 0.0434, profile 0.0342 (l0 = 0.02 is coarse); bed: 0.0422, 0.0321
    assert abs(porous["bottom_pressure"] - plain["bottom_pressure"]) < 0.01 * plain["reference"]
    assert porous["profile_rrmse"] < plain["profile_rrmse"] + 0.005
    assert v_porous <= v_plain
    assert np.all(res[-1].fields["porosity"][res[-1].x[:, 1] < 0.1] == 0.4)


@pytest.mark.parametrize("integration", ["explicit", "implicit"])
def test_forchheimer_channel_reaches_the_bulk_velocity(tmp_path, integration):
    """A channel filled with a porous medium, driven along x: away from the plates'
    Brinkman layers (sqrt(K / phi) = 1.6 l0) the discharge velocity is the root of
    Forchheimer's law, here 36% below Darcy's. Both viscous integrations, 1%."""
    K, nu, f, phi = 1e-6, 1e-6, 1.6e-3, 0.4
    kw = dict(l0=1e-3, depth=0.02, bed=0.0, length=0.014, nu=nu, body_force=[f, 0.0],
              porous="darcy_forchheimer", porous_zones=[[-1, -1, 1, 1]], porosity=phi,
              permeability=K, viscous_integration=integration, t_end=15.0,
              output_interval=5.0)
    res = mpsimplicit.run("porous_channel", out=tmp_path, **kw)
    fr = res[-1]
    f_ = fr.kind == FLUID
    mid = f_ & (np.abs(fr.x[:, 1] - 0.02) < 2e-3)
    exact = forchheimer_velocity(f, nu, K, ergun_forchheimer(phi))
    assert fr.u[mid, 0].mean() == pytest.approx(exact, rel=0.01)
    assert np.max(np.abs(fr.u[f_, 1])) < 1e-2 * exact          # 0.0023 measured
    assert "porosity" in fr.fields and np.all(fr.fields["porosity"] == phi)


def test_porous_restart_is_bitwise_identical(tmp_path):
    """phi, D and c are recomputed from the state at every step, so a restart of a
    porous-bed run repeats it bit for bit, its porosity field included."""
    from conftest import run_and_restart

    fa, fb = run_and_restart(tmp_path, "porous_channel", 20.0, 5.0, l0=0.105 / 21,
                             permeability=1.1025e-5)
    for k in ("x", "u", "p"):
        assert np.array_equal(getattr(fa, k), getattr(fb, k)), k
    assert np.array_equal(fa.fields["porosity"], fb.fields["porosity"])
    assert fa.u[:, 0].max() > 0


def test_free_surface_inside_a_zone_warns_once():
    """This form is for saturated beds: a zone reaching through the free surface warns
    (once) that the surface inside it moves too slowly."""
    kw = dict(l0=0.03, t_end=0.03, output_interval=0.01, porous="darcy",
              porous_zones=[[-1.0, -1.0, 2.0, 0.4]], permeability=1e-6)
    with pytest.warns(RuntimeWarning, match="inside a porous zone") as record:
        sim = mpsimplicit.run("hydrostatic", **kw)
    assert sum("porous zone" in str(w.message) for w in record) == 1
    assert "porous_surface" in sim.model.warned


def test_porous_zone_in_3d():
    """A 3D box (six numbers): the porosity field marks the particles inside it, and a
    still tank over the zone stays nearly at rest (as the 2D tank, within the start-up
    transient of the coarse lattice)."""
    kw = dict(dim=3, l0=0.025, t_end=0.1, output_interval=0.05, water_depth=0.2,
              tank_width=0.3, tank_depth=0.15, tank_height=0.3)
    bed = dict(porous="darcy_forchheimer", porous_zones=[[-1, -1, -1, 2, 2, 0.075]],
               porosity=0.4, permeability=1e-8)
    speeds = []
    for extra in ({}, bed):
        sim = mpsimplicit.run("hydrostatic", **kw, **extra)
        s = sim.model.state
        speeds.append(np.max(np.abs(s.u[s.kind == FLUID])))
    phi = sim.model.output_fields()["porosity"]
    np.testing.assert_array_equal(phi == 0.4, s.x[:, 2] < 0.075)
    assert speeds[1] <= 1.5 * speeds[0] + 1e-3
