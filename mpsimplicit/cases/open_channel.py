"""Open-channel flow fed by a recycling inflow, ending in a free outfall or a level outlet (the seed, Ch. 4); a laminar film by default, about 80 s.

A straight channel ``length`` long on a bed slope ``slope``; coordinates follow the bed (x
along it from the inlet section, y normal to it), gravity tilted. Water enters through
an inflow buffer (``boundaries/inflow.py``: the recycling boundary of Shakibaeinia & Jin
2010 that the seed uses) at ``inflow_depth`` with mean velocity ``inflow_velocity`` and
the profile ``inflow_profile``, and leaves over the free end of the bed at ``x =
length``; the particles that leave are stored and fed back in at the inlet.

The defaults are a laminar film (``nu = 1e-3 m^2/s``, slope 0.1, 0.02 m deep at ``l0 =
0.002 m``, 6 s of flow) that enters with the blunt 1/7-law profile (``power_law``) and
the discharge of Nusselt's film of that depth: downstream it must become Nusselt's steady
film (:func:`nusselt_film`), the half-parabola ``u = (g sin(theta) / nu) (h y - y^2 /
2)`` of depth ``h = (3 nu q / (g sin(theta)))^(1/3)``. ``compare()`` returns the profile, depth
and discharge at the gauge sections against it. The film is subcritical (Froude number
0.3): its depth is set from downstream, so an inflow depth other than Nusselt's does not
relax to his within the channel.

The case takes the corrected pressure gradient (``gradient = "corrected"``, seed Eq.
6.15) by default. The film's particles leave their lattice where the 1/7-law inflow
meets the bed, and on them Koshizuka & Oka's minimum-pressure gradient made the film 4-5%
too deep at h/l0 = 20, deeper than Nusselt's where the outfall's backwater draws it
down; the corrected gradient, exact for the hydrostatic (linear) pressure on any
particle cloud, gives the depth to 0.5% (docs/validation-findings.md, item 8).
``--set gradient=koshizuka`` (or ``scheme=standard``) restores the package default.

A level outlet (``outlet_depth > 0``, ``boundaries/outlet.py``) holds a tailwater level at
the end instead of the free outfall. The seed's Ch. 4 channel (3.6 m, 0.242 m deep at
0.206 m/s, water) is ``--set length=3.6 --set inflow_depth=0.242 --set
inflow_velocity=0.206 --set outlet_depth=0.242 --set nu=1e-6 --set slope=0 --set l0=0.01
--set dt_max=0.02 --set viscous_integration=explicit``; the seed ran it for 500 s (the
seed does not say what held its tailwater).
The seed's roughness model, ghost particles below the bed moving at ``e`` times the mean
velocity, is ``--set wall_velocity=zero --set ghost_velocity_coefficient=e``; the seed
fitted ``e`` per bed and spacing (its values: docs/method.md), and no value is validated
here.
"""
from __future__ import annotations

import numpy as np

from ..boundaries import Boundaries, Inflow, LevelOutlet, Outflow
from ..boundaries.inflow import PROFILES
from ..metrics import rrmse
from .flume import _gravity as flume_gravity, surface_profile
from ..parameters import ConfigError, Parameter as P
from ..particles import FLUID, ParticleState, fluid_block, layers_needed, plates
from .setup import Setup

NAME = "open_channel"
G = 9.81
PARAMETERS = [
    P("length", "float", 0.4, "m",
      "channel length from the inlet section to the free end (or the level outlet's "
      "section)", 0.0, low_open=True),
    P("inflow_depth", "float", 0.02, "m", "water depth at the inlet", 0.0, low_open=True),
    P("inflow_velocity", "float", 0.0, "m/s",
      "mean inflow velocity (0: the discharge of Nusselt's film inflow_depth deep, "
      "g sin(theta) h^2 / (3 nu))", 0.0),
    P("inflow_profile", "str", "power_law", "-",
      "inflow velocity profile: uniform (a plug, which meets a no-slip bed at its full "
      "speed), parabolic (a laminar film) or power_law (1/7, turbulent)",
      choices=PROFILES),
    P("slope", "float", 0.1, "-", "bed slope S0 (tan of the bed angle)", 0.0, 1.0),
    P("outlet_depth", "float", 0.0, "m",
      "tailwater depth held by a level outlet at the end (boundaries/outlet.py; 0: a "
      "free outfall)", 0.0),
    P("ghost_velocity_coefficient", "float", 0.0, "-",
      "the seed's bed roughness (Ch. 4, Eq. 4.1): the bed's wall and dummy particles "
      "carry e times the mean inflow velocity along x (needs wall_velocity = 'zero'); e "
      "is calibrated per bed and spacing, none here (0: a smooth bed)", 0.0),
    P("gauges", "vector", [0.25, 0.5, 0.75], "-",
      "sections compared by compare(), as fractions of the length"),
]
DEFAULTS = {"l0": 0.002, "nu": 1.0e-3, "viscous_integration": "implicit",
            "gradient": "corrected", "t_end": 6.0, "output_interval": 0.1}


def _angle(config) -> float:
    return float(np.arctan(config["slope"]))


def inflow_velocity(config) -> float:
    """The mean inflow velocity: the given one, or Nusselt's for the inflow depth."""
    if config["inflow_velocity"] > 0:
        return config["inflow_velocity"]
    th = _angle(config)
    if th <= 0 or config["nu"] <= 0:
        raise ConfigError("inflow_velocity = 0 asks for the discharge of Nusselt's film, "
                          "which needs slope > 0 and nu > 0: give inflow_velocity [m/s]")
    return G * np.sin(th) * config["inflow_depth"] ** 2 / (3.0 * config["nu"])


def nusselt_film(y, q, config):
    """Nusselt's steady laminar film of discharge ``q`` [m^2/s] on the case's slope: the
    velocity at heights ``y`` and the depth ``h = (3 nu q / (g sin(theta)))^(1/3)``."""
    gs = G * np.sin(_angle(config))
    nu = config["nu"]
    h = (3.0 * nu * q / gs) ** (1.0 / 3.0)
    y = np.clip(np.asarray(y, dtype=float), 0.0, h)
    return gs / nu * (h * y - 0.5 * y * y), h


def _layers(config) -> int:
    re_max = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian"))
    return layers_needed(re_max * config["l0"], config["l0"])


def make_inflow(config) -> Inflow:
    th = _angle(config)
    return Inflow(position=0.0, bed=0.0, depth=config["inflow_depth"],
                  velocity=inflow_velocity(config), l0=config["l0"],
                  layers=_layers(config) + 1, rho=config["rho"],
                  gravity_normal=G * np.cos(th), profile=config["inflow_profile"])


def derived(config: dict) -> dict:
    """Gravity along and normal to the bed."""
    return {"body_force": flume_gravity(config["slope"])}


def build(config: dict) -> Setup:
    l0, L = config["l0"], config["length"]
    h = config["inflow_depth"]
    if h < 3 * l0:
        raise ConfigError(f"inflow_depth = {h:g} m is under three spacings at l0 = {l0:g} m")
    inflow = make_inflow(config)
    nl = _layers(config)
    if L < 4 * inflow.length:
        raise ConfigError(f"length = {L:g} m is too short for the inlet buffer "
                          f"({inflow.length:g} m): give at least {4 * inflow.length:g} m")
    th = _angle(config)
    outlet = None
    if config["outlet_depth"] > 0:
        if config["outlet_depth"] < 3 * l0:
            raise ConfigError(f"outlet_depth = {config['outlet_depth']:g} m is under three "
                              f"spacings at l0 = {l0:g} m")
        outlet = LevelOutlet(position=L, bed=0.0, depth=config["outlet_depth"],
                             length=inflow.length, l0=l0, rho=config["rho"],
                             gravity_normal=G * np.cos(th))
    end = L if outlet is None else outlet.end
    # the bed from the inlet buffer's back to the end (the lower of two plates)
    walls, planes = plates([end + inflow.length], h + (nl + 2) * l0, l0, nl)
    bed = walls.take(np.flatnonzero(walls.x[:, 1] < 0))
    bed.x[:, 0] -= inflow.length
    e = config["ghost_velocity_coefficient"]
    if e > 0:
        if config["wall_velocity"] != "zero":
            raise ConfigError("ghost_velocity_coefficient > 0 gives the bed's particles a "
                              "velocity, which the no_slip wall extension does not read: "
                              "set wall_velocity = 'zero' (the seed's ghost particles)")
        bed.u[:, 0] = e * inflow.velocity
    water = fluid_block([end, h], l0)
    water.u[:, 0] = inflow.profile_velocity(water.x[:, 1])
    state = ParticleState.concatenate([bed, inflow.lattice(2), water])
    pad = (nl + 2) * l0
    boundaries = Boundaries(planes[:1], domain_lo=np.array([-inflow.length - pad, -1.0]),
                            domain_hi=np.array([end + 1.0, 10 * h + 1.0]),
                            conditions=[inflow, *([] if outlet is None else [outlet]),
                                        Outflow(axis=0, position=end)])
    return Setup(state, boundaries, velocity_scale=max(inflow.max_speed, np.sqrt(G * h)))


def estimate_particles(config: dict) -> int:
    """Particle count of ``build(config)`` (fluid, buffer and bed), without building it."""
    l0 = config["l0"]
    t = max(config[k] for k in ("re_density", "re_gradient", "re_laplacian")) * l0
    outlet = t + l0 if config["outlet_depth"] > 0 else 0.0
    return int((config["length"] + 2 * t + outlet) * (config["inflow_depth"] + t) / l0**2)


def section(frame, x0, l0, window=None):
    """The fluid particles within ``window`` (default ``l0``) of the section ``x = x0``:
    ``(y, u)`` (bed-normal height and along-bed velocity)."""
    w = l0 if window is None else window
    sel = (frame.kind == FLUID) & (np.abs(frame.x[:, 0] - x0) <= w)
    return frame.x[sel, 1], frame.u[sel, 0]


def section_discharge(frame, x0, l0, window=None):
    """Discharge through the section ``x = x0`` [m^2/s]: the along-bed velocity of the
    particles within ``window`` of it, times the area each holds (``l0^2``), over the
    window's width ``2 window``."""
    w = l0 if window is None else window
    _, u = section(frame, x0, l0, w)
    return float(u.sum()) * l0 * l0 / (2.0 * w)


def compare(results, t_from: float | None = None) -> dict:
    """At each gauge section (``gauges`` times the length), from ``t_from`` (default half
    the run) on, time-averaged: the depth (the gauge: top of the connected fluid) over
    the inflow depth, and the discharge over the inflow's. For Nusselt's film (slope > 0,
    ``inflow_velocity = 0``) also the velocity profile against his (RRMSE) and the depth
    over his."""

    cfg = results.config
    l0, L = cfg["l0"], cfg["length"]
    inflow = make_inflow(cfg)
    q_in = inflow.discharge()
    film = cfg["inflow_velocity"] <= 0
    t_from = 0.5 * cfg["t_end"] if t_from is None else t_from
    frames = [fr for fr in results if fr.time >= t_from - 1e-12]
    out = {"q_inflow": q_in, "t_from": t_from, "frames": len(frames), "sections": []}
    for g in cfg["gauges"]:
        x0 = g * L
        ys, us, depth, q = [], [], [], []
        for fr in frames:
            y, u = section(fr, x0, l0)
            ys.append(y)
            us.append(u)
            depth.append(float(surface_profile(fr, l0, [x0])[0]))
            q.append(section_discharge(fr, x0, l0, 2 * l0))
        row = {"x": x0, "fraction": g,
               "depth_over_inflow_depth": float(np.nanmean(depth)) / inflow.depth,
               "discharge_over_inflow": float(np.mean(q)) / q_in}
        if film:
            y, u = np.concatenate(ys), np.concatenate(us)
            ref, h = nusselt_film(y, q_in, cfg)
            row.update({"rrmse_u": rrmse(u, ref),
                        "depth_over_nusselt": float(np.nanmean(depth)) / h,
                        "nusselt_depth": h})
        out["sections"].append(row)
    return out
