"""Benchmark the MPS step: particle-steps per second and the time of each phase.

Run by hand (never a timed test):

    python benchmarks/bench.py [--case NAME ...] [--variant implicit|weakly_compressible]
                               [--steps N] [--json FILE] [--time-to-solution T]
                               [--cold-cache] [--set KEY=VALUE ...]

Cases are fixed and deterministic (lattice initial conditions, no randomness):

- ``dam-break-10k``, ``-40k``, ``-160k``: the Koshizuka & Oka geometry (column 0.146 x
  0.292 m, tank 0.584 m) at spacings giving about 10k, 40k and 160k particles (fluid + wall
  + dummy);
- ``flume-seed``: the seed thesis's flagship run, flume 7.31 m on a 0.93% slope, column
  3.37 x 0.25 m, ``l0 = 0.005 m`` (about 40k particles);
- ``seed-channel``: the seed's Ch. 4 open channel (3.6 m, 0.242 m deep at 0.206 m/s,
  water, a level outlet) at ``l0 = 0.005 m``, about 38k particles: the seed ran it for
  500 s of flow (6 days there); ``--time-to-solution 20`` measures 20 s and the row
  projects the 500 s;
- ``peer-dam-break``: PySPH's 2D dam break (column 1 m x 2 m, tank 4 m wide and 4 m high,
  ``l0 = 0.015 m``), the geometry the peers were timed on.

Step mode (default): ``--warmup`` untimed steps (compilation and the start of the
collapse), then ``--steps`` timed ones. These steps are early in the flow, on particles
still near their initial lattice; ``--restart CHECKPOINT`` times steps of a checkpoint's
model instead, late in a flow (on the flume at t = 2 s a step took 1.45x the 40k dam
break's per particle, docs/performance.md). Time-to-solution mode (``--time-to-solution T``):
the case runs as a user runs it (``Simulation`` writing its output frames, log and
checkpoint to a temporary directory) to simulated time ``T``; compilation is done first
(two steps of the same case at a 4x coarser spacing, timed and reported apart). Dam breaks then report their surge front
against Martin & Moyce (T <= 3) and the flume its surface profile against Ritter/Chanson at
``t' = 3.13``, with the validation suite's thresholds.

Each row has the particle count, steps, wall time, particle-steps per second, the time of
each phase (neighbour search, explicit terms, free surface, PPE assembly, AMG setup, CG
solve, correction, boundaries, output), CG iterations per step, AMG hierarchy builds,
neighbour-list builds, the first step's time (with compilation) and peak memory.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

# benchmark the checkout this script belongs to, not whatever copy is installed: a
# non-editable install (``pip install .``, as CI does) otherwise shadows the source tree
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

CASES = {
    "dam-break-10k": dict(case="dam-break", l0=0.146 / 62),
    "dam-break-40k": dict(case="dam-break", l0=0.146 / 135),
    "dam-break-160k": dict(case="dam-break", l0=0.146 / 275),
    "flume-seed": dict(case="flume", l0=0.005),
    "custom-disc": dict(case="custom", l0=0.0025),
    # the seed's Ch. 4 channel at its Run 4 spacing (37,776 particles there), the flow it
    # ran for 500 s: 3.6 m, 0.242 m deep at 0.206 m/s, water, tailwater held at the end
    "seed-channel": dict(case="open_channel", length=3.6, inflow_depth=0.242,
                         inflow_velocity=0.206, outlet_depth=0.242, nu=1e-6, slope=0.0,
                         l0=0.005, dt_max=0.02, viscous_integration="explicit"),
    "peer-dam-break": dict(case="dam-break", l0=0.015, column_width=1.0, column_height=2.0,
                           tank_width=4.0, tank_height=4.0),
}
DEFAULT_CASES = ("dam-break-10k", "dam-break-40k", "dam-break-160k")


def _amg_builds(model) -> int:
    """AMG hierarchies built so far (0 for a pressure model without a linear solver)."""
    return 0 if model.solver is None else model.solver.rebuilds


def _row(name, variant, model, steps, wall, simulated, cg_per_step, builds, amg, first):
    n = model.state.n
    return {
        "case": name, "variant": variant, "n_particles": n,
        "n_fluid": int((model.state.kind == 0).sum()), "steps": steps, "wall_s": wall,
        "ms_per_step": 1000 * wall / steps, "particle_steps_per_s": n * steps / wall,
        "mean_dt_s": simulated / steps, "simulated_s": simulated,
        "wall_s_per_simulated_s": wall / simulated,
        "phases_s": dict(sorted(model.timers.items())),
        "cg_iterations_per_step": cg_per_step,
        "cg_rtol": None if model.solver is None else model.solver.rtol,
        "amg_builds": amg, "neighbor_builds": builds,
        "first_step_s_incl_compile": first,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def run_steps(name: str, variant: str, steps: int, warmup: int, overrides=None,
              restart=None) -> dict:
    from mpsimplicit import cases

    if restart is not None:       # the model of a checkpoint, as it was (variant included)
        from mpsimplicit.simulation import Simulation

        model = Simulation.restart(restart).model
    else:
        spec = {**CASES[name], **(overrides or {})}
        case = spec.pop("case")
        model, _ = cases.build(case, pressure=variant, **spec)
    t0 = time.perf_counter()
    model.step(model.time_step())
    first = time.perf_counter() - t0
    for _ in range(warmup - 1):
        model.step(model.time_step())
    model.timers.clear()
    builds0, amg0 = model.neighbors.builds, _amg_builds(model)
    its = []
    simulated = 0.0
    t0 = time.perf_counter()
    for _ in range(steps):
        dt = model.time_step()
        info = model.step(dt)
        simulated += dt
        its.append(info.solve.iterations)
    wall = time.perf_counter() - t0
    return _row(name, variant, model, steps, wall, simulated, sum(its) / max(len(its), 1),
                model.neighbors.builds - builds0, _amg_builds(model) - amg0, first)


def run_to(name: str, variant: str, t_end: float, overrides=None) -> dict:
    """Run ``name`` to simulated time ``t_end`` with output, as a user would."""
    import mpsimplicit
    from mpsimplicit import cases
    from mpsimplicit.simulation import Simulation

    spec = {**CASES[name], **(overrides or {})}
    case = spec.pop("case")
    model, config = cases.build(case, pressure=variant, t_end=t_end, **spec)
    # compile first: two steps of the same case at a 4x coarser spacing
    warm, _ = cases.build(case, pressure=variant, **{**spec, "l0": 4 * float(spec["l0"])})
    t0 = time.perf_counter()
    for _ in range(2):
        warm.step(warm.time_step())
    first = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{case}.h5"
        sim = Simulation(model, t_end, config["output_interval"], path=path, case=case,
                         config=config, progress="lines", progress_every=30.0)
        t0 = time.perf_counter()
        sim.run()
        wall = time.perf_counter() - t0
        row = _row(name, variant, model, sim.steps, wall, sim.time, sim.mean_cg_iterations,
                   model.neighbors.builds, _amg_builds(model), first)
        row["time_to_solution_s"] = t_end
        row["unconverged_solves"] = sim.unconverged
        res = mpsimplicit.read(path)
        row.update(accuracy(case, res))
        row.update(_time_steps(model, res.diagnostics["dt"]))
    return row


def _time_steps(model, dt) -> dict:
    """The time step along the run and which limit set it at the end."""
    import numpy as np

    limits = {k: float(v) for k, v in model.time_step_limits().items()}
    return {"dt_min_s": float(dt.min()), "dt_median_s": float(np.median(dt)),
            "dt_max_s": float(dt.max()),
            "steps_at_dt_max_share": float(np.mean(
                dt >= model.time_options.dt_max * (1 - 1e-9))),
            "dt_limits_at_end_s": limits, "dt_set_by_at_end": min(limits, key=limits.get)}


def accuracy(case: str, res) -> dict:
    """The validation metric the case has (same measure and threshold as ``validation/``)."""
    import numpy as np

    if case == "dam-break":
        from mpsimplicit.cases.dam_break import front_lead, front_series, load_reference

        T, Z = front_series(res)
        ref = load_reference("martin_moyce_1952_n2_2_front.csv")
        sel = ref[:, 0] <= min(3.0, T.max())
        sim = np.interp(ref[sel, 0], T, Z)
        err = float(np.sqrt(np.sum((sim - ref[sel, 1]) ** 2) / np.sum(ref[sel, 1] ** 2)))
        row = {"front_rrmse_martin_moyce": err, "front_threshold": 0.10,
               "front_T_max": float(min(3.0, T.max()))}
        try:        # the shift-free measures of validation/dam_break.py, where they apply
            fl = front_lead(T, Z, ref)
            row["front_speed_ratio_martin_moyce"] = fl["speed_ratio"]
            row["front_lead_T_martin_moyce"] = fl["lead"]
        except ValueError:          # a run too short to reach the positions
            pass
        return row
    if case == "flume":
        from mpsimplicit.cases import flume

        if res.times[-1] < 3.13 * np.sqrt(0.25 / 9.81):
            return {}
        m = flume.compare(res)
        return {"surface_rrmse_ritter_chanson": m["rrmse"], "surface_threshold": 0.08}
    return {}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", action="append", choices=sorted(CASES),
                    help=f"case(s) to run (default: {', '.join(DEFAULT_CASES)})")
    ap.add_argument("--variant", action="append",
                    choices=("implicit", "weakly_compressible"),
                    help="pressure model(s) (default: both)")
    ap.add_argument("--steps", type=int, default=20, help="timed steps per case")
    ap.add_argument("--warmup", type=int, default=5, help="untimed steps first")
    ap.add_argument("--time-to-solution", type=float, metavar="T",
                    help="run each case to simulated time T s (with output) instead")
    ap.add_argument("--cold-cache", action="store_true",
                    help="compile into an empty Numba cache (measures compile time)")
    ap.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                    help="change a case parameter (e.g. --set turbulence=sps)")
    ap.add_argument("--restart", metavar="CHECKPOINT",
                    help="step mode from this checkpoint, the model as it was (a run "
                         "writes OUT/CASE.checkpoint.h5 at its end: `mpsimplicit run flume "
                         "--set l0=0.005 --set t_end=2 --out OUT`): steps late in a flow, "
                         "on particles long off their initial lattice")
    ap.add_argument("--json", help="write the rows to this file")
    args = ap.parse_args(argv)
    if args.restart and (args.time_to_solution or args.set or args.cold_cache):
        ap.error("--restart times steps of the checkpoint's model as it is: it takes no "
                 "--time-to-solution, --set or --cold-cache")
    if args.cold_cache:        # before Numba is imported: it reads the variable then
        os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="numba-cold-")
    from mpsimplicit.parameters import parse_assignments

    overrides = parse_assignments(args.set)
    rows = []
    if args.restart:
        from mpsimplicit.io.checkpoint import read_checkpoint

        ck = read_checkpoint(args.restart)
        label = f"{ck.case} from t = {ck.time:.3g} s"
        variant = ck.config.get("pressure", "implicit")
        jobs = [(label, variant)]
    else:
        jobs = [(n, v) for n in args.case or DEFAULT_CASES
                for v in args.variant or ("implicit", "weakly_compressible")]
    for name, variant in jobs:
        if args.restart:
            r = run_steps(name, variant, args.steps, args.warmup, restart=args.restart)
        elif args.time_to_solution:
            r = run_to(name, variant, args.time_to_solution, overrides)
        else:
            r = run_steps(name, variant, args.steps, args.warmup, overrides)
        r["overrides"] = overrides
        rows.append(r)
        phases = ", ".join(f"{k} {1000 * v / r['steps']:.1f}"
                           for k, v in r["phases_s"].items())
        extra = "".join(f", {k} {r[k]:.4g}" for k in
                        ("front_rrmse_martin_moyce", "front_speed_ratio_martin_moyce",
                         "front_lead_T_martin_moyce", "surface_rrmse_ritter_chanson")
                        if k in r)
        print(f"{name} [{variant}]: {r['n_particles']} particles, {r['steps']} steps, "
              f"{r['wall_s']:.1f} s wall, {r['ms_per_step']:.1f} ms/step, "
              f"{r['particle_steps_per_s']:.3g} particle-steps/s, "
              f"dt {r['mean_dt_s']:.2e} s, {r['wall_s_per_simulated_s']:.3g} s wall per "
              f"simulated s, CG {r['cg_iterations_per_step']:.1f} it/step, "
              f"{r['amg_builds']} AMG builds, {r['neighbor_builds']} neighbour builds, "
              f"first step {r['first_step_s_incl_compile']:.1f} s, "
              f"peak RSS {r['peak_rss_mb']:.0f} MB{extra}\n  phases (ms/step): {phases}",
              flush=True)
        if "dt_set_by_at_end" in r:
            print(f"  dt {r['dt_min_s']:.3g}..{r['dt_max_s']:.3g} s (median "
                  f"{r['dt_median_s']:.3g}); at the end set by {r['dt_set_by_at_end']} "
                  f"({', '.join(f'{k} {v:.3g}' for k, v in r['dt_limits_at_end_s'].items())}"
                  f"); 500 s of flow would take "
                  f"{500 * r['wall_s_per_simulated_s'] / 3600:.1f} h", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
