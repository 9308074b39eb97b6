"""Dam break in a long sloping flume (the seed thesis, Chapter 3; Larocque et al. 2013).

A column ``column_length`` long and ``water_depth`` deep, held by a back wall, is released
down a flume ``flume_length`` long on a bed slope ``slope``; water leaves at the open
downstream end. Coordinates follow the bed: x along it from the back wall, gravity tilted.
Defaults: the seed's geometry (7.31 m, 0.93%, 3.37 m x 0.25 m) at l0 = 0.025 m, to
``t sqrt(g/D) = 3.13`` (0.5 s): seconds. ``compare()`` returns the water-surface profile
against Ritter's solution in Chanson's form with slope.
"""
from __future__ import annotations

import numpy as np

from ..boundaries import Boundaries, Outflow
from ..probes import Probes
from ..parameters import ConfigError, Parameter as P
from ..particles import ParticleState, fluid_block, layers_needed, tank
from .setup import Setup

NAME = "flume"
G = 9.81
PARAMETERS = [
    P("flume_length", "float", 7.31, "m", "flume length from the back wall to the open end",
      0.0, low_open=True),
    P("column_length", "float", 3.37, "m", "length of the water column behind the dam", 0.0,
      low_open=True),
    P("water_depth", "float", 0.25, "m", "initial depth D of the column", 0.0, low_open=True),
    P("slope", "float", 0.0093, "-", "bed slope S0 (tan of the bed angle)", 0.0, 0.5),
    P("wall_height", "float", 0.4, "m", "height of the back wall", 0.0, low_open=True),
]
DEFAULTS = {"l0": 0.025, "t_end": float(3.13 * np.sqrt(0.25 / 9.81)), "output_interval": 0.05,
            "dt_max": 5.0e-3}
T_PROFILE = 3.13        # dimensionless time t sqrt(g/D) of the profile comparison
#: t sqrt(g/D) of the developed wave's comparison (:func:`compare_developed`): 1.5 s in
#: the seed's flume, before the negative wave reaches the back wall (about 2.3 s)
T_DEVELOPED = 9.4
#: t sqrt(g/D) of the front-position comparison (:func:`front_against_ritter`)
T_FRONT = 6.0


def _gravity(slope):
    th = np.arctan(slope)
    return [float(G * np.sin(th)), float(-G * np.cos(th))]


def _check(config):
    if config["column_length"] >= config["flume_length"]:
        raise ConfigError(f"column_length = {config['column_length']} m must be shorter than "
                          f"flume_length = {config['flume_length']} m")
    if config["water_depth"] > config["wall_height"]:
        raise ConfigError(f"water_depth = {config['water_depth']} m exceeds wall_height = "
                          f"{config['wall_height']} m")


def derived(config: dict) -> dict:
    """Gravity tilted by the bed slope (coordinates follow the bed)."""
    return {"body_force": _gravity(config["slope"])}


def build(config: dict) -> Setup:
    _check(config)
    l0, Lf = config["l0"], config["flume_length"]
    re_max = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian")) * l0
    nl = layers_needed(re_max, l0)
    walls, planes = tank([Lf], config["wall_height"], l0, nl)
    # open downstream end: drop the end wall (particles beyond the floor's end) and its plane
    keep = walls.x[:, 0] < Lf
    walls = walls.take(np.flatnonzero(keep))
    planes = [p for p in planes if not (p.normal[0] < 0)]
    water = fluid_block([config["column_length"], config["water_depth"]], l0)
    state = ParticleState.concatenate([walls, water])
    t = nl * l0
    outflows = [Outflow(axis=0, position=Lf)]
    boundaries = Boundaries(planes, domain_lo=np.array([-t - 2 * l0, -5.0]),
                            domain_hi=np.array([Lf + 5.0, 3 * config["wall_height"]]),
                            conditions=outflows)
    D = config["water_depth"]
    return Setup(state, boundaries, velocity_scale=2 * np.sqrt(G * D))


def estimate_particles(config: dict) -> int:
    l0 = config["l0"]
    t = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian")) * l0
    walls = (config["flume_length"] + t) * t + t * config["wall_height"]
    return int((config["column_length"] * config["water_depth"] + walls) / l0**2)


def chanson(x, t, D, slope, g=G):
    """Ritter's dry-bed dam-break depth in Chanson's form with bed slope ``S0``:
    ``d/D = (1/9) (2 - x/(t sqrt(gD)) + S0 t sqrt(g/D) / 2)^2`` between the negative wave
    and the front, D upstream of the negative wave, 0 beyond the front. ``x`` from the dam."""
    x = np.asarray(x, dtype=float)
    c = np.sqrt(g * D)
    s = 2.0 - x / (t * c) + 0.5 * slope * t * np.sqrt(g / D)
    d = D * np.clip(s, 0.0, None) ** 2 / 9.0
    d = np.where(s > 3.0, D, d)             # undisturbed column upstream of -c t
    return np.where(s <= 0.0, 0.0, d)


def ritter_front(t, D, slope, g=G) -> float:
    """Distance from the dam of Ritter's front (Chanson's form with slope) at time ``t``:
    ``t sqrt(gD) (2 + S0 t sqrt(g/D) / 2)``."""
    return float(t * np.sqrt(g * D) * (2.0 + 0.5 * slope * t * np.sqrt(g / D)))


def negative_wave_foot(t, D, slope, g=G) -> float:
    """Distance from the dam (negative: upstream) of the negative wave's foot, where the
    column's depth starts to fall: ``-t sqrt(gD) (1 - S0 t sqrt(g/D) / 2)``."""
    return float(-t * np.sqrt(g * D) * (1.0 - 0.5 * slope * t * np.sqrt(g / D)))


def surface_profile(frame, l0, x_positions) -> np.ndarray:
    """Water depth above the bed at each ``x`` (gauges: top of the connected fluid)."""
    pr = Probes([], [[x] for x in x_positions], 2 * l0, l0, 2)
    return pr.levels(frame)


def compare(results, T: float = T_PROFILE) -> dict:
    """Water-surface profile at ``t sqrt(g/D) = T`` (nearest frame) against Chanson's form
    of Ritter's solution, over the wave region ``-c t < x - x_dam < 2 c t``: RRMSE and the
    largest error over D."""
    cfg = results.config
    D, L0, l0 = cfg["water_depth"], cfg["column_length"], cfg["l0"]
    t_target = T * np.sqrt(D / G)
    fr = results.at(t_target)
    t = fr.time
    c = np.sqrt(G * D)
    x = np.arange(L0 - c * t, min(L0 + 2 * c * t, cfg["flume_length"]), l0)
    return _against_ritter(fr, cfg, x, chanson(x - L0, t, D, cfg["slope"]))


def _against_ritter(frame, cfg: dict, x, ref) -> dict:
    """The frame's depths at ``x`` (dry: 0) against Ritter's ``ref`` there: the profiles,
    their RRMSE and the largest error over D."""
    D = cfg["water_depth"]
    sim = surface_profile(frame, cfg["l0"], x)
    sim = np.where(np.isnan(sim), 0.0, sim)
    return {"t": frame.time, "T": frame.time * np.sqrt(G / D), "x": x.tolist(),
            "depth": sim.tolist(), "reference": ref.tolist(),
            "rrmse": float(np.sqrt(np.sum((sim - ref) ** 2) / np.sum(ref**2))),
            "max_error_over_D": float(np.max(np.abs(sim - ref)) / D)}


class NoStretch(ValueError):
    """No stretch of the flume is deep enough to compare (:func:`compare_developed`)."""


def compare_developed(results, T: float = T_DEVELOPED, end_margin: float = 10.0,
                      min_depth: float = 2.0) -> dict:
    """Water-surface profile at ``t sqrt(g/D) = T`` (nearest frame) against Chanson's form
    of Ritter's solution over the developed wave: from the negative wave's foot to
    ``end_margin`` spacings before the open end, leaving out where Ritter's depth is below
    ``min_depth`` spacings (a film thinner than the particles resolve). Downstream of the
    dam the flow is supercritical, so the open end sends nothing upstream. RRMSE and the
    largest error over D, with the stretch compared."""
    cfg = results.config
    D, L0, l0 = cfg["water_depth"], cfg["column_length"], cfg["l0"]
    fr = results.at(T * np.sqrt(D / G))
    t = fr.time
    # the foot passes the back wall near t' = 14.7 (2.3 s in the seed's flume)
    x = np.arange(max(L0 + negative_wave_foot(t, D, cfg["slope"]), 0.5 * l0),
                  cfg["flume_length"] - end_margin * l0, l0)
    ref = chanson(x - L0, t, D, cfg["slope"])
    keep = ref >= min_depth * l0
    x, ref = x[keep], ref[keep]
    if x.size == 0:
        raise NoStretch(f"no stretch of the flume has Ritter's depth above {min_depth} l0 "
                        f"at t = {t:.3g} s")
    return {**_against_ritter(fr, cfg, x, ref), "x_range": (float(x[0]), float(x[-1]))}


def front_against_ritter(results, T: float = T_FRONT) -> dict:
    """The front's distance from the dam at ``t sqrt(g/D) = T`` over Ritter's (the front
    gauge's samples, interpolated in time; the run needs ``front_gauge = "+x"``)."""
    cfg = results.config
    D, L0 = cfg["water_depth"], cfg["column_length"]
    pr = results.probes
    if pr is None or pr.get("front_gauge", "none") != "+x":
        raise ValueError("the run has no front gauge '+x' (set front_gauge = \"+x\")")
    t = T * np.sqrt(D / G)
    x_front = float(np.interp(t, pr["time"], pr["front"]))
    ref = ritter_front(t, D, cfg["slope"])
    return {"t": t, "T": T, "front_from_dam": x_front - L0, "ritter_from_dam": ref,
            "ratio": (x_front - L0) / ref}
