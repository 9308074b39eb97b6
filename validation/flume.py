"""Dam break in the seed's long flume (Chapter 3): 7.31 m, bed slope 0.93%, column
3.37 m x 0.25 m, open downstream end. Water-surface profile at ``t sqrt(g/D) = 3.13`` against
Ritter's solution in Chanson's form with slope, over the wave region ``-1 < x' < 2``
(``x' = x / (t sqrt(gD))`` from the dam), at l0 = 0.025 and 0.01 m. Metric: RRMSE of the
depth, and the largest error over D.

The full suite runs the flume on to t = 2.0 s and reports the same RRMSE there: that is
the comparison of the seed's Chapter 6 (Figs. 6-10 and 6-11: l0 = 0.025 m, t = 2.0 s,
against the analytical solution), where its single-phase MPS scored 0.124 and its
air-water (particle-fraction, surface tension) MPS 0.061. Those rows are reported, not
asserted: the threshold is issue #4's, at t' = 3.13. Every run (the quick one too) also
plots the RRMSE of each frame against t'.

Ritter's solution assumes a hydrostatic pressure. Each comparison time also reports, not
asserts, how far the flow is from that in the negative wave (``NEGATIVE_WAVE`` in x'):
the pressure of the bottom fluid layer over ``rho g cos(theta) (d - y)`` with the local
depth ``d`` from the gauge (:func:`bed_pressure_ratio`). Below 1 the fluid above is
accelerating downwards, as where the surface is falling fast.
"""
from __future__ import annotations

import numpy as np

from mpsimplicit.cases import flume as case
from mpsimplicit.particles import FLUID

from .common import Check, pyplot, run_case

NAME = "flume"
G = case.G
D = 0.25                  # m, the seed's column depth (the case's default)
T_SEED_CH6 = 2.0          # s, the seed's Chapter 6 comparison time
SEED_CH6 = {"single-phase MPS": 0.124, "air-water MPS": 0.061}   # RRMSE, l0 = 0.025 m


#: stretch of the negative wave (in x' = x / (t sqrt(gD)) from the dam) where the bed
#: pressure is compared with the hydrostatic pressure of the local depth
NEGATIVE_WAVE = (-1.0, -0.4)


def bed_pressure_ratio(frame, cfg: dict, window=NEGATIVE_WAVE, width: float = 0.1) -> float:
    """Pressure of the bottom fluid layer (particles less than ``l0`` above the bed) over
    its hydrostatic value ``rho g cos(theta) (d - y)``, ``d`` the depth the gauge reads at
    the middle of each bin of ``width`` in x', pooled over the bins in ``window`` (sum of
    pressures over sum of hydrostatic pressures); NaN if no bin holds particles."""
    D, x_dam, l0 = cfg["water_depth"], cfg["column_length"], cfg["l0"]
    g_n = G * np.cos(np.arctan(cfg["slope"]))
    ct = np.sqrt(G * D) * frame.time
    fluid = frame.kind == FLUID
    x, y, p = frame.x[fluid, 0], frame.x[fluid, 1], frame.p[fluid]
    xp = (x - x_dam) / ct
    num = den = 0.0
    for a in np.arange(window[0], window[1] - 1e-9, width):
        sel = (xp >= a) & (xp < a + width) & (y < l0)
        if not sel.any():
            continue
        d = case.surface_profile(frame, l0, [x_dam + (a + 0.5 * width) * ct])[0]
        if not np.isfinite(d):
            continue
        num += float(p[sel].sum())
        den += float(cfg["rho"] * g_n * (d - y[sel]).sum())
    return num / den if den > 0 else float("nan")


def history(results, t_from: float = 0.15):
    """``(t', RRMSE)`` of every frame from ``t_from`` seconds on."""
    times = results.times[results.times >= t_from]
    depth = results.config["water_depth"]
    rows = [case.compare(results, T=t * np.sqrt(G / depth)) for t in times]
    return np.array([m["T"] for m in rows]), np.array([m["rrmse"] for m in rows])


def run(out, quick=False, variants=("implicit",)):
    resolutions = (0.05,) if quick else (0.025, 0.01)
    overrides = {} if quick else {"t_end": T_SEED_CH6 + 0.01}
    checks, curves, histories = [], {}, {}
    for variant in variants:
        for l0 in resolutions:
            res, wall, steps = run_case("flume", out / f"{variant}_l0_{l0:g}", variant, l0=l0,
                                        **overrides)
            m = case.compare(res)
            curves[(variant, l0)] = m
            finest = l0 == resolutions[-1]
            thr = (0.25 if quick else 0.08) if finest else None
            lab = f"l0 = {l0:g} m, t' = {m['T']:.2f}"
            checks.append(Check(NAME, variant, lab, "surface_rrmse_ritter_chanson",
                                m["rrmse"], thr, thr is not None and variant == "implicit"))
            checks.append(Check(NAME, variant, lab, "surface_max_error_over_D",
                                m["max_error_over_D"], None, False))
            checks.append(Check(NAME, variant, lab, "bed_pressure_over_hydrostatic",
                                bed_pressure_ratio(res.at(m["t"]), res.config), None, False))
            histories[(variant, l0)] = history(res)
            if quick:
                continue
            late = case.compare(res, T=T_SEED_CH6 * np.sqrt(G / D))
            lab = f"l0 = {l0:g} m, t = {late['t']:.2f} s (t' = {late['T']:.1f})"
            checks.append(Check(NAME, variant, lab, "surface_rrmse_ritter_chanson",
                                late["rrmse"], None, False))
            checks.append(Check(NAME, variant, lab, "bed_pressure_over_hydrostatic",
                                bed_pressure_ratio(res.at(late["t"]), res.config), None,
                                False))
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4))
    first = next(iter(curves.values()))
    c = np.sqrt(G * D) * first["t"]
    xr = np.linspace(-1.2, 2.0, 300)
    ax.plot(xr, case.chanson(xr * c, first["t"], D, 0.0093) / D, "k-",
            label="Ritter / Chanson (slope)")
    for (variant, l0), m in curves.items():
        x = (np.array(m["x"]) - 3.37) / (np.sqrt(G * D) * m["t"])
        ax.plot(x, np.array(m["depth"]) / D, "-" if variant == "implicit" else "--",
                label=f"{variant}, l0 = {l0:g} m")
    ax.set_xlabel("x' = x / (t sqrt(gD))")
    ax.set_ylabel("d / D")
    ax.set_title("Long flume dam break, t' = 3.13")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "flume_profile.png", dpi=110)
    plt.close(fig)
    if histories:
        fig, ax = plt.subplots(figsize=(8, 4))
        for (variant, l0), (T, e) in histories.items():
            ax.plot(T, e, "-" if variant == "implicit" else "--",
                    label=f"{variant}, l0 = {l0:g} m")
        Ts = T_SEED_CH6 * np.sqrt(G / D)
        for (label, value), mark in zip(SEED_CH6.items(), ("s", "D")):
            ax.plot([Ts], [value], mark, color="k", label=f"seed Ch. 6, {label}, l0 = 0.025 m")
        ax.axhline(0.08, color="0.6", lw=0.8, ls=":", label="issue #4 threshold (t' = 3.13)")
        ax.axvline(case.T_PROFILE, color="0.6", lw=0.8)
        ax.set_xlabel("t' = t sqrt(g/D)")
        ax.set_ylabel("surface RRMSE against Ritter / Chanson")
        ax.set_ylim(bottom=0)
        ax.set_title("Long flume dam break: profile error over time")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / "flume_rrmse_time.png", dpi=110)
        plt.close(fig)
    return checks
