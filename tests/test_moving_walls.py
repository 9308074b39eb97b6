"""Wall planes moving along themselves: the no-slip extension through the wall's velocity,
and start-up Couette flow against its series solution."""
import numpy as np
import pytest

import mpsimplicit
from mpsimplicit import cases
from mpsimplicit import operators as ops
from mpsimplicit.boundaries import PlaneWalls
from mpsimplicit.cases.poiseuille import analytic
from mpsimplicit.parameters import ConfigError
from mpsimplicit.particles import FLUID
from mpsimplicit.particles.generators import Plane
from mpsimplicit.physics import viscosity

U, GAP = 2e-3, 1e-3


def _couette_model(n=20, **kw):
    model, cfg = cases.build("poiseuille", l0=GAP / n, lid_velocity=U, body_force=[0.0, 0.0],
                             **kw)
    model.update_neighbors()
    s = model.state
    f = s.kind == FLUID
    s.u[f, 0] = U * s.x[f, 1] / GAP              # the steady Couette profile
    return model


def test_linear_profile_through_the_moving_wall_is_exact():
    """The no-slip extension through the wall's velocity: a linear profile from 0 at the
    lower plate to U at the moving upper one has a zero viscous term and the strain rate
    U / L at every fluid particle, the layers next to both walls included (1e-10)."""
    model = _couette_model()
    s, fluid = model.state, model.fluid_rows
    acc = np.zeros_like(s.u)
    viscosity.acceleration(model.geometry(), s.u, model.nu, model.weight, model.c_laplacian,
                           fluid, acc, kind=s.kind, walls=model.walls,
                           wall_velocity="no_slip", d_min=0.5 * model.l0)
    scale = model.nu * U / GAP / model.l0
    assert np.max(np.abs(acc[fluid])) < 1e-10 * scale
    mirror = viscosity.wall_mirror(s.x, s.kind, model.walls, "no_slip", 0.5 * model.l0)
    gdot = ops.strain_rate(model.geometry(), s.u, model.weight, model.c_gradient, rows=fluid,
                           wall_mirror=mirror)
    np.testing.assert_allclose(gdot[fluid], U / GAP, rtol=1e-10)
    # the implicit step keeps the steady profile as it is (its solve to 1e-8)
    out = np.zeros_like(s.u)
    viscosity.implicit_acceleration(model.geometry(), s.u, model.nu, model.weight,
                                    model.c_laplacian, fluid, s.kind, model.walls, 1e-3,
                                    np.zeros(2), out, d_min=0.5 * model.l0)
    assert np.max(np.abs(out[fluid])) * 1e-3 < 1e-7 * U


@pytest.mark.parametrize("integration,t_end,threshold", [
    ("explicit", 0.1, 0.05), ("implicit", 1.0, 0.02)])
def test_startup_couette_flow(tmp_path, integration, t_end, threshold):
    """From rest, the upper plate sliding at U: the x-velocity against the start-up series
    at every frame (the Poiseuille thresholds: 0.05 transient, 0.02 steady; L/20)."""
    res = mpsimplicit.run("poiseuille", out=tmp_path, l0=GAP / 20, lid_velocity=U,
                          body_force=[0.0, 0.0], t_end=t_end, output_interval=t_end / 5,
                          viscous_integration=integration)
    m = cases.get_case("poiseuille").compare(res)
    assert len(m["rrmse"]) == 5
    assert max(m["rrmse"]) < threshold, m["rrmse"]
    fr = res[-1]
    f = fr.kind == FLUID
    ref = analytic(fr.x[f, 1], fr.time, 0.0, 1e-6, GAP, U=U)
    assert ref.max() > 0.9 * U if t_end >= 1 else ref.max() > 0.5 * U


def test_couette_series_starts_at_rest_and_ends_linear():
    y = np.linspace(0.0, GAP, 11)[1:-1]
    assert np.max(np.abs(analytic(y, 0.0, 0.0, 1e-6, GAP, U=U))) < 0.01 * U
    np.testing.assert_allclose(analytic(y, 10.0, 0.0, 1e-6, GAP, U=U), U * y / GAP,
                               rtol=1e-12)


def test_wall_velocity_must_be_tangential():
    plane = Plane((0.0, 0.0), (0.0, 1.0), (-np.inf,) * 2, (np.inf,) * 2, velocity=(0.0, 1.0))
    with pytest.raises(ValueError, match="along the plane"):
        PlaneWalls([plane], 2, 0.02)
    with pytest.raises(ConfigError, match="lid_velocity"):
        cases.build("poiseuille", lid_velocity=1e-3, rheology="herschel_bulkley",
                    viscosity_max=1.0)
