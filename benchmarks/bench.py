"""Benchmark the MPS step: particle-steps per second and the time of each phase.

Run by hand (never a timed test):

    python benchmarks/bench.py [--case NAME ...] [--steps N] [--json FILE]

Cases are fixed and deterministic (lattice initial conditions, no randomness): dam breaks
of the Koshizuka & Oka geometry (column 0.146 x 0.292 m, tank 0.584 m) at spacings chosen
for about 10k, 40k and 160k particles (fluid + wall + dummy). The first steps (compilation
and the start of the collapse) are run untimed; the compile time of the first step is
reported separately.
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


def run(name: str, steps: int, warmup: int) -> dict:
    from mpsimplicit import cases

    spec = dict(CASES[name])
    case = spec.pop("case")
    model, config = cases.build(case, **spec)
    t0 = time.perf_counter()
    model.step(model.time_step())
    first = time.perf_counter() - t0
    for _ in range(warmup - 1):
        model.step(model.time_step())
    model.timers.clear()
    builds0 = model.neighbors.builds
    its = []
    t0 = time.perf_counter()
    for _ in range(steps):
        info = model.step(model.time_step())
        its.append(info.solve.iterations)
    wall = time.perf_counter() - t0
    n = model.state.n
    return {
        "case": name, "variant": "implicit", "n_particles": n,
        "n_fluid": int((model.state.kind == 0).sum()), "steps": steps, "wall_s": wall,
        "ms_per_step": 1000 * wall / steps, "particle_steps_per_s": n * steps / wall,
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
    ap.add_argument("--steps", type=int, default=20, help="timed steps per case")
    ap.add_argument("--warmup", type=int, default=5, help="untimed steps first")
    ap.add_argument("--json", help="write the rows to this file")
    args = ap.parse_args(argv)
    rows = []
    for name in args.case or list(CASES):
        r = run(name, args.steps, args.warmup)
        rows.append(r)
        phases = ", ".join(f"{k} {1000 * v / r['steps']:.1f}" for k, v in r["phases_s"].items())
        print(f"{name}: {r['n_particles']} particles, {r['ms_per_step']:.1f} ms/step, "
              f"{r['particle_steps_per_s']:.3g} particle-steps/s, CG "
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
