"""``surface_pressure = "hydrostatic"``: the free-surface particles' Dirichlet values."""
import numpy as np
import pytest

from mpsimplicit import cases
from mpsimplicit.parameters import ConfigError
from mpsimplicit.particles import FLUID
from mpsimplicit.boundaries.free_surface import hydrostatic_surface_values
from mpsimplicit.simulation import Simulation

from test_pressure import surface_of


def test_values_on_the_still_tank_top_row_and_zero_elsewhere():
    """On the lattice tank the free-surface fluid particles away from the side walls have
    their neighbours symmetric left-right and only below, so the outward normal is +y and
    the value is ``rho g l0 / 2`` to rounding; particles that are not surface get 0, and
    a body force along the surface (or away from the fluid) gives 0."""
    l0 = 0.02
    model, _ = cases.build("hydrostatic", l0=l0)
    s = model.state
    surf = surface_of(model)
    nb = model.neighbors
    vals = hydrostatic_surface_values(s.x, nb.indptr, nb.indices, model.period, surf,
                                      model.c_density.re, model.body_force, 0.5 * l0,
                                      model.rho)
    g = -model.body_force[-1]
    x = s.x[:, 0]
    top = surf & (s.kind == FLUID) & (x > x[s.kind == FLUID].min() + 3 * l0) \
        & (x < x[s.kind == FLUID].max() - 3 * l0)
    assert top.sum() >= 5
    np.testing.assert_allclose(vals[top], model.rho * g * l0 / 2, rtol=1e-12)
    assert np.all(vals[~surf] == 0.0)
    assert np.all(vals >= 0.0)
    along = hydrostatic_surface_values(s.x, nb.indptr, nb.indices, model.period, surf,
                                       model.c_density.re, np.array([9.81, 0.0]), 0.5 * l0,
                                       model.rho)
    assert np.abs(along[top]).max() < 1e-9
    up = hydrostatic_surface_values(s.x, nb.indptr, nb.indices, model.period, surf,
                                    model.c_density.re, -model.body_force, 0.5 * l0,
                                    model.rho)
    assert np.all(up[top] == 0.0)


def _zero_line(surface_pressure):
    """Still tank (H = 0.3 m, l0 = H/30, corrected gradient) after 1 s: where a straight
    line fitted to the fluid pressure over 0.2 H < y < 0.7 H vanishes, and its slope over
    rho g."""
    model, config = cases.build("hydrostatic", l0=0.01, gradient="corrected",
                                surface_pressure=surface_pressure)
    sim = Simulation(model, 1.0, 1.0)
    sim.run()
    s = model.state
    f = s.kind == FLUID
    y, p = s.x[f, -1], s.p[f]
    H = config["water_depth"]
    sel = (y > 0.2 * H) & (y < 0.7 * H)
    a, b = np.polyfit(y[sel], p[sel], 1)
    return -b / a, -a / (config["rho"] * -model.body_force[-1]), H, model


def test_hydrostatic_surface_puts_the_pressure_zero_at_the_surface():
    """With ``p = 0`` on the surface particles the pressure's zero lies half a spacing below
    the free surface (measured 0.50 l0); with the hydrostatic value it lies at the surface
    (measured 0.12 l0 below). Both keep the slope hydrostatic."""
    l0 = 0.01
    zero_at, slope, H, _ = _zero_line("zero")
    assert 0.35 * l0 < H - zero_at < 0.65 * l0
    assert abs(slope - 1.0) < 0.01
    zero_at, slope, H, model = _zero_line("hydrostatic")
    assert abs(H - zero_at) < 0.2 * l0
    assert abs(slope - 1.0) < 0.01
    s = model.state
    assert np.all(s.p[s.kind == FLUID] >= 0.0)


def test_hydrostatic_surface_refused_for_the_weakly_compressible_model():
    with pytest.raises(ConfigError, match="surface_pressure"):
        cases.build("hydrostatic", pressure="weakly_compressible",
                    surface_pressure="hydrostatic")
