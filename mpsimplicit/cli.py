"""Command line.

``mpsimplicit list [CASE]``, ``init CASE > case.toml``, ``check CASE|FILE``,
``run CASE|FILE [--out DIR] [--set k=v ...]``, ``run --restart CHECKPOINT``,
``compare CASE --out DIR``, ``probes OUT.h5 --csv DIR``, ``plot OUT.h5 --time T --field F``,
``animate OUT.h5``. Configuration errors exit with status 2 and a one-line message, a
blow-up with 3, an interrupted run (checkpoint written) with 130.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from . import cases
from .casefile import load, template
from .cases import CASES, get_case, summary
from .compare import compare_variants
from .errors import BlowUpError
from .io import open_output, read
from .options import SOLVER
from .parameters import ConfigError, parse_assignments
from .particles import KIND_NAMES
from .plotting import animate, preview, snapshot
from .probes import Probes, impulse_table, noise_table, write_csv
from .simulation import RunInterrupted, Simulation


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        print(f"mpsimplicit: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def _probes_parser(sub):
    pr = sub.add_parser("probes", help="export the probe and gauge samples of an output "
                        "file to CSV")
    pr.add_argument("file", help="output file (.h5)")
    pr.add_argument("--csv", metavar="DIR", help="folder for the CSV files")
    pr.add_argument("--noise", action="store_true",
                    help="print each pressure probe's and sensor's noise: step noise and "
                    "moving-average residual (mpsimplicit.noise)")
    pr.add_argument("--from", dest="t_from", type=float, metavar="T",
                    help="--noise, --impulse: from this time [s] (default: the start)")
    pr.add_argument("--to", dest="t_to", type=float, metavar="T",
                    help="--noise, --impulse: to this time [s] (default: the end)")
    pr.add_argument("--window", type=float, default=0.05, metavar="S",
                    help="--noise: moving-average window [s] (default 0.05)")
    pr.add_argument("--impulse", action="store_true",
                    help="print each wall load's impulse (the force integrated over "
                    "--from to --to)")


def _parser():
    p = _Parser(prog="mpsimplicit", description="MPS simulation of free-surface flows")
    sub = p.add_subparsers(dest="command", required=True)
    ls = sub.add_parser("list", help="list the cases and their parameters")
    ls.add_argument("case", nargs="?", help="show the parameters of one case")
    i = sub.add_parser("init", help="print a commented case file (TOML) of a case: "
                       "mpsimplicit init dam-break > case.toml")
    i.add_argument("case", help="case name (see `mpsimplicit list`)")
    ck = sub.add_parser("check", help="validate a case (name or case file) and build its "
                        "particles without running")
    ck.add_argument("case", help="case name or case file (.toml)")
    ck.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ck.add_argument("--preview", metavar="PNG",
                    help="also draw the initial particles, probes, gauges and wall-load "
                    "groups to this PNG (a 3D case: its x-z slice through the middle)")
    r = sub.add_parser("run", help="run a case (by name or from a case file), or continue "
                       "one with --restart")
    r.add_argument("case", nargs="?", help="case name (see `mpsimplicit list`) or case file "
                   "(.toml, see `mpsimplicit init`)")
    r.add_argument("--out", help="output folder (created; default: results)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a parameter, e.g. --set l0=0.004 --set t_end=1.0")
    r.add_argument("--restart", metavar="CHECKPOINT",
                   help="continue the run of this checkpoint (NAME.checkpoint.h5 beside "
                   "the output); --set may change t_end and the output intervals")
    r.add_argument("--quiet", action="store_true", help="no progress display")
    r.add_argument("--verbose", action="store_true", help="one progress line per step")
    c = sub.add_parser("compare", help="run the implicit and weakly compressible models on "
                       "one case and report accuracy, noise and cost side by side")
    c.add_argument("case", help="case name (hydrostatic or dam-break)")
    c.add_argument("--out", required=True, help="output folder (created)")
    c.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a parameter for both runs")
    c.add_argument("--quiet", action="store_true", help="no progress lines")
    _probes_parser(sub)
    pl = sub.add_parser("plot", help="PNG snapshot of an output file coloured by a field")
    pl.add_argument("file", help="output file (.h5)")
    pl.add_argument("--time", type=float, help="time [s] (nearest frame; default: last)")
    pl.add_argument("--field", default="pressure",
                    help="pressure, speed, ux, uy, uz, kind, id or a model field")
    pl.add_argument("--out", help="PNG file (default: beside the output file)")
    pl.add_argument("--vmin", type=float)
    pl.add_argument("--vmax", type=float)
    an = sub.add_parser("animate", help="animated GIF (or MP4 with ffmpeg) of every frame")
    an.add_argument("file", help="output file (.h5)")
    an.add_argument("--field", default="pressure")
    an.add_argument("--out", help="file ending in .gif or .mp4 (default: GIF beside input)")
    an.add_argument("--fps", type=int, default=10)
    an.add_argument("--vmin", type=float)
    an.add_argument("--vmax", type=float)
    return p


def _resolve(spec: str, sets) -> tuple[str, dict]:
    """Case name or case file + --set overrides -> (case name, overrides)."""
    overrides = parse_assignments(sets)
    if spec.endswith(".toml") or Path(spec).is_file():
        name, from_file = load(spec)
        return name, {**from_file, **overrides}
    return spec, overrides


def _list(case):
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
    mode = "verbose" if args.verbose else (False if args.quiet else True)
    if args.restart:
        if args.case:
            raise ConfigError("give either a case or --restart CHECKPOINT, not both")
        sim = Simulation.restart(args.restart, progress=mode, **parse_assignments(args.set))
        name, config, model = sim.case, sim.config, sim.model
        print(f"{name}: continuing from step {sim.steps}, t = {sim.time:.6g} s to "
              f"t_end = {sim.t_end:g} s -> {sim.path}", file=sys.stderr)
    else:
        if not args.case:
            raise ConfigError("give a case name or case file (see `mpsimplicit list`), or "
                              "--restart CHECKPOINT")
        name, overrides = _resolve(args.case, args.set)
        model, config = cases.build(name, **overrides)
        out = Path(args.out or "results")
        sim = Simulation(model, config["t_end"], config["output_interval"],
                         path=out / f"{name}.h5", case=name, config=config, progress=mode)
        n = model.state.n
        print(f"{name}: {n} particles ({int((model.state.kind == 0).sum())} fluid), "
              f"l0 = {config['l0']:g} m, t_end = {config['t_end']:g} s -> {sim.path}",
              file=sys.stderr)
    path = sim.path
    t0 = time.perf_counter()
    sim.run()
    wall = time.perf_counter() - t0
    report = {"case": name, "file": str(path), "xdmf": str(path.with_suffix(".xdmf")),
              "checkpoint": str(sim.checkpoint_path), "log": str(sim.log_path),
              "steps": sim.steps, "simulated_time_s": sim.time, "wall_time_s": wall,
              "mean_cg_iterations": sim.mean_cg_iterations,
              "unconverged_solves": sim.unconverged, **model.boundaries.counters()}
    try:
        # numbers and records (an open channel's sections), not the series behind them
        report["compare"] = {k: v for k, v in cases.get_case(name).compare(
            read(path)).items() if not isinstance(v, list)
            or (v and all(isinstance(e, dict) for e in v))}
    except Exception as err:  # comparison is a convenience; the run itself succeeded
        report["compare_error"] = str(err)
    (path.parent / "summary.json").write_text(json.dumps(report, indent=2))
    print(json.dumps(report, indent=2))


def _check(args):
    name, overrides = _resolve(args.case, args.set)
    model, config = cases.build(name, **overrides)
    Probes.from_config(config, model.state.dim, model.state)
    kinds = ", ".join(f"{int((model.state.kind == k).sum()):,} {n}"
                      for k, n in KIND_NAMES.items())
    print(f"{name}: valid; {model.state.n:,} particles ({kinds}), l0 = {config['l0']:g} m, "
          f"t_end = {config['t_end']:g} s")
    for region, n in getattr(model, "regions", {}).items():
        print(f"  {region}: {n:,} particles")
    if args.preview:
        print(f"preview: {preview(model.state, config, args.preview, title=name)}")


def _probes(args):
    if not (args.csv or args.noise or args.impulse):
        raise ConfigError("probes: say what to do: --csv DIR, --noise and/or --impulse")
    results = open_output(args.file)
    if args.csv:
        for path in write_csv(results, args.csv):
            print(path)
    if args.noise:
        for line in noise_table(results, args.t_from, args.t_to, args.window):
            print(line)
    if args.impulse:
        for line in impulse_table(results, args.t_from, args.t_to):
            print(line)


def _compare(args):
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
    args = _parser().parse_args(argv)
    try:
        if args.command == "list":
            _list(args.case)
        elif args.command == "run":
            _run(args)
        elif args.command == "compare":
            _compare(args)
        elif args.command == "init":
            print(template(args.case), end="")
        elif args.command == "check":
            _check(args)
        elif args.command == "probes":
            _probes(args)
        elif args.command == "plot":
            print(snapshot(args.file, args.out, args.time, args.field, args.vmin, args.vmax))
        elif args.command == "animate":
            print(animate(args.file, args.out, args.field, args.fps, args.vmin, args.vmax))
    except ConfigError as err:
        print(f"mpsimplicit: error: {err}", file=sys.stderr)
        return 2
    except BlowUpError as err:
        print(f"mpsimplicit: {err} (frames so far are in the output file)", file=sys.stderr)
        return 3
    except RunInterrupted as err:
        print(f"mpsimplicit: stopped by {err}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("mpsimplicit: interrupted; frames so far are in the output file",
              file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
