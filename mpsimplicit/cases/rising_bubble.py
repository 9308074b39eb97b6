"""A bubble rising in a closed box (Hysing et al. 2009, 2D test case 1); 3 s of flow in about two minutes at the default l0.

Hysing, Turek, Kuzmin, Parolini, Burman, Ganesan & Tobiska (2009), "Quantitative benchmark
computations of two-dimensional bubble dynamics", Int. J. Numer. Meth. Fluids
60:1259-1288. A circle of the light fluid (radius 0.25 m, centre (0.5, 0.5)) in the heavy
one fills the box ``[0, 1] x [0, 2]`` m: no-slip walls at the bottom and the top,
free-slip side walls (``side_walls``). Test case 1: heavy fluid ``rho = 1000``, ``mu =
10``; bubble ``rho_2 = 100``, ``mu_2 = 1``; ``sigma = 24.5``; ``g = 0.98`` (Reynolds number
35, Eotvos number 10). Test case 2 is ``--set rho_2=1 --set nu_2=0.1 --set
surface_tension=1.96``, a density ratio of 1000: it runs (with a warning that ratios above
10 are not validated), and no reference curves for it are bundled.

Two fluids by particle fractions (``physics/multiphase.py``) with surface tension
(``physics/surface_tension.py``). The box is full, so the pressure is measured from its
value at the top centre (``boundaries/pressure_reference.py``). ``compare()`` returns the
bubble's centroid and mean rise velocity (its particles' means) against Hysing et al.'s
reference curves (``mpsimplicit/data``), as the RRMSE over the curves' points and the
largest rise velocity.
"""
from __future__ import annotations

import numpy as np

from ..boundaries import Boundaries, PressureReference
from ..metrics import rrmse
from ..parameters import ConfigError, Parameter as P
from ..particles import FLUID, ParticleState, box, fluid_block, layers_needed
from .dam_break import load_reference
from .setup import Setup

NAME = "rising_bubble"
PARAMETERS = [
    P("box_width", "float", 1.0, "m", "box width (x)", 0.0, low_open=True),
    P("box_height", "float", 2.0, "m", "box height (y)", 0.0, low_open=True),
    P("bubble_radius", "float", 0.25, "m", "initial bubble radius", 0.0, low_open=True),
    P("bubble_centre", "vector", [0.5, 0.5], "m", "initial bubble centre (x, y)"),
    P("side_walls", "str", "slip", "-",
      "side walls: slip (free slip, Hysing et al.) or no_slip", choices=("slip", "no_slip")),
]
DEFAULTS = {"l0": 0.02, "rho": 1000.0, "nu": 0.01, "multiphase": "particle_fraction",
            "rho_2": 100.0, "nu_2": 0.01, "surface_tension": 24.5,
            "body_force": [0.0, -0.98], "t_end": 3.0, "output_interval": 0.05,
            "viscous_integration": "explicit", "dt_max": 0.01}  # the capillary limit sets dt


def build(config: dict) -> Setup:
    l0, W, H = config["l0"], config["box_width"], config["box_height"]
    R, centre = config["bubble_radius"], np.asarray(config["bubble_centre"], dtype=float)
    if centre.size != 2:
        raise ConfigError(f"bubble_centre = {config['bubble_centre']} needs two numbers (x, y)")
    if np.any(centre - R < 0) or centre[0] + R > W or centre[1] + R > H:
        raise ConfigError(f"the bubble (radius {R:g} m at {centre.tolist()}) must lie "
                          f"inside the box {W:g} x {H:g} m")
    if R < 2 * l0:
        raise ConfigError(f"bubble_radius = {R:g} m is under two spacings at l0 = {l0:g} m: "
                          f"use l0 <= {R / 5:g} m (a radius of 5 l0 or more)")
    re_max = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian",
                                     "re_interface")) * l0
    nl = layers_needed(re_max, l0)
    slip = (0,) if config["side_walls"] == "slip" else ()
    walls, planes = box([W, H], l0, nl, slip_axes=slip)
    fluid = fluid_block([W, H], l0)
    inside = np.sum((fluid.x - centre) ** 2, axis=1) < R * R
    fluid.phase[:] = inside.astype(np.int8)
    state = ParticleState.concatenate([walls, fluid])
    pad = (nl + 2) * l0
    Wl, Hl = round(W / l0) * l0, round(H / l0) * l0
    boundaries = Boundaries(planes, domain_lo=np.full(2, -pad),
                            domain_hi=np.array([Wl, Hl]) + pad,
                            conditions=[PressureReference([0.5 * Wl, Hl])])
    g = float(np.linalg.norm(config["body_force"]))
    return Setup(state, boundaries, velocity_scale=np.sqrt(g * 2 * R))


def estimate_particles(config: dict) -> int:
    l0 = config["l0"]
    t = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian",
                                "re_interface")) * l0
    W, H = config["box_width"], config["box_height"]
    return int((W + 2 * t) * (H + 2 * t) / l0**2)


def bubble_series(results):
    """``(t, y_c, v_c)``: the time [s], the bubble's centroid height and its mean vertical
    velocity (the means over its particles, Hysing et al.'s area integrals on particles
    of equal volume)."""
    t, yc, vc = [], [], []
    for fr in results:
        ph = fr.fields.get("phase") if fr.fields else None
        if ph is None:
            raise ValueError("the output has no 'phase' field: it is not a two-fluid run")
        b = (fr.kind == FLUID) & (ph == 1)
        t.append(fr.time)
        yc.append(float(fr.x[b, 1].mean()))
        vc.append(float(fr.u[b, 1].mean()))
    return np.array(t), np.array(yc), np.array(vc)


def compare(results) -> dict:
    """Centroid and rise velocity against Hysing et al. (2009), test case 1: RRMSE over
    the reference points the run covers (the simulation interpolated to their times), the
    largest rise velocity and its time (theirs: 0.2417 m/s at 0.921 s), the centroid at
    the last reference time."""
    t, yc, vc = bubble_series(results)
    out = {"t": t.tolist(), "centroid": yc.tolist(), "rise_velocity": vc.tolist()}
    for key, name, series in (("centroid", "hysing_2009_case1_centroid.csv", yc),
                              ("rise_velocity", "hysing_2009_case1_rise_velocity.csv", vc)):
        ref = load_reference(name)
        sel = ref[:, 0] <= t[-1] + 1e-9
        if sel.sum() < 2:
            out[f"{key}_rrmse"] = float("nan")
            continue
        out[f"{key}_rrmse"] = rrmse(np.interp(ref[sel, 0], t, series), ref[sel, 1])
        out[f"{key}_points"] = int(sel.sum())
    k = int(np.argmax(vc))
    out["max_rise_velocity"] = float(vc[k])
    out["max_rise_velocity_time"] = float(t[k])
    out["max_rise_velocity_error"] = float(vc[k] / HYSING_MAX_RISE_VELOCITY - 1.0)
    return out


#: Hysing et al. (2009), Table IV (test case 1, the finest grids): the largest mean rise
#: velocity [m/s] and its time [s], the centroid at t = 3 s [m]
HYSING_MAX_RISE_VELOCITY = 0.2417
HYSING_MAX_RISE_TIME = 0.921
HYSING_CENTROID_T3 = 1.0813
