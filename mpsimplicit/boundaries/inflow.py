"""Recycling inflow: a buffer of particles driven at the inflow velocity, fed from storage.

The seed's open channels (Ch. 4-5) use the recycling boundary of Shakibaeinia & Jin
(2010): particles that leave through the outflow become *storage* particles, and a
storage particle is injected at the inlet whenever the inlet has room for one, with the
inflow velocity and no vertical velocity. Here the inlet is a buffer: ``layers`` columns
of fluid particles upstream of the section ``x = position`` (axis 0, the flow along +x),
on the lattice of the bed, from the bed up to ``depth``. Buffer particles

- take part in every neighbour sum as fluid (number density, viscosity, gradients), so
  the fluid past the section has full support;
- are moved by the inflow profile, not by the momentum equation (their velocity is
  ``(u_in(y), 0)``);
- hold the hydrostatic pressure of the inflow depth, ``rho g_n (y_top - y)``, as
  Dirichlet values of the PPE (``y_top``: the buffer's top row, which holds ``p = 0`` as
  a free-surface particle would).

A buffer particle that passes the section becomes free fluid, and a particle from storage
takes its place at the back of its row, ``layers l0`` upstream: each row stays a lattice
row, and the inflow discharge is ``sum_rows u_in(y) l0`` (per unit width in 2D). The
storage is the ids of particles removed by the outflow sections, oldest first; when it is
empty a new id is minted. Free fluid that crosses back upstream of the section is
mirrored into the channel (it would overlap the buffer's lattice).

Profiles of ``u_in`` over ``eta = (y - bed) / depth``, each with mean ``velocity``:
``uniform``; ``parabolic``, a laminar film's half-parabola with no shear at the surface,
``(3/2) U (2 eta - eta^2)``; ``power_law``, the 1/7 law of developed turbulent channel
flow (Prandtl), ``(8/7) U eta^(1/7)``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..particles import FLUID, ParticleState
from .interface import BoundaryCondition, add_dirichlet

PROFILES = ("uniform", "parabolic", "power_law")


@dataclass(eq=False)
class Inflow(BoundaryCondition):
    """The inlet buffer (module docstring), a boundary condition: it holds its buffer's
    particles and their pressures, drives them, mirrors free particles that cross back,
    stores the ids of the particles the outflows remove (``storage``, oldest first; the
    first inflow of a model takes them) and refills its buffer from them.

    position : x of the inlet section [m]; bed : y of the bed there (last axis) [m];
    depth : inflow depth [m]; velocity : mean inflow velocity [m/s] (> 0, along +x);
    profile : one of :data:`PROFILES`; layers : buffer columns (at least the largest
    kernel radius in spacings, so the first free particles have full support); l0 : the
    spacing [m]; rho : density [kg/m^3]; gravity_normal : gravity's component normal to
    the bed [m/s^2], for the buffer's hydrostatic pressure; lateral : in 3D, the extent
    ``(lo, hi)`` of the inlet along axis 1 [m]."""

    position: float
    bed: float
    depth: float
    velocity: float
    l0: float
    layers: int
    rho: float
    gravity_normal: float
    profile: str = "uniform"
    lateral: tuple | None = None
    #: the ids of removed particles, oldest first, waiting to re-enter
    storage: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64),
                                repr=False)
    #: how many particles it injected
    injected: int = field(default=0, repr=False)

    NAME = "inflow"

    def __post_init__(self):
        if self.profile not in PROFILES:
            raise ValueError(f"inflow profile {self.profile!r} is not one of "
                             f"{', '.join(PROFILES)}")
        if not (self.velocity > 0 and self.depth > 0 and self.layers >= 1):
            raise ValueError("an inflow needs velocity > 0, depth > 0 and layers >= 1")
        self._crossed = None

    @property
    def rows_y(self) -> np.ndarray:
        """Heights of the buffer's rows (cell centres from the bed up to ``depth``)."""
        n = max(1, int(round(self.depth / self.l0)))
        return self.bed + (np.arange(n) + 0.5) * self.l0

    @property
    def length(self) -> float:
        """Length of the buffer along x [m]."""
        return self.layers * self.l0

    def profile_velocity(self, y) -> np.ndarray:
        """``u_in`` at heights ``y`` (module docstring), zero below the bed."""
        eta = np.clip((np.asarray(y, dtype=float) - self.bed) / self.depth, 0.0, 1.0)
        U = self.velocity
        if self.profile == "uniform":
            return np.full(eta.shape, U)
        if self.profile == "parabolic":
            return 1.5 * U * (2.0 * eta - eta**2)
        return (8.0 / 7.0) * U * eta ** (1.0 / 7.0)

    @property
    def max_speed(self) -> float:
        return float(self.profile_velocity(self.rows_y).max())

    def discharge(self) -> float:
        """The buffer's discharge through the section: ``sum_rows u_in l0`` [m^2/s] (2D;
        times the lateral row count and ``l0`` once more in 3D) [m^3/s]."""
        q = float(self.profile_velocity(self.rows_y).sum()) * self.l0
        if self.lateral is not None:
            q *= self._lateral_cells().size * self.l0
        return q

    def _lateral_cells(self) -> np.ndarray:
        lo, hi = self.lateral
        n = max(1, int(round((hi - lo) / self.l0)))
        return lo + (np.arange(n) + 0.5) * self.l0

    def lattice(self, dim: int) -> ParticleState:
        """The buffer's particles at the start: ``layers`` columns upstream of the
        section, moving with the inflow profile, at the buffer's pressure."""
        xs = self.position - (np.arange(self.layers) + 0.5) * self.l0
        ys = self.rows_y
        if dim == 2:
            gx, gy = np.meshgrid(xs, ys, indexing="ij")
            x = np.stack([gx.ravel(), gy.ravel()], axis=1)
        else:
            if self.lateral is None:
                raise ValueError("a 3D inflow needs its lateral extent (lateral = (lo, hi))")
            gx, gz, gy = np.meshgrid(xs, self._lateral_cells(), ys, indexing="ij")
            x = np.stack([gx.ravel(), gz.ravel(), gy.ravel()], axis=1)
        n = x.shape[0]
        u = np.zeros_like(x)
        u[:, 0] = self.profile_velocity(x[:, -1])
        return ParticleState(x, u, self.pressure(x[:, -1]), np.full(n, FLUID),
                             np.arange(n))

    def pressure(self, y) -> np.ndarray:
        """The buffer's hydrostatic pressure at heights ``y``, zero at its top row."""
        top = float(self.rows_y[-1])
        return self.rho * self.gravity_normal * np.maximum(top - np.asarray(y), 0.0)

    def upstream(self, state) -> np.ndarray:
        """Boolean (N,): the fluid particles upstream of the section (the buffer)."""
        return (state.kind == FLUID) & (state.x[:, 0] < self.position)

    def drive_rows(self, state, rows, dt: float):
        """Move the buffer particles ``rows`` by the profile over ``dt``, in place."""
        y = state.x[rows, -1]
        ux = self.profile_velocity(y)
        state.u[rows] = 0.0
        state.u[rows, 0] = ux
        state.x[rows, 0] += dt * ux

    def mirror(self, state, rows):
        """Free particles of ``rows`` upstream of the section: mirrored downstream of it,
        the streamwise velocity made positive. Returns how many."""
        back = rows[state.x[rows, 0] < self.position]
        if back.size:
            state.x[back, 0] = 2.0 * self.position - state.x[back, 0]
            state.u[back, 0] = np.abs(state.u[back, 0])
        return int(back.size)

    # -- the boundary condition's hooks ----------------------------------------------------
    def held(self, state):
        return self.upstream(state)

    def drive(self, ctx):
        """Move the buffer by its profile, and remember where the particles that passed
        the section got to: :meth:`inject` puts their successors ``length`` behind those
        places, on their rows."""
        s = ctx.state
        rows = np.flatnonzero(self.upstream(s))
        self.drive_rows(s, rows, ctx.dt)
        out = rows[s.x[rows, 0] >= self.position]
        self._crossed = (s.x[out].copy(), s.u[out].copy())

    def dirichlet(self, state, mask, values):
        return add_dirichlet(state, mask, values, self.upstream(state), self.pressure)

    def after_step(self, ctx):
        self.mirror(ctx.state, np.asarray(ctx.fluid, dtype=np.int64))

    def recycle(self, ids) -> bool:
        self.storage = np.concatenate([self.storage, ids])
        return True

    def inject(self, ctx):
        """The particles that refill the buffer behind those that passed its section this
        step (:meth:`drive`): ids from storage, oldest first, then new ones."""
        crossed, self._crossed = self._crossed, None
        if crossed is None or crossed[0].shape[0] == 0:
            return None
        x, u = crossed
        n = x.shape[0]
        take = min(n, self.storage.size)
        ids = np.concatenate([self.storage[:take], ctx.model.boundaries.mint(n - take)])
        self.storage = self.storage[take:]
        self.injected += n
        return self.refill(x, u, ids)

    def checkpoint(self) -> dict:
        return {"storage": self.storage, "injected": self.injected}

    def restore(self, saved: dict):
        self.storage = np.asarray(saved.get("storage", np.zeros(0)),
                                  dtype=np.int64).reshape(-1)
        self.injected = int(saved.get("injected", 0))
        self._crossed = None

    def counters(self) -> dict:
        return {"particles_injected": self.injected,
                "particles_in_storage": int(self.storage.size)}

    def refill(self, x, u, ids) -> ParticleState:
        """The particles that take the places of buffer particles that passed the section
        this step: ``x``, ``u`` where the profile drove those (before the step's pressure
        correction, so on their rows), moved back ``length``; ids ``ids``."""
        x = np.array(x, dtype=float)
        x[:, 0] -= self.length
        return ParticleState(x, np.array(u, dtype=float), self.pressure(x[:, -1]),
                             np.full(x.shape[0], FLUID), ids)
