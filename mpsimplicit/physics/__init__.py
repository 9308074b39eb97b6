"""Physics models behind one interface (``interface.py``): turbulence closures, rheology,
porous zones, two fluids, shifting, the viscous term and collisions; each family's
variants in ``registry.py``."""
