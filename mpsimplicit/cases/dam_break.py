"""Dam break of Koshizuka & Oka (1996): a water column L x 2L collapses in a 4L tank.

Defaults: L = 0.146 m, l0 = L/30 (about 1,800 fluid particles); 1 s of flow runs in about a
minute on two cores. ``compare()`` returns the surge front against the Koshizuka et al.
(1995) experiment and the original MPS result.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..boundaries import Boundaries, Outflow
from ..parameters import ConfigError, Parameter as P
from ..particles import ParticleState, fluid_block, layers_needed, tank
from ..probes import leading_edge
from .setup import Setup

NAME = "dam-break"
PARAMETERS = [
    P("column_width", "float", 0.146, "m", "water column width L", 0.0, low_open=True),
    P("column_height", "float", 0.292, "m", "water column height", 0.0, low_open=True),
    P("tank_width", "float", 0.584, "m", "tank width", 0.0, low_open=True),
    P("tank_height", "float", 0.584, "m", "height of the tank walls", 0.0, low_open=True),
]
DEFAULTS = {"l0": 0.146 / 30, "t_end": 1.0, "output_interval": 0.01}
DATA = Path(__file__).resolve().parent.parent / "data"


def build(config: dict) -> Setup:
    l0 = config["l0"]
    L, Hc = config["column_width"], config["column_height"]
    W, Ht = config["tank_width"], config["tank_height"]
    if L > W:
        raise ConfigError(f"column_width = {L} m exceeds tank_width = {W} m: the fluid block "
                          f"must lie inside the tank")
    if Hc > Ht:
        raise ConfigError(f"column_height = {Hc} m exceeds tank_height = {Ht} m: the fluid "
                          f"block must lie inside the tank")
    if min(L, Hc) < l0:
        raise ConfigError(f"l0 = {l0} m is larger than the water column ({L} x {Hc} m)")
    re_max = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian")) * l0
    nl = layers_needed(re_max, l0)
    walls, planes = tank([W], Ht, l0, nl)
    water = fluid_block([L, Hc], l0)
    state = ParticleState.concatenate([walls, water])
    # spray thrown over a wall top leaves the tank: removed (and counted) once it is past
    # the outer face of the wall; the blow-up box lies beyond those sections
    t = nl * l0
    outflows = [Outflow(axis=0, position=-t, sign=-1.0), Outflow(axis=0, position=W + t)]
    pad = t + 2 * l0
    boundaries = Boundaries(planes, domain_lo=np.array([-pad, -pad]),
                            domain_hi=np.array([W + pad, 3 * Ht]), conditions=outflows)
    g = float(np.linalg.norm(config["body_force"]))
    return Setup(state, boundaries, velocity_scale=np.sqrt(2 * g * Hc))


def estimate_particles(config: dict) -> int:
    """Particle count of ``build(config)`` (fluid + wall layers), without building it."""
    l0 = config["l0"]
    t = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian")) * l0
    W, Ht = config["tank_width"], config["tank_height"]
    walls = (W + 2 * t) * (Ht + t) - W * Ht
    return int((config["column_width"] * config["column_height"] + walls) / l0**2)


def surge_front(x, kind, l0, min_neighbors: int = 3) -> float:
    """Largest x of a fluid particle with at least ``min_neighbors`` fluid neighbours within
    ``2 l0`` (lone spray does not count) [m]: the front gauge ``"+x"``
    (:func:`mpsimplicit.probes.leading_edge`)."""
    return leading_edge(x, kind, l0, 0, 1, min_neighbors)


#: T range of the front-speed fit (:func:`front_speed`): past the start (T ~ 1), before
#: the front meets the far wall of the 4L tank (Z = 4, near T = 2.95)
SPEED_WINDOW = (1.0, 2.8)
#: front positions Z at which the lead over a reference is read (:func:`arrival`)
LEAD_LEVELS = (1.5, 2.0, 2.5, 3.0, 3.5)


def front_speed(T, Z, window=SPEED_WINDOW):
    """Least-squares slope ``dZ/dT`` of the samples with ``window[0] <= T <= window[1]``."""
    sel = (T >= window[0]) & (T <= window[1])
    if sel.sum() < 2:
        raise ValueError(f"fewer than 2 front samples in {window[0]} <= T <= {window[1]}")
    return float(np.polyfit(T[sel], Z[sel], 1)[0])


def arrival(T, Z, levels=LEAD_LEVELS):
    """First ``T`` at which the front reaches each of ``levels`` (linear between samples;
    the running maximum of ``Z``, so a front that falls back does not arrive twice; a
    frame without a front, NaN, is passed over)."""
    Zm = np.fmax.accumulate(np.asarray(Z, float))
    if Zm[-1] < max(levels):
        raise ValueError(f"the front reached only Z = {Zm[-1]:.3g} < {max(levels)}")
    out = []
    for z in levels:
        k = int(np.argmax(Zm >= z))
        if k == 0:
            out.append(float(T[0]))
            continue
        f = (z - Zm[k - 1]) / (Zm[k] - Zm[k - 1])
        out.append(float(T[k - 1] + f * (T[k] - T[k - 1])))
    return np.array(out)


def front_lead(T, Z, ref) -> dict:
    """The front ``(T, Z)`` against a reference front ``ref`` (columns T, Z), without any
    time shift: ``speed_ratio`` (:func:`front_speed` over the reference's), ``lead`` (how
    much earlier in T it reaches :data:`LEAD_LEVELS`, the mean) and ``lead_spread`` (the
    largest lead less the smallest). Raises ``ValueError`` when either front does not
    reach the levels or has too few samples in :data:`SPEED_WINDOW`."""
    lead = arrival(ref[:, 0], ref[:, 1]) - arrival(T, Z)
    return {"speed_ratio": front_speed(T, Z) / front_speed(ref[:, 0], ref[:, 1]),
            "lead": float(np.mean(lead)), "lead_spread": float(np.max(lead) - np.min(lead))}


def load_reference(name: str) -> np.ndarray:
    """Reference curve (2 columns) from the package data; the file's first line is its source."""
    return np.loadtxt(DATA / name, delimiter=",", comments="#", skiprows=2)


def front_series(results):
    """(T, Z) with ``T = t sqrt(2g/L)``, ``Z = front/L``."""
    cfg = results.config
    L, l0 = cfg["column_width"], cfg["l0"]
    g = abs(cfg["body_force"][-1])
    T, Z = [], []
    for fr in results:
        T.append(fr.time * np.sqrt(2 * g / L))
        Z.append(surge_front(fr.x, fr.kind, l0) / L)
    return np.array(T), np.array(Z)


def compare(results, T_max: float = 2.7) -> dict:
    """Surge front against the original MPS result (mean relative deviation) and the
    Koshizuka et al. (1995) experiment (mean absolute relative deviation), for T <= T_max."""
    T, Z = front_series(results)
    out = {"T": T.tolist(), "Z": Z.tolist()}
    for key, fname in (("mps", "koshizuka_oka_1996_mps_front.csv"),
                       ("experiment", "koshizuka_1995_experiment_front.csv")):
        ref = load_reference(fname)
        sel = (ref[:, 0] <= T_max) & (ref[:, 0] <= T.max())
        z_sim = np.interp(ref[sel, 0], T, Z)
        rel = (z_sim - ref[sel, 1]) / ref[sel, 1]
        out[f"{key}_mean_deviation"] = float(np.mean(rel))
        out[f"{key}_mean_abs_deviation"] = float(np.mean(np.abs(rel)))
        out[f"{key}_points"] = int(sel.sum())
    return out
