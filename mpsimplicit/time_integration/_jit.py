"""Compiled per-particle updates of the step (prediction and correction).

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

