"""Pressure models: ``implicit/`` (the PPE: source term, assembly, AMG-CG) and
``weakly_compressible`` (the Tait equation of state); registered in ``registry.py``."""
