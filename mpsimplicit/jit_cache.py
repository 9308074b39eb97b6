"""Whether Numba's on-disk cache holds the package's kernels.

Every kernel is compiled with ``cache=True``: the first run compiles them (tens of seconds
on two cores) and writes the machine code beside the installed package; later runs load
it in under a second. :func:`kernels_cached` tells the two apart before the first step,
so a run can say why that step takes long.
"""
from __future__ import annotations

from .neighbors import _jit


def kernels_cached() -> bool | None:
    """True if the cache index of the neighbour list's displacement check is present and
    current for its source (the kernels are then most likely all cached), False if not,
    None if Numba's cache cannot be inspected. The check runs in every case, every
    dimension and every pressure model. This reads Numba's cache internals, so any
    failure gives None rather than an error."""
    try:
        index = _jit.max_displacement2._cache._cache_file._load_index()
        return bool(index)
    except Exception:       # noqa: BLE001 - internals of another package: never fail a run
        return None
