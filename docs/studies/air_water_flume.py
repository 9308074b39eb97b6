"""The seed's flume with air above the water (docs/validation-findings.md, item 2).

    python docs/studies/air_water_flume.py L0 {air,water} {open,closed} OUT [T_END]

Builds the ``flume`` case's geometry by hand: with ``air``, the flume is filled above the
water, up to the top of the back wall, with a second fluid (rho_2 = 1.2 kg/m^3, nu_2 =
1.5e-5 m^2/s, sigma = 0.072 N/m), whose top is a free surface. ``open``: the downstream
end is open for both fluids, as in the case; ``closed``: a wall there. Prints and writes
``OUT/row.json``: the water surface's RRMSE against Ritter/Chanson at t' = 3.13 (and at
t = 2 s if the run gets there), the gauge reading the water particles only.
"""
import json
import sys
import time
import types

import numpy as np

import mpsimplicit
from mpsimplicit import cases
from mpsimplicit.boundaries import Boundaries, Outflow
from mpsimplicit.cases import flume
from mpsimplicit.model import Model
from mpsimplicit.options import solver_part
from mpsimplicit.particles import FLUID, ParticleState, fluid_block, layers_needed, tank
from mpsimplicit.simulation import Simulation


class WaterOnly:
    """A results view in which only the water counts as fluid (for the gauges)."""

    def __init__(self, results):
        self.results, self.config, self.times = results, results.config, results.times

    def at(self, t):
        fr = self.results.at(t)
        kind = fr.kind.copy()
        phase = fr.fields.get("phase") if fr.fields else None
        if phase is not None:
            kind[(kind == FLUID) & (phase == 1)] = -1
        return types.SimpleNamespace(x=fr.x, kind=kind, time=fr.time, p=fr.p)


def main(l0, air, open_end, out, t_end=0.51):
    over = dict(l0=l0, t_end=t_end, output_interval=0.05)
    if air:
        over.update(multiphase="particle_fraction", rho_2=1.2, nu_2=1.5e-5,
                    surface_tension=0.072)
    config = cases.configure("flume", over)
    Lf, Hw = config["flume_length"], config["wall_height"]
    re_max = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian",
                                     "re_interface")) * l0
    nl = layers_needed(re_max, l0)
    walls, planes = tank([Lf], Hw, l0, nl)
    if open_end:                               # as the case: no end wall
        walls = walls.take(np.flatnonzero(walls.x[:, 0] < Lf))
        planes = [p for p in planes if not (p.normal[0] < 0)]
    water = fluid_block([config["column_length"], config["water_depth"]], l0)
    parts = [walls, water]
    if air:
        a = fluid_block([Lf, Hw], l0)
        inside = (a.x[:, 0] < config["column_length"]) & (a.x[:, 1] < config["water_depth"])
        a = a.take(np.flatnonzero(~inside))
        a.phase[:] = 1
        parts.append(a)
    state = ParticleState.concatenate(parts)
    t = nl * l0
    boundaries = Boundaries(planes, domain_lo=np.array([-t - 2 * l0, -5.0]),
                            domain_hi=np.array([Lf + 5.0, 3 * Hw]),
                            conditions=[Outflow(axis=0, position=Lf)] if open_end else [])
    # the configured case holds the tilted gravity its slope sets (cases.derived)
    model = Model(state, boundaries, solver_part(config),
                  velocity_scale=2 * np.sqrt(9.81 * 0.25))
    t0 = time.time()
    sim = Simulation(model, t_end, 0.05, path=f"{out}/flume.h5", case="flume",
                     config=config, progress="lines").run()
    res = WaterOnly(mpsimplicit.read(f"{out}/flume.h5"))
    m = flume.compare(res)
    row = {"l0": l0, "air": air, "open_end": open_end, "particles": state.n,
           "steps": sim.steps, "wall_s": time.time() - t0, "T": m["T"],
           "rrmse_t3.13": m["rrmse"]}
    if t_end > 1.99:
        row["rrmse_t2"] = flume.compare(res, T=2.0 * np.sqrt(9.81 / 0.25))["rrmse"]
    print(json.dumps(row))
    with open(f"{out}/row.json", "w") as f:
        json.dump(row, f)


if __name__ == "__main__":
    a = sys.argv[1:]
    main(float(a[0]), a[1] == "air", a[2] == "open", a[3],
         float(a[4]) if len(a) > 4 else 0.51)
