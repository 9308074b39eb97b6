"""Dam break, column height = 2 x width (Martin & Moyce 1952; Koshizuka et al. 1995).

Column 0.146 x 0.292 m in a 0.584 m tank (the Koshizuka geometry, ``a = 0.146 m``), at
three resolutions. Surge front ``Z = z/a`` against ``T = t sqrt(2 g/a)`` (the front is the
furthest fluid particle with at least 3 fluid neighbours within 2 l0), for T <= 3, against
Martin & Moyce and the Koshizuka experiment; residual column height ``H = eta/(2a)`` at the
back wall against ``tau = t sqrt(g/a)`` for tau <= 3 (Martin & Moyce). Metric: RRMSE at the
reference points (simulation interpolated in time), and the largest relative error. No
time shift. The front is the front gauge ``"+x"`` (``mpsimplicit.probes``), sampled every step.

Asserted (implicit, default time step, L/20, L/30 and L/40): the front's travel time from
``Z = 2`` to ``Z = 3.5`` (:data:`TRAVEL`), ``T(3.5) - T(2)``, within 5% of Martin & Moyce's,
1.139 in ``T`` (their table read linearly between its points, which are 0.12-0.22 apart in
``T`` and given to 0.01: 0.02 in ``T`` on the travel time, 1.8%, at worst). It tests how the
front runs once it runs, without the release, which the front's RRMSE mixes in (reported
only); the column height's RRMSE stays asserted at the finest run. The front is also compared, for information, with the original MPS computation of
Koshizuka & Oka (1996) (a numerical result, not a measurement: it scores 0.127 against
Martin & Moyce on the same measure).

Two shift-free diagnostics of the front against Martin & Moyce, reported, not asserted:
its speed ``dZ/dT`` (least-squares slope over the case module's ``SPEED_WINDOW``,
``mpsimplicit.cases.dam_break``) as a ratio to theirs, and its lead, how much earlier in
``T`` it reaches the positions ``LEAD_LEVELS`` (the mean over them, and their spread). A
front that leads by the same ``T`` at every position, at the measured speed, differs from
the measured one only in how it started; one that runs faster leads more and more.
Nothing is shifted: both are read off the series as computed.

Time-step study (full suite, implicit): the finest resolution is run again at
``cfl = TIMESTEP_CFL`` (half the default Courant number) and its front and height are
reported beside the default run, not asserted: the thresholds are asserted on the runs with
the package's defaults. Measured at L/40 (docs/validation-findings.md): the front RRMSE is
0.108 / 0.107 / 0.104 / 0.098 / 0.099 / 0.100 at cfl = 0.4 / 0.3 / 0.2 / 0.15 / 0.1 / 0.05.
"""
from __future__ import annotations

import numpy as np

from mpsimplicit.cases.dam_break import arrival, front_lead, load_reference
from mpsimplicit.probes import Probes

from .common import Check, max_error, pyplot, rrmse, run_case

NAME = "dam-break"
A, G = 0.146, 9.81
T_MAX, TAU_MAX = 3.0, 3.0
TIMESTEP_CFL = 0.1
#: the front positions Z between which its travel time is asserted
TRAVEL = (2.0, 3.5)
TRAVEL_TOLERANCE = 0.05


def front_per_step(res):
    """``(T, Z)`` of the front gauge, sampled every step (``T = t sqrt(2g/a)``,
    ``Z = front/a``)."""
    cfg = res.config
    a, g = cfg["column_width"], abs(cfg["body_force"][-1])
    return res.probes["time"] * np.sqrt(2 * g / a), res.probes["front"] / a


def travel_time(T, Z, levels=TRAVEL) -> float:
    """``T`` the front takes from ``levels[0]`` to ``levels[1]`` (first arrivals)."""
    t0, t1 = arrival(T, Z, levels)
    return float(t1 - t0)


def on_reference(ref, t, v, t_max):
    """The simulated series ``(t, v)`` at the reference's times up to ``t_max`` (and the
    run's end): ``(simulated, reference)`` values, interpolated in time, never shifted."""
    sel = ref[:, 0] <= min(t_max, t.max())
    return np.interp(ref[sel, 0], t, v), ref[sel, 1]


def height_series(res):
    l0 = res.config["l0"]
    gauge = Probes([], [[l0]], 2 * l0, l0, 2)
    tau, h = [], []
    for fr in res:
        tau.append(fr.time * np.sqrt(G / A))
        h.append(gauge.levels(fr)[0] / (2 * A))
    return np.array(tau), np.array(h)


def run(out, quick=False, variants=("implicit",)):
    resolutions = (15,) if quick else (20, 30, 40)
    t_end = TAU_MAX * np.sqrt(A / G) + 0.01          # 0.376 s, covers T <= 3 too
    mm_front = load_reference("martin_moyce_1952_n2_2_front.csv")
    mm_height = load_reference("martin_moyce_1952_n2_2_height.csv")
    exp_front = load_reference("koshizuka_1995_experiment_front.csv")
    mps_front = load_reference("koshizuka_oka_1996_mps_front.csv")
    mm_travel = travel_time(mm_front[:, 0], mm_front[:, 1])
    checks, curves = [], {}
    runs = [(variant, n, None) for variant in variants for n in resolutions]
    if not quick and "implicit" in variants:
        runs.append(("implicit", resolutions[-1], TIMESTEP_CFL))
    for variant, n, cfl in runs:
        extra = {} if cfl is None else {"cfl": cfl}
        tag = "" if cfl is None else f"_cfl{cfl:g}"
        res, wall, steps = run_case(NAME, out / f"{variant}_L{n}{tag}", variant,
                                    l0=A / n, t_end=t_end, output_interval=0.005,
                                    front_gauge="+x", probe_interval=0.0, **extra)
        T, Z = front_per_step(res)
        tau, Hh = height_series(res)
        curves[(variant, n, cfl)] = (T, Z, tau, Hh)
        # thresholds are shown on the finest runs and asserted on the implicit one with
        # the default time step only
        finest = n == resolutions[-1]
        asserts = variant == "implicit" and cfl is None
        lab = f"L/l0 = {n}" + ("" if cfl is None else f", cfl = {cfl:g}")
        t_ = None if quick else TRAVEL_TOLERANCE
        checks.append(Check(NAME, variant, lab, "front_travel_time_error_martin_moyce",
                            abs(travel_time(T, Z) / mm_travel - 1.0), t_,
                            t_ is not None and asserts))
        checks.append(Check(NAME, variant, lab, "front_travel_time_T", travel_time(T, Z),
                            None, False))
        # the front's RRMSE holds the release too: reported; at L/15 (quick) a
        # regression guard
        for key, ref, thr in (("front_rrmse_martin_moyce", mm_front, 0.15),
                              ("front_rrmse_koshizuka", exp_front, None),
                              ("front_rrmse_koshizuka_oka_mps", mps_front, None)):
            sim, obs = on_reference(ref, T, Z, T_MAX)
            t_ = thr if quick else None
            checks.append(Check(NAME, variant, lab, key, rrmse(sim, obs), t_,
                                t_ is not None and asserts))
            checks.append(Check(NAME, variant, lab, key.replace("rrmse", "max_rel_error"),
                                float(np.max(np.abs(sim - obs) / obs)), None, False))
        # shift-free diagnostics of the front (module docstring), reported only
        fl = front_lead(T, Z, mm_front)
        for key, metric in (("speed_ratio", "front_speed_ratio_martin_moyce"),
                            ("lead", "front_lead_T_martin_moyce"),
                            ("lead_spread", "front_lead_T_spread_martin_moyce")):
            checks.append(Check(NAME, variant, lab, metric, fl[key], None, False))
        sim, obs = on_reference(mm_height, tau, Hh, TAU_MAX)
        t_ = (0.08 if quick else 0.05) if finest else None
        checks.append(Check(NAME, variant, lab, "height_rrmse_martin_moyce",
                            rrmse(sim, obs), t_, t_ is not None and asserts))
        checks.append(Check(NAME, variant, lab, "height_max_error_martin_moyce",
                            max_error(sim, obs, 1.0), None, False))
    _plot(out, curves, mm_front, exp_front, mm_height, mps_front)
    return checks


def _plot(out, curves, mm_front, exp_front, mm_height, mps_front):
    plt = pyplot()
    fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(15, 4))
    a1.plot(mm_front[:, 0], mm_front[:, 1], "ks", ms=4, label="Martin & Moyce 1952")
    a1.plot(exp_front[:, 0], exp_front[:, 1], "k^", ms=4, mfc="none",
            label="Koshizuka et al. 1995")
    a1.plot(mps_front[:, 0], mps_front[:, 1], "k:", lw=1,
            label="Koshizuka & Oka 1996 (MPS, numerical)")
    a2.plot(mm_height[:, 0], mm_height[:, 1], "ks", ms=4, label="Martin & Moyce 1952")
    # the lead: how much earlier in T each front reaches Z than Martin & Moyce's
    levels = np.linspace(1.2, 3.8, 27)
    mm_arrival = arrival(mm_front[:, 0], mm_front[:, 1], levels)
    a3.axhline(0.0, color="k", lw=0.8)
    a3.plot(levels, mm_arrival - arrival(mps_front[:, 0], mps_front[:, 1], levels), "k:",
            lw=1, label="Koshizuka & Oka 1996 (MPS, numerical)")
    for (variant, n, cfl), (T, Z, tau, Hh) in curves.items():
        ls = ":" if cfl is not None else ("-" if variant == "implicit" else "--")
        lab = f"{variant}, L/l0 = {n}" + ("" if cfl is None else f", cfl = {cfl:g}")
        a1.plot(T, Z, ls, label=lab)
        a2.plot(tau, Hh, ls, label=lab)
        a3.plot(levels, mm_arrival - arrival(T, Z, levels), ls, label=lab)
    a1.set_xlim(0, 3.2)
    a1.set_ylim(1, 4.2)
    a1.set_xlabel("T = t sqrt(2g/a)")
    a1.set_ylabel("Z = z/a")
    a2.set_xlim(0, 3.2)
    a2.set_xlabel("tau = t sqrt(g/a)")
    a2.set_ylabel("H = eta / 2a")
    a3.set_xlim(1.2, 3.8)
    a3.set_xlabel("Z = z/a")
    a3.set_ylabel("T(Martin & Moyce) - T(run) at the same Z")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    a3.legend(fontsize=7)
    a1.set_title("surge front")
    a2.set_title("residual column height")
    a3.set_title("front lead over Martin & Moyce (no shift)")
    fig.tight_layout()
    fig.savefig(out / "dam_break_front_height.png", dpi=110)
    plt.close(fig)
