"""Compiled loops of the physics models (collision)."""
import numpy as np
from numba import njit, prange

from ..neighbors._jit import disp, dist2


@njit(cache=True, parallel=True)
def collide(rows, x, u, kind, indptr, indices, period, dist, restitution, dt, u_out, x_out):
    """Pairwise collision of approaching particles closer than ``dist``.

    Fluid-fluid (equal masses): ``du_i = (1+e)/2 (u_ij . n) n``; fluid-wall/dummy (wall
    immovable): ``du_i = (1+e) (u_ij . n) n``, with ``u_ij = u_j - u_i`` and ``n`` the unit
    vector from i to j, applied only when ``u_ij . n < 0``. Positions move by ``dt du_i``.
    """
    d = x.shape[1]
    dist2max = dist * dist
    for r in prange(rows.size):
        i = rows[r]
        for k in range(d):
            u_out[i, k] = u[i, k]
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            r2 = dist2(x, i, j, period)
            if r2 >= dist2max or r2 == 0.0:
                continue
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


@njit(cache=True, parallel=True)
def bounce(rows, x, u, point, normal, lo, hi, depth, restitution):
    """Reflect particles that crossed a plane wall (position mirrored, normal velocity
    reversed with ``restitution``). Plane ``p`` applies inside the box ``lo[p]..hi[p]``
    and to particles at most ``depth`` behind it."""
    d = x.shape[1]
    for r in prange(rows.size):
        i = rows[r]
        for p in range(point.shape[0]):
            inside = True
            for k in range(d):
                if x[i, k] < lo[p, k] or x[i, k] > hi[p, k]:
                    inside = False
            if not inside:
                continue
            s = 0.0
            for k in range(d):
                s += (x[i, k] - point[p, k]) * normal[p, k]
            if s >= 0.0 or s < -depth:
                continue
            un = 0.0
            for k in range(d):
                x[i, k] -= 2.0 * s * normal[p, k]
                un += u[i, k] * normal[p, k]
            if un < 0.0:
                for k in range(d):
                    u[i, k] -= (1.0 + restitution) * un * normal[p, k]
