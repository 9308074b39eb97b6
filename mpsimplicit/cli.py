"""Command line: ``mpsimplicit list``, ``mpsimplicit run CASE --out DIR [--set k=v ...]``,
``mpsimplicit compare CASE --out DIR [--set k=v ...]``."""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        print(f"mpsimplicit: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def _parser():
    p = _Parser(prog="mpsimplicit", description="MPS simulation of free-surface flows")
    sub = p.add_subparsers(dest="command", required=True)
    ls = sub.add_parser("list", help="list the cases and their parameters")
    ls.add_argument("case", nargs="?", help="show the parameters of one case")
    r = sub.add_parser("run", help="run a case")
    r.add_argument("case", help="case name (see `mpsimplicit list`)")
    r.add_argument("--out", required=True, help="output folder (created)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a parameter, e.g. --set l0=0.004 --set t_end=1.0")
    r.add_argument("--quiet", action="store_true", help="no progress lines")
    c = sub.add_parser("compare", help="run the implicit and weakly compressible models on "
                       "one case and report accuracy, noise and cost side by side")
    c.add_argument("case", help="case name (hydrostatic or dam-break)")
    c.add_argument("--out", required=True, help="output folder (created)")
    c.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a parameter for both runs")
    c.add_argument("--quiet", action="store_true", help="no progress lines")
    return p


def _list(case):
    from .cases import CASES, get_case, summary
    from .parameters import SOLVER

    if case is None:
        for name in sorted(CASES):
            print(f"{name:14s} {summary(name)}")
        print("\n`mpsimplicit list CASE` shows a case's parameters.")
        return
    mod = get_case(case)
    print(summary(case))
    defaults = {p.name: p.default for p in SOLVER + mod.PARAMETERS}
    defaults.update(mod.DEFAULTS)
    for p in mod.PARAMETERS + SOLVER:
        print(f"  {p.name:20s} = {defaults[p.name]!s:22s} [{p.unit}] {p.meaning}; "
              f"{p.allowed()}")


def _run(args):
    from . import cases
    from .parameters import parse_assignments
    from .simulation import Simulation

    overrides = parse_assignments(args.set)
    model, config = cases.build(args.case, **overrides)
    out = Path(args.out)
    path = out / f"{args.case}.h5"
    n = model.state.n
    print(f"{args.case}: {n} particles ({int((model.state.kind == 0).sum())} fluid), "
          f"l0 = {config['l0']:g} m, t_end = {config['t_end']:g} s -> {path}",
          file=sys.stderr)
    t0 = time.perf_counter()
    sim = Simulation(model, config["t_end"], config["output_interval"], path=path,
                     case=args.case, config=config, progress=not args.quiet).run()
    wall = time.perf_counter() - t0
    its = [h.solve.iterations for h in sim.history]
    summary = {"case": args.case, "file": str(path), "steps": sim.steps,
               "simulated_time_s": sim.time, "wall_time_s": wall,
               "mean_cg_iterations": sum(its) / max(len(its), 1),
               "unconverged_solves": sim.unconverged, "particles_removed": model.removed}
    try:
        from .io import read

        summary["compare"] = {k: v for k, v in cases.get_case(args.case).compare(
            read(path)).items() if not isinstance(v, list)}
    except Exception as err:  # comparison is a convenience; the run itself succeeded
        summary["compare_error"] = str(err)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(json.dumps(summary, indent=2))


def _compare(args):
    from .cases import get_case
    from .compare import compare_variants
    from .parameters import ConfigError, parse_assignments

    overrides = parse_assignments(args.set)
    get_case(args.case)
    if "pressure" in overrides:
        raise ConfigError("compare runs both pressure models; do not --set pressure")
    rep = compare_variants(args.case, args.out, progress=not args.quiet, **overrides)
    for v, m in rep["variants"].items():
        keys = [k for k in m if not isinstance(m[k], list) and k != "file"]
        print(f"{v}: " + ", ".join(f"{k} = {m[k]:.4g}" if isinstance(m[k], float)
                                   else f"{k} = {m[k]}" for k in keys))
    print(f"report: {Path(args.out) / 'report.md'}")


def main(argv=None):
    from .model import BlowUpError
    from .parameters import ConfigError

    args = _parser().parse_args(argv)
    try:
        if args.command == "list":
            _list(args.case)
        elif args.command == "run":
            _run(args)
        elif args.command == "compare":
            _compare(args)
    except ConfigError as err:
        print(f"mpsimplicit: error: {err}", file=sys.stderr)
        return 2
    except BlowUpError as err:
        print(f"mpsimplicit: {err} (frames so far are in the output file)", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("mpsimplicit: interrupted; frames so far are in the output file",
              file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
