"""Compiled per-particle updates of the step (prediction, correction, the largest
speed).

Written as NumPy on index arrays (``u[rows] += dt * acc[rows]``) each update gathers,
computes into temporaries and scatters back: at 43k particles the prediction and the
correction took 4.2 and 7.3 ms a step of Python-side time (cProfile, 40k dam break); these
loops do the same arithmetic, in the same order, in one pass. They are serial: a pass over
the rows is far below a millisecond, and a parallel kernel costs seconds more to compile
on a first run.
"""
from numba import njit


@njit(cache=True)
def predict(rows, u, x, acc, dt):
    """``u_i += dt a_i``, then ``x_i += dt u_i``, for ``i`` in ``rows``."""
    d = x.shape[1]
    for r in range(rows.size):
        i = rows[r]
        for k in range(d):
            u[i, k] += dt * acc[i, k]
            x[i, k] += dt * u[i, k]


@njit(cache=True)
def correct(rows, u, x, grad, u_star, c, dt):
    """``u_i -= c grad_i``, then ``x_i += dt (u_i - u*_i)``, for ``i`` in ``rows``."""
    d = x.shape[1]
    for r in range(rows.size):
        i = rows[r]
        for k in range(d):
            u[i, k] -= c * grad[i, k]
            x[i, k] += dt * (u[i, k] - u_star[i, k])


@njit(cache=True)
def max_speed2(rows, u):
    """``max_i |u_i|^2`` over ``rows``: per row the squares summed in axis order, as
    NumPy's ``(u**2).sum(axis=1)`` does for two or three components."""
    d = u.shape[1]
    best = 0.0
    for r in range(rows.size):
        i = rows[r]
        s = u[i, 0] * u[i, 0]
        for k in range(1, d):
            s += u[i, k] * u[i, k]
        if s > best:
            best = s
    return best


@njit(cache=True)
def predict_damped(rows, u, x, acc, dt, drag):
    """The prediction with an implicit drag: ``u_i = (u_i + dt a_i) / (1 + dt D_i)``,
    then ``x_i += dt u_i``, for ``i`` in ``rows`` (porous zones)."""
    d = x.shape[1]
    for r in range(rows.size):
        i = rows[r]
        f = 1.0 / (1.0 + dt * drag[i])
        for k in range(d):
            u[i, k] = (u[i, k] + dt * acc[i, k]) * f
            x[i, k] += dt * u[i, k]


@njit(cache=True)
def correct_scaled(rows, u, x, grad, u_star, scale, c, dt):
    """``u_i -= c scale_i grad_i``, then ``x_i += dt (u_i - u*_i)``, for ``i`` in
    ``rows`` (porous zones: ``scale = phi / (1 + dt D)``)."""
    d = x.shape[1]
    for r in range(rows.size):
        i = rows[r]
        ci = c * scale[i]
        for k in range(d):
            u[i, k] -= ci * grad[i, k]
            x[i, k] += dt * (u[i, k] - u_star[i, k])
