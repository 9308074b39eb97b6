"""Explicit physics models: viscosity and collisions."""
