"""Dam break in the seed's long flume (Chapter 3): 7.31 m, bed slope 0.93%, column
3.37 m x 0.25 m, open downstream end, against Ritter's solution in Chanson's form with
slope.

Asserted (implicit, l0 = 0.005 m): the water-surface profile of the developed wave at
``t' = t sqrt(g/D) = 9.4`` (t = 1.5 s, before the negative wave reaches the back wall at
about 2.3 s), from the negative wave's foot to 10 l0 before the open end, leaving out
where Ritter's depth is below 2 l0 (``flume.compare_developed``): RRMSE at most 0.06.
Downstream of the dam the flow is supercritical, so the open end sends nothing upstream.
Reported at l0 = 0.025, 0.01 and 0.0025 m (the finest to t = 1.5 s only).

Reported, not asserted:

- the front's distance from the dam at t' = 6 over Ritter's (``front_against_ritter``,
  from the front gauge);
- the profile at t' = 3.13 over the wave region ``-1 < x' < 2`` (``x' = x / (t sqrt(gD))``
  from the dam): early, where the flow is not yet hydrostatic, so Ritter's solution is
  not the flow's (a quick-suite regression guard at l0 = 0.05 m);
- the profile at t = 2.0 s, the comparison of the seed's Chapter 6 (Figs. 6-10 and 6-11:
  l0 = 0.025 m, against the analytical solution), where its single-phase MPS scored
  0.124 and its air-water MPS 0.061;
- how far the flow is from hydrostatic in the negative wave (``NEGATIVE_WAVE`` in x') at
  each comparison time: the pressure of the bottom fluid layer over ``rho g cos(theta)
  (d - y)`` with the local depth ``d`` from the gauge (:func:`bed_pressure_ratio`).

Every run also plots the RRMSE of each frame against t'.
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


def history(results, measure=case.compare_developed, t_from: float = 0.15):
    """``(t', RRMSE)`` of every frame from ``t_from`` seconds on, by ``measure``
    (``case.compare_developed``, or ``case.compare``'s wave region)."""
    times = results.times[results.times >= t_from]
    depth = results.config["water_depth"]
    rows = []
    for t in times:
        try:
            rows.append(measure(results, T=t * np.sqrt(G / depth)))
        except case.NoStretch:        # no stretch resolved yet
            continue
    return np.array([m["T"] for m in rows]), np.array([m["rrmse"] for m in rows])


#: spacings of the full suite [m]; the profile at t' = 9.4 is asserted at ASSERTED_L0
RESOLUTIONS = (0.025, 0.01, 0.005, 0.0025)
ASSERTED_L0 = 0.005
DEVELOPED_TOLERANCE = 0.06
#: the weakly compressible model runs the coarser spacings only (its step is the
#: sound speed's, 10-20x shorter)
WC_RESOLUTIONS = (0.025, 0.01)


def _t_end(l0: float) -> float:
    """To the seed's t = 2.0 s; the finest spacing to the asserted time only."""
    t_dev = case.T_DEVELOPED * np.sqrt(D / G)
    return (t_dev if l0 == min(RESOLUTIONS) else T_SEED_CH6) + 0.01


def run(out, quick=False, variants=("implicit",)):
    checks, curves, developed, histories = [], {}, {}, {}
    for variant in variants:
        resolutions = ((0.05,) if quick else
                       RESOLUTIONS if variant == "implicit" else WC_RESOLUTIONS)
        for l0 in resolutions:
            overrides = {} if quick else {"t_end": _t_end(l0), "front_gauge": "+x",
                                          "probe_interval": 0.005}
            res, wall, steps = run_case("flume", out / f"{variant}_l0_{l0:g}", variant, l0=l0,
                                        **overrides)
            histories[(variant, l0)] = history(res, case.compare if quick else
                                               case.compare_developed)
            m = case.compare(res)
            curves[(variant, l0)] = m
            thr = 0.25 if quick else None          # a regression guard at l0 = 0.05 m
            lab = f"l0 = {l0:g} m, t' = {m['T']:.2f}"
            checks.append(Check(NAME, variant, lab, "surface_rrmse_ritter_chanson",
                                m["rrmse"], thr, thr is not None and variant == "implicit"))
            checks.append(Check(NAME, variant, lab, "surface_max_error_over_D",
                                m["max_error_over_D"], None, False))
            checks.append(Check(NAME, variant, lab, "bed_pressure_over_hydrostatic",
                                bed_pressure_ratio(res.at(m["t"]), res.config), None, False))
            if quick:
                continue
            dev = case.compare_developed(res)
            developed[(variant, l0)] = dev
            thr = DEVELOPED_TOLERANCE if l0 == ASSERTED_L0 else None
            lab = (f"l0 = {l0:g} m, t' = {dev['T']:.2f}, x = {dev['x_range'][0]:.2f}-"
                   f"{dev['x_range'][1]:.2f} m")
            checks.append(Check(NAME, variant, lab, "developed_surface_rrmse_ritter_chanson",
                                dev["rrmse"], thr, thr is not None and variant == "implicit"))
            checks.append(Check(NAME, variant, lab, "developed_surface_max_error_over_D",
                                dev["max_error_over_D"], None, False))
            checks.append(Check(NAME, variant, lab, "bed_pressure_over_hydrostatic",
                                bed_pressure_ratio(res.at(dev["t"]), res.config), None,
                                False))
            front = case.front_against_ritter(res)
            checks.append(Check(NAME, variant, f"l0 = {l0:g} m, t' = {front['T']:g}",
                                "front_distance_over_ritter", front["ratio"], None, False))
            if res.times[-1] < T_SEED_CH6 - 1e-9:
                continue
            late = case.compare(res, T=T_SEED_CH6 * np.sqrt(G / D))
            lab = f"l0 = {l0:g} m, t = {late['t']:.2f} s (t' = {late['T']:.1f})"
            checks.append(Check(NAME, variant, lab, "surface_rrmse_ritter_chanson",
                                late["rrmse"], None, False))
            checks.append(Check(NAME, variant, lab, "bed_pressure_over_hydrostatic",
                                bed_pressure_ratio(res.at(late["t"]), res.config), None,
                                False))
    _plot_profiles(out, curves, developed)
    plt = pyplot()
    if histories:
        fig, ax = plt.subplots(figsize=(8, 4))
        for (variant, l0), (T, e) in histories.items():
            ax.plot(T, e, "-" if variant == "implicit" else "--",
                    label=f"{variant}, l0 = {l0:g} m")
        Ts = T_SEED_CH6 * np.sqrt(G / D)
        for (label, value), mark in zip(SEED_CH6.items(), ("s", "D")):
            ax.plot([Ts], [value], mark, color="k",
                    label=f"seed Ch. 6, {label}, l0 = 0.025 m (wave region)")
        if developed:
            ax.axhline(DEVELOPED_TOLERANCE, color="0.6", lw=0.8, ls=":",
                       label="threshold at t' = 9.4, l0 = 0.005 m")
            ax.axvline(case.T_DEVELOPED, color="0.6", lw=0.8)
        ax.set_xlabel("t' = t sqrt(g/D)")
        ax.set_ylabel("surface RRMSE against Ritter / Chanson\n(developed wave; quick: "
                      "-1 < x' < 2)")
        ax.set_ylim(bottom=0)
        ax.set_title("Long flume dam break: profile error over time")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / "flume_rrmse_time.png", dpi=110)
        plt.close(fig)
    return checks


def _plot_profiles(out, curves, developed):
    """The profiles at t' = 3.13 and, in the full suite, at t' = 9.4, against Ritter's."""
    plt = pyplot()
    panels = [("t' = 3.13", curves)] + ([("t' = 9.4", developed)] if developed else [])
    fig, axes = plt.subplots(1, len(panels), figsize=(8 * len(panels), 4), squeeze=False)
    for ax, (title, runs) in zip(axes[0], panels):
        first = next(iter(runs.values()))
        c = np.sqrt(G * D) * first["t"]
        xr = np.linspace(-1.2, 2.0, 300)
        ax.plot(xr, case.chanson(xr * c, first["t"], D, 0.0093) / D, "k-",
                label="Ritter / Chanson (slope)")
        for (variant, l0), m in runs.items():
            x = (np.array(m["x"]) - 3.37) / (np.sqrt(G * D) * m["t"])
            ax.plot(x, np.array(m["depth"]) / D, "-" if variant == "implicit" else "--",
                    label=f"{variant}, l0 = {l0:g} m")
        ax.set_xlabel("x' = x / (t sqrt(gD))")
        ax.set_ylabel("d / D")
        ax.set_title(f"Long flume dam break, {title}")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "flume_profile.png", dpi=110)
    plt.close(fig)
