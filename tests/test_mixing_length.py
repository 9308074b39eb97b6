"""The mixing-length closure (``turbulence = "mixing_length"``, physics/mixing_length.py):
Prandtl's ``l = kappa y`` with van Driest's damping."""
import numpy as np
import pytest
from scipy.optimize import brentq

from mpsimplicit import Boundaries, Model, cases
from mpsimplicit.parameters import ConfigError
from mpsimplicit.particles import FLUID, fluid_block
from mpsimplicit.physics.interface import StepContext

KAPPA, A_PLUS = 0.41, 26.0


def _eddy_viscosity(model):
    """The closure's ``nu_t`` (N,) of the model's current velocities."""
    model.update_neighbors()
    model.turbulence.prepare(StepContext(model, 1e-4))
    return model.state.fields["nu_t"]


def _channel(**kw):
    """A periodic channel 0.2 m deep (plates at y = 0 and 0.2 m), l0 = 5 mm."""
    model, cfg = cases.build("poiseuille", gap=0.2, length=0.1, l0=0.005, nu=1e-6,
                             body_force=[0.0, 0.0], turbulence="mixing_length", **kw)
    return model


def _cubic_error_factor(l0, re):
    """``M / 3`` with ``M = sum w dy^4 / r^2 / sum w dy^2 / r^2`` over the ideal lattice
    (Koshizuka's weight, radius ``re``): on a symmetric neighbourhood the corrected
    gradient of ``u(y)`` is exact to second order and its leading error is ``M u_yyy / 6``,
    relative ``(u_yyy / u_y) M / 6``; for ``u = a ln y`` that is ``M / (3 y^2)``."""
    k = np.arange(-4, 5)
    dx, dy = (a.ravel() * l0 for a in np.meshgrid(k, k, indexing="ij"))
    r = np.hypot(dx, dy)
    inside = (r > 0) & (r < re)
    w = re / r[inside] - 1.0
    dy, r = dy[inside], r[inside]
    return np.sum(w * dy**4 / r**2) / np.sum(w * dy**2 / r**2) / 3.0


def test_log_law_shear_gets_kappa_y_squared_times_the_shear():
    """In the log layer, ``u = (u_tau / kappa) ln(y / y0)``, the closure gives ``nu_t =
    (kappa y)^2 du/dy = kappa u_tau y``: y+ is in the thousands, so the damping is 1, and
    what is left is the corrected gradient's truncation error on the curved profile,
    ``M / (3 y^2)`` of the shear (:func:`_cubic_error_factor`, 0.5% at y = 10 l0): every
    particle's error is within 10% of that term."""
    model = _channel()
    s = model.state
    f = s.kind == FLUID
    u_tau, y0 = 0.05, 1e-5
    y = s.x[:, 1]
    s.u[f, 0] = u_tau / KAPPA * np.log(np.minimum(y[f], 0.2 - y[f]) / y0)
    nu_t = _eddy_viscosity(model)
    l0 = model.l0
    sel = f & (y > 10 * l0) & (y < 0.08)            # the lower half, off the centre
    assert sel.sum() >= 20 * 4
    expect = KAPPA * u_tau * y[sel]
    bound = _cubic_error_factor(l0, 3.0 * l0) / y[sel] ** 2
    assert np.all(np.abs(nu_t[sel] / expect - 1.0) < 1.1 * bound)


def _fixed_point(y, shear, nu, kappa=KAPPA, a_plus=A_PLUS):
    """The damped ``nu_t`` at distance ``y`` in a shear ``|S|``, independently: the root
    of ``nu_t - (kappa y (1 - exp(-y+ / A+)))^2 |S|`` with ``y+ = y sqrt((nu + nu_t)|S|)
    / nu``, bracketed below the undamped value."""
    def g(t):
        yp = y * np.sqrt((nu + t) * shear) / nu
        return t - (kappa * y * (1.0 - np.exp(-yp / a_plus))) ** 2 * shear

    top = (kappa * y) ** 2 * shear
    return brentq(g, 1e-30, top, xtol=1e-300, rtol=1e-14) if g(top) > 0 else top


def test_damped_value_near_the_wall_in_couette_flow():
    """A linear shear between a plate at rest and one sliding at U (Couette flow): with
    the no-slip extension through both walls the strain rate is G = U / gap at every
    particle, and ``nu_t`` is the van Driest fixed point at each particle's distance to
    the nearer wall, damped far below ``(kappa y)^2 G`` in the first rows (y+ ~ 10)."""
    U = 0.02
    model = _channel(lid_velocity=U)
    s = model.state
    f = s.kind == FLUID
    G = U / 0.2
    s.u[f, 0] = G * s.x[f, 1]
    nu_t = _eddy_viscosity(model)
    y = np.minimum(s.x[:, 1], 0.2 - s.x[:, 1])
    rows = np.flatnonzero(f)
    expect = np.array([_fixed_point(y[i], G, 1e-6) for i in rows])
    np.testing.assert_allclose(nu_t[rows], expect, rtol=1e-9)
    first = rows[y[rows] < model.l0]
    undamped = (KAPPA * y[first]) ** 2 * G
    assert np.all(nu_t[first] < 0.1 * undamped)          # the wall damps it
    # mid-channel y+ ~ 370: the damping factor's square is 1 - 2 exp(-y+ / A+) ~ 1 - 1e-6
    mid = rows[y[rows] > 0.09]
    np.testing.assert_allclose(nu_t[mid], (KAPPA * y[mid]) ** 2 * G, rtol=5e-6)


@pytest.mark.parametrize("dim", [2, 3])
def test_no_eddy_viscosity_in_solid_body_rotation(dim):
    """A rigid rotation (about the vertical axis in 3D) has no strain: ``nu_t`` vanishes
    to rounding at the particles whose neighbourhood is all fluid (next to a wall the
    no-slip extension is not a rotation)."""
    l0 = 0.02 if dim == 2 else 0.03
    box = {} if dim == 2 else dict(tank_width=0.45, tank_depth=0.45, water_depth=0.45,
                                   tank_height=0.45)
    model, _ = cases.build("hydrostatic", dim=dim, l0=l0, turbulence="mixing_length", **box)
    s = model.state
    f = s.kind == FLUID
    omega = 3.0
    c = s.x[f].mean(axis=0)
    r = s.x - c
    s.u[f, 0] = -omega * r[f, 1]
    s.u[f, 1] = omega * r[f, 0]
    nu_t = _eddy_viscosity(model)
    lo, hi = s.x[f].min(axis=0), s.x[f].max(axis=0)
    inner = f & np.all((s.x > lo + 3 * l0) & (s.x < hi - 3 * l0), axis=1)
    assert inner.sum() >= 10
    scale = (KAPPA * 0.1) ** 2 * omega
    assert np.max(np.abs(nu_t[inner])) < 1e-10 * scale


def test_mixing_length_runs_caps_and_needs_walls(tmp_path):
    """The closure runs in a case and writes ``nu_t``; ``mixing_length_max`` caps the
    length; a case without walls is refused."""
    import mpsimplicit

    res = mpsimplicit.run("dam-break", out=tmp_path, l0=0.146 / 10, t_end=0.02,
                          output_interval=0.01, turbulence="mixing_length")
    nu_t = res[-1].fields["nu_t"]
    assert np.all(np.isfinite(nu_t)) and nu_t.max() > 0
    U = 0.02
    model = _channel(lid_velocity=U, mixing_length_max=0.01)
    s = model.state
    f = s.kind == FLUID
    s.u[f, 0] = U / 0.2 * s.x[f, 1]
    nu_t = _eddy_viscosity(model)
    assert nu_t[f].max() <= 0.01 ** 2 * U / 0.2 * (1 + 1e-12)
    with pytest.raises(ConfigError, match="von_karman"):
        cases.build("poiseuille", turbulence="mixing_length", von_karman=0.0)
    water = fluid_block([0.1, 0.1], 0.01)
    with pytest.raises(ConfigError, match="no wall planes"):
        Model(water, Boundaries([], [-1.0, -1.0], [1.0, 1.0]),
              {"turbulence": "mixing_length"})


def test_explicit_time_step_bounded_by_the_eddy_viscosity():
    """With the explicit viscous term the step obeys ``visc_number l0^2 / (nu + nu_t)``
    with the largest ``nu_t`` (which is far above ``nu`` in a deep shear); the implicit
    term has no such bound. A non-Newtonian or two-fluid model is refused (y+ needs one
    ``nu``)."""
    U = 2.0
    for integration in ("explicit", "implicit"):
        model = _channel(lid_velocity=U, viscous_integration=integration)
        s = model.state
        f = s.kind == FLUID
        s.u[f, 0] = U / 0.2 * s.x[f, 1]
        nu_t = _eddy_viscosity(model)
        bound = model.time_options.visc_number * model.l0**2 / (1e-6 + nu_t.max())
        assert nu_t.max() > 100 * 1e-6
        dt = model.time_step()
        if integration == "explicit":
            assert dt == pytest.approx(bound, rel=1e-12)
        else:
            assert dt > 1.5 * bound                 # the CFL limit
    with pytest.raises(ConfigError, match="one Newtonian"):
        cases.build("poiseuille", turbulence="mixing_length", rheology="herschel_bulkley",
                    viscosity_max=1.0)
