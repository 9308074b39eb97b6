"""Speed A/B of an older checkout against this one, in one process, step by step.

    python benchmarks/ab_speed.py --old /path/to/old/checkout [--case dam-break-40k]
                                  [--steps 40] [--warmup 5]

This machine's speed drifts by up to 2x between hours and by 20% within minutes, so two
benchmark runs one after the other can differ more than the change being measured. Here
the old package is imported beside this one (a copy of ``OLD/mpsimplicit`` under the
name ``mps_old``; the package uses relative imports only), both build the same case, and
their steps alternate (old, new, then new, old, ...): each pair of steps sees the same
machine. Per phase it prints the mean time a step of each and the ratio new / old of the
sums and the median of the paired ratios. It also says whether both ended on the same
particle positions, and exits with status 1 if not (expected when the newer code changes
the numbers on purpose).

The copy keeps the sources' modification times, so its Numba cache (in the copy) stays
valid from run to run; the first run compiles the old package.
"""
from __future__ import annotations

import argparse
import hashlib
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))


def import_old(checkout: Path):
    """The package of ``checkout`` imported as ``mps_old`` (from a copy beside the temp
    directory, reused from run to run)."""
    src = checkout.resolve() / "mpsimplicit"
    if not src.is_dir():
        raise SystemExit(f"ab_speed: {checkout} holds no mpsimplicit/ package")
    key = hashlib.sha1(str(src).encode()).hexdigest()[:12]
    root = Path(tempfile.gettempdir()) / f"mpsimplicit-ab-{key}"
    dest = root / "mps_old"
    if dest.exists():          # sources of an earlier copy out, its Numba cache kept
        for f in dest.rglob("*"):
            if f.is_file() and "__pycache__" not in f.parts:
                f.unlink()
    # copy2 keeps the modification times, which Numba's cache checks
    shutil.copytree(src, dest, dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("__pycache__"))
    sys.path.insert(0, str(root))
    import mps_old.cases

    return mps_old.cases


def main(argv=None) -> int:
    from bench import CASES

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--old", required=True, type=Path, help="the older checkout")
    ap.add_argument("--case", default="dam-break-40k", choices=sorted(CASES),
                    help="a case of bench.py")
    ap.add_argument("--steps", type=int, default=40, help="timed steps of each")
    ap.add_argument("--warmup", type=int, default=5, help="untimed steps of each first")
    args = ap.parse_args(argv)

    import numpy as np

    from mpsimplicit import cases as new_cases

    old_cases = import_old(args.old)
    spec = dict(CASES[args.case])
    case = spec.pop("case")
    models = {"old": old_cases.build(case, pressure="implicit", **spec)[0],
              "new": new_cases.build(case, pressure="implicit", **spec)[0]}
    for m in models.values():
        for _ in range(args.warmup):
            m.step(m.time_step())
    times: dict[str, dict[str, list[float]]] = {}
    for k in range(args.steps):
        for who in (("old", "new") if k % 2 == 0 else ("new", "old")):
            m = models[who]
            before = dict(m.timers)
            t0 = time.perf_counter()
            m.step(m.time_step())
            wall = time.perf_counter() - t0
            for phase, total in list(m.timers.items()) + [("step", None)]:
                v = wall if total is None else total - before.get(phase, 0.0)
                times.setdefault(phase, {}).setdefault(who, []).append(v)
    same = np.array_equal(models["old"].state.x, models["new"].state.x)
    print(f"{args.case}: {args.steps} steps each, alternating; same positions at the end: "
          f"{same}")
    print(f"{'phase':<14} {'old ms':>8} {'new ms':>8} {'sum new/old':>12} {'paired median':>14}")
    for phase in sorted(times, key=lambda p: (p == "step", p)):
        old, new = times[phase].get("old", []), times[phase].get("new", [])
        if len(old) != len(new) or not sum(old):
            print(f"{phase:<14} timed by one of the two only")
            continue
        paired = statistics.median(b / a for a, b in zip(old, new) if a > 0)
        print(f"{phase:<14} {1e3 * sum(old) / len(old):8.2f} {1e3 * sum(new) / len(new):8.2f} "
              f"{sum(new) / sum(old):12.3f} {paired:14.3f}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
