"""Runnable, self-documenting cases, registered by name.

Each case module provides ``PARAMETERS`` (its geometry), ``DEFAULTS`` (its changes to the
solver defaults), ``build(config) -> Model``, ``estimate_particles(config) -> int`` and
``compare(results) -> dict``; the first
docstring line says what it is and how long it runs.
"""
from __future__ import annotations

from ..parameters import SOLVER, ConfigError, validate
from . import (dam_break, flume, hydrostatic, incline, open_channel, poiseuille,
               porous_channel, rising_bubble)

CASES = {m.NAME: m for m in (hydrostatic, dam_break, poiseuille, flume, incline,
                              porous_channel, rising_bubble, open_channel)}


def get_case(name: str):
    try:
        return CASES[name]
    except KeyError:
        raise ConfigError(f"unknown case {name!r}; available: {', '.join(sorted(CASES))} "
                          f"(see `mpsimplicit list`)") from None


def configure(name: str, overrides: dict | None = None) -> dict:
    """Validated full configuration of case ``name`` with ``overrides`` applied."""
    case = get_case(name)
    return validate(SOLVER + case.PARAMETERS, overrides or {}, case.DEFAULTS)


def build(name: str, **overrides):
    """Build the model of case ``name``; returns ``(model, config)``.

    Refuses (``ConfigError``) when the case would hold more than ``max_particles``
    particles, before allocating anything."""
    config = configure(name, overrides)
    case = get_case(name)
    n = case.estimate_particles(config)
    if n > config["max_particles"]:
        raise ConfigError(f"l0 = {config['l0']:g} m gives about {n:,} particles, more than "
                          f"max_particles = {config['max_particles']:,}: use a larger l0, or "
                          f"raise max_particles if you mean it")
    return case.build(config), config


def summary(name: str) -> str:
    """First docstring line of the case."""
    return (get_case(name).__doc__ or "").strip().splitlines()[0]
