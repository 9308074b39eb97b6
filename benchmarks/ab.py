"""Bit-for-bit A/B of two checkouts: every shipped case and validation set-up, N steps.

Run by hand, once per checkout, then compare:

    PYTHONPATH=/path/to/old python benchmarks/ab.py run --out /tmp/ab_old
    PYTHONPATH=/path/to/new python benchmarks/ab.py run --out /tmp/ab_new
    python benchmarks/ab.py compare /tmp/ab_old /tmp/ab_new

``run`` builds each configuration of :data:`CONFIGS` through the public API
(``cases.build``), advances it ``--steps`` steps (``model.time_step()``, ``model.step``)
and writes ``NAME.npz`` with the final ``x``, ``u``, ``p``, ``id`` and the sequence of
time steps. ``compare`` prints, per configuration, whether the arrays are identical and
otherwise the largest difference relative to each array's largest magnitude. It exits
non-zero if any configuration differs. The mpsimplicit imported is whatever Python finds
first: set ``PYTHONPATH`` to the checkout to test.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

#: name -> (case, overrides); coarse spacings so that 100 steps take seconds
CONFIGS = {
    "hydrostatic": ("hydrostatic", {}),
    "hydrostatic-3d": ("hydrostatic", {"dim": 3, "l0": 0.03}),
    "hydrostatic-wc": ("hydrostatic", {"pressure": "weakly_compressible",
                                       "density_smoothing": 0.3}),
    "dam-break": ("dam-break", {}),
    "dam-break-accurate": ("dam-break", {"scheme": "accurate"}),
    "dam-break-standard": ("dam-break", {"scheme": "standard"}),
    "dam-break-wc": ("dam-break", {"pressure": "weakly_compressible"}),
    "dam-break-sps-loglaw": ("dam-break", {"turbulence": "sps", "wall_friction": "log_law"}),
    "dam-break-shifting": ("dam-break", {"shifting": "fickian"}),
    "dam-break-kg-symmetric": ("dam-break", {"source": "khayyer_gotoh",
                                             "gradient": "symmetric"}),
    "dam-break-ko-kglap": ("dam-break", {"source": "koshizuka_oka",
                                         "laplacian": "khayyer_gotoh"}),
    "dam-break-reassembled-reuse": ("dam-break", {"amg_matrix": "reassembled",
                                                  "amg_policy": "reuse"}),
    "dam-break-rebuild-noamgradius": ("dam-break", {"amg_policy": "rebuild",
                                                    "amg_radius": 0.0}),
    "dam-break-surface-hydrostatic": ("dam-break", {"surface_pressure": "hydrostatic"}),
    "dam-break-viscous-corrected": ("dam-break", {"viscous_operator": "gradient_corrected"}),
    "dam-break-zero-cubic": ("dam-break", {"wall_velocity": "zero",
                                           "weight": "shakibaeinia_jin"}),
    "dam-break-implicit-viscous": ("dam-break", {"viscous_integration": "implicit",
                                                 "nu": 1e-3}),
    "dam-break-compressibility": ("dam-break", {"compressibility": 1e-7, "dt": 5e-4}),
    "poiseuille": ("poiseuille", {}),
    "couette": ("poiseuille", {"lid_velocity": 1e-3, "body_force": [0.0, 0.0]}),
    "poiseuille-hb": ("poiseuille", dict(rheology="herschel_bulkley", hb_consistency=1.0e-3,
                                         hb_index=0.7, yield_stress=3.0e-5,
                                         papanastasiou_m=1.0e4, viscosity_max=0.05,
                                         l0=1e-4)),
    "poiseuille-hb-explicit": ("poiseuille", dict(rheology="herschel_bulkley",
                                                  viscosity_max=0.002,
                                                  viscous_integration="explicit",
                                                  l0=1e-4, turbulence="sps")),
    "two-layer": ("poiseuille", {"multiphase": "particle_fraction",
                                 "interface_height": 0.5e-3, "rho_2": 500.0,
                                 "nu_2": 5.0e-7, "l0": 1e-4}),
    "poiseuille-wc": ("poiseuille", {"pressure": "weakly_compressible", "sound_speed": 0.05}),
    "flume": ("flume", {"l0": 0.05}),
    "flume-wc": ("flume", {"l0": 0.05, "pressure": "weakly_compressible"}),
    "incline": ("incline", {"l0": 0.005}),
    "incline-mohr-coulomb": ("incline", {"l0": 0.005, "yield_stress": 10.0,
                                         "friction_angle": 5.0}),
    "incline-newtonian": ("incline", {"l0": 0.005, "rheology": "newtonian", "nu": 0.01,
                                      "viscous_operator": "gradient_corrected"}),
    "porous-channel": ("porous_channel", {"l0": 0.105 / 21}),
    "porous-forchheimer-explicit": ("porous_channel", {"l0": 0.105 / 21,
                                                       "porous": "darcy_forchheimer",
                                                       "viscous_integration": "explicit",
                                                       "dt_max": 0.005}),
    "rising-bubble": ("rising_bubble", {"l0": 0.04}),
    "static-bubble": ("rising_bubble", {"l0": 0.04, "body_force": [0.0, 0.0],
                                        "box_height": 1.0, "bubble_centre": [0.5, 0.5],
                                        "side_walls": "no_slip", "turbulence": "sps"}),
    "open-channel": ("open_channel", {"l0": 0.004, "length": 0.4}),
    "open-channel-outlet": ("open_channel", {"l0": 0.004, "length": 0.4,
                                             "outlet_depth": 0.02,
                                             "viscous_integration": "explicit",
                                             "gradient": "koshizuka",
                                             "shifting": "fickian"}),
    "open-channel-ghost": ("open_channel", {"l0": 0.004, "length": 0.4,
                                            "wall_velocity": "zero",
                                            "ghost_velocity_coefficient": 0.5,
                                            "surface_pressure": "hydrostatic"}),
    "open-channel-wc": ("open_channel", {"l0": 0.004, "length": 0.4,
                                         "pressure": "weakly_compressible"}),
}


def run(out: Path, steps: int, names):
    import mpsimplicit
    from mpsimplicit import cases

    print(f"mpsimplicit from {Path(mpsimplicit.__file__).parent}", file=sys.stderr)
    out.mkdir(parents=True, exist_ok=True)
    for name in names:
        case, overrides = CONFIGS[name]
        t0 = time.perf_counter()
        model, _ = cases.build(case, **overrides)
        dts = []
        for _ in range(steps):
            dt = model.time_step()
            model.step(dt)
            dts.append(dt)
        s = model.state
        np.savez(out / f"{name}.npz", x=s.x, u=s.u, p=s.p, id=s.id, dt=np.array(dts))
        print(f"{name:32s} {s.n:6d} particles  {time.perf_counter() - t0:6.1f} s",
              file=sys.stderr, flush=True)


def compare(a: Path, b: Path) -> int:
    bad = 0
    for name in CONFIGS:
        fa, fb = a / f"{name}.npz", b / f"{name}.npz"
        if not (fa.exists() and fb.exists()):
            print(f"{name:32s} missing")
            bad += 1
            continue
        da, db = np.load(fa), np.load(fb)
        diffs = []
        for k in ("x", "u", "p", "id", "dt"):
            va, vb = da[k], db[k]
            if va.shape != vb.shape:
                diffs.append(f"{k} shape {va.shape} vs {vb.shape}")
            elif not np.array_equal(va, vb):
                scale = max(float(np.abs(va).max()), 1e-300)
                diffs.append(f"{k} {float(np.abs(va - vb).max()) / scale:.2e}")
        print(f"{name:32s} {'identical' if not diffs else 'DIFFERS: ' + ', '.join(diffs)}")
        bad += bool(diffs)
    return 1 if bad else 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run")
    r.add_argument("--out", required=True, type=Path)
    r.add_argument("--steps", type=int, default=100)
    r.add_argument("names", nargs="*", help="configurations (default all)")
    c = sub.add_parser("compare")
    c.add_argument("a", type=Path)
    c.add_argument("b", type=Path)
    args = ap.parse_args(argv)
    if args.command == "run":
        unknown = [n for n in args.names if n not in CONFIGS]
        if unknown:
            ap.error(f"unknown configurations {unknown}; choose from {', '.join(CONFIGS)}")
        run(args.out, args.steps, args.names or list(CONFIGS))
        return 0
    return compare(args.a, args.b)


if __name__ == "__main__":
    sys.exit(main())
