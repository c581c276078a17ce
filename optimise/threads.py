"""BLAS threads in the optimiser's own work.

The main process (GP fits, acquisition search, NLP set-up) runs beside the
simulation workers, which already occupy the cores.  Multithreaded BLAS
then spins on cores the workers need: on the 2-core reference machine a GPy
fit took 15-35 times longer with OpenBLAS's default threads than with one.
The optimisers therefore do their linear algebra on one thread.
"""

from __future__ import annotations

from threadpoolctl import threadpool_limits


def single_thread_blas():
    """A context in which BLAS/LAPACK (numpy's OpenBLAS) uses one thread."""
    return threadpool_limits(limits=1, user_api="blas")
