import numpy as np
import pytest
from scipy.spatial import cKDTree

from mpsimplicit.neighbors import NeighborList


def pairs_of(nl):
    i = np.repeat(np.arange(nl.indptr.size - 1), np.diff(nl.indptr))
    return set(zip(i.tolist(), nl.indices.tolist()))


@pytest.mark.parametrize("dim", [2, 3])
def test_matches_kdtree_both_directions_sorted(rng, dim):
    x = rng.random((3000 if dim == 2 else 2000, dim))
    nl = NeighborList(0.05, 0.01, np.zeros(dim))
    nl.build(x)
    ref = cKDTree(x).query_pairs(0.06, output_type="ndarray")
    expected = set(map(tuple, ref.tolist())) | set(map(tuple, ref[:, ::-1].tolist()))
    assert pairs_of(nl) == expected
    for i in range(0, x.shape[0], 97):
        row = nl.indices[nl.indptr[i]:nl.indptr[i + 1]]
        assert np.all(np.diff(row) > 0) and i not in row


@pytest.mark.parametrize("periodic", [(True, False), (False, True), (True, True)])
def test_periodic_pairs_across_seam(rng, periodic):
    box = np.array([1.0, 0.5])
    x = rng.random((2000, 2)) * box
    nl = NeighborList(0.05, 0.0, np.where(periodic, box, 0.0))
    nl.build(x)
    ref = cKDTree(x, boxsize=np.where(periodic, box, 1e6)).query_pairs(
        0.05, output_type="ndarray")
    expected = set(map(tuple, ref.tolist())) | set(map(tuple, ref[:, ::-1].tolist()))
    assert pairs_of(nl) == expected
    if not periodic[0]:
        return
    # particles on opposite sides of the seam are neighbours
    y = np.array([[0.001, 0.2], [0.999, 0.2], [0.5, 0.2]])
    nl.build(y)
    assert set(nl.indices[nl.indptr[0]:nl.indptr[1]].tolist()) == {1}


def test_skin_reuse_keeps_all_pairs(rng):
    x = rng.random((2000, 2))
    nl = NeighborList(0.05, 0.02, np.zeros(2))
    nl.build(x)
    y = x + rng.uniform(-1, 1, x.shape) * 0.0099 / np.sqrt(2)  # < skin/2
    assert nl.update(y) is False
    ref = cKDTree(y).query_pairs(0.05, output_type="ndarray")
    have = pairs_of(nl)
    assert all((int(a), int(b)) in have for a, b in ref)
    assert nl.update(y + 0.02) is True       # moved past skin/2: rebuilt


def test_far_flown_particle_is_a_blow_up_not_a_huge_grid(rng):
    # one particle thrown 1e9 m away inside a step: the search stops with BlowUpError
    # instead of allocating ~1e17 cells; non-finite positions likewise
    from mpsimplicit.errors import BlowUpError

    x = rng.random((500, 2))
    nl = NeighborList(0.05, 0.01, np.zeros(2))
    nl.build(x)
    x[7] = (1e9, 0.5)
    with pytest.raises(BlowUpError, match="search cells"):
        nl.build(x)
    x[7] = (np.nan, 0.5)
    with pytest.raises(BlowUpError, match="non-finite"):
        nl.build(x)


def test_short_period_rejected():
    with pytest.raises(ValueError, match="periodic length"):
        NeighborList(0.05, 0.0, np.array([0.1, 0.0]))


def test_capacity_grows_on_clustered_particles(rng):
    """A cluster far denser than the lattice overflows the first capacity: the list grows
    and stays exact."""
    lattice = np.stack(np.meshgrid(np.arange(20.0), np.arange(20.0)), -1).reshape(-1, 2)
    cluster = 10.0 + rng.random((200, 2)) * 0.5
    x = np.concatenate([lattice, cluster])
    nl = NeighborList(2.1, 0.0, np.zeros(2), spacing=1.0)
    nl.build(x)
    assert nl.regrowths >= 1
    ref = cKDTree(x).query_pairs(2.1, output_type="ndarray")
    expected = set(map(tuple, ref.tolist())) | set(map(tuple, ref[:, ::-1].tolist()))
    assert pairs_of(nl) == expected


def test_candidate_runs_longer_than_the_distance_block(rng):
    """The 2D search takes its candidates a column of cells at a time, their distances a
    block of ``_BLOCK`` at a time: a cluster denser than one block per column, which also
    overflows the first row capacity, and on a periodic axis across the seam, still gives
    the exact list with sorted rows."""
    from mpsimplicit.neighbors import _jit

    box = np.array([4.0, 3.0])
    cluster = np.array([3.9, 1.5]) + (rng.random((3 * _jit._BLOCK, 2)) - 0.5) * 0.3
    x = np.concatenate([rng.random((500, 2)) * box, np.mod(cluster, box)])
    for periodic in ((False, False), (True, True)):
        nl = NeighborList(0.4, 0.0, np.where(periodic, box, 0.0), spacing=0.1)
        nl.build(x)
        assert nl.regrowths >= 1
        ref = cKDTree(x, boxsize=np.where(periodic, box, 1e6)).query_pairs(
            0.4, output_type="ndarray")
        expected = set(map(tuple, ref.tolist())) | set(map(tuple, ref[:, ::-1].tolist()))
        assert pairs_of(nl) == expected
        for i in range(x.shape[0]):
            row = nl.indices[nl.indptr[i]:nl.indptr[i + 1]]
            assert np.all(np.diff(row.astype(np.int64)) > 0)


def test_drop_equals_a_build_without_the_dropped_particles(rng):
    """Outflow removal compacts the list instead of searching again: the result is exactly
    the list built on the kept particles' reference positions, and it stays valid."""
    x = rng.random((3000, 2))
    nl = NeighborList(0.05, 0.02, np.zeros(2))
    nl.build(x)
    keep = np.flatnonzero(rng.random(3000) > 0.1)
    nl.drop(keep)
    ref = NeighborList(0.05, 0.02, np.zeros(2))
    ref.build(x[keep])
    assert np.array_equal(nl.indptr, ref.indptr)
    assert np.array_equal(nl.indices, ref.indices)
    assert nl.valid and nl.update(x[keep]) is False
    with pytest.raises(ValueError, match="ascending"):
        nl.drop(keep[::-1])


def test_row_scratch_holds_every_row_after_builds_and_drops(rng):
    """The pair kernels stage a row's distances in :meth:`NeighborList.row_scratch`, one
    row per chunk of particles, with no bounds check: it must hold the longest row of the
    current list (after a build, and after a drop, which only shortens rows), and a
    geometry without a list gets one of its own. The staged kernels then equal the dense
    sums."""
    from mpsimplicit import operators as ops
    from mpsimplicit.neighbors._jit import ROW_CHUNK
    from mpsimplicit.weights import get_weight

    x = rng.random((3000, 2))
    x[:40] = 0.5 + 0.002 * rng.random((40, 2))          # a dense clump: long rows
    nl = NeighborList(0.05, 0.02, np.zeros(2))
    nl.build(x)
    for step in range(2):
        if step:
            nl.drop(np.flatnonzero(rng.random(nl.indptr.size - 1) > 0.2))
        scratch = nl.row_scratch()
        assert scratch.shape[0] * ROW_CHUNK >= nl.indptr.size - 1
        assert scratch.shape[1] >= np.diff(nl.indptr).max() > 60
    xs = x[np.flatnonzero(rng.random(3000) > 0.5)]
    nl.build(xs)
    w = get_weight("koshizuka")
    g = ops.Geometry.of(xs, nl)
    bare = ops.Geometry(xs, nl.indptr.copy(), nl.indices.copy(), nl.period)
    assert bare.row_scratch().shape[1] == np.diff(nl.indptr).max()
    dist = np.linalg.norm(xs[None] - xs[:, None], axis=2)
    near = (dist < 0.05) & (dist > 0)
    dense = np.where(near, w(np.where(near, dist, 1.0), 0.05), 0.0).sum(1)
    for geom in (g, bare):
        assert np.allclose(ops.number_density(geom, w, 0.05), dense, rtol=1e-12)


@pytest.mark.parametrize("periodic", [False, True])
def test_build_from_the_reorders_binning_equals_a_fresh_build(rng, periodic):
    """The binning that ``cell_order(binned=True)`` hands on gives the list a fresh build
    gives: reordered, for the particles stored in its order; as it is, for the particles
    as stored. The same rows, entry for entry (2D and 3D, with a periodic axis)."""
    for dim in (2, 3):
        x = rng.uniform(0, 1, size=(900 if dim == 2 else 2500, dim))
        period = np.zeros(dim)
        if periodic:
            period[0] = 1.0
        a = NeighborList(0.1, 0.02, period)
        order, binning = a.cell_order(x, binned=True)
        xs = np.take(x, order, axis=0)
        a.build(xs, binning=binning.reordered())
        b = NeighborList(0.1, 0.02, period)
        b.build(xs)
        assert np.array_equal(a.indptr, b.indptr)
        assert np.array_equal(a.indices, b.indices)
        assert a.n_pairs > 10 * x.shape[0]
        with pytest.raises(ValueError, match="binning"):
            a.build(xs[:-1], binning=binning.reordered())
        # the binning of the particles as stored: the list of a fresh build of x
        c = NeighborList(0.1, 0.02, period)
        c.build(x, binning=binning)
        d = NeighborList(0.1, 0.02, period)
        d.build(x)
        assert np.array_equal(c.indptr, d.indptr)
        assert np.array_equal(c.indices, d.indices)
        assert binning.run_breaks() == np.count_nonzero(np.diff(order.astype(int)) != 1)
        assert binning.reordered().run_breaks() == 0
