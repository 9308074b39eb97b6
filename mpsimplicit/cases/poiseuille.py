"""Transient plane Poiseuille flow between plates, periodic along x (Morris et al. 1997).

Body-force driven from rest; seconds to run at L/l0 = 20. The pressure problem has no free
surface, so the Ikeda et al. (2001) compressibility term keeps the PPE definite. With
``lid_velocity = U`` the upper plate slides along x at ``U`` (Couette flow, started from
rest, with the body force on top of it if given). With
``rheology = herschel_bulkley`` the fluid is viscoplastic and ``compare`` measures the
approach to its steady plug-flow profile. With ``interface_height = h > 0`` the
fluid above ``y = h`` is a second one (``multiphase = particle_fraction``, ``rho_2``,
``nu_2``): two-layer Poiseuille flow, compared with its steady profile
(:func:`~mpsimplicit.physics.multiphase.two_layer_poiseuille`).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..boundaries import Boundaries, Periodic
from ..metrics import profile_rrmse
from ..parameters import ConfigError, Parameter as P
from ..particles import ParticleState, fluid_block, layers_needed, plates
from ..physics.multiphase import two_layer_poiseuille
from ..physics.rheology import plane_poiseuille
from .setup import Setup

NAME = "poiseuille"
PARAMETERS = [
    P("gap", "float", 1.0e-3, "m", "distance L between the plates", 0.0, low_open=True),
    P("length", "float", 2.0e-3, "m", "periodic length along x", 0.0, low_open=True),
    P("lid_velocity", "float", 0.0, "m/s",
      "velocity of the upper plate along x (0: both plates at rest; Couette flow)"),
    P("interface_height", "float", 0.0, "m",
      "two layers: the second fluid (rho_2, nu_2; multiphase = particle_fraction) fills "
      "the gap above this height (0: one fluid)", 0.0),
]
DEFAULTS = {"l0": 1.0e-3 / 20, "body_force": [2.0e-4, 0.0], "t_end": 0.1,
            "output_interval": 0.01, "compressibility": 1.0e-6, "dt_max": 1.0e-3}


def build(config: dict) -> Setup:
    l0, L, length = config["l0"], config["gap"], config["length"]
    re_max = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian")) * l0
    nl = layers_needed(re_max, l0)
    walls, planes = plates([length], L, l0, nl)
    U = config["lid_velocity"]
    if U:
        if config["rheology"] == "herschel_bulkley":
            raise ConfigError("lid_velocity with rheology = 'herschel_bulkley' has no "
                              "reference profile here: set lid_velocity = 0, or use a "
                              "newtonian fluid")
        planes[1] = replace(planes[1], velocity=(U, 0.0))
        walls.u[walls.x[:, 1] > L / 2, 0] = U       # the upper plate's particles move too
    water = fluid_block([length, L], l0)
    h = config["interface_height"]
    if h > 0:
        if config["multiphase"] != "particle_fraction":
            raise ConfigError("interface_height > 0 puts a second fluid above it: set "
                              "multiphase = 'particle_fraction' (with rho_2 and nu_2)")
        if h >= L or U or config["rheology"] != "newtonian":
            raise ConfigError(f"interface_height = {h:g} m needs 0 < h < gap = {L:g} m, "
                              f"plates at rest and a newtonian fluid")
        water.phase[:] = (water.x[:, 1] > h).astype(np.int8)
    state = ParticleState.concatenate([walls, water])
    period_len = round(length / l0) * l0
    pad = (nl + 2) * l0
    boundaries = Boundaries(planes, domain_lo=np.array([-pad, -pad]),
                            domain_hi=np.array([period_len + pad, L + pad]),
                            conditions=[Periodic([period_len, 0.0], np.zeros(2))])
    if config["rheology"] == "herschel_bulkley":
        u_max = float(steady_herschel_bulkley(np.array([L / 2]), config)[0])
    elif h > 0:
        u_max = float(steady_two_layer(np.linspace(0, L, 201), config).max())
    else:
        u_max = abs(config["body_force"][0]) * L**2 / (8 * config["nu"]) if config["nu"] else 0
        u_max = max(u_max, abs(U))
    return Setup(state, boundaries, velocity_scale=u_max or None)


def estimate_particles(config: dict) -> int:
    """Particle count of ``build(config)`` (fluid + wall layers), without building it."""
    l0 = config["l0"]
    t = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian")) * l0
    return int(config["length"] * (config["gap"] + 2 * t) / l0**2)


def analytic(y, t, F, nu, L, terms: int = 200, U: float = 0.0):
    """Morris, Fox & Zhu (1997) series solution ``u(y, t)``; plates at ``y = 0, L``. With
    ``U``, the upper plate moves at ``U`` from ``t = 0`` and the start-up Couette series
    ``U y / L + (2 U / pi) sum_n (-1)^n / n sin(n pi y / L) exp(-n^2 pi^2 nu t / L^2)``
    is added (the problem is linear)."""
    y = np.asarray(y, dtype=float)
    u = F / (2 * nu) * y * (L - y)
    for n in range(terms):
        k = 2 * n + 1
        u -= (4 * F * L**2 / (nu * np.pi**3 * k**3) * np.sin(k * np.pi * y / L)
              * np.exp(-(k**2) * np.pi**2 * nu * t / L**2))
    if U:
        u = u + U * y / L
        for n in range(1, 2 * terms + 1):
            u += (2 * U / np.pi * (-1) ** n / n * np.sin(n * np.pi * y / L)
                  * np.exp(-(n**2) * np.pi**2 * nu * t / L**2))
    return u


def steady_herschel_bulkley(y, config: dict):
    """Steady ``u(y)`` of the case's Herschel-Bulkley fluid (no friction angle), from
    :func:`mpsimplicit.physics.rheology.plane_poiseuille`."""
    return plane_poiseuille(y, config["body_force"][0], config["rho"], config["gap"],
                            config["hb_consistency"], config["hb_index"],
                            config["yield_stress"])


def steady_two_layer(y, config: dict):
    """Steady ``u(y)`` of the two layers (``interface_height > 0``)."""
    rho = (config["rho"], config["rho_2"])
    mu = (config["rho"] * config["nu"], config["rho_2"] * config["nu_2"])
    return two_layer_poiseuille(y, config["body_force"][0], rho, mu, config["gap"],
                                config["interface_height"])


def compare(results) -> dict:
    """RRMSE of the fluid x-velocity at every frame (t > 0) against the series solution,
    or, for a Herschel-Bulkley fluid or two layers, against the steady profile (the flow approaches it
    from rest, so only the late frames should match)."""
    def reference(y, t, cfg):
        if cfg.get("rheology", "newtonian") == "herschel_bulkley":
            return steady_herschel_bulkley(y, cfg)
        if cfg.get("interface_height", 0.0) > 0:
            return steady_two_layer(y, cfg)
        return analytic(y, t, cfg["body_force"][0], cfg["nu"], cfg["gap"],
                        U=cfg.get("lid_velocity", 0.0))

    return profile_rrmse(results, reference)
