"""The MPS step of Koshizuka & Oka (1996), one named call per stage.

The pressure stage is the only place the two pressure models differ: ``implicit`` solves
the pressure Poisson equation (semi-implicit MPS), ``weakly_compressible`` evaluates the
Tait equation of state (WC-MPS). Everything else (neighbours, explicit terms, walls,
gradient, collisions, output) is shared.
"""
from __future__ import annotations

import time
import warnings
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from .. import operators as ops
from ..boundaries import copy_dummy_pressure, wrap
from ..errors import BlowUpError
from ..particles import DUMMY, FLUID
from ..physics import (collision, multiphase, rheology, shifting, surface_tension,
                       turbulence, viscosity)
from ..pressure.implicit import (SOURCES, SourceInputs, Truncation, assemble,
                                detect_free_surface, hydrostatic_surface_values)
from ..pressure.implicit.solver import SolveResult
from ..pressure.weakly_compressible import tait
from . import _jit


@dataclass
class StepInfo:
    """What one step did."""

    dt: float
    solve: SolveResult
    n_unknowns: int
    n_surface: int
    n_removed: int


@contextmanager
def phase(model, name):
    t0 = time.perf_counter()
    yield
    model.timers[name] = model.timers.get(name, 0.0) + time.perf_counter() - t0


def step(model, dt: float) -> StepInfo:
    """Advance ``model.state`` by ``dt``."""
    with phase(model, "neighbors"):
        model.update_neighbors(reorder=True)
    if model.buffers:
        model.invalidate_fluid_rows()    # the last step's correction may have moved
    s = model.state                      # particles into or out of a buffer
    fluid = model.fluid_rows
    with phase(model, "explicit"):
        if model.phases is not None:
            # two fluids: each particle's fraction, density and viscosity (kept through
            # the step; a reorder permutes them with the state)
            model.props = model.phases.properties(model.geometry(), s)
        # the PPE's particles only: the source is read there (dummies take no part)
        n_old = (number_density(model, rows=np.flatnonzero(s.kind != DUMMY))
                 if model.source_needs_old_density else None)
        # porous zones: (phi, D, c) at the step's start (physics/porous.py), else None
        porous = (None if model.porous is None
                  else model.porous.coefficients(s.x, s.u, dt))
        acc = explicit_acceleration(model, fluid, dt, porous)
        u_star = predict(model, acc, dt, fluid, porous)
    with phase(model, "neighbors"):
        # once the particles move about a skin in a step, this rebuild is the step's only
        # one (the correction moves them too little for the next step's): so it too stores
        # them in cell order, or the storage order decays with the flow
        carry = (u_star, n_old) + (() if porous is None else porous)
        _, carry = model.update_neighbors(reorder=True, carry=carry)
        u_star, n_old = carry[:2]
        porous = None if porous is None else carry[2:]
        fluid = model.fluid_rows
    with phase(model, "free_surface"):
        n_star, count, div_u = predicted_density(model)
        surface = free_surface(model, n_star, count)
        if porous is not None and not model.porous_surface_warned:
            warn_surface_in_porous_zone(model, surface)
    if model.pressure_model == "implicit":
        with phase(model, "assembly"):
            system, b = pressure_system(model, n_star, n_old, surface, dt, div_u)
            if porous is not None:
                b = b / porous[2][system.rows]      # the PPE for the density rho / c
            if system.dirichlet_rhs is not None:
                b = b + system.dirichlet_rhs        # the buffers' known pressures
            if model.reference is not None:
                # a filled domain: the Neumann problem is solvable only for a source of
                # zero sum (the constant is its null vector); the held particle then
                # sets the level and is no sink
                b = b - b.mean()
        result = solve_pressure(model, system, b)
        n_unknowns = system.rows.size
    else:
        with phase(model, "equation_of_state"):
            result = state_equation_pressure(model, n_star, surface)
        n_unknowns = 0
    with phase(model, "correction"):
        scale = None if porous is None else porous[2]
        if model.props is not None:
            # two fluids: u = u* - (dt / rho_i) grad p (Shakibaeinia & Jin 2012), whose
            # divergence pairs the mobilities as the PPE's entries do (docs/method.md)
            scale = model.rho / model.props.rho
        correct(model, dt, fluid, u_star, scale)
    with phase(model, "boundaries"):
        collide(model, dt, fluid)
    if model.shifting != "none":
        with phase(model, "shifting"):
            shift(model, fluid)
    with phase(model, "boundaries"):
        removed = boundaries(model, fluid)
    return StepInfo(dt, result, n_unknowns, int(surface.sum()), removed)


def number_density(model, rows=None):
    return ops.number_density(model.geometry(), model.weight, model.c_density.re, rows=rows)


def viscous_surface(model):
    """The free-surface particles at the step's start, for the gradient-corrected viscous
    term (which keeps the pair sum beside them): the PPE's test (``free_surface``) on
    the current positions, without the buffers' Dirichlet rows; None for the pair sum."""
    if model.viscous_operator == "pair":
        return None
    s = model.state
    if model.reference is not None:
        return np.zeros(s.n, dtype=bool)
    n, count = ops.density_and_count(model.geometry(), model.weight, model.c_density.re)
    return detect_free_surface(s.kind, n, count, model.c_density.n0, model.c_density.count,
                               model.beta, model.beta_count)


def explicit_acceleration(model, fluid, dt, porous=None):
    """Viscosity plus body force for the fluid particles (N, d); with an implicit viscous
    term, the acceleration of its backward-Euler step of length ``dt``. ``porous``: the
    step's ``(phi, D, c)`` in porous zones (``physics/porous.py``): the body force and the
    pressure gradient scale with ``phi``, and an implicit viscous step takes the drag
    ``D`` into its matrix (the explicit term leaves it to :func:`predict`)."""
    acc = np.zeros_like(model.state.u)
    nu = model.nu
    strain = None
    mirror = "find"
    if model.rheology != "newtonian":
        mirror = viscosity.wall_mirror(model.state.x, model.state.kind, model.walls,
                                       model.wall_velocity, 0.5 * model.l0)
        strain = ops.strain_rate(model.geometry(), model.state.u, model.weight,
                                 model.c_gradient, rows=fluid, wall_mirror=mirror)
        # fluid rows anew; wall and dummy particles keep the cap (the wall planes' pairs
        # take the fluid particle's own viscosity)
        rheology.apparent_viscosity(strain, model.state.p, fluid, model.nu_app, **model.hb)
        nu = model.nu_app
    if model.turbulence == "sps":
        model.nu_t[:] = 0.0
        turbulence.sps_viscosity(model.geometry(), model.state.u, model.weight,
                                 model.c_gradient, model.l0, model.smagorinsky, fluid,
                                 model.nu_t, strain=strain)
        nu = nu + model.nu_t
    if model.phases is not None:
        return two_fluid_acceleration(model, fluid)
    if model.viscous_implicit:
        # backward Euler on the velocity the body force and the last pressure gradient
        # leave, the gradient then handed back for the projection. With the body force
        # alone in the solve, a stiff viscosity damps near the walls the part of dt f that
        # the pressure balances (gravity's normal component), and the PPE then finds too
        # little pressure there (5-8% low at the bed of the viscoplastic incline)
        grad = ops.gradient(model.geometry(), model.state.p, model.weight,
                            model.c_gradient, rows=fluid, minimum=True,
                            variant=model.gradient)[fluid] / model.rho
        force, drag = model.body_force - grad, None
        if porous is not None:
            phi, rate, c = (a[fluid] for a in porous)
            force, drag = phi[:, None] * force, dt * rate
        viscosity.implicit_acceleration(model.geometry(), model.state.u, nu, model.weight,
                                        model.c_laplacian, fluid, model.state.kind,
                                        model.walls, dt, force, acc,
                                        wall_velocity=model.wall_velocity,
                                        d_min=0.5 * model.l0, lap_kind=model.lap_kind,
                                        lap_coef=model.lap_coef, mirror=mirror, drag=drag,
                                        operator=model.viscous_operator,
                                        surface=viscous_surface(model))
        # handed back as the projection will take it off: damped by the drag
        acc[fluid] += grad if porous is None else c[:, None] * grad
        return acc
    if model.nu > 0 or model.turbulence != "none" or strain is not None:
        viscosity.acceleration(model.geometry(), model.state.u, nu, model.weight,
                               model.c_laplacian, fluid, acc, kind=model.state.kind,
                               walls=model.walls, wall_velocity=model.wall_velocity,
                               d_min=0.5 * model.l0, lap_kind=model.lap_kind,
                               lap_coef=model.lap_coef, wall_friction=model.wall_friction,
                               nu_molecular=model.nu if strain is None else None,
                               operator=model.viscous_operator,
                               surface=viscous_surface(model))
    if porous is None:
        _jit.add_body_force(fluid, acc, model.body_force)
    else:
        _jit.add_scaled_body_force(fluid, acc, model.body_force, porous[0])
    return acc


def two_fluid_acceleration(model, fluid):
    """Explicit terms with two fluids (``physics/multiphase.py``): the viscous term
    ``(1 / rho_i) [sum_j mu_ij (u_j - u_i) K_ij + (grad u)^T . grad mu]`` (harmonic
    ``mu_ij``; a turbulent ``nu_t`` adds ``rho_i nu_t`` to ``mu_i``), the surface force and
    the body force."""
    props = model.props
    acc = np.zeros_like(model.state.u)
    mu = props.mu if model.nu_t is None else props.mu + props.rho * model.nu_t
    # the kernels take nu = mu / rho_0 (harmonic mean of mu), scaled by rho_0 / rho_i after
    viscosity.acceleration(model.geometry(), model.state.u, mu / model.rho, model.weight,
                           model.c_laplacian, fluid, acc, kind=model.state.kind,
                           walls=model.walls, wall_velocity=model.wall_velocity,
                           d_min=0.5 * model.l0, lap_kind=model.lap_kind,
                           lap_coef=model.lap_coef, wall_friction=model.wall_friction,
                           nu_molecular=float(model.phases.nu.min()),
                           operator=model.viscous_operator, surface=viscous_surface(model))
    multiphase.transposed_stress(model.geometry(), model.state.u, mu / model.rho,
                                 props.fraction, model.weight, model.c_gradient, fluid, acc)
    acc[fluid] *= (model.rho / props.rho[fluid])[:, None]
    if model.phases.sigma > 0:
        surface_tension.acceleration(model.geometry(), props.fraction,
                                     float(model.phases.rho.mean()), model.phases.sigma,
                                     model.weight, model.c_interface, fluid, acc)
    _jit.add_body_force(fluid, acc, model.body_force)
    return acc


def predict(model, acc, dt, fluid, porous=None):
    """``u* = u + dt a``, ``x* = x + dt u*``; returns ``u*`` of all particles. In porous
    zones with the explicit viscous term, ``u* = (u + dt a) / (1 + dt D)`` (the implicit
    drag; an implicit viscous step has it in its solve already)."""
    s = model.state
    if model.buffers:
        model.drive_buffers(dt)      # the buffers move as their boundaries say
    if porous is None or model.viscous_implicit:
        _jit.predict(fluid, s.u, s.x, acc, dt)
    else:
        _jit.predict_damped(fluid, s.u, s.x, acc, dt, porous[1])
    return s.u.copy()


def warn_surface_in_porous_zone(model, surface):
    """Warn once if free-surface fluid particles lie inside a porous zone, where the
    discharge-velocity form moves the surface at ``phi`` times its speed
    (``physics/porous.py``)."""
    s = model.state
    k = model.porous.surface_inside(s.x, surface, s.kind == FLUID)
    if k:
        model.porous_surface_warned = True
        warnings.warn(f"{k} free-surface particles are inside a porous zone: this porous "
                      f"model carries the discharge velocity, so a free surface inside the "
                      f"medium moves at phi (the zone's porosity) times its true speed, "
                      f"and the water it holds is not corrected for the porosity (the "
                      f"model is meant for saturated, submerged beds; docs/method.md, "
                      f"'Porous media')", RuntimeWarning, stacklevel=2)


def predicted_density(model):
    """Number density and neighbour count at the predicted positions, and the divergence
    of ``u*`` there for the PPE's particles when its source needs it (else ``None``), in
    one pass over the pairs: ``(n*, count, div_u)``."""
    g = model.geometry()
    if model.pressure_model == "implicit" and SOURCES[model.source][1] == "div_u":
        return ops.density_count_and_divergence(g, model.state.u, model.weight,
                                                model.c_density.re, model.c_gradient,
                                                with_divergence=model.state.kind != DUMMY)
    n_star, count = ops.density_and_count(g, model.weight, model.c_density.re)
    return n_star, count, None


def free_surface(model, n_star, count=None):
    if model.reference is not None:
        # a domain that fluid fills: no free surface; the PPE particle nearest the
        # reference point holds p = 0
        s = model.state
        surface = np.zeros(s.n, dtype=bool)
        cand = np.flatnonzero(s.kind == FLUID)
        d2 = ((s.x[cand] - model.reference) ** 2).sum(axis=1)
        surface[cand[np.argmin(d2)]] = True
        return surface
    if count is None:
        count = ops.neighbor_count(model.geometry(), model.c_density.re)
    surface = detect_free_surface(model.state.kind, n_star, count, model.c_density.n0,
                                  model.c_density.count, model.beta, model.beta_count)
    if model.buffers:
        surface |= model.buffer_mask()   # Dirichlet rows: the buffers' own pressures
    return surface


def pressure_system(model, n_star, n_old, surface, dt, div_u=None):
    """The PPE system and its right-hand side; ``div_u``: the divergence of ``u*`` when
    :func:`predicted_density` computed it (else computed here if the source needs it)."""
    s = model.state
    shift = model.rho * model.compressibility / dt**2
    truncate = model.c_amg is not None and model.amg_matrix == "truncated"
    ratio = None if model.props is None else model.props.rho / model.rho
    known = model.buffer_pressure(surface) if model.buffers else None
    model.surface_values = None
    if model.surface_pressure == "hydrostatic" and model.reference is None:
        # the surface particles' Dirichlet values (a buffer's own pressures win there)
        rho = model.rho if model.props is None else model.props.rho
        vals = hydrostatic_surface_values(s.x, model.neighbors.indptr,
                                          model.neighbors.indices, model.period, surface,
                                          model.c_density.re, model.body_force,
                                          0.5 * model.l0, rho)
        if known is not None:
            vals = np.where(model.buffer_mask(), known, vals)
        known = model.surface_values = vals
    system = assemble(s.x, model.neighbors, s.kind, surface, model.weight, model.c_laplacian,
                      shift, kind_lap=model.lap_kind, coef=model.lap_coef,
                      workspace=model.workspace,
                      amg_floor=model.amg_floor if truncate else None,
                      density_ratio=ratio, dirichlet_values=known)
    # the compact-radius matrix of the AMG hierarchy, made only when the solver asks
    if truncate:
        system.hierarchy_matrix = Truncation(model.amg_floor, system.kept_nnz)
    elif model.c_amg is not None:
        system.hierarchy_matrix = lambda: assemble(s.x, model.neighbors, s.kind, surface,
                                                   model.weight, model.c_amg, shift,
                                                   kind_lap=model.lap_kind,
                                                   coef=model.amg_lap_coef,
                                                   density_ratio=ratio).A
    func, needs = SOURCES[model.source]
    g = model.geometry()
    if needs == "div_u" and div_u is None:
        div_u = ops.divergence(g, s.u, model.weight, model.c_gradient, rows=system.rows)
    dn_dt = (ops.density_rate(g, s.u, model.weight, model.c_density.re, rows=system.rows)
             if needs == "dn_dt" else None)
    src = func(SourceInputs(n_star, model.c_density.n0, n_old, div_u, model.rho, dt, dn_dt),
               model.source_gamma)
    return system, src[system.rows]


def solve_pressure(model, system, b):
    s = model.state
    if not np.all(np.isfinite(b)):
        raise BlowUpError(f"the PPE source is not finite in {int((~np.isfinite(b)).sum())} "
                          f"rows: the particle state has broken down")
    try:
        p, result = model.solver.solve(system.A, b, x0=s.p[system.rows],
                                       hierarchy_matrix=system.hierarchy_matrix,
                                       ids=s.id[system.rows], diagonal=system.diagonal)
    except (RuntimeError, ArithmeticError, ValueError) as err:
        raise BlowUpError(f"the pressure solve failed ({err}); the particle distribution has "
                          f"broken down (a smaller time step or cfl may help)") from err
    model.timers["amg_setup"] = model.timers.get("amg_setup", 0.0) + result.setup_time
    model.timers["cg_solve"] = model.timers.get("cg_solve", 0.0) + result.solve_time
    s.p[:] = 0.0
    # negative pressures are clipped at a free surface's level, kept in a filled domain
    s.p[system.rows] = p if model.reference is not None else np.maximum(p, 0.0)
    if model.surface_values is not None:     # the surface particles hold their values
        held = model.surface_values > 0.0
        s.p[held] = model.surface_values[held]
    if model.buffers:
        model.hold_buffer_pressures()
    copy_dummy_pressure(s)
    return result


def state_equation_pressure(model, n_star, surface):
    """WC-MPS: Tait pressure for fluid and wall particles, zero on the surface, clipped
    at zero, dummies copied from their wall particle. With ``density_smoothing = a > 0``
    the number density is first blended with its neighbour average (Koshizuka & Oka 1996,
    seed Sec. 7.2.3): ``(1 - a) n* + a n_bar``."""
    s = model.state
    a = model.density_smoothing
    if a > 0:
        n_bar = ops.neighbor_average(model.geometry(), n_star, model.weight,
                                     model.c_density.re, use=s.kind != DUMMY)
        n_star = (1.0 - a) * n_star + a * n_bar
    p = tait(n_star, model.c_density.n0, model.rho, model.sound_speed, model.eos_gamma)
    p[surface | (s.kind == DUMMY)] = 0.0
    s.p[:] = np.maximum(p, 0.0)
    if model.buffers:
        model.hold_buffer_pressures()
    copy_dummy_pressure(s)
    return SolveResult(0, 0.0, True, 0.0, 0.0)


def correct(model, dt, fluid, u_star, scale=None):
    """``u = u* - (dt/rho) grad p`` (minimum-pressure gradient), ``x += dt (u - u*)``;
    ``scale``: (N,) factor on the gradient, ``c = phi / (1 + dt D)`` of porous zones or
    ``rho_0 / rho_i`` of two fluids."""
    s = model.state
    grad = ops.gradient(model.geometry(), s.p, model.weight, model.c_gradient, rows=fluid,
                        minimum=True, variant=model.gradient)
    if scale is None:
        _jit.correct(fluid, s.u, s.x, grad, u_star, dt / model.rho, dt)
    else:
        _jit.correct_scaled(fluid, s.u, s.x, grad, u_star, scale, dt / model.rho, dt)


def collide(model, dt, fluid):
    s = model.state
    if model.collision_distance > 0:
        collision.apply(s, fluid, model.neighbors, model.collision_distance,
                        model.restitution, dt)
    model.walls.bounce(s, fluid, model.restitution)


def shift(model, fluid):
    """Particle shifting (``physics/shifting.py``), then the wall bounce again."""
    model.update_neighbors()
    n = number_density(model)
    dr = np.zeros_like(model.state.x)
    shifting.displacement(model.geometry(), model.weight, model.c_density, fluid, n,
                          model.shifting_coefficient, model.shifting_surface, model.l0, dr)
    model.state.x[fluid] += dr[fluid]
    model.walls.bounce(model.state, fluid, model.restitution)


def boundaries(model, fluid=None) -> int:
    """Periodic wrap, outflow removal and, with inflows, the free particles of ``fluid``
    that crossed back upstream of an inlet mirrored and the buffers refilled (from the
    removed particles, the storage); returns the number of particles removed."""
    s = model.state
    wrap(s.x, model.period, model.period_lo)
    if model.inflows and fluid is not None:
        model.mirror_at_inlets(fluid)
    removed = model.remove_outflow()
    if model.inflows:
        model.inject()
    return removed
