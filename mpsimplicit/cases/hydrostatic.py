"""Still water in a tank (2D or 3D): the pressure must settle to ``rho g (H - y)``.

Runs in about 10 s for 1 s of flow at the defaults (2D, l0 = H/30, 1,800 fluid particles).
"""
from __future__ import annotations

import numpy as np

from ..boundaries import Boundaries
from ..parameters import ConfigError, Parameter as P
from ..particles import FLUID, WALL, ParticleState, fluid_block, layers_needed, tank
from .setup import Setup

NAME = "hydrostatic"
PARAMETERS = [
    P("dim", "int", 2, "-", "spatial dimension", 2, 3),
    P("water_depth", "float", 0.3, "m", "still-water depth H", 0.0, low_open=True),
    P("tank_width", "float", 0.6, "m", "tank width (x)", 0.0, low_open=True),
    P("tank_depth", "float", 0.1, "m", "tank extent along y (3D only)", 0.0, low_open=True),
    P("tank_height", "float", 0.45, "m", "height of the side walls", 0.0, low_open=True),
]
DEFAULTS = {"l0": 0.01, "t_end": 1.0, "output_interval": 0.02}


def derived(config: dict) -> dict:
    """Gravity along the last axis when ``body_force`` has another dimension's count
    (the 2D default in a 3D tank)."""
    d = config["dim"]
    if len(config["body_force"]) == d:
        return {}
    return {"body_force": [0.0] * (d - 1) + [-9.81]}


def build(config: dict) -> Setup:
    """Tank of ``tank_width`` filled to ``water_depth``; gravity along the last axis."""
    d, l0, H = config["dim"], config["l0"], config["water_depth"]
    if H > config["tank_height"]:
        raise ConfigError(f"water_depth = {H} m exceeds tank_height = "
                          f"{config['tank_height']} m: the water must fit in the tank")
    lateral = [config["tank_width"]] + ([config["tank_depth"]] if d == 3 else [])
    re_max = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian")) * l0
    nl = layers_needed(re_max, l0)
    walls, planes = tank(lateral, config["tank_height"], l0, nl)
    water = fluid_block(lateral + [H], l0)
    state = ParticleState.concatenate([walls, water])
    pad = (nl + 2) * l0
    hi = np.array(lateral + [2 * config["tank_height"]]) + pad
    boundaries = Boundaries(planes, domain_lo=np.full(d, -pad), domain_hi=hi)
    g = float(np.linalg.norm(config["body_force"]))
    return Setup(state, boundaries, velocity_scale=np.sqrt(2 * g * H))


def estimate_particles(config: dict) -> int:
    """Particle count of ``build(config)`` (fluid + wall layers), without building it."""
    d, l0 = config["dim"], config["l0"]
    t = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian")) * l0
    lateral = [config["tank_width"]] + ([config["tank_depth"]] if d == 3 else [])
    fluid = np.prod(lateral) * config["water_depth"]
    box = np.prod([s + 2 * t for s in lateral]) * (config["tank_height"] + t)
    return int((fluid + box - np.prod(lateral) * config["tank_height"]) / l0**d)


def compare(results, t_from: float | None = None) -> dict:
    """Time-averaged pressure of the floor wall particles (away from the side walls) against
    ``rho g H``, and the RRMSE of the fluid pressure against ``rho g (H - y)``, over the
    frames with ``t >= t_from`` (default: 0.5 s, or the second half of a shorter run)."""
    cfg = results.config
    if t_from is None:
        t_from = min(0.5, 0.5 * float(results.times[-1]))
    H, l0, rho = cfg["water_depth"], cfg["l0"], cfg["rho"]
    g = float(np.linalg.norm(cfg["body_force"]))
    ref = rho * g * H
    vals, errs = [], []
    for fr in results:
        if fr.time < t_from - 1e-12:
            continue
        floor = ((fr.kind == WALL) & (np.abs(fr.x[:, -1] + 0.5 * l0) < 0.1 * l0)
                 & np.all((fr.x[:, :-1] > 3 * l0)
                          & (fr.x[:, :-1] < np.array(_lateral(cfg)) - 3 * l0), axis=1))
        vals.append(fr.p[floor].mean())
        err, exact = hydrostatic_error(fr, cfg)
        errs.append(np.sqrt(np.sum(err**2) / np.sum(exact**2)))
    if not vals:
        raise ValueError(f"no frames after t = {t_from} s to average")
    p_bottom = float(np.mean(vals))
    return {"bottom_pressure": p_bottom, "reference": ref,
            "bottom_relative_error": abs(p_bottom - ref) / ref,
            "profile_rrmse": float(np.mean(errs)), "frames": len(vals)}


def hydrostatic_error(frame, cfg):
    """``p - rho g (H - y)`` over the fluid particles of a frame, and ``rho g (H - y)``."""
    f = frame.kind == FLUID
    g = float(np.linalg.norm(cfg["body_force"]))
    ref = cfg["rho"] * g * (cfg["water_depth"] - frame.x[f, -1])
    return frame.p[f] - ref, ref


def _lateral(cfg):
    return [cfg["tank_width"]] + ([cfg["tank_depth"]] if cfg["dim"] == 3 else [])
