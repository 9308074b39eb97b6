"""Compiled sparse linear algebra: products, Gauss-Seidel sweeps, the AMG V-cycle, and
the one conjugate-gradient loop of the package (:func:`block_cg`).

Index arrays are unsigned (uint32 columns, uint64 row pointers): Numba indexes with a
signed integer through a negative-index wrap-around test, which in a sparse product sits on
every entry. Measured on the 40k dam break's PPE (36k rows, 1.7M entries): 5.2 ms for the
product with signed indices, 1.6 ms with unsigned ones (SciPy's: 1.5-1.8 ms), 1.2-1.3 ms
with the rows split over the two cores.

Row-parallel loops (``prange``) are used where every row is written by one thread in a
fixed order (products, residuals, restriction and prolongation), so the result does not
depend on the number of threads. Gauss-Seidel is sequential by nature: the large levels
are swept as a fixed number of contiguous row blocks in parallel (block, or hybrid,
Gauss-Seidel: each block sweeps its own rows in order and takes the other blocks' values
from before the sweep), the small levels serially. The block count comes from the level
size, never the thread count. Dot products stay serial: they are short and keep their
summation order.
"""
import numpy as np
from numba import njit, prange, types
from numba.extending import overload


@njit(cache=True, parallel=True)
def _spmv(ptr, idx, val, x, y):
    for i in prange(y.size):
        s = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            s += val[k] * x[idx[k]]
        y[i] = s


@njit(cache=True, parallel=True)
def _add_product(ptr, idx, val, x, y):
    for i in prange(y.size):
        s = y[i]
        for k in range(ptr[i], ptr[i + 1]):
            s += val[k] * x[idx[k]]
        y[i] = s


@njit(cache=True)
def gauss_seidel_forward_from_zero(ptr, idx, val, upper, diag, x, b, low):
    """One forward Gauss-Seidel sweep from ``x = 0`` (pyamg's ``gauss_seidel``,
    ``sweep='forward'``): rows sorted, ``upper[i]`` the first entry of row ``i`` past the
    diagonal, ``diag[i]`` the diagonal. Entries right of the diagonal multiply zeros, so
    they are skipped. ``low[i]`` gets the part of the residual the sweep leaves,
    ``b_i - sum_{j<i} a_ij x_j - a_ii x_i``: zero unless the diagonal is zero (then
    ``x_i`` stays 0, as in pyamg)."""
    for i in range(b.size):
        s = b[i]
        d = diag[i]
        stop = upper[i] - 1 if d != 0.0 else upper[i]
        for k in range(ptr[i], stop):
            s -= val[k] * x[idx[k]]
        if d != 0.0:
            x[i] = s / d
            low[i] = 0.0
        else:
            x[i] = 0.0
            low[i] = s


@njit(cache=True, parallel=True)
def _upper_residual(ptr, idx, val, upper, x, r):
    """``r_i -= sum_{k >= upper[i]} a_ik x_k`` over row ``i`` from entry ``upper[i]`` on,
    row-parallel (``upper = ptr[:-1]``: the whole row)."""
    for i in prange(r.size):
        s = r[i]
        for k in range(upper[i], ptr[i + 1]):
            s -= val[k] * x[idx[k]]
        r[i] = s


@njit(cache=True)
def gauss_seidel_backward(ptr, idx, val, x, b):
    """One backward Gauss-Seidel sweep (``sweep='backward'``)."""
    n = b.size
    for ii in range(n):
        i = np.uint64(n - 1 - ii)
        s = b[i]
        diag = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if j == i:
                diag = val[k]
            else:
                s -= val[k] * x[j]
        if diag != 0.0:
            x[i] = s / diag


@njit(cache=True, inline="always")
def _block(blk, n, nblocks):
    """Rows ``lo .. hi-1`` of block ``blk`` of ``nblocks`` equal, contiguous blocks."""
    return blk * n // nblocks, (blk + 1) * n // nblocks


@njit(cache=True, parallel=True)
def gauss_seidel_forward_blocks_from_zero(ptr, idx, val, upper, diag, x, b, nblocks):
    """Forward block Gauss-Seidel from ``x = 0`` (a hybrid sweep): the rows fall into
    ``nblocks`` contiguous blocks, each swept in order with the values of its own rows;
    the other blocks' values are the old ones, zero here, so their entries are skipped.
    That is ``x = M^-1 b`` with ``M`` the block-diagonal part of ``D + L``, and the blocks
    run in parallel. A zero diagonal leaves ``x_i = 0``, as the serial sweep does."""
    n = b.size
    for blk in prange(nblocks):
        lo, hi = _block(blk, n, nblocks)
        for i in range(lo, hi):
            s = b[i]
            d = diag[i]
            stop = upper[i] - 1 if d != 0.0 else upper[i]
            start = ptr[i]
            if start < stop and idx[start] < lo:      # a row reaching into earlier blocks
                for k in range(start, stop):
                    j = idx[k]
                    if j >= lo:
                        s -= val[k] * x[j]
            else:                                     # the whole lower part in the block
                for k in range(start, stop):
                    s -= val[k] * x[idx[k]]
            x[i] = s / d if d != 0.0 else 0.0


@njit(cache=True, parallel=True)
def gauss_seidel_backward_blocks(ptr, idx, val, diag, x, b, x_old, nblocks):
    """Backward block Gauss-Seidel, the transpose of
    :func:`gauss_seidel_forward_blocks_from_zero`: ``x += M^-T (b - A x)``. Each block
    sweeps its rows backwards with the values of its own rows as they are updated and the
    other blocks' values from before the sweep (copied to ``x_old``), so no block reads
    what another writes and the result does not depend on the number of threads."""
    n = b.size
    for i in prange(n):
        x_old[i] = x[i]
    for blk in prange(nblocks):
        lo, hi = _block(blk, n, nblocks)
        for ii in range(hi - lo):
            i = hi - 1 - ii
            d = diag[i]
            if d == 0.0:
                continue
            s = b[i]
            start = ptr[i]
            stop = ptr[i + 1]
            if start < stop and (idx[start] < lo or idx[stop - 1] >= hi):
                for k in range(start, stop):      # a row reaching into other blocks
                    j = idx[k]
                    if j == i:
                        continue
                    if lo <= j < hi:
                        s -= val[k] * x[j]
                    else:
                        s -= val[k] * x_old[j]
            else:                                 # the whole row in the block (most rows)
                # the whole row's product, then the diagonal's term taken back out: no
                # branch in the loop. Skipping the diagonal inside it mispredicts once a
                # row where its place varies; on the 5 s flume's PPE at t = 2 s (34k rows,
                # particles no longer on a lattice) this sweep took 0.48 -> 0.34 ms
                t = 0.0
                for k in range(start, stop):
                    t += val[k] * x[idx[k]]
                s -= t - d * x[i]
            x[i] = s / d


@njit(cache=True, inline="always")
def _vectors(lv, v_off, rhs, sol, b0, z0):
    """Right-hand side and solution of level ``lv`` (level 0: the caller's)."""
    if lv == 0:
        return b0, z0
    return rhs[v_off[lv]:v_off[lv + 1]], sol[v_off[lv]:v_off[lv + 1]]


@njit(cache=True, inline="always")
def _csr(lv, ptr, idx, val, po, no):
    """CSR arrays of packed matrix ``lv``."""
    return ptr[po[lv]:po[lv + 1]], idx[no[lv]:no[lv + 1]], val[no[lv]:no[lv + 1]]


@njit(cache=True)
def vcycle(sizes, v_off, a_ptr, a_idx, a_val, a_po, a_no, a_upper, a_diag, r_ptr, r_idx,
           r_val, r_po, r_no, p_ptr, p_idx, p_val, p_po, p_no, coarse_inv, rhs, sol, res,
           blocks, b0, z0):
    """One V-cycle for ``A z0 = b0`` from ``z0 = 0``: forward sweep, coarse correction,
    backward sweep on every level; dense inverse on the coarsest. Level ``l`` is swept
    serially when ``blocks[l] == 1`` and by ``blocks[l]`` parallel blocks otherwise
    (:func:`gauss_seidel_forward_blocks_from_zero`); either way the backward sweep is the
    forward one's transpose, so the cycle stays symmetric.

    Level ``l``'s CSR arrays are the slices ``[a_po[l]:a_po[l+1]]`` (row pointers) and
    ``[a_no[l]:a_no[l+1]]`` (columns, values) of ``a_*``, likewise for ``r_*`` (restriction)
    and ``p_*`` (prolongation); its vectors are ``[v_off[l]:v_off[l+1]]`` of ``rhs``,
    ``sol`` and ``res`` (level 0 uses ``b0`` and ``z0`` instead), and of ``a_upper`` (first
    entry past the diagonal, rows sorted) and ``a_diag``.

    After the forward sweep from zero the residual ``b - A x`` is, row by row, what the
    sweep left (zero where the diagonal is not) minus the entries right of the diagonal:
    the product with the lower part and the diagonal is not computed a second time."""
    nlev = sizes.size
    for lv in range(nlev - 1):
        b, x = _vectors(lv, v_off, rhs, sol, b0, z0)
        ap, aj, ax = _csr(lv, a_ptr, a_idx, a_val, a_po, a_no)
        up = a_upper[v_off[lv]:v_off[lv + 1]]
        r = res[v_off[lv]:v_off[lv + 1]]
        dg = a_diag[v_off[lv]:v_off[lv + 1]]
        if blocks[lv] == 1:
            gauss_seidel_forward_from_zero(ap, aj, ax, up, dg, x, b, r)
            _upper_residual(ap, aj, ax, up, x, r)
        else:
            gauss_seidel_forward_blocks_from_zero(ap, aj, ax, up, dg, x, b, blocks[lv])
            # r = b - A x, whole rows; a loop, since `r[:] = b` compiles Numba's
            # shape-checked copy and its message (2.5 s with an empty cache)
            for i in range(r.size):
                r[i] = b[i]
            _upper_residual(ap, aj, ax, ap[:-1], x, r)
        rp, rj, rx = _csr(lv, r_ptr, r_idx, r_val, r_po, r_no)
        _spmv(rp, rj, rx, r, rhs[v_off[lv + 1]:v_off[lv + 2]])
    bc, xc = _vectors(nlev - 1, v_off, rhs, sol, b0, z0)
    for i in range(xc.size):        # the coarsest level (the whole cycle if it is level 0)
        s = 0.0
        for j in range(xc.size):
            s += coarse_inv[i, j] * bc[j]
        xc[i] = s
    for lv in range(nlev - 2, -1, -1):
        b, x = _vectors(lv, v_off, rhs, sol, b0, z0)
        pp, pj, px = _csr(lv, p_ptr, p_idx, p_val, p_po, p_no)
        _add_product(pp, pj, px, sol[v_off[lv + 1]:v_off[lv + 2]], x)
        ap, aj, ax = _csr(lv, a_ptr, a_idx, a_val, a_po, a_no)
        if blocks[lv] == 1:
            gauss_seidel_backward(ap, aj, ax, x, b)
        else:
            # the level's residual is spent (restricted on the way down): scratch here
            gauss_seidel_backward_blocks(ap, aj, ax, a_diag[v_off[lv]:v_off[lv + 1]], x, b,
                                         res[v_off[lv]:v_off[lv + 1]], blocks[lv])


@njit(cache=True)
def _dot(a, b):
    s = 0.0
    for i in range(a.size):
        s += a[i] * b[i]
    return s


@njit(cache=True)
def norm(a):
    """Euclidean norm, summed in order. Not NumPy's, which calls BLAS: in a process that
    imported NumPy before this package (whose ``OPENBLAS_NUM_THREADS=1`` then comes too
    late), that call, right after a parallel kernel, waited for the kernel's spinning
    worker threads to yield the cores: 2.5-7 ms a call, two a solve, against 0.03 ms
    here."""
    return np.sqrt(_dot(a, a))


@njit(cache=True)
def residual_norm(ptr, idx, val, x, b, work):
    """``||b - A x||`` (``work``: a scratch vector of ``b``'s size)."""
    _spmv(ptr, idx, val, x, work)
    for i in range(b.size):
        work[i] = b[i] - work[i]
    return norm(work)


@njit(cache=True)
def precondition(h, known, target, dinv, hb, hz, r, z):
    """``z = M r``, in CG and for callers outside it. Without a map (``dinv`` empty) the
    V-cycle applies directly; otherwise ``z = S^T V S r + D_u^{-1} r`` on the unknowns the
    hierarchy does not know (module docstring of ``solver``)."""
    (sizes, v_off, a_ptr, a_idx, a_val, a_po, a_no, a_upper, a_diag, r_ptr, r_idx, r_val,
     r_po, r_no, p_ptr, p_idx, p_val, p_po, p_no, coarse_inv, blocks, rhs, sol, res) = h
    if dinv.size == 0:
        vcycle(sizes, v_off, a_ptr, a_idx, a_val, a_po, a_no, a_upper, a_diag, r_ptr, r_idx,
               r_val, r_po, r_no, p_ptr, p_idx, p_val, p_po, p_no, coarse_inv, rhs, sol,
               res, blocks, r, z)
        return
    _gather(known, target, r, hb)
    vcycle(sizes, v_off, a_ptr, a_idx, a_val, a_po, a_no, a_upper, a_diag, r_ptr, r_idx,
           r_val, r_po, r_no, p_ptr, p_idx, p_val, p_po, p_no, coarse_inv, rhs, sol, res,
           blocks, hb, hz)
    _scatter(known, target, hz, dinv, r, z)


@njit(cache=True)
def _gather(known, target, r, hb):
    """``hb = S r``: the hierarchy's right-hand side, zero on rows no unknown maps to."""
    for i in range(hb.size):
        hb[i] = 0.0
    for q in range(known.size):
        hb[target[q]] = r[known[q]]


@njit(cache=True)
def _scatter(known, target, hz, dinv, r, z):
    """``z = S^T hz`` on the known unknowns, ``D^-1 r`` on the others."""
    for i in range(r.size):
        z[i] = dinv[i] * r[i]
    for q in range(known.size):
        z[known[q]] = hz[target[q]]


@njit(cache=True)
def _xpby(x, beta, y):
    """``y = x + beta y``."""
    for i in range(y.size):
        y[i] = x[i] + beta * y[i]


@njit(cache=True, parallel=True)
def _spmv_rows(ptr, idx, val, x, y, active):
    """``y[c] = A x[c]`` for the rows ``c`` of ``x`` (k, n), k <= 3, with ``active[c]``,
    the matrix read once for all of them (each row's sum in the order of :func:`_spmv`)."""
    k = x.shape[0]
    for i in prange(y.shape[1]):
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        for q in range(ptr[i], ptr[i + 1]):
            v = val[q]
            j = idx[q]
            s0 += v * x[0, j]
            if k > 1:
                s1 += v * x[1, j]
            if k > 2:
                s2 += v * x[2, j]
        if active[0]:
            y[0, i] = s0
        if k > 1 and active[1]:
            y[1, i] = s1
        if k > 2 and active[2]:
            y[2, i] = s2


def _product(ptr, idx, val, x, y, active, cycle):
    """``y[c] = A x[c]`` for the active rows of ``x`` (k, n): with the AMG cycle (one
    right-hand side, the PPE) :func:`_spmv` of the one row, with Jacobi (``cycle`` None)
    :func:`_spmv_rows`. Chosen by ``cycle``'s type when the loop compiles (an overload:
    Numba does not prune ``cycle is None`` for a tuple), so each compiles only the
    product it uses. (Called from Python, e.g. with NUMBA_DISABLE_JIT, it branches.)"""
    if cycle is None:
        _spmv_rows(ptr, idx, val, x, y, active)
    else:
        _spmv(ptr, idx, val, x[0], y[0])


@overload(_product)
def _product_typed(ptr, idx, val, x, y, active, cycle):
    if isinstance(cycle, types.NoneType):
        def rows(ptr, idx, val, x, y, active, cycle):
            _spmv_rows(ptr, idx, val, x, y, active)
        return rows

    def one(ptr, idx, val, x, y, active, cycle):
        _spmv(ptr, idx, val, x[0], y[0])
    return one


def _apply(cycle, known, target, dinv, diag, hb, hz, r, z):
    """``z = M r``: the V-cycle of ``cycle`` (:func:`precondition`), or with ``cycle``
    None, Jacobi: ``z = r / diag``; chosen by type as :func:`_product`."""
    if cycle is None:
        for i in range(r.size):
            z[i] = r[i] / diag[i]
    else:
        precondition(cycle, known, target, dinv, hb, hz, r, z)


@overload(_apply)
def _apply_typed(cycle, known, target, dinv, diag, hb, hz, r, z):
    if isinstance(cycle, types.NoneType):
        def jacobi(cycle, known, target, dinv, diag, hb, hz, r, z):
            for i in range(r.size):
                z[i] = r[i] / diag[i]
        return jacobi

    def amg(cycle, known, target, dinv, diag, hb, hz, r, z):
        precondition(cycle, known, target, dinv, hb, hz, r, z)
    return amg


@njit(cache=True)
def block_cg(ptr, idx, val, b, x, tol, maxiter, cycle, known, target, dinv, diag, hb, hz,
             r, z, p, q, rz, active, iters, res):
    """Preconditioned conjugate gradients for ``A x_c = b_c``, the rows ``c`` of ``b``
    (k, n), k <= 3 (k = 1 with the AMG cycle), advanced in step so that each iteration
    reads the matrix once for all; from the ``x`` given (k, n; overwritten with the
    solution). Row ``c`` stops when its residual ``||b_c - A x_c|| <= tol[c]`` (the
    recursively updated residual).

    The preconditioner is the V-cycle of the packed hierarchy ``cycle`` (through the map
    ``known``, ``target``, ``dinv``; :func:`precondition`), or, with ``cycle`` None,
    Jacobi's ``r / diag``. ``r``, ``z``, ``p``, ``q`` (k, n) and ``rz`` (k,) are scratch;
    ``active`` (k,) ends True for a row that did not converge in ``maxiter`` iterations,
    ``iters`` (k,) holds each row's iterations and ``res`` (k,) its last residual norm.
    Dots are summed in order, so the result does not depend on the thread count."""
    k, n = b.shape
    for c in range(k):
        active[c] = True
    _product(ptr, idx, val, x, q, active, cycle)
    for c in range(k):
        rc = r[c]
        for i in range(n):
            rc[i] = b[c, i] - q[c, i]
        res[c] = np.sqrt(_dot(rc, rc))
        iters[c] = 0
        if res[c] <= tol[c]:
            active[c] = False
            continue
        _apply(cycle, known, target, dinv, diag, hb, hz, rc, z[c])
        for i in range(n):
            p[c, i] = z[c, i]
        rz[c] = _dot(rc, z[c])
    it = 0
    while it < maxiter:
        if not (active[0] or (k > 1 and active[1]) or (k > 2 and active[2])):
            break
        it += 1
        _product(ptr, idx, val, p, q, active, cycle)
        for c in range(k):
            if not active[c]:
                continue
            xc, rc, pc, qc = x[c], r[c], p[c], q[c]
            alpha = rz[c] / _dot(pc, qc)
            rr = 0.0
            for i in range(n):
                xc[i] += alpha * pc[i]
                rc[i] -= alpha * qc[i]
                rr += rc[i] * rc[i]
            iters[c] = it
            res[c] = np.sqrt(rr)
            if res[c] <= tol[c]:
                active[c] = False
                continue
            _apply(cycle, known, target, dinv, diag, hb, hz, rc, z[c])
            rz_new = _dot(rc, z[c])
            beta = rz_new / rz[c]
            _xpby(z[c], beta, pc)
            rz[c] = rz_new
    return it
