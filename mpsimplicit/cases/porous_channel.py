"""Laminar channel flow over porous beds (seed Sec. 5.4.2), periodic along x; 25 s at the default l0.

The seed's case is an open channel 0.105 m deep over a porous bed 0.055 m deep (porosity
0.4404, permeability 5.549e-7 m^2; Prinos et al. 2003), compared with the analytic
solution of the Darcy-Brinkman problem (Poulikakos & Kazmierczak 1987). Its laminar free
surface is flat (Froude number 0.002), so this case mirrors it about the surface: plates
at ``y = 0`` and ``y = 2 depth``, a bed ``bed`` deep on each, driven by the body force
``g S0`` along x, no gravity across. The plane ``y = depth`` is then the free surface
(``u' = 0``), and no free surface has to be carried.

The defaults keep the seed's geometry, porosity and Darcy number ``K / depth^2`` with a
fluid 100 times as viscous and a 100 times larger force: the profile scaled by ``A =
f depth^2 / nu`` is the seed's, and its slowest mode decays in 11 s instead of 1,100 s
(steady to 0.1% by about 80 s). (``--set nu=1e-6 --set body_force=1e-6,0`` is the seed's water.) ``compare()``
returns the RRMSE of the x-velocity against :func:`~mpsimplicit.physics.porous.
channel_over_porous_bed` at every frame.
"""
from __future__ import annotations

import numpy as np

from ..boundaries import Boundaries, Periodic
from ..metrics import profile_rrmse
from ..parameters import ConfigError, Parameter as P
from ..particles import ParticleState, fluid_block, layers_needed, plates
from ..physics.porous import channel_over_porous_bed
from .setup import Setup

NAME = "porous_channel"
PARAMETERS = [
    P("depth", "float", 0.105, "m",
      "flow depth H, wall to free surface (the channel is 2 H between its plates)", 0.0,
      low_open=True),
    P("bed", "float", 0.055, "m", "porous bed depth h_p on each plate (0: no bed)", 0.0),
    P("length", "float", 0.07, "m",
      "periodic length along x (at least 3 x (re_max + skin), 13.2 l0 at the defaults)",
      0.0, low_open=True),
]
DEFAULTS = {"l0": 0.105 / 42, "nu": 1.0e-4, "body_force": [1.0e-4, 0.0],
            "porous": "darcy", "porosity": 0.4404, "permeability": 5.549e-7,
            "viscous_integration": "implicit", "compressibility": 1.0e-6,
            "dt_max": 0.05, "t_end": 100.0, "output_interval": 5.0}


def _geometry(config):
    """``(layers, period, pad, top)``: the wall layers, the periodic length, the margin
    beyond the walls and the upper plate's height [m]."""
    l0, H, bed = config["l0"], config["depth"], config["bed"]
    if bed >= H:
        raise ConfigError(f"bed = {bed:g} m must be below depth = {H:g} m (the clear layer "
                          f"above the bed has to hold particles)")
    re_max = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian")) * l0
    nl = layers_needed(re_max, l0)
    return nl, round(config["length"] / l0) * l0, (nl + 2) * l0, round(2 * H / l0) * l0


def derived(config: dict) -> dict:
    """The porous zones of the two beds, unless the zones are given; no porous model
    without beds."""
    if config["porous_zones"]:
        return {}
    _, period_len, pad, top = _geometry(config)
    bed = config["bed"]
    if bed > 0:
        return {"porous_zones": [[-pad, -pad, period_len + pad, bed],
                                 [-pad, top - bed, period_len + pad, top + pad]]}
    return {"porous": "none"}


def build(config: dict) -> Setup:
    l0, H, length = config["l0"], config["depth"], config["length"]
    nl, period_len, pad, top = _geometry(config)
    walls, planes = plates([length], 2 * H, l0, nl)
    water = fluid_block([length, 2 * H], l0)
    state = ParticleState.concatenate([walls, water])
    boundaries = Boundaries(planes, domain_lo=np.array([-pad, -pad]),
                            domain_hi=np.array([period_len + pad, top + pad]),
                            conditions=[Periodic([period_len, 0.0], np.zeros(2))])
    u_max = float(steady(np.array([H]), config)[0])
    return Setup(state, boundaries, velocity_scale=u_max or None)


def estimate_particles(config: dict) -> int:
    """Particle count of ``build(config)`` (fluid + wall layers), without building it."""
    l0 = config["l0"]
    t = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian")) * l0
    return int(config["length"] * (2 * config["depth"] + 2 * t) / l0**2)


def steady(y, config: dict):
    """The exact steady x-velocity at heights ``y`` of the mirrored channel (the half
    below ``depth`` is the seed's open channel; the upper half its mirror image)."""
    H = config["depth"]
    y = np.asarray(y, dtype=float)
    y_half = np.where(y > H, 2 * H - y, y)
    bed = config["bed"] if config["porous"] != "none" else 0.0
    return channel_over_porous_bed(y_half, H, bed, config["porosity"],
                                   config["permeability"], config["body_force"][0],
                                   config["nu"])


def compare(results) -> dict:
    """RRMSE of the fluid x-velocity against the steady exact profile at every frame (t >
    0; from rest, so only the late frames should match), and the scale ``A = f depth^2 /
    nu`` of the seed's figure."""
    out = profile_rrmse(results, lambda y, t, cfg: steady(y, cfg))
    cfg = results.config
    out["velocity_scale_A"] = cfg["body_force"][0] * cfg["depth"] ** 2 / cfg["nu"]
    return out
