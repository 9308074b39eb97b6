"""Cost of one output frame along a run: wall time and bytes written (``wchar``, Linux) for
a 40,000-particle frame after 100 diagnostic rows and 100 probe samples, at frames 10, 200
and 500. ``--old DIR`` measures another checkout's writer too, back to back:

    git worktree add /tmp/old <commit>
    python benchmarks/writer_cost.py --old /tmp/old
"""
from __future__ import annotations

import argparse
import importlib
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

AT = (10, 200, 500)


def _written() -> int:
    with open("/proc/self/io") as fh:
        return next(int(ln.split()[1]) for ln in fh if ln.startswith("wchar"))


class _Probes:
    """Two pressure probes and a level gauge."""
    pressure_points = np.array([[0.1, 0.1], [0.2, 0.1]])
    gauge_points = np.array([[0.3]])
    radius, front_gauge = 0.02, "none"

    class sensors:
        specs = []

    class loads:
        specs = []


def measure(root: str) -> dict:
    """{frame: (seconds, bytes)} for the writer of the checkout at ``root``."""
    for k in [m for m in sys.modules if m.startswith("mpsimplicit")]:
        del sys.modules[k]
    sys.path.insert(0, root)
    try:
        io = importlib.import_module("mpsimplicit.io")
        state = importlib.import_module("mpsimplicit.particles").fluid_block([2.0, 0.5], 0.005)
    finally:
        sys.path.pop(0)
    out = Path(tempfile.mkdtemp(prefix="writer-cost-"))
    w = io.HDF5Writer(out / "r.h5", {}, "model", 2, "bench", probes=_Probes())
    res, step = {}, 0
    for f in range(1, max(AT) + 1):
        for _ in range(100):
            step += 1
            w.log(time=step, dt=1.0, cg_iterations=3, cg_residual=0.0, cg_converged=1,
                  n_unknowns=1, n_surface=0, n_particles=1, removed=0)
            w.probe(step, np.zeros(2), np.zeros(1))
        b0, t0 = _written(), time.perf_counter()
        w.frame(step, float(step), state)
        if f in AT:
            res[f] = (time.perf_counter() - t0, _written() - b0)
    w.close()
    return state.n, res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", help="another checkout, measured first")
    args = ap.parse_args(argv)
    roots = ([("old", args.old)] if args.old else []) + [
        ("this", str(Path(__file__).resolve().parents[1]))]
    for name, root in roots:
        n, res = measure(root)
        cells = ", ".join(f"frame {k}: {1e3 * t:.1f} ms {b / 1e6:.2f} MB"
                          for k, (t, b) in res.items())
        print(f"{name} ({root}), {n} particles: {cells}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
