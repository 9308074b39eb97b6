"""Accuracy metrics the cases and the validation share."""
from __future__ import annotations

import numpy as np

from .particles import FLUID


def rrmse(sim, ref) -> float:
    """The seed's accuracy metric ``sqrt(sum (sim - ref)^2 / sum ref^2)``."""
    sim, ref = np.asarray(sim, float), np.asarray(ref, float)
    return float(np.sqrt(np.sum((sim - ref) ** 2) / np.sum(ref**2)))


def profile_rrmse(results, reference) -> dict:
    """RRMSE of the fluid's x-velocity against ``reference(y, t, config)`` (``y`` the last
    coordinate) at every frame with ``t > 0``: ``{"t", "rrmse", "final_rrmse"}``. For the
    channel cases: a transient series, or a steady profile that a run from rest meets in
    its late frames."""
    cfg = results.config
    out = {"t": [], "rrmse": []}
    for fr in results:
        if fr.time <= 0:
            continue
        f = fr.kind == FLUID
        out["t"].append(fr.time)
        out["rrmse"].append(rrmse(fr.u[f, 0], reference(fr.x[f, -1], fr.time, cfg)))
    out["final_rrmse"] = out["rrmse"][-1] if out["rrmse"] else float("nan")
    return out
