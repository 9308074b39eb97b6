"""The model: particle state, physics choices and boundaries. It computes, never writes files.

Notation glossary: ``l0`` particle spacing [m]; ``re`` effective radius (given as a multiple
of ``l0``, stored in m); ``n0``, ``lambda`` lattice constants per radius; the PPE matrix is
``-lap`` (symmetric positive definite), with free-surface particles as Dirichlet ``p = 0``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import operators as ops
from .boundaries import PlaneWalls
from .errors import BlowUpError
from .neighbors import NeighborList
from .parameters import SOLVER, ConfigError, validate
from .particles import FLUID, ParticleState
from .physics.multiphase import TwoFluids
from .physics.porous import PorousMedium
from .pressure.implicit import AMGCG
from .pressure.weakly_compressible import sound_speed
from .time_integration import semi_implicit, timestep
from .weights import (LAPLACIANS, get_weight, laplacian_coefficient, laplacian_kernel,
                      lattice_constants)
from .workspace import Workspace


@dataclass
class Boundary:
    """Boundary description of a case.

    planes : walls for the bounce (``particles.Plane``); period : (d,) period length per axis
    (0: not periodic); period_lo : (d,) start of each periodic interval; outflows :
    ``boundaries.Outflow`` sections; domain_lo, domain_hi : (d,) box outside which a particle
    means the run blew up; pressure_reference : (d,) point of a domain that fluid fills
    (no free surface, e.g. two fluids in a closed box), or None. With it no free surface
    is detected, the PPE's particle nearest the point holds ``p = 0`` (the level the
    pressure is measured from) and negative pressures are kept. inflows :
    ``boundaries.Inflow`` buffers (recycling inflow; their particles must be in the
    state, from ``Inflow.lattice``). outlets : ``boundaries.LevelOutlet`` buffers
    (prescribed-level outlets; each needs an outflow at its ``end``).
    """

    planes: list
    domain_lo: np.ndarray
    domain_hi: np.ndarray
    period: np.ndarray | None = None
    period_lo: np.ndarray | None = None
    outflows: list = field(default_factory=list)
    pressure_reference: np.ndarray | None = None
    inflows: list = field(default_factory=list)
    outlets: list = field(default_factory=list)


class Model:
    """Semi-implicit MPS model.

    Parameters
    ----------
    state : ParticleState
    boundary : Boundary
    config : dict
        Solver parameters (see :data:`mpsimplicit.parameters.SOLVER`); missing keys take
        their defaults, unknown keys are rejected (a case passes
        ``parameters.solver_part(config)``).
    velocity_scale : float, optional
        Estimate of the largest velocity [m/s] (e.g. ``sqrt(2 g H)``); sets the sound speed
        of the weakly compressible model when ``sound_speed = 0``.
    """

    def __init__(self, state: ParticleState, boundary: Boundary, config: dict | None = None,
                 velocity_scale: float | None = None):
        cfg = validate(SOLVER, config or {})
        self.config = cfg
        self.state = state
        d = state.dim
        self.l0 = l0 = cfg["l0"]
        self.rho, self.nu = cfg["rho"], cfg["nu"]
        if len(cfg["body_force"]) != d:
            raise ConfigError(f"body_force = {cfg['body_force']} has {len(cfg['body_force'])} "
                              f"components; this case is {d}D, give {d}")
        self.body_force = np.array(cfg["body_force"], dtype=float)
        self.weight = get_weight(cfg["weight"])
        self.c_density = lattice_constants(self.weight, cfg["re_density"] * l0, l0, d)
        self.c_gradient = lattice_constants(self.weight, cfg["re_gradient"] * l0, l0, d)
        self.c_laplacian = lattice_constants(self.weight, cfg["re_laplacian"] * l0, l0, d)
        ra = cfg["amg_radius"]
        self.c_amg = (lattice_constants(self.weight, ra * l0, l0, d)
                      if 0 < ra < cfg["re_laplacian"] else None)
        self.pressure_model = cfg["pressure"]
        self.eos_gamma = cfg["eos_gamma"]
        self.density_smoothing = cfg["density_smoothing"]
        self.sound_speed = None
        if self.pressure_model == "weakly_compressible":
            if cfg["sound_speed"] <= 0 and not velocity_scale:
                raise ConfigError("sound_speed = 0 asks for c0 from the case's velocity "
                                  "scale, and this model has none: give sound_speed > 0 [m/s]")
            self.sound_speed = sound_speed(cfg, velocity_scale or 0.0)
            if velocity_scale and self.sound_speed < velocity_scale:
                raise ConfigError(f"sound_speed = {self.sound_speed:g} m/s is below the "
                                  f"estimated maximum velocity {velocity_scale:.3g} m/s: need "
                                  f"c0 >= that (10x is usual; sound_speed_factor >= 1)")
        self.velocity_scale = velocity_scale
        self.surface_pressure = cfg["surface_pressure"]
        self.surface_values = None       # the step's (N,) Dirichlet values of that choice
        if self.surface_pressure != "zero" and self.pressure_model != "implicit":
            raise ConfigError(f"surface_pressure = {self.surface_pressure!r} sets the PPE's "
                              "Dirichlet values and needs pressure = 'implicit'; the weakly "
                              "compressible model takes its surface pressure from the "
                              "equation of state")
        self.source = cfg["source"]
        self.source_gamma = cfg["source_gamma"]
        self.source_needs_old_density = (self.source in ("tanaka_masunaga", "khayyer_gotoh")
                                         and self.pressure_model == "implicit")
        self.gradient = cfg["gradient"]
        self.laplacian = cfg["laplacian"]
        self.lap_kind = LAPLACIANS[self.laplacian][0]
        self.lap_coef = laplacian_coefficient(self.weight, self.c_laplacian.re, l0, d,
                                              self.lap_kind)[0]
        self.amg_lap_coef = (None if self.c_amg is None else laplacian_coefficient(
            self.weight, self.c_amg.re, l0, d, self.lap_kind)[0])
        self.amg_matrix = cfg["amg_matrix"]
        # "truncated": the PPE's entries below coef K(amg_radius) are dropped
        self.amg_floor = (None if self.c_amg is None else self.lap_coef * float(
            laplacian_kernel(self.weight, ra * l0, self.c_laplacian.re, self.lap_kind)))
        self.turbulence = cfg["turbulence"]
        self.smagorinsky = cfg["smagorinsky"]
        self.nu_t = np.zeros(state.n) if self.turbulence != "none" else None
        self.rheology = cfg["rheology"]
        self.nu_app = None
        if self.rheology == "herschel_bulkley":
            if cfg["viscosity_max"] <= 0:
                raise ConfigError("rheology = 'herschel_bulkley' needs viscosity_max > 0 "
                                  "[Pa s], the cap of the apparent viscosity where the fluid "
                                  "is nearly rigid: e.g. 10-1000 times the apparent "
                                  "viscosity of the sheared fluid (a larger cap costs CG "
                                  "iterations of the implicit viscous step; with "
                                  "viscous_integration = 'explicit', dt <= visc_number l0^2 "
                                  "rho / viscosity_max)")
            self.hb = {"rho": self.rho, "consistency": cfg["hb_consistency"],
                       "index": cfg["hb_index"], "yield_stress": cfg["yield_stress"],
                       "friction_angle": cfg["friction_angle"],
                       "regularisation": cfg["papanastasiou_m"],
                       "viscosity_max": cfg["viscosity_max"]}
            # apparent viscosity mu_app / rho [m^2/s], recomputed at the start of every step
            self.nu_app = np.full(state.n, cfg["viscosity_max"] / self.rho)
        vi = cfg["viscous_integration"]
        self.viscous_implicit = vi == "implicit" or (vi == "auto"
                                                     and self.rheology != "newtonian")
        if self.viscous_implicit and cfg["wall_friction"] != "laminar":
            raise ConfigError(f"wall_friction = {cfg['wall_friction']!r} needs the explicit "
                              "viscous term: set viscous_integration = 'explicit' (or "
                              "wall_friction = 'laminar')")
        self.viscous_operator = cfg["viscous_operator"]
        if self.viscous_operator != "pair" and any(p.slip for p in boundary.planes):
            raise ConfigError(f"viscous_operator = {self.viscous_operator!r} needs no-slip "
                              "walls: a free-slip plane mirrors the tangential velocity, "
                              "which the correction's gradient does not follow; use "
                              "viscous_operator = 'pair'")
        #: porous zones (``physics/porous.py``), None without them
        self.porous = PorousMedium.from_config(cfg, d)
        self.porous_surface_warned = False
        #: two fluids (``physics/multiphase.py``), None with one; ``props``: their
        #: per-particle fraction, density and viscosity, renewed at every step's start
        self.phases = TwoFluids.from_config(cfg)
        self.props = None
        self.c_interface = None
        if self.phases is not None:
            self.phases.check_phases(state)
            self.c_interface = lattice_constants(self.weight, cfg["re_interface"] * l0, l0, d)
            if cfg["wall_velocity"] != "no_slip" and any(p.slip for p in boundary.planes):
                raise ConfigError("free-slip wall planes need wall_velocity = 'no_slip'")
        elif state.phase.any():
            raise ConfigError("the case gives particles a second fluid (phase 1), and "
                              "multiphase = 'none': set multiphase = 'particle_fraction'")
        self.beta, self.beta_count = cfg["beta"], cfg["beta_count"]
        self.compressibility = cfg["compressibility"]
        self.solver = AMGCG(cfg["cg_rtol"], cfg["cg_atol"], cfg["cg_maxiter"],
                            policy=cfg["amg_policy"],
                            rebuild_iterations=cfg["amg_rebuild_iterations"])
        self.wall_velocity = cfg["wall_velocity"]
        self.wall_friction = cfg["wall_friction"]
        if self.wall_friction != "laminar" and self.wall_velocity != "no_slip":
            raise ConfigError(f"wall_friction = {self.wall_friction!r} needs wall_velocity = "
                              f"'no_slip' (got {self.wall_velocity!r}): the wall function "
                              "acts through the no-slip wall terms")
        self.shifting = cfg["shifting"]
        self.shifting_coefficient = cfg["shifting_coefficient"]
        self.shifting_surface = cfg["shifting_surface"]
        self.collision_distance = cfg["collision_distance"] * l0
        self.restitution = cfg["restitution"]
        self.boundary = boundary
        self.period = (np.zeros(d) if boundary.period is None
                       else np.asarray(boundary.period, dtype=float))
        self.period_lo = (np.zeros(d) if boundary.period_lo is None
                          else np.asarray(boundary.period_lo, dtype=float))
        self.walls = PlaneWalls(boundary.planes, d, depth=2.0 * l0)
        self.reference = (None if boundary.pressure_reference is None
                          else np.asarray(boundary.pressure_reference, dtype=float))
        re_max = max(self.c_density.re, self.c_gradient.re, self.c_laplacian.re,
                     0.0 if self.c_interface is None else self.c_interface.re)
        self.neighbors = NeighborList(re_max, cfg["skin"] * l0, self.period, self.period_lo,
                                      spacing=l0)
        self.workspace = Workspace()     # the PPE's arrays, reused step to step
        self.removed = 0
        self.inflows = list(boundary.inflows)
        self.outlets = list(boundary.outlets)
        #: inflow or outlet buffers: fluid particles that the boundaries move, not the
        #: momentum equation, and that hold Dirichlet pressures
        self.buffers = bool(self.inflows or self.outlets)
        if self.buffers and self.rheology != "newtonian":
            raise ConfigError("an inflow or level outlet with a non-Newtonian rheology is "
                              "not built (the buffer's apparent viscosity is not defined): "
                              "use rheology = 'newtonian', or periodic ends")
        #: recycling inflow (``boundaries/inflow.py``): the ids of the particles the
        #: outflows removed, oldest first (the storage), the next id to mint, and how
        #: many particles the inlets took in
        self.storage = np.zeros(0, dtype=np.int64)
        self.next_id = int(state.id.max(initial=-1)) + 1
        self.injected = 0
        self._crossed = None
        self.timers: dict[str, float] = {}
        self._fluid_rows = None

    # -- bookkeeping ---------------------------------------------------------------------
    @property
    def fluid_rows(self) -> np.ndarray:
        """Indices of the fluid particles the momentum equation moves (cached until the
        particle set changes), unsigned as the compiled kernels take them
        (``neighbors/cell_list.py``). The buffers' particles (an inflow's, a level
        outlet's) are fluid and not in it: their boundaries move them."""
        if self._fluid_rows is None or self._fluid_rows_n != self.state.n:
            free = self.state.kind == FLUID
            if self.buffers:
                free &= ~self.buffer_mask()
            self._fluid_rows = np.flatnonzero(free).astype(np.uint32)
            self._fluid_rows_n = self.state.n
        return self._fluid_rows

    def invalidate_fluid_rows(self):
        """Recompute :attr:`fluid_rows` at its next use."""
        self._fluid_rows = None

    # -- inflow and outlet buffers (boundaries/inflow.py, boundaries/outlet.py) -----------
    def buffer_mask(self) -> np.ndarray:
        """Boolean (N,): the buffers' particles (fluid upstream of an inflow's section or
        past an outlet's)."""
        m = np.zeros(self.state.n, dtype=bool)
        for f in self.inflows:
            m |= f.upstream(self.state)
        for o in self.outlets:
            m |= o.downstream(self.state)
        return m

    def buffer_pressure(self, mask) -> np.ndarray:
        """The buffers' Dirichlet pressure of the particles of ``mask`` (N,), 0 elsewhere."""
        p = np.zeros(self.state.n)
        for f in self.inflows:
            sel = mask & f.upstream(self.state)
            p[sel] = f.pressure(self.state.x[sel, -1])
        for o in self.outlets:
            sel = mask & o.downstream(self.state)
            p[sel] = o.pressure(self.state.x[sel, -1])
        return p

    def hold_buffer_pressures(self):
        """Set the buffers' particles to their Dirichlet pressures (after a solve or the
        equation of state)."""
        buffer = self.buffer_mask()
        self.state.p[buffer] = self.buffer_pressure(buffer)[buffer]

    def drive_buffers(self, dt: float):
        """Move the buffer particles as their boundaries say over ``dt``, and remember
        where the inflow particles that passed their section got to: :meth:`inject` puts
        their successors ``Inflow.length`` behind those places, on their rows."""
        crossed = []
        for k, f in enumerate(self.inflows):
            rows = np.flatnonzero(f.upstream(self.state))
            f.drive(self.state, rows, dt)
            out = rows[self.state.x[rows, 0] >= f.position]
            crossed.append((k, self.state.x[out].copy(), self.state.u[out].copy()))
        for o in self.outlets:
            o.drive(self.state, np.flatnonzero(o.downstream(self.state)), dt)
        self._crossed = crossed
        self._fluid_rows = None            # particles that passed a section are free now

    def mirror_at_inlets(self, rows) -> int:
        """Free particles of ``rows`` that crossed back upstream of an inlet, mirrored."""
        rows = np.asarray(rows, dtype=np.int64)
        return sum(f.mirror(self.state, rows) for f in self.inflows)

    def inject(self) -> int:
        """Refill the buffers behind the particles that passed their sections this step
        (:meth:`drive_buffers`): the new particles take ids from storage, oldest first,
        then new ones. Returns how many were injected."""
        crossed, self._crossed = self._crossed or [], None
        parts = []
        for k, x, u in crossed:
            n = x.shape[0]
            if n == 0:
                continue
            take = min(n, self.storage.size)
            ids = np.concatenate([self.storage[:take],
                                  self.next_id + np.arange(n - take, dtype=np.int64)])
            self.storage = self.storage[take:]
            self.next_id += n - take
            parts.append(self.inflows[k].refill(x, u, ids))
        if not parts:
            return 0
        k = sum(q.n for q in parts)
        for q in parts:
            self.state = self.state.extend(q)
        self._append_fields(k)
        self.neighbors.invalidate()
        self._fluid_rows = None
        self.injected += k
        return k

    #: with ``reorder``, the particles are permuted into cell order only once cell order
    #: breaks the stored order's runs at more than this fraction of places (about half as
    #: many particles have changed cell since the last reorder); below it the build takes
    #: the particles as stored, which costs it little (docs/performance.md, ninth round)
    REORDER_BREAKS = 0.1

    def update_neighbors(self, reorder: bool = False, carry: tuple = ()):
        """Rebuild the neighbour list if particles moved too far; with ``reorder``, first
        store the particles in cell order (all per-particle arrays are permuted together)
        once their order has decayed (:attr:`REORDER_BREAKS`). ``carry``: the caller's own
        per-particle arrays (first axis N, or None), permuted along with the state.
        Returns ``(rebuilt, carry)``."""
        nl = self.neighbors
        if not nl.needs_rebuild(self.state.x):
            return False, carry
        binning = None
        if reorder:
            order, binning = nl.cell_order(self.state.x, binned=True)
            if binning.run_breaks() > self.REORDER_BREAKS * self.state.n:
                self.state = self.state.take(order)
                self._take_fields(order)
                self._fluid_rows = None
                carry = tuple(None if a is None else np.take(a, order, axis=0)
                              for a in carry)
                binning = binning.reordered()
        nl.build(self.state.x, binning=binning)
        return True, carry

    def geometry(self) -> ops.Geometry:
        """Positions + the current neighbour list, for operator calls."""
        return ops.Geometry.of(self.state.x, self.neighbors)

    def remove_outflow(self) -> int:
        """Remove fluid particles past the outflow sections; returns how many."""
        if not self.boundary.outflows:
            return 0
        leaving = np.zeros(self.state.n, dtype=bool)
        for o in self.boundary.outflows:
            leaving |= o.leaving(self.state)
        k = int(leaving.sum())
        if k:
            if self.inflows:                 # to storage, for the inlets
                self.storage = np.concatenate([self.storage, self.state.id[leaving]])
            keep = np.flatnonzero(~leaving)
            self.state = self.state.take(keep)
            self._take_fields(keep)
            self.neighbors.drop(keep)        # still valid: no new search needed
            self._fluid_rows = None
            self.removed += k
        return k

    def output_fields(self) -> dict:
        """Per-particle fields written to output frames beside x, u, p, kind and id:
        ``nu_t`` (SPS-LES) and ``nu_app`` (the apparent viscosity of a non-Newtonian
        rheology, mu_app / rho) [m^2/s]; ``porosity`` with porous zones (1 in clear
        fluid); with two fluids ``phase`` (0 or 1), ``fraction`` (of the first fluid) and
        ``density`` [kg/m^3] (of the last step's start)."""
        porosity = (None if self.porous is None
                    else self.porous.porosity_at(self.state.x))
        two = {}
        if self.phases is not None:
            two["phase"] = self.state.phase
            if self.props is not None and self.props.rho.size == self.state.n:
                two["fraction"] = self.props.fraction
                two["density"] = self.props.rho
        return {k: v for k, v in (("nu_t", self.nu_t), ("nu_app", self.nu_app),
                                  ("porosity", porosity), *two.items())
                if v is not None}

    def _append_fields(self, k: int):
        """Extend the model's per-particle fields by ``k`` appended particles."""
        if self.nu_t is not None:
            self.nu_t = np.concatenate([self.nu_t, np.zeros(k)])
        self.props = None                      # recomputed at the start of every step

    def _take_fields(self, index):
        """Keep the model's per-particle fields in step with ``state.take(index)``."""
        if self.nu_t is not None:
            self.nu_t = self.nu_t[index]
        if self.nu_app is not None:
            self.nu_app = self.nu_app[index]
        if self.props is not None:
            p = self.props
            p.fraction, p.rho, p.mu = p.fraction[index], p.rho[index], p.mu[index]

    # -- restart -------------------------------------------------------------------------
    def checkpoint_state(self) -> dict:
        """Everything beyond the particle arrays that the next steps depend on."""
        nl = self.neighbors
        inflow = ({"inflow_storage": self.storage, "inflow_next_id": self.next_id,
                   "injected": self.injected} if self.inflows else {})
        return {"removed": self.removed,
                "neighbor_x_ref": nl.x_ref if nl.valid else None, **inflow,
                **self.solver.state()}

    def restore(self, state: ParticleState, saved: dict):
        """Continue from a checkpoint: the particle ``state`` and ``checkpoint_state()``."""
        self.state = state
        self._fluid_rows = None
        self.props = None                      # recomputed at the start of every step
        if self.nu_t is not None:
            self.nu_t = np.zeros(state.n)      # recomputed at the start of every step
        if self.nu_app is not None:            # so is this; the cap until then
            self.nu_app = np.full(state.n, self.hb["viscosity_max"] / self.rho)
        self.removed = int(saved.get("removed", 0))
        if self.inflows:
            self.storage = np.asarray(saved.get("inflow_storage", np.zeros(0)),
                                      dtype=np.int64).reshape(-1)
            self.next_id = int(saved.get("inflow_next_id", int(state.id.max()) + 1))
            self.injected = int(saved.get("injected", 0))
        x_ref = saved.get("neighbor_x_ref")
        if x_ref is not None and x_ref.shape == state.x.shape:
            self.neighbors.build(np.ascontiguousarray(x_ref))   # the list the run had
        else:
            self.neighbors.invalidate()
        self.solver.restore(saved)

    # -- stepping ------------------------------------------------------------------------
    def time_step(self) -> float:
        """The next time step [s] from the CFL and viscous limits (or the fixed ``dt``).
        A non-Newtonian rheology's viscous limit is that of its cap, the largest apparent
        viscosity any particle can take; an implicit viscous term has none."""
        c = self.config
        rows = self.fluid_rows
        if self.buffers:                  # the buffers' particles move too
            rows = np.flatnonzero(self.state.kind == FLUID).astype(np.uint32)
        umax = timestep.max_speed(self.state.u, rows)
        nu = self.nu if self.nu_app is None else self.hb["viscosity_max"] / self.rho
        if self.phases is not None:
            # mu / rho of a mixture lies between the two fluids' nu (monotone in C)
            nu = float(self.phases.nu.max())
        if self.viscous_implicit:
            nu = 0.0                          # backward Euler: no viscous limit
        dt = timestep.stable_dt(None, self.l0, nu, c["cfl"], c["visc_number"],
                                c["dt_max"], c["dt"], self.sound_speed, umax=umax)
        if self.phases is not None and c["dt"] <= 0:
            dt = min(dt, self.phases.time_step_limit(self.l0))
        return dt

    def step(self, dt: float):
        """Advance one semi-implicit step; returns :class:`StepInfo`."""
        return semi_implicit.step(self, dt)

    def check_health(self, step: int, t: float):
        """Raise :class:`BlowUpError` naming step, time and particles if the state is bad."""
        s = self.state
        bad = ~(np.isfinite(s.x).all(axis=1) & np.isfinite(s.u).all(axis=1)
                & np.isfinite(s.p))
        if bad.any():
            ids = s.id[bad][:10]
            raise BlowUpError(f"blow-up at step {step}, t = {t:.6g} s: non-finite values in "
                              f"{int(bad.sum())} particles (ids {ids.tolist()})")
        lo, hi = self.boundary.domain_lo, self.boundary.domain_hi
        out = ((s.x < lo) | (s.x > hi)).any(axis=1)
        if out.any():
            i = np.flatnonzero(out)[:10]
            raise BlowUpError(f"blow-up at step {step}, t = {t:.6g} s: {int(out.sum())} "
                              f"particles left the domain {lo.tolist()}..{hi.tolist()} m "
                              f"(ids {s.id[i].tolist()}, at {np.round(s.x[i], 4).tolist()})")
