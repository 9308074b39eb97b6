"""Benchmark the MPS step: particle-steps per second and the time of each phase.

Run by hand (never a timed test):

    python benchmarks/bench.py [--case NAME ...] [--variant implicit|weakly_compressible]
                               [--steps N] [--json FILE]

Cases are fixed and deterministic (lattice initial conditions, no randomness): dam breaks
of the Koshizuka & Oka geometry (column 0.146 x 0.292 m, tank 0.584 m) at spacings chosen
for about 10k, 40k and 160k particles (fluid + wall + dummy). The first steps (compilation
and the start of the collapse) are run untimed; the compile time of the first step is
reported separately. Wall time per simulated second is measured over the timed steps
only (early in the collapse, where the implicit step is still at ``dt_max``); whole-run
figures come from ``mpsimplicit compare``.
"""
from __future__ import annotations

import argparse
import json
import resource
import sys
import time

CASES = {
    "dam-break-10k": dict(case="dam-break", l0=0.146 / 62),
    "dam-break-40k": dict(case="dam-break", l0=0.146 / 135),
    "dam-break-160k": dict(case="dam-break", l0=0.146 / 275),
}


def run(name: str, variant: str, steps: int, warmup: int) -> dict:
    from mpsimplicit import cases

    spec = dict(CASES[name])
    case = spec.pop("case")
    model, config = cases.build(case, pressure=variant, **spec)
    t0 = time.perf_counter()
    model.step(model.time_step())
    first = time.perf_counter() - t0
    for _ in range(warmup - 1):
        model.step(model.time_step())
    model.timers.clear()
    builds0 = model.neighbors.builds
    its = []
    simulated = 0.0
    t0 = time.perf_counter()
    for _ in range(steps):
        dt = model.time_step()
        info = model.step(dt)
        simulated += dt
        its.append(info.solve.iterations)
    wall = time.perf_counter() - t0
    n = model.state.n
    return {
        "case": name, "variant": variant, "n_particles": n,
        "n_fluid": int((model.state.kind == 0).sum()), "steps": steps, "wall_s": wall,
        "ms_per_step": 1000 * wall / steps, "particle_steps_per_s": n * steps / wall,
        "mean_dt_s": simulated / steps, "wall_s_per_simulated_s": wall / simulated,
        "phases_s": dict(sorted(model.timers.items())),
        "cg_iterations_per_step": sum(its) / len(its),
        "neighbor_rebuilds": model.neighbors.builds - builds0,
        "first_step_s_incl_compile": first,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", action="append", choices=sorted(CASES),
                    help="case(s) to run (default: all)")
    ap.add_argument("--variant", action="append",
                    choices=("implicit", "weakly_compressible"),
                    help="pressure model(s) (default: both)")
    ap.add_argument("--steps", type=int, default=20, help="timed steps per case")
    ap.add_argument("--warmup", type=int, default=5, help="untimed steps first")
    ap.add_argument("--json", help="write the rows to this file")
    args = ap.parse_args(argv)
    rows = []
    for name in args.case or list(CASES):
        for variant in args.variant or ("implicit", "weakly_compressible"):
            r = run(name, variant, args.steps, args.warmup)
            rows.append(r)
            phases = ", ".join(f"{k} {1000 * v / r['steps']:.1f}"
                               for k, v in r["phases_s"].items())
            print(f"{name} [{variant}]: {r['n_particles']} particles, {r['ms_per_step']:.1f} "
                  f"ms/step, {r['particle_steps_per_s']:.3g} particle-steps/s, "
                  f"dt {r['mean_dt_s']:.2e} s, {r['wall_s_per_simulated_s']:.3g} s wall per "
                  f"simulated s, CG "
                  f"{r['cg_iterations_per_step']:.1f} it/step, {r['neighbor_rebuilds']} "
                  f"neighbour builds, first step {r['first_step_s_incl_compile']:.1f} s, "
                  f"peak RSS {r['peak_rss_mb']:.0f} MB\n  phases (ms/step): {phases}",
                  flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
