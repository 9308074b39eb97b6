"""Dam break in the seed's long flume (Chapter 3): 7.31 m, bed slope 0.93%, column
3.37 m x 0.25 m, open downstream end. Water-surface profile at ``t sqrt(g/D) = 3.13`` against
Ritter's solution in Chanson's form with slope, over the wave region ``-1 < x' < 2``
(``x' = x / (t sqrt(gD))`` from the dam), at l0 = 0.025 and 0.01 m. Metric: RRMSE of the
depth, and the largest error over D.
"""
from __future__ import annotations

import numpy as np

from mpsimplicit.cases import flume as case

from .common import Check, pyplot, run_case

NAME = "flume"


def run(out, quick=False, variants=("implicit",)):
    resolutions = (0.05,) if quick else (0.025, 0.01)
    checks, curves = [], {}
    for variant in variants:
        for l0 in resolutions:
            res, wall, steps = run_case("flume", out / f"{variant}_l0_{l0:g}", variant, l0=l0)
            m = case.compare(res)
            curves[(variant, l0)] = m
            finest = l0 == resolutions[-1]
            thr = (0.25 if quick else 0.08) if finest else None
            lab = f"l0 = {l0:g} m, t' = {m['T']:.2f}"
            checks.append(Check(NAME, variant, lab, "surface_rrmse_ritter_chanson",
                                m["rrmse"], thr, thr is not None and variant == "implicit"))
            checks.append(Check(NAME, variant, lab, "surface_max_error_over_D",
                                m["max_error_over_D"], None, False))
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4))
    first = next(iter(curves.values()))
    D = 0.25
    c = np.sqrt(9.81 * D) * first["t"]
    xr = np.linspace(-1.2, 2.0, 300)
    ax.plot(xr, case.chanson(xr * c, first["t"], D, 0.0093) / D, "k-",
            label="Ritter / Chanson (slope)")
    for (variant, l0), m in curves.items():
        x = (np.array(m["x"]) - 3.37) / (np.sqrt(9.81 * D) * m["t"])
        ax.plot(x, np.array(m["depth"]) / D, "-" if variant == "implicit" else "--",
                label=f"{variant}, l0 = {l0:g} m")
    ax.set_xlabel("x' = x / (t sqrt(gD))")
    ax.set_ylabel("d / D")
    ax.set_title("Long flume dam break, t' = 3.13")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "flume_profile.png", dpi=110)
    plt.close(fig)
    return checks
