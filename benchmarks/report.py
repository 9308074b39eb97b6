"""Tables and plots for docs/performance.md from the JSON rows of ``bench.py``.

    python benchmarks/report.py ROWS.json [MORE.json ...] --out docs/

prints the Markdown tables (benchmark, phase breakdown, scaling fit) and writes
``performance_scaling.png`` (time per step against particle count, log-log, with the
fitted exponent of each pressure model) and ``performance_phases.png`` (phase breakdown
per case) into ``--out``.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

PHASES = ("neighbors", "explicit", "free_surface", "assembly", "amg_setup", "cg_solve",
          "equation_of_state", "correction", "boundaries", "output")
LABEL = {"implicit": "implicit", "weakly_compressible": "weakly compressible"}


def load(paths):
    rows = []
    for p in paths:
        rows.extend(json.loads(Path(p).read_text()))
    return rows


def scaling(rows, variant, prefix="dam-break-"):
    """(n, ms/step) of the dam-break series and the fitted exponent of ms ~ n^k."""
    sel = sorted((r["n_particles"], r["ms_per_step"]) for r in rows
                 if r["variant"] == variant and r["case"].startswith(prefix)
                 and "time_to_solution_s" not in r)
    if len(sel) < 2:
        return None
    n, ms = np.array(sel, dtype=float).T
    k, _ = np.polyfit(np.log(n), np.log(ms), 1)
    return n, ms, float(k)


def tables(rows) -> str:
    out = ["| case | variant | particles | steps | ms/step | particle-steps/s | CG it/step | "
           "AMG builds | neighbour builds | peak RSS MB |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        cg = f"{r['cg_iterations_per_step']:.1f}" if r["variant"] == "implicit" else "-"
        amg = str(r["amg_builds"]) if r["variant"] == "implicit" else "-"
        out.append(f"| {r['case']} | {LABEL[r['variant']]} | {r['n_particles']:,} | "
                   f"{r['steps']} | {r['ms_per_step']:.1f} | {r['particle_steps_per_s']:.3g} | "
                   f"{cg} | {amg} | {r['neighbor_builds']} | {r['peak_rss_mb']:.0f} |")
    out += ["", "Phases, ms per step:", "",
            "| case | variant | " + " | ".join(PHASES) + " |",
            "|---|---|" + "---|" * len(PHASES)]
    for r in rows:
        ph = r["phases_s"]
        out.append(f"| {r['case']} | {LABEL[r['variant']]} | " + " | ".join(
            f"{1000 * ph[p] / r['steps']:.1f}" if p in ph else "-" for p in PHASES) + " |")
    fits = [(v, scaling(rows, v)) for v in LABEL]
    fits = [(v, f) for v, f in fits if f is not None]
    if fits:
        out += [""] + [f"Cost per step grows as N^{f[2]:.2f} ({LABEL[v]}, dam breaks "
                       f"{int(f[0][0]):,} to {int(f[0][-1]):,} particles)." for v, f in fits]
    return "\n".join(out)


def plots(rows, out: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4))
    for v, marker in (("implicit", "o"), ("weakly_compressible", "s")):
        f = scaling(rows, v)
        if f is None:
            continue
        n, ms, k = f
        ax.loglog(n, ms, marker, label=f"{LABEL[v]}: N^{k:.2f}")
        c = np.polyfit(np.log(n), np.log(ms), 1)
        nn = np.geomspace(n.min(), n.max(), 50)
        ax.loglog(nn, np.exp(np.polyval(c, np.log(nn))), "k:", lw=0.8)
    ax.set_xlabel("particles N")
    ax.set_ylabel("wall time per step [ms]")
    ax.set_title("Dam break, 2 cores")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "performance_scaling.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(9, 4.5))
    labels, bottom = [], None
    steps = [r for r in rows if "time_to_solution_s" not in r]
    for r in steps:
        name = r["case"].replace("dam-break-", "dam ")
        labels.append(f"{name}\n{'implicit' if r['variant'] == 'implicit' else 'WC'}")
    bottom = np.zeros(len(steps))
    for p in PHASES:
        vals = np.array([1000 * r["phases_s"].get(p, 0.0) / r["steps"] for r in steps])
        if not vals.any():
            continue
        share = vals / np.array([r["ms_per_step"] for r in steps])
        ax.bar(range(len(steps)), share, bottom=bottom, label=p)
        bottom += share
    ax.set_xticks(range(len(steps)), labels, fontsize=7, rotation=30)
    ax.set_ylabel("share of the step")
    ax.legend(fontsize=7, ncol=2, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    fig.savefig(out / "performance_phases.png", dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("json", nargs="+")
    ap.add_argument("--out", default="docs")
    args = ap.parse_args(argv)
    rows = load(args.json)
    print(tables(rows))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plots(rows, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
