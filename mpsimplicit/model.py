"""The model: particle state, boundaries and the physics its options choose. It computes,
never writes files.

Notation glossary: ``l0`` particle spacing [m]; ``re`` effective radius (given as a multiple
of ``l0``, stored in m); ``n0``, ``lambda`` lattice constants per radius; the PPE matrix is
``-lap`` (symmetric positive definite), with free-surface particles as Dirichlet ``p = 0``.
"""
from __future__ import annotations

import time
from contextlib import contextmanager

import numpy as np

from . import operators as ops
from .boundaries import Boundaries, PlaneWalls
from .errors import BlowUpError
from .neighbors import NeighborList
from .options import Options
from .parameters import ConfigError
from .particles import FLUID, ParticleState
from .physics.interface import NO_COUPLING
from .time_integration import semi_implicit, timestep
from .weights import LAPLACIANS, get_weight, laplacian_coefficient, lattice_constants
from .workspace import Workspace


class Model:
    """Semi-implicit MPS model.

    Parameters
    ----------
    state : ParticleState
    boundaries : Boundaries
        The wall planes, the boundary conditions and the domain box of the case.
    options : Options or dict
        The solver options (:class:`~mpsimplicit.options.Options`), or a dict of solver
        parameters (:data:`mpsimplicit.options.SOLVER`; missing keys take their
        defaults, unknown keys are rejected) validated into them.
    velocity_scale : float, optional
        Estimate of the largest velocity [m/s] (e.g. ``sqrt(2 g H)``); sets the sound speed
        of the weakly compressible model when ``sound_speed = 0``.

    The physics families are ``turbulence``, ``rheology``, ``porous``, ``multiphase`` and
    ``shifting`` (``physics/registry.py``; the null model where the options say
    ``"none"``), ``pressure`` the pressure model and ``viscous`` the viscous term.
    """

    #: with ``reorder``, the particles are permuted into cell order only once cell order
    #: breaks the stored order's runs at more than this fraction of places (about half as
    #: many particles have changed cell since the last reorder); below it the build takes
    #: the particles as stored, which costs it little
    REORDER_BREAKS = 0.1

    def __init__(self, state: ParticleState, boundaries: Boundaries, options=None,
                 velocity_scale: float | None = None):
        self.options = options if isinstance(options, Options) else Options.from_config(
            options)
        self.state, self.boundaries = state, boundaries
        self.velocity_scale = velocity_scale
        self.time = 0.0
        self.timers: dict[str, float] = {}
        #: the one-time warnings already given (``physics/porous.py``)
        self.warned: set = set()
        self._discretise()
        self._choose_physics()
        self._bind_boundaries()
        for part in (self.viscous, self.pressure, *self.physics):
            part.check(self)
        for c in self.boundaries.conditions:
            c.bind(self)
        self._add_fields(self.state)
        self.neighbors = NeighborList(self._reach(), self.options.operators.skin * self.l0,
                                      self.period, self.period_lo, spacing=self.l0)
        self.solver = self.pressure.make_solver(self)
        self.workspace = Workspace()     # the PPE's arrays, reused step to step
        self._fluid_rows = None

    # -- construction ------------------------------------------------------------------------
    def _discretise(self):
        """Spacing, fluid, weight and the lattice constants of every radius."""
        o, d = self.options, self.state.dim
        op = o.operators
        self.l0 = l0 = op.l0
        self.rho, self.nu = o.fluid.rho, o.fluid.nu
        if len(o.fluid.body_force) != d:
            raise ConfigError(f"body_force = {list(o.fluid.body_force)} has "
                              f"{len(o.fluid.body_force)} components; this case is {d}D, "
                              f"give {d}")
        self.body_force = np.array(o.fluid.body_force, dtype=float)
        self.weight = get_weight(op.weight)
        self.c_density = lattice_constants(self.weight, op.re_density * l0, l0, d)
        self.c_gradient = lattice_constants(self.weight, op.re_gradient * l0, l0, d)
        self.c_laplacian = lattice_constants(self.weight, op.re_laplacian * l0, l0, d)
        self.gradient = op.gradient
        self.lap_kind = LAPLACIANS[op.laplacian][0]
        self.lap_coef = laplacian_coefficient(self.weight, self.c_laplacian.re, l0, d,
                                              self.lap_kind)[0]
        self.time_options = o.time
        self.collisions = o.collisions

    def _choose_physics(self):
        o = self.options
        self.viscous, self.pressure = o.viscous, o.pressure
        self.turbulence, self.rheology, self.porous = o.turbulence, o.rheology, o.porous
        self.multiphase, self.shifting = o.multiphase, o.shifting
        #: the physics models in the order their hooks are called: two fluids' properties,
        #: the porous coefficients, the rheology's viscosity (and strain rate), then the
        #: closure (which reads that strain rate). ``add_acceleration`` goes in this order
        #: too: the two-fluid model divides the viscous sum in ``acc`` by each particle's
        #: density before the others add theirs (accelerations already)
        self.physics = (self.multiphase, self.porous, self.rheology, self.turbulence,
                        self.shifting)

    def _bind_boundaries(self):
        b, d = self.boundaries, self.state.dim
        b.bind(self.state)
        self.period, self.period_lo = b.period, b.period_lo
        self.walls = PlaneWalls(b.planes, d, depth=2.0 * self.l0, boxed=b.boxed)
        self.walls.attach(lambda: self.state)
        #: the Dirichlet condition of the pressure: the free surface, or a filled
        #: domain's pressure reference
        self.surface = b.surface if b.surface is not None else self.options.surface

    def _reach(self) -> float:
        """The neighbour list's radius: the operators' and the physics models' largest."""
        return max(self.c_density.re, self.c_gradient.re, self.c_laplacian.re,
                   *(p.radius(self) for p in self.physics))

    def _add_fields(self, state: ParticleState):
        """Give ``state`` the physics models' fields it does not carry yet."""
        for f in self.fields():
            if hasattr(state, f.name) or f.name in state.fields:
                continue
            values = f.initial(state) if f.initial else np.full(state.n, f.fill)
            state.add_field(f.name, values, f.fill)

    def fields(self) -> list:
        """The physics models' :class:`~mpsimplicit.physics.interface.Field` s."""
        return [f for p in self.physics for f in p.fields(self)]

    # -- bookkeeping -------------------------------------------------------------------------
    @property
    def fluid_rows(self) -> np.ndarray:
        """Indices of the fluid particles the momentum equation moves (cached until the
        particle set changes), unsigned as the compiled kernels take them
        (``neighbors/cell_list.py``). The particles a boundary holds (an inflow's, a
        level outlet's buffer) are fluid and not in it: their boundaries move them."""
        if self._fluid_rows is None or self._fluid_rows_n != self.state.n:
            free = self.state.kind == FLUID
            if self.boundaries.holds_particles:
                free &= ~self.boundaries.held(self.state)
            self._fluid_rows = np.flatnonzero(free).astype(np.uint32)
            self._fluid_rows_n = self.state.n
        return self._fluid_rows

    def refresh_held(self):
        """Particles may have entered or left a boundary's hold (a buffer's): recompute
        :attr:`fluid_rows` at its next use, where a boundary holds particles."""
        if self.boundaries.holds_particles:
            self._fluid_rows = None

    @contextmanager
    def phase(self, name: str):
        """Add the time of the block to ``timers[name]``."""
        t0 = time.perf_counter()
        yield
        self.timers[name] = self.timers.get(name, 0.0) + time.perf_counter() - t0

    def update_neighbors(self, reorder: bool = False, carry: tuple = ()):
        """Rebuild the neighbour list if particles moved too far; with ``reorder``, first
        store the particles in cell order (the state and its fields permuted together)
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
                self._fluid_rows = None
                carry = tuple(None if a is None else np.take(a, order, axis=0)
                              for a in carry)
                binning = binning.reordered()
        nl.build(self.state.x, binning=binning)
        return True, carry

    def geometry(self) -> ops.Geometry:
        """Positions + the current neighbour list, for operator calls."""
        return ops.Geometry.of(self.state.x, self.neighbors)

    def keep(self, index):
        """Keep the particles ``index`` only (the others left the domain); the neighbour
        list stays valid."""
        self.state = self.state.take(index)
        self.neighbors.drop(index)
        self._fluid_rows = None

    def append(self, particles: ParticleState):
        """Add ``particles`` (a boundary's new ones, with their own ids)."""
        self.state = self.state.extend(particles)
        self.neighbors.invalidate()
        self._fluid_rows = None

    # -- what the physics read -----------------------------------------------------------------
    def viscosity(self, ctx):
        """``(nu, nu_molecular)`` of the viscous term: the rheology's viscosity with the
        closure's eddy viscosity, as the fluid (one or two) combines them."""
        return self.multiphase.viscosity(ctx, self.rheology.viscosity(ctx),
                                         self.turbulence.eddy_viscosity(ctx))

    def coupling(self, ctx):
        """The step's coupling: the one physics model's that has one (the options
        exclude two), or none."""
        for p in self.physics:
            c = p.coupling(ctx)
            if c is not None:
                return c
        return NO_COUPLING

    def output_fields(self) -> dict:
        """Per-particle fields written to output frames beside x, u, p, kind and id: the
        physics models' fields marked for output (``nu_t``, ``nu_app``, ``porosity``,
        ``phase``, ``fraction``, ``density``), and ``wall_group`` where the walls are
        made from shapes."""
        s = self.state
        out = {f.name: (getattr(s, f.name) if hasattr(s, f.name) else s.fields[f.name])
               for f in self.fields() if f.output}
        if "wall_group" in s.fields:        # walls made from shapes, by solid
            out["wall_group"] = s.fields["wall_group"]
        return out

    # -- restart -----------------------------------------------------------------------------
    def checkpoint_state(self) -> dict:
        """Everything beyond the particle arrays that the next steps depend on."""
        nl = self.neighbors
        return {"model_time": self.time, "neighbor_x_ref": nl.x_ref if nl.valid else None,
                **self.boundaries.checkpoint(),
                **({} if self.solver is None else self.solver.state())}

    def restore(self, state: ParticleState, saved: dict):
        """Continue from a checkpoint: the particle ``state`` and ``checkpoint_state()``."""
        self._add_fields(state)
        self.state = state
        self._fluid_rows = None
        self.time = float(saved.get("model_time", 0.0))
        self.boundaries.restore(saved, state)
        x_ref = saved.get("neighbor_x_ref")
        if x_ref is not None and x_ref.shape == state.x.shape:
            self.neighbors.build(np.ascontiguousarray(x_ref))   # the list the run had
        else:
            self.neighbors.invalidate()
        if self.solver is not None:
            self.solver.restore(saved)

    # -- stepping ----------------------------------------------------------------------------
    def time_step(self) -> float:
        """The next time step [s]: the fixed ``dt``, or the smallest of
        :meth:`time_step_limits`."""
        if self.time_options.dt > 0:
            return self.time_options.dt
        return min(self.time_step_limits().values())

    def time_step_limits(self) -> dict:
        """Each limit on the next step [s] by name: the CFL limit, the viscous limit of the
        largest viscosity any particle can take (none with the implicit viscous term),
        ``dt_max``, and the limits of the pressure model (the acoustic one), the physics
        models (the capillary one) and the boundaries; ``inf`` where one does not apply."""
        t = self.time_options
        rows = np.flatnonzero(self.state.kind == FLUID).astype(np.uint32)
        umax = timestep.max_speed(self.state.u, rows)
        nu = 0.0 if self.viscous.implicit else self.multiphase.viscosity_bound(
            self, self.rheology.viscosity_bound(self))
        out = timestep.limits(None, self.l0, nu, t.cfl, t.visc_number, t.dt_max, umax=umax)
        out.pop("acoustic")
        out["pressure"] = self.pressure.time_step_limit(self)
        out["physics"] = min((p.time_step_limit(self) for p in self.physics),
                             default=np.inf)
        out["boundaries"] = self.boundaries.time_step_limit(self)
        return out

    def step(self, dt: float):
        """Advance one semi-implicit step; returns :class:`StepInfo`."""
        info = semi_implicit.step(self, dt)
        self.time += dt
        return info

    def check_health(self, step: int, t: float):
        """Raise :class:`BlowUpError` naming step, time and particles if the state is bad."""
        s = self.state
        bad = ~(np.isfinite(s.x).all(axis=1) & np.isfinite(s.u).all(axis=1)
                & np.isfinite(s.p))
        if bad.any():
            ids = s.id[bad][:10]
            raise BlowUpError(f"blow-up at step {step}, t = {t:.6g} s: non-finite values in "
                              f"{int(bad.sum())} particles (ids {ids.tolist()})")
        self.boundaries.check_domain(s, step, t)
