"""The neighbour list: one CSR structure shared by every operator and the PPE matrix.

Format
------
``indptr`` (N+1,) int64 and ``indices`` (nnz,) uint32: the neighbours of particle ``i`` are
``indices[indptr[i]:indptr[i+1]]``, sorted ascending, ``i`` itself excluded, and every pair
appears in both rows. A pair is listed when its (minimum-image) distance is below
``cutoff = re_max + skin``. Operators evaluate ``w(r, re)``, which is zero beyond their own
radius, so a list built with a skin stays valid until some particle has moved by more than
``skin / 2`` since the build (Verlet's rule); :meth:`NeighborList.update` rebuilds only then.
A build writes into the arrays of the previous one (:mod:`mpsimplicit.workspace`): keep a
copy of ``indptr`` / ``indices`` to hold a list past the next build.

The indices are unsigned on purpose. Numba indexes an array with a signed integer through a
negative-index wrap-around test, and in a pair kernel that test sits on every neighbour
load: with unsigned indices it is compiled away. Measured at 43k particles (40k dam break):
number density 5.0-7.4 -> 3.5-4.0 ms, a CSR matrix-vector product 5.2 -> 1.6 ms. 32 bits
also halve the list's memory traffic; :meth:`NeighborList.build` refuses more than 2^32 - 1
particles.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from ..errors import BlowUpError
from ..parameters import ConfigError
from ..workspace import Workspace

from . import _jit

#: dtype of the neighbour indices (module docstring: why unsigned)
INDEX = np.uint32


@dataclass(frozen=True)
class Binning:
    """The cell grid of a set of positions (``lo``, ``cell``, ``ncell``), the cell of each
    particle as stored (``cell_of``), each cell's first place in cell order (``start``)
    and the permutation into cell order (``order``; None: stored in cell order)."""

    lo: np.ndarray
    cell: np.ndarray
    ncell: np.ndarray
    cell_of: np.ndarray
    start: np.ndarray
    order: np.ndarray | None

    def reordered(self) -> "Binning":
        """The binning of the particles once stored in cell order."""
        if self.order is None:
            return self
        return Binning(self.lo, self.cell, self.ncell, np.take(self.cell_of, self.order),
                       self.start, None)

    def run_breaks(self) -> int:
        """How often cell order breaks the stored order's runs (``order[k+1] !=
        order[k] + 1``): 0 when the particles are stored in cell order; each particle
        that has changed cell since adds about two."""
        if self.order is None or self.order.size < 2:
            return 0
        return _jit.run_breaks(self.order)


class NeighborList:
    """Cell-list neighbour search with a Verlet skin.

    Parameters
    ----------
    re_max : float
        Largest operator radius [m].
    skin : float
        Extra search distance [m]; the list is rebuilt once a particle moved ``skin / 2``.
    period : (d,) array
        Period length per axis [m], 0 where the axis is not periodic.
    period_lo : (d,) array
        Lower bound of the periodic interval per axis [m] (ignored on other axes).
    spacing : float, optional
        Particle spacing ``l0`` [m]; sizes the first row capacity of the one-pass search
        (twice the lattice count). Rows longer than the capacity make it grow (counted in
        ``regrowths``), never a crash.
    """

    #: cells per cutoff length: a particle's candidates come from the (2s+1)^d cells around
    #: its own, an area of (2s+1)^2 / s^2 cutoffs^2 in 2D (9 with s = 1, 6.25 with s = 2).
    #: Measured at 43k particles (40k dam break, one process, interleaved): a build 46 ms
    #: with s = 1 and 34 ms with s = 2, the same list; s = 3 was slower than both.
    SUBCELLS = 2

    #: a grid with more cells than this per particle means particles have flown far from
    #: the flow (a blow-up inside a step, before the step's health check): the search stops
    #: with :class:`BlowUpError` rather than allocate the grid. The bundled cases have
    #: 0.2-1.4 cells per particle (the 40k dam break 1.4: its tank box is mostly air).
    MAX_CELLS_PER_PARTICLE = 64

    def __init__(self, re_max: float, skin: float, period, period_lo=None, spacing=None):
        self.re_max = float(re_max)
        self.skin = float(skin)
        self.cutoff = self.re_max + self.skin
        self.period = np.asarray(period, dtype=np.float64)
        d = self.period.size
        self.period_lo = np.zeros(d) if period_lo is None else np.asarray(period_lo, float)
        for k in range(d):
            if self.period[k] > 0 and self.period[k] < 3 * self.cutoff:
                raise ConfigError(f"periodic length {self.period[k]:g} m on axis {k} must be at "
                                 f"least 3 x (re_max + skin) = {3 * self.cutoff:g} m")
        self.offsets = np.array(list(itertools.product(range(-self.SUBCELLS, self.SUBCELLS + 1),
                                                       repeat=d)), dtype=np.int64)
        self.indptr = None
        self.indices = None
        self.x_ref = None
        self.builds = 0
        self.valid = False
        self.spacing = spacing
        self.capacity = 0          # row capacity of the one-pass search, grown on overflow
        self._buf = None
        self.regrowths = 0
        self.longest_row = 0       # the longest row of the last build (drop only shortens)
        # the list's arrays, reused build to build: a build overwrites the previous list
        self._workspace = Workspace()

    def invalidate(self):
        """Force a rebuild on the next :meth:`update` (after particles were added/removed)."""
        self.valid = False

    def drop(self, keep: np.ndarray):
        """Take particles out of a valid list without searching again: ``keep`` holds the
        ascending indices of the particles that stay, which become ``0 .. keep.size-1``.
        The result is the list a build at the reference positions of the kept particles
        would give, so it stays valid under the same skin rule (outflow removal uses this
        instead of a rebuild). An invalid list stays invalid."""
        if not self.valid:
            return
        keep = np.asarray(keep, dtype=np.int64)
        n = self.indptr.size - 1
        if keep.size and (np.any(np.diff(keep) <= 0) or keep[0] < 0 or keep[-1] >= n):
            raise ValueError("keep must hold ascending, distinct particle indices")
        new_index = np.full(n, -1, dtype=np.int64)
        new_index[keep] = np.arange(keep.size)
        counts = np.empty(keep.size, dtype=np.int64)
        _jit.drop_rows_count(self.indptr, self.indices, keep, new_index, counts)
        indptr = np.zeros(keep.size + 1, dtype=np.int64)
        np.cumsum(counts, out=indptr[1:])
        indices = np.empty(indptr[-1], dtype=INDEX)
        _jit.drop_rows_fill(self.indptr, self.indices, keep, new_index, indptr, indices)
        self.indptr, self.indices = indptr, indices
        self.x_ref = np.take(self.x_ref, keep, axis=0)

    def needs_rebuild(self, x: np.ndarray) -> bool:
        """True if some particle moved more than ``skin / 2`` since the build (or the
        particle set changed)."""
        if self.valid and self.x_ref.shape == x.shape:
            moved2 = _jit.max_displacement2(x, self.x_ref, self.period)
            return moved2 >= (0.5 * self.skin) ** 2
        return True

    def update(self, x: np.ndarray) -> bool:
        """Rebuild if needed for positions ``x``; returns True when it rebuilt."""
        if not self.needs_rebuild(x):
            return False
        self.build(x)
        return True

    def cell_order(self, x: np.ndarray, binned: bool = False):
        """Permutation that sorts particles by cell. Storing particles in this order makes
        the search read positions sequentially and its rows come out sorted.

        With ``binned``, returns ``(order, binning)``: ``binning`` (a :class:`Binning`)
        bins the particles as they are stored now, ``binning.reordered()`` the particles
        once stored in that order (``x[order]``); :meth:`build` takes either instead of
        binning them again. The reordered one is what a new binning would give: the grid
        depends only on the set of positions, and the counting sort is stable."""
        lo, cell, ncell, period = self._grid(x)
        cell_of, start, order = _jit.bin_particles(x, lo, cell, ncell, period)
        if not binned:
            return order
        return order, Binning(lo, cell, ncell, cell_of, start, order)

    def _grid(self, x):
        n, d = x.shape
        lo = np.empty(d)
        cell = np.empty(d)
        ncell = np.empty(d, dtype=np.int64)
        for k in range(d):
            if self.period[k] > 0:
                lo[k] = self.period_lo[k]
                ncell[k] = int(self.period[k] // (self.cutoff / self.SUBCELLS))
                cell[k] = self.period[k] / ncell[k]
            else:
                lo[k] = x[:, k].min() if n else 0.0
                span = (x[:, k].max() - lo[k]) if n else 0.0
                if not np.isfinite(span):
                    raise BlowUpError(f"non-finite particle positions on axis {k}: the "
                                      f"particle state has broken down (a smaller time step "
                                      f"or cfl may help)")
                cell[k] = self.cutoff / self.SUBCELLS
                ncell[k] = max(1, int(min(span // cell[k], 2.0**62)) + 1)
        total = float(np.prod(ncell.astype(float)))
        if total > max(self.MAX_CELLS_PER_PARTICLE * n, 2.0**20):
            raise BlowUpError(
                f"the particles spread over {total:.3g} search cells for {n} particles "
                f"(extent {np.round(x.max(axis=0) - x.min(axis=0), 3).tolist()} m): some "
                f"have flown far from the flow, a blow-up (a smaller time step or cfl may "
                f"help)")
        return lo, cell, ncell, self.period

    def build(self, x: np.ndarray, binning=None):
        """Build the list for positions ``x`` (N, d). ``binning``: a :class:`Binning` of
        ``x`` as it is stored (the one :meth:`cell_order` returned, or its
        ``reordered()`` once ``x`` was permuted into cell order); saves binning the
        particles a second time."""
        n = x.shape[0]
        if n > np.iinfo(INDEX).max:
            raise ValueError(f"{n} particles exceed the neighbour list's index range "
                             f"({np.iinfo(INDEX).max})")
        if binning is None:
            lo, cell, ncell, _ = self._grid(x)
            cell_of, start, order = _jit.bin_particles(x, lo, cell, ncell, self.period)
        else:
            lo, cell, ncell = binning.lo, binning.cell, binning.ncell
            cell_of, start, order = binning.cell_of, binning.start, binning.order
            if cell_of.size != n:
                raise ValueError(f"the binning is of {cell_of.size} particles, not {n}")
            if order is None:
                order = np.arange(n, dtype=INDEX)      # stored in cell order already
        counts = np.empty(n, dtype=np.int64)
        c2 = self.cutoff**2
        if self.capacity == 0:
            self.capacity = (2 * self._lattice_count(x.shape[1]) if self.spacing else 32)
        xs = self._workspace.get("xs", x.size, x.dtype).reshape(x.shape[1], n)
        _jit.sorted_coordinates(x, order, xs)
        r2 = self._workspace.get("r2", -(-n // _jit.CHUNK) * _jit._BLOCK,
                                 np.float64).reshape(-1, _jit._BLOCK)
        while True:
            # one spare column: the search's stores past the capacity land there
            if self._buf is None or self._buf.shape != (n, self.capacity + 1):
                self._buf = np.empty((n, self.capacity + 1), dtype=INDEX)   # reused
            buf = self._buf
            _jit.fill_pairs_capped(x, cell_of, start, order, ncell, self.offsets, self.period,
                                   c2, buf, counts, xs, r2)
            most = int(counts.max()) if n else 0
            if most <= self.capacity:
                break
            self.capacity = int(1.5 * most) + 1      # overflow: grow and search again
            self.regrowths += 1
        indptr = self._workspace.get("indptr", n + 1, np.int64)
        indptr[0] = 0
        np.cumsum(counts, out=indptr[1:])
        indices = self._workspace.get("indices", int(indptr[-1]), INDEX)
        _jit.compact_rows(buf, indptr, indices)
        self.indptr, self.indices = indptr, indices
        self.longest_row = most
        self.x_ref = self._workspace.get("x_ref", x.size, x.dtype).reshape(x.shape)
        self.x_ref[...] = x
        self.builds += 1
        self.valid = True

    def _lattice_count(self, d: int) -> int:
        """Neighbours within the cutoff on the ideal lattice of spacing ``l0``."""
        ax = np.arange(-int(np.ceil(self.cutoff / self.spacing)),
                       int(np.ceil(self.cutoff / self.spacing)) + 1, dtype=float)
        grid = np.meshgrid(*([ax] * d), indexing="ij")
        pts = np.stack([g.ravel() for g in grid], axis=1) * self.spacing
        r2 = (pts**2).sum(axis=1)
        return int(np.count_nonzero((r2 < self.cutoff**2) & (r2 > 0)))

    def pair_scratch(self) -> np.ndarray:
        """A float64 array with one element per stored pair (contents undefined), kept
        with the list's arrays: a pair kernel stages a value per pair in it (the viscous
        term and the PPE assembly their kernel values). The next call hands out the same
        memory."""
        return self._workspace.get("pair_scratch", self.n_pairs, np.float64)

    def row_scratch(self) -> np.ndarray:
        """One float64 row per chunk of :data:`._jit.ROW_CHUNK` particles, as long as the
        longest row (contents undefined), kept with the list's arrays: the pair kernels
        stage a row's squared distances in it (:func:`._jit.row_dist2`). The next call
        hands out the same memory."""
        n = self.indptr.size - 1
        rows = max(1, -(-n // _jit.ROW_CHUNK))
        width = max(1, self.longest_row)
        return self._workspace.get("row_scratch", rows * width, np.float64).reshape(rows, width)

    @property
    def n_pairs(self) -> int:
        """Number of stored (directed) pairs."""
        return int(self.indices.size)
