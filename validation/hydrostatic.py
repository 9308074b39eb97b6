"""Hydrostatic tank: the time-averaged pressure profile against ``rho g (H - y)``.

Tank 0.6 m wide, water 0.3 m deep, l0 = H/30, 1 s; the fluid pressure is averaged over the
frames with t >= 0.5 s in horizontal layers one l0 thick. Metric: RRMSE of the layer
profile, and the largest error over ``rho g H``.
"""
from __future__ import annotations

import numpy as np

from mpsimplicit.particles import FLUID

from .common import Check, max_error, pyplot, rrmse, run_case

NAME = "hydrostatic"
H, RHO, G = 0.3, 1000.0, 9.81


def profile(res, t_from):
    l0 = res.config["l0"]
    edges = np.arange(0.0, H + l0, l0)
    sums = np.zeros(edges.size - 1)
    counts = np.zeros(edges.size - 1)
    ysum = np.zeros(edges.size - 1)
    for fr in res:
        if fr.time < t_from - 1e-12:
            continue
        f = fr.kind == FLUID
        k = np.clip(np.digitize(fr.x[f, 1], edges) - 1, 0, edges.size - 2)
        np.add.at(sums, k, fr.p[f])
        np.add.at(ysum, k, fr.x[f, 1])
        np.add.at(counts, k, 1)
    ok = counts > 0
    return ysum[ok] / counts[ok], sums[ok] / counts[ok]


def run(out, quick=False, variants=("implicit",)):
    l0 = 0.03 if quick else H / 30
    t_end = 0.4 if quick else 1.0
    t_from = 0.2 if quick else 0.5
    checks, curves = [], {}
    for variant in variants:
        res, wall, steps = run_case(NAME, out / variant, variant, l0=l0, t_end=t_end,
                                    output_interval=0.02)
        y, p = profile(res, t_from)
        ref = RHO * G * (H - y)
        curves[variant] = (y, p)
        run_label = f"l0 = H/{round(H / l0)}, t >= {t_from:g} s"
        thr = 0.06 if quick else 0.03      # quick: guard at l0 = H/10
        checks.append(Check(NAME, variant, run_label, "pressure_profile_rrmse", rrmse(p, ref),
                            thr, variant == "implicit"))
        checks.append(Check(NAME, variant, run_label, "pressure_max_error",
                            max_error(p, ref, RHO * G * H), None, False))
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5, 5))
    yy = np.linspace(0, H, 50)
    ax.plot(RHO * G * (H - yy), yy, "k-", label="rho g (H - y)")
    for variant, (y, p) in curves.items():
        ax.plot(p, y, "o", ms=3, label=variant)
    ax.set_xlabel("time-averaged pressure [Pa]")
    ax.set_ylabel("y [m]")
    ax.legend()
    ax.set_title("Hydrostatic tank")
    fig.tight_layout()
    fig.savefig(out / "hydrostatic_profile.png", dpi=110)
    plt.close(fig)
    return checks
