"""Compiled loops of the physics models: collision, the viscous term and its implicit
system, shifting, the rheology, porous coefficients, two fluids, the body force."""
import numpy as np
from numba import njit, prange

from ..neighbors._jit import ROW_CHUNK, chunk_end, disp, disp_vector, n_chunks, staged_row
from ..weights._jit import weight


@njit(cache=True, parallel=True)
def collide(rows, x, u, kind, indptr, indices, period, dist, restitution, dt, u_out, x_out,
            scratch):
    """Pairwise collision of approaching particles closer than ``dist``.

    Fluid-fluid (equal masses): ``du_i = (1+e)/2 (u_ij . n) n``; fluid-wall/dummy (wall
    immovable): ``du_i = (1+e) (u_ij . n) n``, with ``u_ij = u_j - u_i`` and ``n`` the unit
    vector from i to j, applied only when ``u_ij . n < 0``. Positions move by ``dt du_i``.
    The rows go in chunks, each row's squared distances staged first in the chunk's
    ``scratch`` row (:func:`~mpsimplicit.neighbors._jit.row_dist2`): of the 60 or so
    stored pairs one or two are this close.
    """
    d = x.shape[1]
    dist2max = dist * dist
    for ch in prange(n_chunks(rows.size)):
        r2s = scratch[ch]
        for r in range(ch * ROW_CHUNK, chunk_end(ch, rows.size)):
            i, lo, m = staged_row(rows, r, x, indptr, indices, period, r2s)
            for k in range(d):
                u_out[i, k] = u[i, k]
            for q in range(m):
                r2 = r2s[q]
                if r2 >= dist2max or r2 == 0.0:
                    continue
                j = indices[lo + q]
                rr = np.sqrt(r2)
                vn = 0.0
                for k in range(d):
                    vn += (u[j, k] - u[i, k]) * disp(x, i, j, k, period)
                vn /= rr
                if vn >= 0.0:
                    continue
                f = (1.0 + restitution) * (0.5 if kind[j] == 0 else 1.0) * vn / rr
                for k in range(d):
                    u_out[i, k] += f * disp(x, i, j, k, period)
            for k in range(d):
                x_out[i, k] = x[i, k] + dt * (u_out[i, k] - u[i, k])


@njit(cache=True)
def copy_rows(rows, src, dst):
    """``dst[i] = src[i]`` for ``i`` in ``rows`` (2-D arrays): the collision result copied
    back, without the gather and scatter of ``dst[rows] = src[rows]``."""
    for r in range(rows.size):
        i = rows[r]
        for k in range(src.shape[1]):
            dst[i, k] = src[i, k]


KAPPA = 0.41           # von Karman constant
E_SMOOTH = 9.8         # log-law constant of a smooth wall
Y_PLUS_SUBLAYER = 11.53  # where u+ = y+ meets u+ = ln(E y+) / kappa


@njit(cache=True)
def log_law_viscosity(ut, y, nu):
    """Wall viscosity ``u_tau^2 y / u_t`` of the two-layer law of the wall (Launder &
    Spalding 1974): ``u+ = y+`` up to ``y+ = 11.53``, ``u+ = ln(E y+) / kappa`` above it,
    for tangential speed ``ut`` at distance ``y`` from a smooth wall; ``nu`` itself in the
    viscous sublayer (there the wall stress is the laminar ``nu ut / y``)."""
    if ut <= 0.0 or nu <= 0.0:
        return nu
    us = np.sqrt(nu * ut / y)
    if us * y / nu <= Y_PLUS_SUBLAYER:
        return nu
    # Newton on g(us) = us ln(E y us / nu) / kappa - ut (convex, increasing here)
    for _ in range(50):
        lg = np.log(E_SMOOTH * y * us / nu)
        step = (us * lg / KAPPA - ut) / ((lg + 1.0) / KAPPA)
        us -= step
        if abs(step) <= 1e-12 * us:
            break
    return max(nu, us * us * y / ut)


@njit(cache=True, parallel=True)
def viscous_no_slip(rows, x, u, plane, depth, indptr, indices, kval, coef, point, normal,
                    d_min, mu, variable, log_law, nu_mol, scale, out, wall_u, slip, period,
                    grad, surface, correction_only):
    """``coef sum_j mu_ij (u_j - u_i) K_ij`` with the wall velocity of Morris, Fox & Zhu
    (1997): a wall or dummy particle ``j`` at depth ``d_j`` behind its plane is given, for
    fluid particle ``i`` at distance ``d_i`` in front of it, ``u_j = U - (d_j / d_i) (u_i -
    U)``, the linear extension through the wall surface's velocity ``U = wall_u[k]`` (zero
    for a fixed wall) at the surface. ``d_i >= d_min``.
    ``plane`` and ``depth`` come from :func:`wall_planes`; ``rows`` is unsigned (no
    wrap-around test on the row's loads).
    ``K_ij = kval[q]``, the Laplacian kernel of stored pair ``q`` (-1 beyond its radius;
    :func:`~mpsimplicit.weights._jit.pair_laplacian_kernel`); ``mu_ij = 1`` unless
    ``variable``, then the
    harmonic mean of ``mu`` between fluid particles and ``mu_i`` across the wall. With
    ``log_law`` (needs ``variable``) the coefficient across plane ``k`` is
    ``max(mu_i, log_law_viscosity(|u_i,t|, d_i, nu_mol))``, once per row and plane. The
    sum times ``coef`` is multiplied by ``scale`` (the constant viscosity; 1 with
    ``variable``) on the way out. Across a plane with ``slip[k]`` only the normal part of
    ``u_i - U`` is extended (a free-slip wall: no tangential stress).

    With a 3-D ``grad`` (N, d, d), the velocity gradient of each row (the corrected
    gradient with the same wall extension, ``operators.velocity_gradient``), the sum is
    the gradient-corrected Laplacian ``sum_j mu_ij K_ij (u_j - u_i - grad u_i . r_ij)``
    (Fatehi & Manzari 2011), zero for every linear field on any particle cloud: the row
    also sums the first moment ``sum_j mu_ij K_ij r_ij`` (``r_ij`` over ``period``) and
    takes ``grad u_i`` times it off, unless ``i`` or a neighbour within the kernel's
    radius is on the free surface (``surface``): there the support is cut, the gradient
    of a one-sided fit is biased by the curvature, and the plain pair sum, whose pairs
    carry nothing through the surface, is kept. ``correction_only`` writes the correction
    alone, ``-coef grad u_i . sum_j mu_ij K_ij r_ij`` (the implicit step's deferred part).
    Otherwise (a 1-D ``grad``, the rank known when it compiles) the plain pair sum, with
    nothing added to its loop.

    Measured at 43k particles (40k dam break, one process, interleaved, the same bits),
    against the plane search per wall pair and signed rows: 12.3-14.6 -> 9.8-11.2 ms."""
    m = u.shape[1]
    nplanes = point.shape[0]
    # per-row cache of the wall viscosity of each plane (-1: not computed yet); only the
    # log law needs it, so the laminar path allocates nothing per row
    wall_mu = np.full((rows.size if log_law else 1, max(nplanes, 1)), -1.0)
    for r in prange(rows.size):
        i = rows[r]
        wm = wall_mu[r] if log_law else wall_mu[0]
        ui0 = u[i, 0]
        ui1 = u[i, 1]
        ui2 = u[i, 2] if m == 3 else 0.0
        # the components accumulate in scalars, written out (a loop over the run-time
        # dimension is not unrolled; same additions in the same order as before)
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        m0 = 0.0                       # the first moment (corrected only)
        m1 = 0.0
        m2 = 0.0
        cut = False
        if grad.ndim == 3:             # the rank, known when it compiles: no test in
            cut = surface[i]           # the plain sum's loop
        lo = indptr[i]
        hi = indptr[i + 1]
        for q in range(lo, hi):
            j = indices[q]
            w = kval[q]
            k = plane[j]
            if k < 0:
                # a pair beyond re adds (u_j - u_i) * 0 = +-0, which leaves the sums' bits
                # as they are (a sum that starts at +0 is never -0): no branch here
                w = max(w, 0.0)
                if variable:
                    sm = mu[i] + mu[j]
                    w *= 2.0 * mu[i] * mu[j] / sm if sm > 0.0 else 0.0
                a0 += (u[j, 0] - ui0) * w
                a1 += (u[j, 1] - ui1) * w
                if m == 3:
                    a2 += (u[j, 2] - ui2) * w
                if grad.ndim == 3:
                    e0, e1, e2 = disp_vector(x, i, j, period)
                    m0 += w * e0
                    m1 += w * e1
                    m2 += w * e2
                    if w > 0.0 and surface[j]:
                        cut = True
                continue
            if w < 0.0:
                continue
            di = 0.0
            for a in range(m):
                di += (x[i, a] - point[k, a]) * normal[k, a]
            if di < d_min:
                di = d_min
            if variable:
                if log_law:
                    if wm[k] < 0.0:
                        un = 0.0
                        for a in range(m):
                            un += (u[i, a] - wall_u[k, a]) * normal[k, a]
                        ut2 = 0.0
                        for a in range(m):
                            t = u[i, a] - wall_u[k, a] - un * normal[k, a]
                            ut2 += t * t
                        wm[k] = max(mu[i], log_law_viscosity(np.sqrt(ut2), di, nu_mol))
                    w *= wm[k]
                else:
                    w *= mu[i]
            f = -(1.0 + depth[j] / di) * w
            if grad.ndim == 3:
                e0, e1, e2 = disp_vector(x, i, j, period)
                m0 += w * e0
                m1 += w * e1
                m2 += w * e2
                if surface[j]:
                    cut = True
            if slip[k]:
                un = 0.0
                for a in range(m):
                    un += (u[i, a] - wall_u[k, a]) * normal[k, a]
                a0 += f * un * normal[k, 0]
                a1 += f * un * normal[k, 1]
                if m == 3:
                    a2 += f * un * normal[k, 2]
                continue
            a0 += f * (ui0 - wall_u[k, 0])
            a1 += f * (ui1 - wall_u[k, 1])
            if m == 3:
                a2 += f * (ui2 - wall_u[k, 2])
        if grad.ndim == 3:
            if correction_only:
                a0 = 0.0
                a1 = 0.0
                a2 = 0.0
            if not cut:
                gi = grad[i]
                if m == 3:
                    a0 -= gi[0, 0] * m0 + gi[0, 1] * m1 + gi[0, 2] * m2
                    a1 -= gi[1, 0] * m0 + gi[1, 1] * m1 + gi[1, 2] * m2
                    a2 -= gi[2, 0] * m0 + gi[2, 1] * m1 + gi[2, 2] * m2
                else:
                    a0 -= gi[0, 0] * m0 + gi[0, 1] * m1
                    a1 -= gi[1, 0] * m0 + gi[1, 1] * m1
        out[i, 0] = a0 * coef * scale
        out[i, 1] = a1 * coef * scale
        if m == 3:
            out[i, 2] = a2 * coef * scale


@njit(cache=True, parallel=True)
def shift_displacement(rows, x, indptr, indices, period, re, wkind, coef, fixed, max_shift,
                       out, scratch):
    """Particle shifting ``dr_i = -coef sum_j r_ij w_ij / r_ij^2`` (``coef = A l0^2 d/n0``:
    ``-A l0^2`` times the concentration gradient), capped at ``max_shift``; rows with
    ``fixed[r]`` (the free-surface region) are not shifted."""
    d = x.shape[1]
    re2 = re * re
    for ch in prange(n_chunks(rows.size)):
        r2s = scratch[ch]
        for r in range(ch * ROW_CHUNK, chunk_end(ch, rows.size)):
            i = rows[r]
            for k in range(d):
                out[i, k] = 0.0
            if fixed[r]:
                continue
            i, lo, m = staged_row(rows, r, x, indptr, indices, period, r2s)
            # scalar sums, written once per row (the same bits as sums into ``out``)
            s0 = 0.0
            s1 = 0.0
            sz = 0.0
            for q in range(m):
                r2 = r2s[q]
                if r2 >= re2 or r2 == 0.0:
                    continue
                j = indices[lo + q]
                f = weight(np.sqrt(r2), re, wkind) / r2
                dx, dy, dz = disp_vector(x, i, j, period)
                s0 -= coef * f * dx
                s1 -= coef * f * dy
                if d == 3:
                    sz -= coef * f * dz
            out[i, 0] = s0
            out[i, 1] = s1
            if d == 3:
                out[i, 2] = sz
            s2 = 0.0
            for k in range(d):
                s2 += out[i, k] * out[i, k]
            if s2 > max_shift * max_shift:
                f = max_shift / np.sqrt(s2)
                for k in range(d):
                    out[i, k] *= f


@njit(cache=True, parallel=True)
def herschel_bulkley(rows, gdot, p, rho, k, n, tau0, tan_phi, m, mu_max, out):
    """``out[i] = min(mu_app, mu_max) / rho`` for ``i`` in ``rows``, with the regularised
    Herschel-Bulkley viscosity ``mu_app = k g^(n-1) + tau_y (1 - exp(-m g)) / g`` at the
    shear rate ``g = gdot[i]`` and the yield stress ``tau_y = tau0 + tan_phi max(p_i, 0)``.
    At ``g = 0`` the limit is taken: ``tau_y m`` plus ``k`` (``n = 1``), 0 (``n > 1``) or
    unbounded (``n < 1``, so the cap)."""
    for r in prange(rows.size):
        i = rows[r]
        g = gdot[i]
        ty = tau0 + tan_phi * max(p[i], 0.0)
        if g > 0.0:
            mu = k * g ** (n - 1.0) - ty * np.expm1(-m * g) / g
        elif n < 1.0:
            mu = mu_max
        else:
            mu = ty * m + (k if n == 1.0 else 0.0)
        out[i] = min(mu, mu_max) / rho


@njit(cache=True, parallel=True)
def implicit_viscous_count(rows, fmap, indptr, indices, kval, counts):
    """Entries of each row of the implicit viscous matrix: the diagonal plus the fluid
    neighbours ``j`` (``fmap[j] >= 0``) within the Laplacian's radius (``kval >= 0``)."""
    for r in prange(rows.size):
        i = rows[r]
        c = 1
        for q in range(indptr[i], indptr[i + 1]):
            if kval[q] >= 0.0 and fmap[indices[q]] >= 0:
                c += 1
        counts[r] = c


@njit(cache=True, parallel=True)
def implicit_viscous_fill(rows, fmap, x, u, plane, depth, point, normal, d_min, indptr,
                          indices, kval, coef, mu, dt, start, cols, vals, rhs, wall_u):
    """Row ``r`` (particle ``rows[r]``) of ``(I - dt coef sum_j mu_ij K_ij (. _j - . _i))``
    into ``cols[start[r]:start[r+1]]`` / ``vals`` (the diagonal first), and the known part
    into ``rhs[r]`` (which holds ``u_i + dt f`` on entry). Fluid neighbours are unknowns
    (``mu_ij`` the harmonic mean); a wall or dummy particle behind wall plane
    ``plane[j] >= 0`` carries the no-slip extension ``U - (depth_j / d_i) (u_i - U)`` of
    the unknown (``mu_i``, ``U = wall_u[k]``; the explicit kernel's treatment), so it adds
    to the diagonal (and its wall-velocity part to ``rhs``); any
    other non-fluid particle is a known velocity ``u_j`` (``mu_ij``). The off-diagonal
    entries are ``-dt coef mu_ij K_ij``, symmetric; the diagonal is larger than the row's
    other entries summed, so the matrix is symmetric positive definite."""
    m = x.shape[1]
    for r in prange(rows.size):
        i = rows[r]
        p = start[r] + 1
        diag = 1.0
        for q in range(indptr[i], indptr[i + 1]):
            w = kval[q]
            if w < 0.0:
                continue
            j = indices[q]
            fj = fmap[j]
            k = plane[j]
            if fj < 0 and k >= 0:
                di = 0.0
                for a in range(m):
                    di += (x[i, a] - point[k, a]) * normal[k, a]
                c_w = dt * coef * mu[i] * w * (1.0 + depth[j] / max(di, d_min))
                diag += c_w
                for a in range(m):
                    rhs[r, a] += c_w * wall_u[k, a]
                continue
            sm = mu[i] + mu[j]
            a_ij = dt * coef * w * (2.0 * mu[i] * mu[j] / sm if sm > 0.0 else 0.0)
            diag += a_ij
            if fj >= 0:
                cols[p] = fj
                vals[p] = -a_ij
                p += 1
            else:
                for a in range(m):
                    rhs[r, a] += a_ij * u[j, a]
        cols[start[r]] = r
        vals[start[r]] = diag


@njit(cache=True)
def porous_coefficients(x, u, lo, hi, porosity, darcy, forchheimer, dt, phi, drag, c):
    """Per particle, from the first zone ``z`` whose box ``[lo[z], hi[z])`` holds it:
    ``phi = porosity[z]``, the drag rate ``D = darcy[z] + forchheimer[z] |u|`` and ``c =
    phi / (1 + dt D)``; outside every zone 1, 0 and 1. One pass (``physics/porous.py``)."""
    n, d = x.shape
    for i in range(n):
        zone = -1
        for z in range(lo.shape[0]):
            ok = True
            for a in range(d):
                if x[i, a] < lo[z, a] or x[i, a] >= hi[z, a]:
                    ok = False
                    break
            if ok:
                zone = z
                break
        if zone >= 0:
            s = 0.0
            for a in range(d):
                s += u[i, a] * u[i, a]
            rate = darcy[zone] + forchheimer[zone] * np.sqrt(s)
            phi[i] = porosity[zone]
            drag[i] = rate
            c[i] = porosity[zone] / (1.0 + dt * rate)
        else:
            phi[i] = 1.0
            drag[i] = 0.0
            c[i] = 1.0


@njit(cache=True, parallel=True)
def phase_fraction(rows, x, phase, kind, indptr, indices, period, re, out):
    """``C_i = sum_j W_ij [phase_j = 0] / sum_j W_ij`` over fluid particles ``j`` within
    ``re``, the row's own particle included when it is fluid (``W = (1 - r/re)^3``, 1 at
    ``r = 0``); 1 where no fluid particle is near. ``rows`` unsigned."""
    re2 = re * re
    for r in prange(rows.size):
        i = rows[r]
        s = 0.0
        sw = 0.0
        if kind[i] == 0:
            sw = 1.0
            s = 1.0 if phase[i] == 0 else 0.0
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            if kind[j] != 0:
                continue
            dx, dy, dz = disp_vector(x, i, j, period)
            r2 = dx * dx + dy * dy + dz * dz
            if r2 >= re2:
                continue
            t = 1.0 - np.sqrt(r2) / re
            w = t * t * t
            sw += w
            if phase[j] == 0:
                s += w
        out[i] = s / sw if sw > 0.0 else 1.0


@njit(cache=True, parallel=True)
def normal_divergence(rows, x, normal, band, indptr, indices, period, re, wkind, out):
    """``-d sum_j (n_j - n_i) . r_ij w_ij / r_ij^2 / sum_j w_ij`` over the neighbours ``j``
    in the interface band (``band[j]``) within ``re``: the curvature ``-div n`` of the unit
    normal field ``normal`` (N, d), the MPS divergence normalised by the weights the band
    offers (exact for a linear field on any point set symmetric about ``x_i``). Rows off
    the band, or without band neighbours, get 0."""
    d = x.shape[1]
    re2 = re * re
    for r in prange(rows.size):
        i = rows[r]
        out[i] = 0.0
        if not band[i]:
            continue
        s = 0.0
        sw = 0.0
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            if not band[j] or j == i:
                continue
            dx, dy, dz = disp_vector(x, i, j, period)
            r2 = dx * dx + dy * dy + dz * dz
            if r2 >= re2:
                continue
            w = weight(np.sqrt(r2), re, wkind)
            t = (normal[j, 0] - normal[i, 0]) * dx + (normal[j, 1] - normal[i, 1]) * dy
            if d == 3:
                t += (normal[j, 2] - normal[i, 2]) * dz
            s += t * w / r2
            sw += w
        out[i] = -d * s / sw if sw > 0.0 else 0.0


@njit(cache=True)
def add_body_force(rows, acc, f):
    """``a_i += f`` for ``i`` in ``rows``."""
    d = acc.shape[1]
    for r in range(rows.size):
        i = rows[r]
        for k in range(d):
            acc[i, k] += f[k]


@njit(cache=True)
def add_scaled_body_force(rows, acc, f, scale):
    """``a_i += scale_i f`` for ``i`` in ``rows`` (porous zones: ``scale = phi``)."""
    d = acc.shape[1]
    for r in range(rows.size):
        i = rows[r]
        for k in range(d):
            acc[i, k] += scale[i] * f[k]
