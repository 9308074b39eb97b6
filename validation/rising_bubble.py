"""A rising bubble: Hysing et al. (2009), 2D test case 1 (``cases.rising_bubble``).

A bubble of radius 0.25 m (rho_2 = 100 kg/m^3, mu_2 = 1 Pa s) rises from rest at (0.5,
0.5) in a closed 1 m x 2 m box of the heavy fluid (rho = 1000, mu = 10; sigma = 24.5 N/m,
g = 0.98 m/s^2; free-slip side walls), to t = 3 s. The references are Hysing et al.'s
curves of the bubble's centroid and mean rise velocity (digitised, ``mpsimplicit/data``)
and their Table IV: the largest rise velocity 0.2417 m/s at t = 0.921 s and the centroid
1.0813 m at t = 3 s (the finest grids of three codes, which agree to 1%).

Metrics at D/l0 = 12.5 and 25 (l0 = 0.04, 0.02 m): the RRMSE of the centroid and of the
rise velocity over the reference points, the largest rise velocity and its time, the
centroid at t = 3 s. The targets, set before the runs from the agreement particle methods
report on this case: rise-velocity RRMSE <= 0.05, largest rise velocity within 5%,
centroid at t = 3 s within 2%. They are asserted on the finer run (D/l0 = 25, R/l0 =
12.5) of the full suite; the particle-fraction model misses them (docs/validation-
findings.md, item 7, which lists what was measured), so they stand as failures until it
does. The references are Hysing et al.'s curves digitised every 0.25 s (12 points): the
RRMSEs are taken at those points, the run's series (a frame every 0.05 s) interpolated
linearly onto them; the largest rise velocity is Table IV's, against the largest of the
run's frames, 0.05 s apart (a frame is at most 0.025 s from the maximum, where the
velocity is within 0.05% of it: Hysing's curve falls 0.006 m/s over the 0.17 s before
its peak, a curvature of 0.19 m/s^3). Asserted besides: a regression guard on the
coarse run (rise-velocity RRMSE <= 0.15; 0.102 measured) and that the finer run is not
worse on the rise velocity. Implicit pressure only (two fluids, ``physics/multiphase.py``).
"""
from __future__ import annotations

import numpy as np

from mpsimplicit.cases.dam_break import load_reference
from mpsimplicit.cases.rising_bubble import (HYSING_CENTROID_T3, HYSING_MAX_RISE_TIME,
                                             HYSING_MAX_RISE_VELOCITY, bubble_series,
                                             compare)

from .common import Check, pyplot, run_case

NAME = "rising_bubble"
TARGETS = {"rise_velocity_rrmse": 0.05, "max_rise_velocity_error": 0.05,
           "centroid_t3_error": 0.02, "centroid_rrmse": None}
GUARD = 0.15


def run(out, quick=False, variants=("implicit",)):
    spacings = (0.04,) if quick else (0.04, 0.02)
    checks, series, vel = [], {}, []
    variant = "implicit"
    for l0 in spacings:
        res, wall, steps = run_case(NAME, out / f"l0_{l0:g}", variant, l0=l0, t_end=3.0,
                                    output_interval=0.05)
        m = compare(res)
        t, yc, vc = bubble_series(res)
        k3 = int(np.argmin(np.abs(t - 3.0)))
        values = {"rise_velocity_rrmse": m["rise_velocity_rrmse"],
                  "centroid_rrmse": m["centroid_rrmse"],
                  "max_rise_velocity_error": abs(m["max_rise_velocity_error"]),
                  "centroid_t3_error": abs(yc[k3] / HYSING_CENTROID_T3 - 1.0)}
        label = f"D/l0 = {0.5 / l0:g}"
        finest = not quick and l0 == spacings[-1]
        for key, value in values.items():
            checks.append(Check(NAME, variant, label, key, value, TARGETS[key],
                                finest and TARGETS[key] is not None))
        checks.append(Check(NAME, variant, label, "max_rise_velocity", m["max_rise_velocity"],
                            None, False))
        checks.append(Check(NAME, variant, label, "max_rise_velocity_time",
                            m["max_rise_velocity_time"], None, False))
        checks.append(Check(NAME, variant, label, "centroid_t3", float(yc[k3]), None, False))
        checks.append(Check(NAME, variant, label, "steps", float(steps), None, False))
        vel.append(m["rise_velocity_rrmse"])
        series[l0] = (t, yc, vc)
    checks.append(Check(NAME, variant, f"D/l0 = {0.5 / spacings[0]:g} (regression guard)",
                        "rise_velocity_rrmse", vel[0], GUARD, True))
    if len(vel) > 1:
        checks.append(Check(NAME, variant, f"D/l0 = 12.5 -> {0.5 / spacings[-1]:g}",
                            "rise_velocity_error_not_above_coarsest",
                            0.0 if vel[-1] <= vel[0] else 1.0, 0.5, True))
    _plot(out, series)
    return checks


def _plot(out, series):
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, col, name, ylabel in ((axes[0], 1, "hysing_2009_case1_centroid.csv",
                                   "centroid y [m]"),
                                  (axes[1], 2, "hysing_2009_case1_rise_velocity.csv",
                                   "rise velocity [m/s]")):
        ref = load_reference(name)
        ax.plot(ref[:, 0], ref[:, 1], "ks", ms=4, label="Hysing et al. 2009")
        for l0, s in series.items():
            ax.plot(s[0], s[col], "-", lw=1.2, label=f"MPS, D/l0 = {0.5 / l0:g}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=7)
    axes[1].plot([HYSING_MAX_RISE_TIME], [HYSING_MAX_RISE_VELOCITY], "k*", ms=9)
    fig.suptitle("Rising bubble, Hysing et al. (2009) test case 1", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "rising_bubble.png", dpi=110)
    plt.close(fig)
