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


def pytest_collection_modifyitems(config, items):
    """The soak test runs only when its marker is asked for (-m soak)."""
    if "soak" in (config.getoption("markexpr") or ""):
        return
    skip = pytest.mark.skip(reason="the soak test runs only with -m soak (about 25 minutes)")
    for item in items:
        if "soak" in item.keywords:
            item.add_marker(skip)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def neighbors_for(x, cutoff, period=None, skin=0.0):
    d = x.shape[1]
    nl = NeighborList(cutoff, skin, np.zeros(d) if period is None else period)
    nl.build(x)
    return nl


def run_and_restart(tmp_path, case, t_end, output_interval, **overrides):
    """Run ``case`` to ``t_end`` in one go, and again to ``t_end / 2`` then restarted from
    its checkpoint to ``t_end``; returns the two runs' last frames (for bit-for-bit
    restart tests)."""
    from mpsimplicit import Simulation, cases, read

    for name, t in (("A", t_end), ("B", 0.5 * t_end)):
        m, c = cases.build(case, t_end=t, output_interval=output_interval, **overrides)
        Simulation(m, t, output_interval, path=tmp_path / name / "r.h5", case=case,
                   config=c).run()
    Simulation.restart(tmp_path / "B" / "r.checkpoint.h5", t_end=t_end).run()
    return read(tmp_path / "A" / "r.h5")[-1], read(tmp_path / "B" / "r.h5")[-1]
