"""Self-describing parameters: name, SI unit, meaning, valid range, default.

The one table of solver parameters (:data:`SOLVER`) and each case's geometry table drive
validation, ``mpsimplicit list`` and the reference docs. Radii are given as multiples of
``l0``. Unknown keys, wrong types and out-of-range values raise :class:`ConfigError` naming
the key, the value and what is allowed.
"""
from __future__ import annotations

import difflib

from dataclasses import dataclass, field, replace
import json
import math


class ConfigError(ValueError):
    """Invalid configuration: the message names the parameter and the valid range."""


@dataclass(frozen=True)
class Parameter:
    name: str
    type: str                 # "float", "int", "str", "vector"
    default: object
    unit: str
    meaning: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False    # True: value must be > low (else >= low)
    high_open: bool = False
    choices: tuple = field(default=())
    group: str = ""           # section of a case file (see GROUPS); "" -> set by the table

    def allowed(self) -> str:
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.low is None and self.high is None:
            return f"any {self.type}"
        lo = "" if self.low is None else f"{self.low:g} {'<' if self.low_open else '<='} "
        hi = "" if self.high is None else f" {'<' if self.high_open else '<='} {self.high:g}"
        return f"{lo}{self.name}{hi}"

    TYPE_WORDS = {"float": "number", "int": "integer", "str": "string",
                  "vector": "list of numbers", "points": "list of points (lists of numbers)",
                  "boxes": "list of boxes (lists of 4 or 6 numbers)"}

    def parse(self, value, strict: bool = False):
        """Convert ``value`` and check it. ``strict`` (values from a case file): the value
        must already have the right type; otherwise strings are converted (``--set``)."""
        try:
            v = self._convert(value, strict)
        except (TypeError, ValueError, OverflowError):
            word = self.TYPE_WORDS[self.type]
            article = "an" if word[0] in "aeiou" else "a"
            raise ConfigError(f"{self.name} = {value!r}: expected {article} {word}"
                              f" ({self.allowed()}) [{self.unit}]") from None
        self.check(v)
        return v

    def _convert(self, value, strict=False):
        if isinstance(value, bool):
            raise TypeError
        if strict and isinstance(value, str) and self.type != "str":
            raise TypeError
        if self.type == "float":
            v = float(value)
            if not math.isfinite(v):
                raise ValueError
            return v
        if self.type == "int":
            if isinstance(value, str):
                return int(value)
            if isinstance(value, float) and (strict or value != int(value)):
                raise ValueError
            return int(value)
        if self.type == "str":
            if not isinstance(value, str):
                raise TypeError
            return value
        if self.type == "vector":
            if isinstance(value, str):
                value = [s for s in value.strip("[]() ").split(",") if s.strip()]
            if not isinstance(value, (list, tuple)):
                raise TypeError
            v = [_number(s, strict) for s in value]
            if not v and self.default != []:     # an empty list only where it is the default
                raise ValueError
            return v
        if self.type == "points":         # "x,y; x,y" or "[[x, y], [x, y]]"
            value = _list_of_lists(value)
            pts = []
            for pt in value:
                pt = [pt] if isinstance(pt, (int, float)) and not isinstance(pt, bool) else pt
                if not isinstance(pt, (list, tuple)) or not pt or len(pt) > 3:
                    raise ValueError
                pts.append([_number(c, strict) for c in pt])
            return pts
        if self.type == "boxes":          # "[[x0, y0, x1, y1], ...]" or "x0,y0,x1,y1; ..."
            value = _list_of_lists(value)
            boxes = []
            for box in value:
                if not isinstance(box, (list, tuple)) or len(box) not in (4, 6):
                    raise ValueError
                boxes.append([_number(c, strict) for c in box])
            return boxes
        raise TypeError

    def check(self, v):
        if self.choices and v not in self.choices:
            raise ConfigError(f"{self.name} = {v!r} is not valid: use {self.allowed()}")
        if self.type in ("float", "int"):
            bad = ((self.low is not None and (v <= self.low if self.low_open else v < self.low))
                   or (self.high is not None
                       and (v >= self.high if self.high_open else v > self.high)))
            if bad:
                raise ConfigError(f"{self.name} = {v!r} is out of range: need {self.allowed()}"
                                  f" [{self.unit}]")


def _list_of_lists(value):
    """A list of lists as given: from a case file as is, from ``--set`` as JSON
    (``"[[1, 2], [3, 4]]"``) or as ``"1,2; 3,4"``."""
    if isinstance(value, str):
        text = value.strip()
        if text.startswith("["):
            value = json.loads(text)
        else:
            value = [[s for s in part.split(",") if s.strip()]
                     for part in text.split(";") if part.strip()]
    if not isinstance(value, (list, tuple)):
        raise TypeError
    return value


def _number(value, strict):
    if isinstance(value, bool) or (strict and isinstance(value, str)):
        raise TypeError
    v = float(value)
    if not math.isfinite(v):
        raise ValueError
    return v


P = Parameter
WEIGHT_NAMES = ("koshizuka", "shakibaeinia_jin")
SOURCE_NAMES = ("koshizuka_oka", "tanaka_masunaga", "khayyer_gotoh")

#: Solver parameters shared by every case (a case may change their defaults).
SOLVER = [
    P("l0", "float", 0.01, "m", "initial particle spacing", 0.0, low_open=True),
    P("rho", "float", 1000.0, "kg/m^3", "fluid density", 0.0, low_open=True),
    P("nu", "float", 1.0e-6, "m^2/s",
      "kinematic viscosity (a Newtonian fluid; a herschel_bulkley rheology sets its own)",
      0.0),
    P("body_force", "vector", [0.0, -9.81], "m/s^2",
      "body force per unit mass (gravity, a driving force, or gravity tilted for a slope); "
      "one component per dimension"),
    P("wall_velocity", "str", "no_slip", "-",
      "wall velocity in the viscous term: no_slip (Morris et al. 1997 mirror, zero at the "
      "wall surface) or zero (wall particles at rest, original MPS)",
      choices=("no_slip", "zero")),
    P("wall_friction", "str", "laminar", "-",
      "wall stress with no_slip walls: laminar (viscous stress of the resolved profile) or "
      "log_law (smooth-wall law of the wall, Launder & Spalding 1974, for turbulent flows "
      "whose wall layer the spacing does not resolve)", choices=("laminar", "log_law")),
    P("viscous_operator", "str", "pair", "-",
      "viscous Laplacian: pair (the plain MPS pair sum) or gradient_corrected (each pair "
      "less its first-order term, Fatehi & Manzari 2011: exact for linear velocity fields "
      "on disordered particles; no-slip or resting walls)",
      choices=("pair", "gradient_corrected")),
    P("weight", "str", "koshizuka", "-", "weight function", choices=WEIGHT_NAMES),
    P("re_density", "float", 2.1, "l0", "radius of number density and free surface", 1.0,
      low_open=True),
    P("re_gradient", "float", 3.0, "l0", "radius of the pressure gradient", 1.0, low_open=True),
    P("re_laplacian", "float", 4.0, "l0",
      "radius of the Laplacian (viscosity and PPE), Koshizuka & Oka's; 3.0 (the seed's) "
      "makes a step 20-25% cheaper with noisier pressure (docs/operators.md)", 1.0,
      low_open=True),
    P("scheme", "str", "default", "-",
      "operator set: default (the package defaults, as validated), standard (Koshizuka & Oka "
      "1996 operators) or accurate (corrected gradient, higher-order Laplacian); a preset "
      "fills the keys a case file or --set does not give (docs/operators.md)",
      choices=("default", "standard", "accurate")),
    P("gradient", "str", "koshizuka", "-",
      "pressure gradient: koshizuka (minimum pressure), corrected (matrix L_i, seed Eq. "
      "6.15) or symmetric (momentum conserving, after Khayyer & Gotoh 2008)",
      choices=("koshizuka", "corrected", "symmetric")),
    P("laplacian", "str", "koshizuka", "-",
      "Laplacian (viscosity and PPE): koshizuka (weight kernel) or khayyer_gotoh "
      "(higher-order, 2010; normalised on the lattice)",
      choices=("koshizuka", "khayyer_gotoh")),
    P("turbulence", "str", "none", "-",
      "turbulence closure: none or sps (SPS-LES, Gotoh et al. 2001)",
      choices=("none", "sps")),
    P("smagorinsky", "float", 0.15, "-", "SPS model constant Cs in nu_t = (Cs l0)^2 S, S = sqrt(2 S_ij S_ij)", 0.0),
    P("rheology", "str", "newtonian", "-",
      "fluid rheology: newtonian (viscosity nu) or herschel_bulkley (viscoplastic, "
      "Papanastasiou-regularised; physics/rheology.py)",
      choices=("newtonian", "herschel_bulkley")),
    P("hb_consistency", "float", 1.0e-3, "Pa s^n",
      "herschel_bulkley: consistency k in tau = tau_y + k gdot^n", 0.0, low_open=True),
    P("hb_index", "float", 1.0, "-",
      "herschel_bulkley: flow index n (1 Bingham, < 1 shear thinning)", 0.0, low_open=True),
    P("yield_stress", "float", 0.0, "Pa",
      "herschel_bulkley: yield stress tau_y (the cohesion c with a friction angle)", 0.0),
    P("friction_angle", "float", 0.0, "deg",
      "herschel_bulkley: Mohr-Coulomb friction angle, tau_y = c + max(p, 0) tan(angle)",
      0.0, 90.0, high_open=True),
    P("papanastasiou_m", "float", 1000.0, "s",
      "herschel_bulkley: regularisation m of Papanastasiou (1987), mu = ... + tau_y "
      "(1 - exp(-m gdot)) / gdot", 0.0, low_open=True),
    P("viscosity_max", "float", 0.0, "Pa s",
      "herschel_bulkley: cap of the apparent viscosity (required); with an explicit "
      "viscous term it limits dt <= visc_number l0^2 rho / viscosity_max", 0.0),
    P("viscous_integration", "str", "auto", "-",
      "viscous term in time: explicit (dt <= visc_number l0^2 / nu), implicit (backward "
      "Euler, a CG solve per component, no viscous limit) or auto (implicit for a "
      "non-Newtonian rheology, else explicit)", choices=("auto", "explicit", "implicit")),
    P("porous", "str", "none", "-",
      "porous zones (physics/porous.py): none, darcy (linear resistance, pore Reynolds "
      "number below about 10) or darcy_forchheimer (with the quadratic term); particles "
      "carry the discharge velocity (seed Ch. 5, Shao 2010), for saturated beds",
      choices=("none", "darcy", "darcy_forchheimer")),
    P("porous_zones", "boxes", [], "m",
      "porous zones: boxes [[x_lo, y_lo, x_hi, y_hi], ...] (3D: six numbers, lower corner "
      "then upper), fixed in space"),
    P("porosity", "float", 0.4, "-", "porosity phi of the porous zones", 0.0, 1.0,
      low_open=True),
    P("permeability", "float", 0.0, "m^2",
      "permeability K of the porous zones (required with porous zones)", 0.0),
    P("zone_porosity", "vector", [], "-",
      "porosity of each porous zone, in porous_zones' order (empty: porosity for all)"),
    P("zone_permeability", "vector", [], "m^2",
      "permeability of each porous zone, in porous_zones' order (empty: permeability for "
      "all)"),
    P("forchheimer", "float", 0.0, "-",
      "Forchheimer coefficient c_F of darcy_forchheimer (0: Ergun's 1.75 / sqrt(150 "
      "phi^3))", 0.0),
    P("multiphase", "str", "none", "-",
      "two immiscible fluids: none, or particle_fraction (PF-MPS, Shakibaeinia & Jin 2012; "
      "seed Ch. 6): density and viscosity from each particle's neighbourhood, a "
      "variable-density PPE (physics/multiphase.py)", choices=("none", "particle_fraction")),
    P("rho_2", "float", 1.204, "kg/m^3",
      "multiphase: density of the second fluid (phase 1; the case says which particles)",
      0.0, low_open=True),
    P("nu_2", "float", 1.5e-5, "m^2/s", "multiphase: kinematic viscosity of the second fluid",
      0.0),
    P("surface_tension", "float", 0.0, "N/m",
      "multiphase: surface tension coefficient sigma between the two fluids (CSF, "
      "Brackbill et al. 1992); 0: none", 0.0),
    P("capillary_cfl", "float", 0.1, "-",
      "multiphase with surface tension: dt <= capillary_cfl sqrt(rho_mean l0^3 / (2 pi "
      "sigma)), Brackbill et al. (1992)'s capillary limit (its stability bound is 1; at 0.1 "
      "the rising bubble's largest rise velocity is within 2% of that at half the step, "
      "docs/validation-findings.md)", 0.0, 1.0, low_open=True),
    P("re_interface", "float", 3.0, "l0",
      "multiphase: radius of the particle fractions and of the interface's normal and "
      "curvature", 1.0, low_open=True),
    P("pressure", "str", "implicit", "-",
      "pressure model: implicit (PPE, semi-implicit MPS) or weakly_compressible (Tait EOS)",
      choices=("implicit", "weakly_compressible")),
    P("eos_gamma", "float", 7.0, "-", "Tait exponent gamma (weakly_compressible)", 0.0,
      low_open=True),
    P("density_smoothing", "float", 0.0, "-",
      "weakly compressible: weight a of the neighbour average in n* before the equation of "
      "state, (1-a) n* + a n_bar (Koshizuka & Oka 1996, seed Sec. 7.2.3); 0: off. a = 1 "
      "removes the short-wave restoring force (the still tank blew up); 0.3 measured",
      0.0, 1.0, high_open=True),
    P("sound_speed", "float", 0.0, "m/s",
      "numerical sound speed c0 (weakly_compressible; 0: sound_speed_factor x the case's "
      "velocity scale)", 0.0),
    P("sound_speed_factor", "float", 10.0, "-",
      "c0 as a multiple of the case's velocity scale when sound_speed = 0", 1.0),
    P("source", "str", "tanaka_masunaga", "-", "PPE source term", choices=SOURCE_NAMES),
    P("source_gamma", "float", 0.01, "-", "density weight of the mixed (tanaka_masunaga) source",
      0.0, 1.0),
    P("beta", "float", 0.97, "-", "free surface if n* < beta n0", 0.0, 1.0, low_open=True),
    P("beta_count", "float", 0.85, "-",
      "auxiliary test: surface only if neighbour count < beta_count N0", 0.0, 1.0,
      low_open=True),
    P("surface_pressure", "str", "zero", "-",
      "Dirichlet pressure of the free-surface particles (implicit): zero, or hydrostatic "
      "(the hydrostatic pressure of the half spacing above them, rho l0/2 max(0, -f.n): "
      "the zero of p then lies at the surface, not half a spacing below it; for surfaces "
      "in hydrostatic balance, not for spray; docs/method.md)",
      choices=("zero", "hydrostatic")),
    P("compressibility", "float", 0.0, "1/Pa",
      "artificial compressibility alpha of Ikeda et al. (2001) in the PPE", 0.0),
    P("cg_rtol", "float", 1.0e-8, "-", "CG relative tolerance: ||r|| <= max(rtol ||b||, atol)",
      0.0, 1.0, low_open=True, high_open=True),
    P("cg_atol", "float", 0.0, "same as b", "CG absolute tolerance", 0.0),
    P("cg_maxiter", "int", 500, "-", "CG iteration limit", 1),
    P("amg_radius", "float", 2.1, "l0",
      "build the AMG hierarchy from the PPE on the pairs within this smaller radius "
      "(cheaper, CG still solves the PPE); 0 or >= re_laplacian: from the PPE itself", 0.0),
    P("amg_matrix", "str", "truncated", "-",
      "that compact-radius matrix: truncated (the PPE's own entries within amg_radius, "
      "each dropped entry added to the diagonal) or reassembled (the PPE assembled anew "
      "with the weight of radius amg_radius)", choices=("truncated", "reassembled")),
    P("amg_policy", "str", "refresh", "-",
      "AMG hierarchy: refresh (kept over steps with its finest level renewed every step), "
      "reuse (kept as built), both rebuilt by the rule in pressure/implicit/solver.py, or "
      "rebuild (new every step)", choices=("refresh", "reuse", "rebuild")),
    P("amg_rebuild_iterations", "int", 30, "-",
      "reuse policy: rebuild once the extra CG iterations since the last build exceed this",
      0),
    P("shifting", "str", "none", "-",
      "particle shifting after each step: none, or fickian (Lind et al. 2012 style, "
      "free-surface region left alone)", choices=("none", "fickian")),
    P("shifting_coefficient", "float", 0.01, "-",
      "A of the shift dr = -A l0^2 grad C per step", 0.0, 1.0),
    P("shifting_surface", "float", 0.98, "-",
      "particles with n < shifting_surface n0 are the free-surface region (not shifted)",
      0.0, 1.0),
    P("collision_distance", "float", 0.85, "l0", "collision model acts below this distance",
      0.0, 1.0),
    P("restitution", "float", 0.2, "-", "restitution of collisions and wall bounce", 0.0, 1.0),
    P("cfl", "float", 0.2, "-", "Courant number: dt <= cfl l0 / |u|max", 0.0, 1.0,
      low_open=True),
    P("visc_number", "float", 0.2, "-", "viscous limit: dt <= visc_number l0^2 / nu", 0.0,
      0.5, low_open=True),
    P("dt", "float", 0.0, "s", "fixed time step (0: automatic from the limits)", 0.0),
    P("dt_max", "float", 1.0e-3, "s", "largest automatic time step", 0.0, low_open=True),
    P("skin", "float", 0.4, "l0", "neighbour-list skin (rebuilt after skin/2 displacement)",
      0.0),
    P("t_end", "float", 1.0, "s", "simulated end time", 0.0, low_open=True),
    P("output_interval", "float", 0.05, "s", "time between output frames", 0.0,
      low_open=True),
    P("checkpoint_interval", "float", 0.0, "s",
      "simulated time between restart checkpoints (0: only at the end or on interrupt)", 0.0),
    P("max_particles", "int", 5_000_000, "-",
      "refuse to build a case with more particles than this (guards against a mistyped l0)",
      1),
    P("pressure_probes", "points", [], "m",
      "pressure probes: points, each with one coordinate per dimension, e.g. "
      "[[0.584, 0.02]]; kernel-averaged pressure of the fluid and wall particles", ),
    P("probe_radius", "float", 2.0, "l0", "averaging radius of the pressure probes", 0.0,
      low_open=True),
    P("level_gauges", "points", [], "m",
      "water-level gauges: horizontal positions (x in 2D, [x, y] in 3D); the level is the "
      "top of the connected fluid above that position"),
    P("probe_interval", "float", 0.0, "s", "time between probe samples (0: every step)", 0.0),
]

#: Sections of a case file, in the order the template writes them.
GROUPS = {
    "geometry": "case geometry and resolution",
    "fluid": "fluid properties and forcing",
    "porous": "porous zones (Darcy-Forchheimer resistance)",
    "multiphase": "two fluids (particle fractions) and surface tension",
    "operators": "MPS operators and neighbour search",
    "pressure": "pressure model, PPE source and linear solver",
    "collisions": "particle collisions, wall bounce and particle shifting",
    "time": "time stepping",
    "output": "output frames, checkpoints and size guard",
    "probes": "pressure probes and water-level gauges",
}
_GROUP_OF = {
    "l0": "geometry",
    "rho": "fluid", "nu": "fluid", "body_force": "fluid", "wall_velocity": "fluid",
    "wall_friction": "fluid", "viscous_operator": "fluid",
    "weight": "operators", "re_density": "operators", "re_gradient": "operators",
    "re_laplacian": "operators", "skin": "operators", "scheme": "operators",
    "gradient": "operators", "laplacian": "operators",
    "turbulence": "fluid", "smagorinsky": "fluid",
    "rheology": "fluid", "hb_consistency": "fluid", "hb_index": "fluid",
    "yield_stress": "fluid", "friction_angle": "fluid", "papanastasiou_m": "fluid",
    "viscosity_max": "fluid", "viscous_integration": "fluid",
    "porous": "porous", "porous_zones": "porous", "porosity": "porous",
    "permeability": "porous", "forchheimer": "porous", "zone_porosity": "porous",
    "zone_permeability": "porous",
    "multiphase": "multiphase", "rho_2": "multiphase", "nu_2": "multiphase",
    "surface_tension": "multiphase", "re_interface": "multiphase",
    "capillary_cfl": "multiphase",
    "collision_distance": "collisions", "restitution": "collisions",
    "shifting": "collisions", "shifting_coefficient": "collisions",
    "shifting_surface": "collisions",
    "cfl": "time", "visc_number": "time", "dt": "time", "dt_max": "time", "t_end": "time",
    "output_interval": "output", "checkpoint_interval": "output", "max_particles": "output",
    "pressure_probes": "probes", "probe_radius": "probes", "level_gauges": "probes",
    "probe_interval": "probes",
}
SOLVER = [p if p.group else replace(p, group=_GROUP_OF.get(p.name, "pressure"))
          for p in SOLVER]


def table(params) -> dict:
    return {p.name: p for p in params}


#: Operator presets (``scheme``): the values a preset gives to keys the user leaves unset.
#: ``standard`` is the plain method of Koshizuka & Oka (1996) (operators and radii) with the
#: mixed source: their density source alone blew up in every dam break tried (docs/
#: operators.md); ``accurate`` the corrected gradient (seed Eq. 6.15) with the higher-order
#: Laplacian of Khayyer & Gotoh (2010), the quietest pressure of the combinations measured
#: in the still tank (docs/operators.md).
PRESETS = {
    "default": {},
    "standard": {"gradient": "koshizuka", "laplacian": "koshizuka",
                 "source": "tanaka_masunaga", "re_density": 2.1, "re_gradient": 2.1,
                 "re_laplacian": 4.0, "shifting": "none"},
    "accurate": {"gradient": "corrected", "laplacian": "khayyer_gotoh",
                 "source": "tanaka_masunaga"},
}


def validate(params, overrides: dict, defaults: dict | None = None) -> dict:
    """Merge ``overrides`` into the defaults and check every value.

    ``defaults`` (a case's changes to the solver defaults) are applied first, then the
    preset named by ``scheme`` (:data:`PRESETS`), then ``overrides``.
    """
    tab = table(params)
    config = {p.name: p.default for p in params}
    preset = {}
    if "scheme" in tab:
        scheme = overrides.get("scheme", (defaults or {}).get("scheme", tab["scheme"].default))
        preset = PRESETS[tab["scheme"].parse(scheme)]
    for source in (defaults or {}), preset, overrides:
        for key, value in source.items():
            if key not in tab:
                close = difflib.get_close_matches(str(key), list(tab), n=3, cutoff=0.6)
                hint = f" (did you mean {', '.join(close)}?)" if close else ""
                raise ConfigError(f"unknown parameter {key!r}{hint}; valid: "
                                  f"{', '.join(sorted(tab))}")
            config[key] = tab[key].parse(value)
    return config


def solver_part(config: dict) -> dict:
    """The solver parameters of a full case configuration."""
    names = {p.name for p in SOLVER}
    return {k: v for k, v in config.items() if k in names}


def parse_assignments(items) -> dict:
    """``["l0=0.004", "t_end=1"]`` -> ``{"l0": "0.004", "t_end": "1"}``."""
    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"--set {item!r}: expected key=value, e.g. --set l0=0.004")
        out[key.strip()] = value.strip()
    return out


def markdown() -> str:
    """The reference table of every parameter (``docs/parameters.md`` is generated by
    ``python -m mpsimplicit.parameters > docs/parameters.md``)."""
    from .cases import CASES

    def rows(params, defaults):
        out = ["| name | default | unit | meaning | allowed |", "|---|---|---|---|---|"]
        for p in params:
            d = defaults.get(p.name, p.default)
            out.append(f"| `{p.name}` | `{d}` | {p.unit} | {p.meaning} | {p.allowed()} |")
        return out

    lines = ["# Parameters", "",
             "Generated from `mpsimplicit/parameters.py` and the case modules; set them with "
             "`--set key=value` or as keyword arguments of `mpsimplicit.run`. Radii are "
             "multiples of `l0`.", "", "## Solver (every case)", ""]
    lines += rows(SOLVER, {})
    for name, mod in sorted(CASES.items()):
        lines += ["", f"## Case `{name}`", "", mod.__doc__.strip().splitlines()[0], ""]
        lines += rows(mod.PARAMETERS, {})
        if mod.DEFAULTS:
            lines += ["", "Changed solver defaults: " + ", ".join(
                f"`{k} = {v:g}`" if isinstance(v, float) else f"`{k} = {v}`"
                for k, v in mod.DEFAULTS.items())]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(markdown(), end="")
