import numpy as np
import pytest

from mpsimplicit.neighbors import NeighborList


def lattice_points(dim, n, l0=1.0):
    """Cubic lattice of n^dim points, spacing l0."""
    ax = np.arange(n) * l0
    g = np.meshgrid(*([ax] * dim), indexing="ij")
    return np.stack([a.ravel() for a in g], axis=1)


def interior(x, margin):
    lo, hi = x.min(axis=0) + margin, x.max(axis=0) - margin
    return np.flatnonzero(np.all((x >= lo - 1e-12) & (x <= hi + 1e-12), axis=1))


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def neighbors_for(x, cutoff, period=None, skin=0.0):
    d = x.shape[1]
    nl = NeighborList(cutoff, skin, np.zeros(d) if period is None else period)
    nl.build(x)
    return nl
