"""One BLAS thread for the hierarchy build's dense algebra.

The build's few dense calls (the Lanczos vectors' dots and norms, the small eigenvalue
problems, the coarse level's pseudo-inverse) run in OpenBLAS, which spreads them over its
own thread pool and then keeps those threads spinning for a while. On two cores the
spinning threads take the cores from the compiled kernels' OpenMP threads. The package's
``OPENBLAS_NUM_THREADS=1`` (``__init__.py``) prevents that only when it is imported
before NumPy; in a script that imports NumPy first, on the 5 s flume at t = 2 s (34k
unknowns), the first CG solve after a build ran at 8.2 ms an iteration
instead of 2.0, and the CG took 43.4 ms a step instead of 33.8. These calls are far too
small to gain from threads, so the build holds BLAS to one thread (threadpoolctl, as
scikit-learn does around its OpenMP code) and restores the user's setting after it.
"""
from __future__ import annotations

from threadpoolctl import ThreadpoolController

_controller = None


def single_threaded():
    """A context manager holding every loaded BLAS library to one thread."""
    global _controller
    if _controller is None:        # after NumPy and SciPy loaded their BLAS libraries
        _controller = ThreadpoolController()
    return _controller.limit(limits=1, user_api="blas")
