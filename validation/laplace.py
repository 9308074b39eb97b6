"""A static bubble without gravity: the Laplace pressure jump ``sigma / R`` (2D).

The rising-bubble case's fluids (rho = 1000 / 100 kg/m^3, mu = 10 / 1 Pa s, sigma = 24.5
N/m, R = 0.25 m) in a closed 1 m x 1 m box, the bubble in the middle, no gravity, from rest
to t = 0.5 s. The jump is the mean pressure of the fluid more than 3 l0 inside the
interface less that of the fluid more than 3 l0 outside it, averaged over the frames with
t >= 0.25 s, against ``sigma / R`` = 98 Pa; at R/l0 = 6.25, 12.5, 25. Threshold, set
before the runs: within 5% at the finest (asserted; 1.7% measured). A regression guard,
10% at the coarsest, is asserted in the quick subset too (2.9% measured). The plain
surface force over each particle's density gave 6-7% high at every resolution
(docs/validation-findings.md, item 7). The spurious currents are reported as the
capillary number ``mu_1 |u|_max / sigma`` of the last frame.

It checks the surface force (``physics/surface_tension.py``: the curvature and ``grad C``)
against the pressure the variable-density PPE builds from it. Implicit pressure only (two
fluids, ``physics/multiphase.py``).
"""
from __future__ import annotations

import numpy as np

from mpsimplicit.particles import FLUID

from .common import Check, pyplot, run_case

NAME = "laplace_drop"
R, SIGMA, MU1 = 0.25, 24.5, 10.0
GUARD = 0.10
BOX = {"body_force": [0.0, 0.0], "box_height": 1.0, "bubble_centre": [0.5, 0.5],
       "t_end": 0.5, "output_interval": 0.025}


def jump(frame, cfg):
    """``p_in - p_out`` [Pa] of a frame (module docstring)."""
    c = np.asarray(cfg["bubble_centre"], dtype=float)
    l0 = cfg["l0"]
    f = frame.kind == FLUID
    r = np.linalg.norm(frame.x - c, axis=1)
    return float(frame.p[f & (r < R - 3 * l0)].mean() - frame.p[f & (r > R + 3 * l0)].mean())


def run(out, quick=False, variants=("implicit",)):
    spacings = (0.04, 0.02) if quick else (0.04, 0.02, 0.01)
    checks, series = [], {}
    variant = "implicit"
    ref = SIGMA / R
    for l0 in spacings:
        res, wall, steps = run_case("rising_bubble", out / f"l0_{l0:g}", variant, l0=l0, **BOX)
        t = np.array([fr.time for fr in res])
        dp = np.array([jump(fr, res.config) for fr in res])
        late = t >= 0.25 - 1e-9
        err = float(dp[late].mean() / ref - 1.0)
        last = res[len(res) - 1]
        f = last.kind == FLUID
        ca = MU1 * float(np.sqrt((last.u[f] ** 2).sum(axis=1)).max()) / SIGMA
        label = f"R/l0 = {R / l0:g}"
        finest = l0 == spacings[-1]
        thr = 0.05 if finest and not quick else None
        checks.append(Check(NAME, variant, label, "laplace_jump_error", abs(err), thr,
                            thr is not None))
        if l0 == spacings[0]:
            checks.append(Check(NAME, variant, label + " (regression guard)",
                                "laplace_jump_error", abs(err), GUARD, True))
        checks.append(Check(NAME, variant, label, "laplace_jump_over_sigma_R", 1.0 + err, None,
                            False))
        checks.append(Check(NAME, variant, label, "spurious_capillary_number", ca, None, False))
        checks.append(Check(NAME, variant, label, "steps", float(steps), None, False))
        series[l0] = (t, dp)
    _plot(out, series, ref)
    return checks


def _plot(out, series, ref):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for l0, (t, dp) in series.items():
        ax.plot(t, dp, "-o", ms=2.5, lw=1, label=f"R/l0 = {R / l0:g}")
    ax.axhline(ref, color="k", lw=1.2, label="sigma / R")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("p_in - p_out [Pa]")
    ax.set_title("Static bubble, Laplace jump (sigma = 24.5 N/m, R = 0.25 m)", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "laplace_jump.png", dpi=110)
    plt.close(fig)
