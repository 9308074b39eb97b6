"""A viscoplastic layer flowing down an incline, periodic along the slope (steady film flow).

A layer ``depth`` deep on a bed inclined at ``angle`` degrees, periodic along the bed over
``length``, with a free surface; coordinates follow the bed (x along it, y normal to it),
gravity tilted. The default fluid is a Bingham mud (k = 10 Pa s, tau_y = 20 Pa, implicit
viscous step): from rest it reaches its plug flow in about 0.3 s; 1 s of flow at the
default l0 = depth/20 runs in seconds. ``compare()`` returns the velocity profile against
the exact Herschel-Bulkley (with Mohr-Coulomb yield) solution, ``inclined_layer``.

The case takes the corrected pressure gradient (``gradient = "corrected"``, seed Eq.
6.15), as the open channel does. With Koshizuka & Oka's minimum-pressure gradient the
Bingham layer ran 1.7% fast at depth/l0 = 20 and 40 alike (velocity RRMSE 0.018 / 0.017),
a bias that did not fall with resolution; with the corrected one, exact for the
hydrostatic (linear) pressure on disordered particles, it is 0.007 / 0.005
(docs/validation-findings.md, item 5). ``--set gradient=koshizuka`` (or
``scheme=standard``) restores the package default.

The surface particles hold the hydrostatic pressure of the half spacing above them
(``surface_pressure = "hydrostatic"``) rather than zero. With ``p = 0`` on them the zero
of the pressure lay half a spacing below the surface, and the Mohr-Coulomb yield, which
reads the pressure, ran the layer 11.5 / 6.3 / 3.0% fast at depth/l0 = 10 / 20 / 40; with
the hydrostatic value its RRMSE is 0.024 / 0.011 / 0.0089 (the Bingham layer, whose yield
does not read the pressure, moves by 0.0001).
"""
from __future__ import annotations

import numpy as np

from ..boundaries import Boundaries, Periodic
from ..metrics import profile_rrmse
from ..parameters import Parameter as P
from ..particles import ParticleState, fluid_block, layers_needed, plates
from ..physics.rheology import inclined_layer
from .setup import Setup

NAME = "incline"
G = 9.81
PARAMETERS = [
    P("depth", "float", 0.05, "m", "layer depth h, normal to the bed", 0.0, low_open=True),
    P("length", "float", 0.1, "m", "periodic length along the bed", 0.0, low_open=True),
    P("angle", "float", 10.0, "deg", "bed inclination", 0.0, 90.0, high_open=True),
]
DEFAULTS = {"l0": 0.05 / 20, "t_end": 1.0, "output_interval": 0.05,
            "rheology": "herschel_bulkley", "hb_consistency": 10.0, "hb_index": 1.0,
            "yield_stress": 20.0, "viscosity_max": 1000.0, "gradient": "corrected",
            "surface_pressure": "hydrostatic"}


def _gravity(angle):
    th = np.radians(angle)
    return [float(G * np.sin(th)), float(-G * np.cos(th))]


def derived(config: dict) -> dict:
    """Gravity tilted by the bed angle (coordinates follow the bed)."""
    return {"body_force": _gravity(config["angle"])}


def build(config: dict) -> Setup:
    l0, h, length = config["l0"], config["depth"], config["length"]
    re_max = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian")) * l0
    nl = layers_needed(re_max, l0)
    walls, planes = plates([length], h + (nl + 2) * l0, l0, nl)
    bed = walls.take(np.flatnonzero(walls.x[:, 1] < 0))          # the lower plate only
    layer = fluid_block([length, h], l0)
    state = ParticleState.concatenate([bed, layer])
    period_len = round(length / l0) * l0
    pad = (nl + 2) * l0
    boundaries = Boundaries(planes[:1], domain_lo=np.array([-pad, -pad]),
                            domain_hi=np.array([period_len + pad, 4 * h + pad]),
                            conditions=[Periodic([period_len, 0.0], np.zeros(2))])
    return Setup(state, boundaries, velocity_scale=_velocity_scale(config))


def _velocity_scale(cfg) -> float:
    u = steady(np.array([cfg["depth"]]), cfg)[0]
    if cfg["rheology"] == "newtonian" and cfg["nu"] > 0:
        th = np.radians(cfg["angle"])
        u = G * np.sin(th) * cfg["depth"] ** 2 / (2 * cfg["nu"])
    return max(float(u), np.sqrt(G * cfg["depth"]))


def steady(y, config: dict):
    """The exact steady profile of the case's fluid (a Newtonian one: ``n = 1``, ``k = rho
    nu``, no yield)."""
    hb = config["rheology"] == "herschel_bulkley"
    return inclined_layer(y, config["depth"], config["rho"], G, config["angle"],
                          config["hb_consistency"] if hb else config["rho"] * config["nu"],
                          config["hb_index"] if hb else 1.0,
                          config["yield_stress"] if hb else 0.0,
                          config["friction_angle"] if hb else 0.0)


def estimate_particles(config: dict) -> int:
    """Particle count of ``build(config)`` (fluid + bed layers), without building it."""
    l0 = config["l0"]
    t = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian")) * l0
    return int(config["length"] * (config["depth"] + t) / l0**2)


def compare(results) -> dict:
    """RRMSE of the fluid's along-bed velocity against the steady exact profile at every
    frame (t > 0; the flow starts from rest, so only the late frames should match)."""
    return profile_rrmse(results, lambda y, t, cfg: steady(y, cfg))
