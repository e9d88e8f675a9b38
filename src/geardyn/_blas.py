"""One BLAS thread per geardyn worker process.

geardyn's numerics are batches of small (<= 12 x 12) matrices and tall, thin products such as
(n, 11) @ (11, 5) over every step of a period, where a BLAS thread pool costs more than it
saves; with a worker process per core the pools' threads only fight for the cores (a
(11400 x 11) @ (11 x 5) product took 12.5 ms with two OpenBLAS threads next to busy
processes against 0.46 ms with one). The ``geardyn`` command sets the thread variables
before numpy loads (:mod:`geardyn.cli.main`); a library caller that already has numpy gets
the limit at run time from threadpoolctl, here.
"""

from __future__ import annotations

from contextlib import contextmanager

__all__: list[str] = []


def _load_blas() -> None:
    """Load numpy's and scipy's BLAS, so that a limit set now reaches both."""
    import numpy  # noqa: F401
    import scipy.linalg  # noqa: F401


@contextmanager
def one_blas_thread():
    """Single-threaded BLAS inside the ``with`` block (restored after); forked workers
    started inside it inherit the setting."""
    from threadpoolctl import threadpool_limits

    _load_blas()
    with threadpool_limits(limits=1, user_api="blas"):
        yield


def limit_worker_blas() -> None:
    """Initializer of a worker process: one BLAS thread for the rest of its life."""
    from threadpoolctl import threadpool_limits

    _load_blas()
    threadpool_limits(limits=1, user_api="blas")
