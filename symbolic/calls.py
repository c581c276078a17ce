"""Calling compiled model functions from Python without per-call conversions.

A plain ``Function.__call__`` turns every NumPy input into a DM and every
output back (the 46 × 100 state history of a chunk included, wanted or not):
at the few-microsecond scale of one compiled chunk that bookkeeping was a
third of a simulation.  ``BufferedCall`` evaluates through CasADi's
``Function.buffer()`` on preallocated arrays instead and hands back NumPy
copies of the outputs.  ``PlainCall`` is the former path (kept for
benchmark B1's "before" variant and for functions without a buffer).
"""

from __future__ import annotations

import threading

import casadi as ca
import numpy as np


class PlainCall:
    """``fn(*args)`` as it is (DM outputs: callers take ``np.asarray`` of what they use)."""

    def __init__(self, fn: ca.Function):
        self.fn = fn

    def __call__(self, *args) -> list:
        return self.fn(*args)


class BufferedCall:
    """``fn(*args)`` through preallocated buffers; outputs are dense NumPy arrays of the outputs' shapes.

    One lock per object: a Dask worker may run two tasks of one process in two threads.
    """

    def __init__(self, fn: ca.Function):
        self.fn = fn
        self._inputs = [np.zeros(fn.nnz_in(i)) for i in range(fn.n_in())]
        self._outputs = [np.zeros(fn.nnz_out(i)) for i in range(fn.n_out())]
        self._shapes = [fn.size_out(i) for i in range(fn.n_out())]
        # dense outputs are reshaped (column-major, CasADi's order); sparse ones scattered into zeros
        self._scatter = []
        for i in range(fn.n_out()):
            sp = fn.sparsity_out(i)
            self._scatter.append(None if sp.is_dense() else tuple(np.asarray(v) for v in sp.get_triplet()))
        for i in range(fn.n_in()):
            if not fn.sparsity_in(i).is_dense():
                raise ValueError(f"{fn.name()}: input {i} is sparse; BufferedCall takes dense inputs only")
        self._buffer, self._evaluate = fn.buffer()
        for i, a in enumerate(self._inputs):
            self._buffer.set_arg(i, memoryview(a))
        for i, a in enumerate(self._outputs):
            self._buffer.set_res(i, memoryview(a))
        self._lock = threading.Lock()

    def __call__(self, *args) -> list[np.ndarray]:
        with self._lock:
            for buf, value in zip(self._inputs, args):
                # column-major like CasADi: a (1, n) row and an (n,) vector fill the buffer alike
                buf[:] = np.ravel(np.asarray(value, dtype=float), order="F")
            self._evaluate()
            return [self._dense(i) for i in range(len(self._outputs))]

    def _dense(self, i: int) -> np.ndarray:
        shape, scatter = self._shapes[i], self._scatter[i]
        if scatter is None:
            return self._outputs[i].reshape(shape, order="F").copy()
        out = np.zeros(shape)
        out[scatter[0], scatter[1]] = self._outputs[i]
        return out


def fast_call(fn: ca.Function) -> BufferedCall | PlainCall:
    """A buffered call where CasADi offers one for ``fn``, else the plain call."""
    try:
        return BufferedCall(fn)
    except (RuntimeError, NotImplementedError, ValueError, AttributeError):
        return PlainCall(fn)


__all__ = ["BufferedCall", "PlainCall", "fast_call"]
