"""The pressure models, one line each, by ``NAME`` (the ``pressure`` option)."""
from __future__ import annotations

from .implicit.projection import ImplicitPressure
from .weakly_compressible import WeaklyCompressible

PRESSURE = {cls.NAME: cls for cls in (
    ImplicitPressure,       # the PPE, semi-implicit MPS (Koshizuka & Oka 1996)
    WeaklyCompressible,     # the Tait equation of state, WC-MPS (Shakibaeinia & Jin 2010)
)}
