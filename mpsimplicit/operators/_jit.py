"""Compiled MPS operators as gather loops over the CSR neighbour list.

Each kernel computes values for the particles listed in ``rows`` only and writes to their
own entries, so ``prange`` has no races. Neighbours beyond the operator radius ``re`` get
weight zero. ``coef`` carries the lattice normalisation (``d/n0`` or ``2d/(lambda n0)``).

The kernels that run every step over radii shorter than the list's (number density,
count, divergence, every gradient, the strain rate, the density rate, the neighbour
average) take their rows
in chunks of :data:`ROW_CHUNK`: each row's squared distances go first into the chunk's
``scratch`` row in a vectorised loop (:func:`~mpsimplicit.neighbors._jit.row_dist2`),
then the sums walk them and branch only on the pairs within the radius. The same sums in
the same order, so the same bits.
"""
import numpy as np
from numba import njit, prange

from ..neighbors._jit import (ROW_CHUNK, chunk_end, disp, disp_vector, dist2, n_chunks,
                              staged_row)
from ..weights._jit import R_GUARD, laplacian_kernel, weight, weight_derivative


@njit(cache=True, parallel=True)
def number_density(rows, x, indptr, indices, period, re, wkind, out, scratch):
    re2 = re * re
    for ch in prange(n_chunks(rows.size)):
        r2s = scratch[ch]
        for r in range(ch * ROW_CHUNK, chunk_end(ch, rows.size)):
            i, lo, m = staged_row(rows, r, x, indptr, indices, period, r2s)
            s = 0.0
            for k in range(m):
                r2 = r2s[k]
                if r2 < re2:
                    s += weight(np.sqrt(r2), re, wkind)
            out[i] = s


@njit(cache=True, parallel=True)
def neighbor_count(rows, x, indptr, indices, period, re, out):
    re2 = re * re
    for r in prange(rows.size):
        i = rows[r]
        c = 0
        for q in range(indptr[i], indptr[i + 1]):
            if dist2(x, i, indices[q], period) < re2:
                c += 1
        out[i] = c


@njit(cache=True, parallel=True)
def density_and_count(rows, x, indptr, indices, period, re, wkind, n_out, c_out, scratch):
    """Number density and neighbour count within ``re`` in one pass."""
    re2 = re * re
    for ch in prange(n_chunks(rows.size)):
        r2s = scratch[ch]
        for r in range(ch * ROW_CHUNK, chunk_end(ch, rows.size)):
            i, lo, m = staged_row(rows, r, x, indptr, indices, period, r2s)
            s = 0.0
            c = 0
            for k in range(m):
                r2 = r2s[k]
                if r2 < re2:
                    s += weight(np.sqrt(r2), re, wkind)
                    c += 1
            n_out[i] = s
            c_out[i] = c


@njit(cache=True, parallel=True)
def density_count_divergence(rows, x, u, indptr, indices, period, re_n, re_div, wkind, coef,
                             with_div, n_out, c_out, div_out, scratch):
    """:func:`density_and_count` within ``re_n`` and, for the rows with ``with_div[i]``,
    :func:`divergence` of ``u`` within ``re_div``, in one pass over the pairs: each pair's
    displacement and distance once for both (the predicted state of a step needs both at
    the same positions). The same sums in the same order as the two kernels, so the same
    bits. 40k dam break, one process, interleaved, every row: 12.6 ms for the two kernels,
    6.5 ms fused; with the distances staged (module docstring), 10.3 -> 7.5 ms
    (another hour). The displacement of a pair within ``re_div`` is recomputed
    (the same bits as its distance's); staging the displacements as well was slower."""
    d = x.shape[1]
    ren2 = re_n * re_n
    red2 = re_div * re_div
    rmin2 = (R_GUARD * re_div) ** 2
    for ch in prange(n_chunks(rows.size)):
        r2s = scratch[ch]
        for r in range(ch * ROW_CHUNK, chunk_end(ch, rows.size)):
            i, lo, m = staged_row(rows, r, x, indptr, indices, period, r2s)
            want = with_div[i]
            s = 0.0
            c = 0
            dv = 0.0
            for k in range(m):
                r2 = r2s[k]
                if r2 >= ren2 and (r2 >= red2 or not want):
                    continue
                rr = np.sqrt(r2)
                if r2 < ren2:
                    s += weight(rr, re_n, wkind)
                    c += 1
                if want and r2 < red2:
                    j = indices[lo + k]
                    dx, dy, dz = disp_vector(x, i, j, period)
                    dot = (u[j, 0] - u[i, 0]) * dx + (u[j, 1] - u[i, 1]) * dy
                    if d == 3:
                        dot += (u[j, 2] - u[i, 2]) * dz
                    dv += dot * weight(rr, re_div, wkind) / max(r2, rmin2)
            n_out[i] = s
            c_out[i] = c
            if want:
                div_out[i] = coef * dv


@njit(cache=True, parallel=True)
def gradient(rows, x, phi, indptr, indices, period, re, wkind, coef, use_min, out, scratch):
    """``(d/n0) sum_j (phi_j - phi_hat_i) r_ij w_ij / r^2``; ``phi_hat_i = phi_i`` or, with
    ``use_min``, ``min(phi_i, min_j phi_j)`` over neighbours within ``re``.

    One pass over the pairs: with ``e_ij = r_ij w_ij / r^2`` the sum is
    ``sum_j (phi_j - phi_i) e_ij + (phi_i - phi_hat_i) sum_j e_ij``, and the minimum is
    found on the way."""
    d = x.shape[1]
    re2 = re * re
    rmin2 = (R_GUARD * re) ** 2
    for ch in prange(n_chunks(rows.size)):
        r2s = scratch[ch]
        for r in range(ch * ROW_CHUNK, chunk_end(ch, rows.size)):
            i, lo, m = staged_row(rows, r, x, indptr, indices, period, r2s)
            phi_i = phi[i]
            ref = phi_i
            # the sums accumulate in scalars, written once per row (same additions in the
            # same order as into ``out``): 40k dam break, one process, interleaved, the
            # same bits, with ``rows`` unsigned: 4.4-5.3 -> 4.0-4.1 ms
            g0 = 0.0
            g1 = 0.0
            g2 = 0.0
            e0 = 0.0
            e1 = 0.0
            e2 = 0.0
            for k in range(m):
                r2 = r2s[k]
                if r2 >= re2:
                    continue
                j = indices[lo + k]
                dx, dy, dz = disp_vector(x, i, j, period)
                if phi[j] < ref:
                    ref = phi[j]
                f = weight(np.sqrt(r2), re, wkind) / max(r2, rmin2)
                dphi = phi[j] - phi_i
                e = f * dx
                g0 += dphi * e
                e0 += e
                e = f * dy
                g1 += dphi * e
                e1 += e
                if d == 3:
                    e = f * dz
                    g2 += dphi * e
                    e2 += e
            if use_min:
                shift = phi_i - ref
                g0 += shift * e0
                g1 += shift * e1
                g2 += shift * e2
            out[i, 0] = g0 * coef
            out[i, 1] = g1 * coef
            if d == 3:
                out[i, 2] = g2 * coef


@njit(cache=True, parallel=True)
def divergence(rows, x, u, indptr, indices, period, re, wkind, coef, out):
    """``(d/n0) sum_j (u_j - u_i) . r_ij w_ij / r^2``."""
    d = x.shape[1]
    re2 = re * re
    rmin2 = (R_GUARD * re) ** 2
    for r in prange(rows.size):
        i = rows[r]
        s = 0.0
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            dx, dy, dz = disp_vector(x, i, j, period)
            r2 = dx * dx + dy * dy + dz * dz
            if r2 >= re2:
                continue
            dot = (u[j, 0] - u[i, 0]) * dx + (u[j, 1] - u[i, 1]) * dy
            if d == 3:
                dot += (u[j, 2] - u[i, 2]) * dz
            s += dot * weight(np.sqrt(r2), re, wkind) / max(r2, rmin2)
        out[i] = coef * s


@njit(cache=True, parallel=True)
def laplacian(rows, x, f, mu, variable, indptr, indices, period, re, wkind, lkind, coef, out):
    """``coef sum_j mu_ij (f_j - f_i) K(r_ij)`` for each column of ``f`` (N, m); ``K`` is
    the weight (``lkind = 0``, ``coef = 2d/(lambda n0)``) or the higher-order kernel.
    ``mu_ij = 1`` unless ``variable``, then the harmonic mean
    ``2 mu_i mu_j / (mu_i + mu_j)`` (zero when either is zero)."""
    m = f.shape[1]
    re2 = re * re
    for r in prange(rows.size):
        i = rows[r]
        for c in range(m):
            out[i, c] = 0.0
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            r2 = dist2(x, i, j, period)
            if r2 >= re2:
                continue
            w = laplacian_kernel(np.sqrt(r2), re, wkind, lkind)
            if variable:
                s = mu[i] + mu[j]
                w *= 2.0 * mu[i] * mu[j] / s if s > 0.0 else 0.0
            for c in range(m):
                out[i, c] += (f[j, c] - f[i, c]) * w
        for c in range(m):
            out[i, c] *= coef


@njit(cache=True, parallel=True)
def gradient_symmetric(rows, x, phi, indptr, indices, period, re, wkind, coef, out, scratch):
    """``(d/n0) sum_j (phi_i + phi_j) r_ij w_ij / r^2``: the pair terms are antisymmetric
    (pressure forces conserve momentum, the aim of Khayyer & Gotoh 2008), the gradient of a
    linear field is exact on the ideal lattice, and for ``phi >= 0`` the ``phi_i`` part is
    repulsive."""
    d = x.shape[1]
    re2 = re * re
    rmin2 = (R_GUARD * re) ** 2
    for ch in prange(n_chunks(rows.size)):
        r2s = scratch[ch]
        for r in range(ch * ROW_CHUNK, chunk_end(ch, rows.size)):
            i, lo, m = staged_row(rows, r, x, indptr, indices, period, r2s)
            # scalar sums, written once per row (the same bits as sums into ``out``)
            g0 = 0.0
            g1 = 0.0
            g2 = 0.0
            for q in range(m):
                r2 = r2s[q]
                if r2 >= re2:
                    continue
                j = indices[lo + q]
                f = (phi[i] + phi[j]) * weight(np.sqrt(r2), re, wkind) / max(r2, rmin2)
                dx, dy, dz = disp_vector(x, i, j, period)
                g0 += f * dx
                g1 += f * dy
                if d == 3:
                    g2 += f * dz
            out[i, 0] = g0 * coef
            out[i, 1] = g1 * coef
            if d == 3:
                out[i, 2] = g2 * coef


@njit(cache=True, inline="always")
def _invert_small(a, inv, d):
    """Inverse of the d x d matrix ``a`` (d <= 3) into ``inv``; returns the determinant."""
    if d == 1:
        det = a[0, 0]
        if det != 0.0:
            inv[0, 0] = 1.0 / det
        return det
    if d == 2:
        det = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
        if det != 0.0:
            inv[0, 0] = a[1, 1] / det
            inv[1, 1] = a[0, 0] / det
            inv[0, 1] = -a[0, 1] / det
            inv[1, 0] = -a[1, 0] / det
        return det
    c00 = a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
    c01 = a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]
    c02 = a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]
    det = a[0, 0] * c00 + a[0, 1] * c01 + a[0, 2] * c02
    if det != 0.0:
        inv[0, 0] = c00 / det
        inv[1, 0] = c01 / det
        inv[2, 0] = c02 / det
        inv[0, 1] = (a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]) / det
        inv[1, 1] = (a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0]) / det
        inv[2, 1] = (a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]) / det
        inv[0, 2] = (a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]) / det
        inv[1, 2] = (a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]) / det
        inv[2, 2] = (a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]) / det
    return det


@njit(cache=True, inline="always")
def _moment_add(mom, f, e0, e1, e2, d):
    """``mom + f e (x) e``: the moment matrix ``sum_j f_j e_j (x) e_j`` of the corrected
    operators, as the 9 scalars ``(a00, a01, a02, a10, a11, a12, a20, a21, a22)`` (row
    major; the third row and column stay 0 in 2D), one pair added. Each entry is
    ``(f e_k) e_l``, so ``a_kl`` and ``a_lk`` may differ in the last bit, as the sums
    into an array did."""
    a00, a01, a02, a10, a11, a12, a20, a21, a22 = mom
    fe0 = f * e0
    fe1 = f * e1
    a00 += fe0 * e0
    a01 += fe0 * e1
    a10 += fe1 * e0
    a11 += fe1 * e1
    if d == 3:
        fe2 = f * e2
        a02 += fe0 * e2
        a12 += fe1 * e2
        a20 += fe2 * e0
        a21 += fe2 * e1
        a22 += fe2 * e2
    return a00, a01, a02, a10, a11, a12, a20, a21, a22


@njit(cache=True, inline="always")
def _moment_store(a, mom, coef, d):
    """``a = coef mom`` (:func:`_moment_add`'s scalars into the d x d array ``a``)."""
    a00, a01, a02, a10, a11, a12, a20, a21, a22 = mom
    a[0, 0] = a00 * coef
    a[0, 1] = a01 * coef
    a[1, 0] = a10 * coef
    a[1, 1] = a11 * coef
    if d == 3:
        a[0, 2] = a02 * coef
        a[1, 2] = a12 * coef
        a[2, 0] = a20 * coef
        a[2, 1] = a21 * coef
        a[2, 2] = a22 * coef


@njit(cache=True, parallel=True)
def gradient_corrected(rows, x, phi, indptr, indices, period, re, wkind, coef, use_min,
                       min_det, out, scratch):
    """Corrected gradient (seed Eq. 6.15, after Bonet & Lok 1999):
    ``(d/n0) sum_j (phi_j - phi_hat_i) L_i r_ij w_ij / r^2`` with
    ``L_i = [(d/n0) sum_j w_ij r_ij (x) r_ij / r^2]^-1``, exact for linear fields when
    ``phi_hat_i = phi_i``. Where ``det`` of the bracket falls below ``min_det`` (1 on the
    ideal lattice; a truncated neighbourhood at the free surface) ``L_i = I``. The
    distances are staged per row (module docstring), and both passes (the minimum, the
    sums) read them. The sums accumulate in scalars, written once per row (as in
    :func:`strain_rate`; the same bits as sums into per-row arrays)."""
    d = x.shape[1]
    re2 = re * re
    rmin2 = (R_GUARD * re) ** 2
    for ch in prange(n_chunks(rows.size)):
        r2s = scratch[ch]
        a = np.empty((d, d))
        inv = np.empty((d, d))
        g = np.empty(d)
        for r in range(ch * ROW_CHUNK, chunk_end(ch, rows.size)):
            i, lo, m = staged_row(rows, r, x, indptr, indices, period, r2s)
            ref = phi[i]
            if use_min:
                for q in range(m):
                    j = indices[lo + q]
                    if phi[j] < ref and r2s[q] < re2:
                        ref = phi[j]
            mom = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            g0 = g1 = g2 = 0.0
            for q in range(m):
                r2 = r2s[q]
                if r2 >= re2:
                    continue
                j = indices[lo + q]
                f = weight(np.sqrt(r2), re, wkind) / max(r2, rmin2)
                e0, e1, e2 = disp_vector(x, i, j, period)
                dp = (phi[j] - ref) * f
                g0 += dp * e0
                g1 += dp * e1
                if d == 3:
                    g2 += dp * e2
                mom = _moment_add(mom, f, e0, e1, e2, d)
            _moment_store(a, mom, coef, d)
            g[0] = g0
            g[1] = g1
            if d == 3:
                g[2] = g2
            inv[:, :] = 0.0
            det = _invert_small(a, inv, d)
            if det < min_det:
                for k in range(d):
                    out[i, k] = coef * g[k]
            else:
                for k in range(d):
                    s = 0.0
                    for l in range(d):
                        s += inv[k, l] * g[l]
                    out[i, k] = coef * s


@njit(cache=True, parallel=True)
def strain_rate(rows, x, u, indptr, indices, period, re, wkind, coef, min_det, out, scratch,
                plane, depth, point, normal, d_min, wall_u):
    """``|S| = sqrt(2 S:S)``, ``S = (grad u + grad u^T)/2`` from the corrected gradient of
    each velocity component (``L_i = I`` where ``det < min_det``), for SPS-LES and the
    non-Newtonian rheology. The distances are staged per row (module docstring).

    With a 3-D ``out`` (N, d, d) the kernel writes the corrected velocity gradient itself,
    ``out[i, c, k] = d u_c / d x_k``, instead of ``|S|`` (the gradient-corrected viscous
    Laplacian, ``physics._jit.viscous_no_slip``); the rank is known when it compiles.

    With a 1-D ``plane``, a wall or dummy particle ``j`` behind wall plane ``plane[j] >= 0`` (at
    ``depth[j]``; ``physics._jit.wall_planes``) enters with the no-slip extension of the
    viscous term, ``u_j = U - (depth_j / d_i) (u_i - U)`` (``d_i >= d_min`` the distance of
    ``i`` in front of that plane, ``U = wall_u[k]`` the wall surface's velocity; Morris, Fox
    & Zhu 1997), so that a linear profile through the wall's velocity at its surface has
    its exact gradient up to the wall. Without it wall particles
    enter with their own (zero) velocity, which halves the gradient seen in the first
    fluid layer. ``plane`` 2-D (any, unread) turns the extension off; the test is on the
    array's rank, which Numba knows when it compiles, so the plain kernel (SPS-LES) has
    no per-pair branch (at 43k particles 6.0 ms before the extension existed, 6.3 with a
    run-time flag, 6.1 with the rank test).

    The moment matrix and the velocity gradient accumulate in scalars over a row's pairs
    and are written once per row (the same products in the same order as sums into
    arrays, so the same bits in 2D, 3D and periodic): 40k dam break, best of 20 calls,
    10.0 -> 4.4 ms."""
    d = x.shape[1]
    re2 = re * re
    rmin2 = (R_GUARD * re) ** 2
    for ch in prange(n_chunks(rows.size)):
        r2s = scratch[ch]
        a = np.empty((d, d))
        inv = np.empty((d, d))
        g = np.empty((d, d))                # g[c, k] = sum (u_jc - u_ic) f e_k
        for r in range(ch * ROW_CHUNK, chunk_end(ch, rows.size)):
            i, lo, m = staged_row(rows, r, x, indptr, indices, period, r2s)
            mom = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            g00 = g01 = g02 = g10 = g11 = g12 = g20 = g21 = g22 = 0.0
            u0, u1 = u[i, 0], u[i, 1]
            u2 = u[i, 2] if d == 3 else 0.0
            for q in range(m):
                r2 = r2s[q]
                if r2 >= re2:
                    continue
                j = indices[lo + q]
                f = weight(np.sqrt(r2), re, wkind) / max(r2, rmin2)
                e0, e1, e2 = disp_vector(x, i, j, period)
                mom = _moment_add(mom, f, e0, e1, e2, d)
                uj0 = u[j, 0]
                uj1 = u[j, 1]
                uj2 = u[j, 2] if d == 3 else 0.0
                if plane.ndim == 1:
                    k = plane[j]
                    if k >= 0:
                        di = 0.0
                        for c in range(d):
                            di += (x[i, c] - point[k, c]) * normal[k, c]
                        sj = -depth[j] / max(di, d_min)
                        uj0 = wall_u[k, 0] + sj * (u0 - wall_u[k, 0])
                        uj1 = wall_u[k, 1] + sj * (u1 - wall_u[k, 1])
                        uj2 = (wall_u[k, 2] + sj * (u2 - wall_u[k, 2])) if d == 3 else 0.0
                d0 = (uj0 - u0) * f
                d1 = (uj1 - u1) * f
                g00 += d0 * e0
                g10 += d1 * e0
                g01 += d0 * e1
                g11 += d1 * e1
                if d == 3:
                    d2 = (uj2 - u2) * f
                    g20 += d2 * e0
                    g21 += d2 * e1
                    g02 += d0 * e2
                    g12 += d1 * e2
                    g22 += d2 * e2
            _moment_store(a, mom, coef, d)
            g[0, 0] = g00
            g[0, 1] = g01
            g[1, 0] = g10
            g[1, 1] = g11
            if d == 3:
                g[0, 2] = g02
                g[1, 2] = g12
                g[2, 0] = g20
                g[2, 1] = g21
                g[2, 2] = g22
            inv[:, :] = 0.0                 # (a singular ``a`` leaves ``inv`` as it is)
            det = _invert_small(a, inv, d)
            if det < min_det:
                for k in range(d):
                    for l in range(d):
                        inv[k, l] = 1.0 if k == l else 0.0
            if out.ndim == 3:
                for c in range(d):
                    for k in range(d):
                        gck = 0.0
                        for l in range(d):
                            gck += inv[k, l] * g[c, l]
                        out[i, c, k] = coef * gck
                continue
            s2 = 0.0
            for c in range(d):
                for k in range(d):
                    gck = 0.0
                    gkc = 0.0
                    for l in range(d):
                        gck += inv[k, l] * g[c, l]
                        gkc += inv[c, l] * g[k, l]
                    sck = 0.5 * coef * (gck + gkc)
                    s2 += sck * sck
            out[i] = np.sqrt(2.0 * s2)


@njit(cache=True, parallel=True)
def density_rate(rows, x, u, indptr, indices, period, re, wkind, out, scratch):
    """``Dn_i/Dt = sum_j w'(r_ij) (r_ij . u_ij) / r_ij`` (``u_ij = u_j - u_i``), the time
    derivative of the number density (Khayyer & Gotoh 2009)."""
    d = x.shape[1]
    re2 = re * re
    rmin = R_GUARD * re
    for ch in prange(n_chunks(rows.size)):
        r2s = scratch[ch]
        for r in range(ch * ROW_CHUNK, chunk_end(ch, rows.size)):
            i, lo, m = staged_row(rows, r, x, indptr, indices, period, r2s)
            s = 0.0
            for q in range(m):
                r2 = r2s[q]
                if r2 >= re2:
                    continue
                j = indices[lo + q]
                rr = np.sqrt(r2)
                dot = 0.0
                for k in range(d):
                    dot += (u[j, k] - u[i, k]) * disp(x, i, j, k, period)
                s += weight_derivative(rr, re, wkind) * dot / max(rr, rmin)
            out[i] = s


@njit(cache=True, parallel=True)
def neighbor_average(rows, x, f, use, indptr, indices, period, re, wkind, out, scratch):
    """``sum_j f_j w_ij / sum_j w_ij`` over neighbours ``j != i`` with ``use[j]`` (``f_i``
    where there are none): the smoothing of Koshizuka & Oka (1996), seed Sec. 7.2.3."""
    re2 = re * re
    for ch in prange(n_chunks(rows.size)):
        r2s = scratch[ch]
        for r in range(ch * ROW_CHUNK, chunk_end(ch, rows.size)):
            i, lo, m = staged_row(rows, r, x, indptr, indices, period, r2s)
            s = 0.0
            sw = 0.0
            for q in range(m):
                r2 = r2s[q]
                if r2 >= re2:
                    continue
                j = indices[lo + q]
                if not use[j]:
                    continue
                w = weight(np.sqrt(r2), re, wkind)
                s += w * f[j]
                sw += w
            out[i] = s / sw if sw > 0.0 else f[i]
