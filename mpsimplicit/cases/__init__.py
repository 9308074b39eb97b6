"""Runnable, self-documenting cases, registered by name.

Each case module provides ``PARAMETERS`` (its geometry), ``DEFAULTS`` (its changes to the
solver defaults), ``build(config) -> Model`` and ``compare(results) -> dict``; the first
docstring line says what it is and how long it runs.
"""
from __future__ import annotations

from ..parameters import SOLVER, ConfigError, validate
from . import dam_break, hydrostatic, poiseuille

CASES = {m.NAME: m for m in (hydrostatic, dam_break, poiseuille)}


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
    """Build the model of case ``name``; returns ``(model, config)``."""
    config = configure(name, overrides)
    return get_case(name).build(config), config


def summary(name: str) -> str:
    """First docstring line of the case."""
    return (get_case(name).__doc__ or "").strip().splitlines()[0]
