"""Compiled cell-list neighbour search producing a CSR list with both directions of a pair.

Inputs are arrays and numbers only. ``period[k] > 0`` marks axis ``k`` periodic with that
length (minimum-image distances); ``period[k] == 0`` means not periodic.
"""
import numpy as np
from numba import njit, prange


@njit(cache=True, inline="always")
def disp(x, i, j, k, period):
    """Component ``k`` of ``x_j - x_i`` with the minimum-image convention."""
    dx = x[j, k] - x[i, k]
    L = period[k]
    if L > 0.0:
        dx -= L * np.floor(dx / L + 0.5)
    return dx


@njit(cache=True, inline="always")
def disp_vector(x, i, j, period):
    """``x_j - x_i`` (minimum image) as ``(dx, dy, dz)``, ``dz = 0`` in 2D (``d`` is 2 or 3,
    as ``ParticleState`` enforces): the components written out, for kernels that need the
    vector and its length (a loop over a run-time dimension calling :func:`disp` is not
    unrolled). At 43k particles, against the loop, same bits: gradient 12.9-13.9 ->
    9.5-10.6 ms, divergence 10.8-11.9 -> 8.6-9.0 ms."""
    dx = x[j, 0] - x[i, 0]
    L = period[0]
    if L > 0.0:
        dx -= L * np.floor(dx / L + 0.5)
    dy = x[j, 1] - x[i, 1]
    L = period[1]
    if L > 0.0:
        dy -= L * np.floor(dy / L + 0.5)
    dz = 0.0
    if x.shape[1] == 3:
        dz = x[j, 2] - x[i, 2]
        L = period[2]
        if L > 0.0:
            dz -= L * np.floor(dz / L + 0.5)
    return dx, dy, dz


@njit(cache=True, inline="always")
def dist2(x, i, j, period):
    """Squared minimum-image distance between particles ``i`` and ``j``, from
    :func:`disp_vector` (components written out: LLVM cannot unroll a loop over a run-time
    dimension, and the unrolled form was measured 30% faster in every pair kernel; number
    density at 40k particles: 11.1 -> 7.6 ms)."""
    dx, dy, dz = disp_vector(x, i, j, period)
    return dx * dx + dy * dy + dz * dz


#: rows per parallel chunk of the pair kernels that stage a row's squared distances
#: (:func:`row_dist2`); each chunk has its own scratch row
ROW_CHUNK = 128


@njit(cache=True, inline="always")
def row_dist2(x, i, lo, hi, indices, period, out):
    """``out[k] = dist2(x, i, indices[lo + k], period)`` for the stored pairs ``lo .. hi-1``
    of particle ``i``; returns their number. A loop without branches, which LLVM
    vectorises (gathered positions) in the plain 2D case: the kernels that then walk the
    pairs with the distances ready branch only on the few within their radius. The same
    bits as :func:`dist2` (in 2D it adds ``+0.0`` for the third axis, which changes no
    bit). Number density at 43k particles, one process, interleaved, the same bits: 5.9 ->
    3.3 ms; collisions 4.4 -> 2.4 ms."""
    lo = np.uint64(lo)       # unsigned: no wrap-around test, which keeps a loop scalar
    m = np.uint64(hi) - lo
    if x.shape[1] == 2 and period[0] == 0.0 and period[1] == 0.0:
        xi0 = x[i, 0]
        xi1 = x[i, 1]
        for k in range(m):
            j = indices[lo + k]
            d0 = x[j, 0] - xi0
            d1 = x[j, 1] - xi1
            out[k] = d0 * d0 + d1 * d1
    else:
        for k in range(m):
            out[k] = dist2(x, i, indices[lo + k], period)
    return m


@njit(cache=True, inline="always")
def n_chunks(n):
    """Number of :data:`ROW_CHUNK`-row chunks of ``n`` rows (the ``prange`` of a staged
    kernel, one scratch row each)."""
    return -(-n // ROW_CHUNK)


@njit(cache=True, inline="always")
def chunk_end(ch, n):
    """One past the last row of chunk ``ch`` of ``n`` rows (it starts at
    ``ch * ROW_CHUNK``)."""
    return min(n, (ch + 1) * ROW_CHUNK)


@njit(cache=True, inline="always")
def staged_row(rows, r, x, indptr, indices, period, r2s):
    """Row ``rows[r]``'s squared distances into ``r2s`` (:func:`row_dist2`): returns
    ``(i, lo, m)``, the particle, its first stored pair (unsigned) and its pair count, so
    that pair ``k`` of the row is ``indices[lo + k]`` at squared distance ``r2s[k]``."""
    i = rows[r]
    lo = np.uint64(indptr[i])
    return i, lo, row_dist2(x, i, lo, indptr[i + 1], indices, period, r2s)


@njit(cache=True)
def bin_particles(x, lo, cell, ncell, period):
    """Counting sort of particles by cell. Returns ``(cell_of, start, order)``."""
    n, d = x.shape
    cell_of = np.empty(n, dtype=np.int64)
    total = 1
    for k in range(d):
        total *= ncell[k]
    for i in range(n):
        lin = 0
        for k in range(d):
            c = int(np.floor((x[i, k] - lo[k]) / cell[k]))
            if period[k] > 0.0:
                c = c % ncell[k]
            else:
                c = min(max(c, 0), ncell[k] - 1)
            lin = lin * ncell[k] + c
        cell_of[i] = lin
    start = np.zeros(total + 1, dtype=np.int64)
    for i in range(n):
        start[cell_of[i] + 1] += 1
    for c in range(total):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.uint32)     # unsigned: no wrap-around test on x[j]
    for i in range(n):
        c = cell_of[i]
        order[fill[c]] = i
        fill[c] += 1
    return cell_of, start, order


@njit(cache=True, inline="always")
def _neighbor_cell(lin, off, ncell, period, d):
    """Linear index of the cell at offset ``off`` from cell ``lin``; -1 if outside."""
    out = 0
    stride = 1
    rem = lin
    for k in range(d - 1, -1, -1):
        c = rem % ncell[k]
        rem //= ncell[k]
        c += off[k]
        if period[k] > 0.0:
            c %= ncell[k]
        elif c < 0 or c >= ncell[k]:
            return -1
        out += c * stride
        stride *= ncell[k]
    return out


@njit(cache=True, inline="always")
def _wrap(g, n, period):
    """Cell coordinate ``g`` on an axis of ``n`` cells: its periodic image (``|g|`` is
    less than one period off) or -1 outside a non-periodic axis."""
    if period > 0.0:
        if g < 0:
            return g + n
        if g >= n:
            return g - n
        return g
    return g if 0 <= g < n else -1


@njit(cache=True, inline="always")
def _insertion_sort(row):
    """Sort ``row`` in place. A row comes out of order when particles have moved since
    they were last stored in cell order (most builds come mid-step, where they are not
    reordered): then it is nearly sorted, a few entries out of place, and insertion sort
    takes time linear in the row plus those displacements. Peer dam break at t = 0.3 s
    (12k particles, one process, interleaved, the same list): a build 15.0-16.7 ms with
    NumPy's sort, 9.8-10.3 ms with this one; 6.8 ms on freshly reordered particles."""
    for a in range(1, row.size):
        v = row[a]
        b = a - 1
        while b >= 0 and row[b] > v:
            row[b + 1] = row[b]
            b -= 1
        row[b + 1] = v


#: candidates whose squared distances one pass computes into its scratch (a block of them)
_BLOCK = 256

#: particles per parallel chunk of the 2D search (each chunk has its own scratch)
CHUNK = 128


@njit(cache=True, parallel=True)
def sorted_coordinates(x, order, xs):
    """``xs[k, q] = x[order[q], k]``: the coordinates in cell order, one contiguous row per
    axis, so that the 2D search reads a cell range's candidates as unit-stride vectors."""
    for q in prange(order.size):
        j = order[q]
        for k in range(x.shape[1]):
            xs[k, q] = x[j, k]


@njit(cache=True, inline="always")
def _take_range(i, q0, q1, xi0, xi1, xs0, xs1, order, period, cutoff2, r2, row, cap, c):
    """Candidates ``order[q0:q1]`` of particle ``i`` (2D) into its ``row``: their squared
    distances first, a block at a time in a loop without branches that LLVM vectorises
    (unit-stride reads of ``xs0``, ``xs1``, unsigned indices: a signed one brings Numba's
    wrap-around test, which keeps the loop scalar), then every candidate stored at
    ``row[c]`` and ``c`` advanced only for those within the cutoff (no branch to mispredict;
    the row has one spare column for the stores past the capacity). The distances are
    :func:`dist2`'s to the bit (the same subtraction and, on a periodic axis, the same
    minimum image)."""
    periodic = period[0] > 0.0 or period[1] > 0.0
    L0 = period[0]
    L1 = period[1]
    ui = np.uint64(i)
    for b0 in range(q0, q1, _BLOCK):
        m = np.uint64(min(_BLOCK, q1 - b0))
        ub = np.uint64(b0)
        if periodic:
            for k in range(m):
                d0 = xs0[ub + k] - xi0
                if L0 > 0.0:
                    d0 -= L0 * np.floor(d0 / L0 + 0.5)
                d1 = xs1[ub + k] - xi1
                if L1 > 0.0:
                    d1 -= L1 * np.floor(d1 / L1 + 0.5)
                r2[k] = d0 * d0 + d1 * d1
        else:
            for k in range(m):
                d0 = xs0[ub + k] - xi0
                d1 = xs1[ub + k] - xi1
                r2[k] = d0 * d0 + d1 * d1
        for k in range(m):
            j = order[ub + k]
            row[np.uint64(min(c, cap))] = j
            c += np.int64((r2[k] < cutoff2) & (j != ui))
    return c


@njit(cache=True, inline="always")
def _sort_row(row):
    """Sort a row in place unless it already is (it is when the particles are stored in
    cell order: the walk visits cells, and particles within a cell, in index order)."""
    for a in range(1, row.size):
        if row[a] < row[a - 1]:
            _insertion_sort(row)
            return


def fill_pairs_capped(x, cell_of, start, order, ncell, offsets, period, cutoff2, buf, counts,
                      xs, r2):
    """One pass: the neighbours of ``i`` go to ``buf[i, :]`` (capacity
    ``buf.shape[1] - 1``: the last column takes the stores past it); ``counts[i]`` is the
    true count, larger than the capacity on overflow (caller regrows). Rows come out
    sorted. ``xs`` and ``r2`` serve the 2D search (:func:`fill_pairs_2d`); 3D walks the
    ``(2s+1)^3`` cells one by one (:func:`fill_pairs_3d`).

    Two compiled kernels, not one with a branch on the dimension: a kernel compiles both
    branches of such a test, and a run needs one. The first list build of a process with
    an empty cache (2D, 40k positions, three interleaved pairs of processes): 10.6-11.5 s
    with one kernel, 8.0-9.4 s with two; the build itself 9.8-10.1 against 9.7-10.3 ms
    (best of 40), the same list. (Taking :func:`_take_range` out of line as well saved
    another 1.5 s of compilation but made the build 10% slower: not done.)"""
    if x.shape[1] == 2:
        fill_pairs_2d(x, cell_of, start, order, ncell, offsets, period, cutoff2, buf, counts,
                      xs, r2)
    else:
        fill_pairs_3d(x, cell_of, start, order, ncell, offsets, period, cutoff2, buf, counts)


@njit(cache=True, parallel=True)
def fill_pairs_2d(x, cell_of, start, order, ncell, offsets, period, cutoff2, buf, counts,
                  xs, r2):
    """The 2D search of :func:`fill_pairs_capped`. Cells are numbered ``gx * ny + gy``, so
    the ``2s+1`` cells of one cell column around a particle's (``s`` from ``offsets``) are
    one contiguous range of the cell-sorted particles, whose coordinates ``xs``
    (:func:`sorted_coordinates`) are read as vectors (:func:`_take_range`); a periodic
    ``y`` axis splits a range at the period's seam. The particles go in chunks of
    :data:`CHUNK`, each with its scratch row ``r2[chunk]``. At 43k particles (40k dam
    break), against taking the candidates one at a time through ``order`` with a branch
    on each: 30-33 ms -> 16-21 ms, the same list."""
    n = x.shape[0]
    cap = buf.shape[1] - 1
    reach = -offsets[0, 0]
    nx = ncell[0]
    ny = ncell[1]
    wrap_y = period[1] > 0.0
    xs0 = xs[0]
    xs1 = xs[1]
    for ch in prange(r2.shape[0]):
        scratch = r2[ch]
        for i in range(ch * CHUNK, min(n, (ch + 1) * CHUNK)):
            row = buf[i]
            c = 0
            cx = cell_of[i] // ny
            cy = cell_of[i] - cx * ny
            xi0 = x[i, 0]
            xi1 = x[i, 1]
            for ox in range(-reach, reach + 1):
                gx = _wrap(cx + ox, nx, period[0])
                if gx < 0:
                    continue
                col = gx * ny
                lo = cy - reach
                hi = cy + reach
                if wrap_y and lo < 0:
                    c = _take_range(i, start[col + lo + ny], start[col + ny], xi0, xi1,
                                    xs0, xs1, order, period, cutoff2, scratch,
                                    row, cap, c)
                    lo = 0
                if wrap_y and hi >= ny:
                    c = _take_range(i, start[col], start[col + hi - ny + 1], xi0, xi1,
                                    xs0, xs1, order, period, cutoff2, scratch,
                                    row, cap, c)
                    hi = ny - 1
                lo = max(lo, 0)
                hi = min(hi, ny - 1)
                c = _take_range(i, start[col + lo], start[col + hi + 1], xi0, xi1,
                                xs0, xs1, order, period, cutoff2, scratch, row, cap, c)
            counts[i] = c
            if c <= cap:
                _sort_row(row[:c])


@njit(cache=True, parallel=True)
def fill_pairs_3d(x, cell_of, start, order, ncell, offsets, period, cutoff2, buf, counts):
    """The 3D search of :func:`fill_pairs_capped`: the ``(2s+1)^3`` cells around each
    particle's, one by one."""
    n, d = x.shape
    cap = buf.shape[1] - 1
    for i in prange(n):
        c = 0
        for o in range(offsets.shape[0]):
            nc = _neighbor_cell(cell_of[i], offsets[o], ncell, period, d)
            if nc < 0:
                continue
            for q in range(start[nc], start[nc + 1]):
                j = order[q]
                if j != i and dist2(x, i, j, period) < cutoff2:
                    if c < cap:
                        buf[i, c] = j
                    c += 1
        counts[i] = c
        if c <= cap:
            _sort_row(buf[i, :c])


@njit(cache=True, parallel=True)
def compact_rows(buf, indptr, indices):
    """Copy the padded rows of ``buf`` into the CSR ``indices``."""
    for i in prange(indptr.size - 1):
        a = indptr[i]
        for q in range(indptr[i + 1] - a):
            indices[a + q] = buf[i, q]


@njit(cache=True, parallel=True)
def drop_rows_count(indptr, indices, keep, new_index, counts):
    """Entries of each kept row ``keep[r]`` that point to a kept particle."""
    for r in prange(keep.size):
        i = keep[r]
        c = 0
        for q in range(indptr[i], indptr[i + 1]):
            if new_index[indices[q]] >= 0:
                c += 1
        counts[r] = c


@njit(cache=True, parallel=True)
def drop_rows_fill(indptr, indices, keep, new_index, out_indptr, out_indices):
    """The kept rows with the dropped particles taken out and the rest renumbered
    (``new_index`` is increasing over the kept particles, so rows stay sorted)."""
    for r in prange(keep.size):
        i = keep[r]
        a = out_indptr[r]
        for q in range(indptr[i], indptr[i + 1]):
            j = new_index[indices[q]]
            if j >= 0:
                out_indices[a] = j
                a += 1


@njit(cache=True, parallel=True)
def max_displacement2(x, x_ref, period):
    """Largest squared minimum-image displacement between ``x`` and ``x_ref``."""
    n = x.shape[0]
    d = x.shape[1]
    best = np.zeros(n)
    for i in prange(n):
        s = 0.0
        for k in range(d):
            dx = x[i, k] - x_ref[i, k]
            L = period[k]
            if L > 0.0:
                dx -= L * np.floor(dx / L + 0.5)
            s += dx * dx
        best[i] = s
    return best.max() if n > 0 else 0.0


@njit(cache=True)
def run_breaks(order):
    """Number of ``k`` with ``order[k + 1] != order[k] + 1``."""
    c = 0
    for k in range(order.size - 1):
        if order[k + 1] != order[k] + 1:
            c += 1
    return c
