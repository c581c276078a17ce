"""The FMI calls a simulation makes at every step, made straight on the FMU's C functions (issue 26).

FMPy's wrappers (``setFloat64``, ``doStep``, ``getFloat64``, their FMI 2.0 namesakes) build new ctypes arrays
and go through a generic call at every use: about 8 µs a step, half the time crosswind's own Co-Simulation FMU
takes for a 10 ms step.  Here the value-reference arrays are built once and the values travel as pointers
into numpy arrays (no copies, no conversions).  Any FMU: FMI 2.0 or 3.0, the real inputs and outputs of
either interface and the Co-Simulation step.  The status is checked as FMPy checks it (anything above a
warning raises FMPy's ``FMICallException``), so a failing FMU fails with the same words.
"""

from __future__ import annotations

import ctypes

import numpy as np

_P, _N, _D = ctypes.c_void_p, ctypes.c_size_t, ctypes.c_double
#: the highest status that is no failure (FMI 2.0 and 3.0 alike: 0 OK, 1 warning; discard, error, fatal above)
_WARNING = 1


def _function(dll, name: str, argtypes: list, restype=ctypes.c_int):
    """A function pointer of its own (``dll[name]``, not FMPy's: their argument types stay as FMPy set them)."""
    f = dll[name]
    f.argtypes, f.restype = argtypes, restype
    return f


def _failed(name: str, status: int) -> Exception:
    from fmpy.fmi1 import FMICallException  # FMPy's exception and words: the reasons stay what they were

    return FMICallException(function=name, status=status)


class StepCalls:
    """``set_inputs``/``get_outputs`` of fixed value references and (Co-Simulation) ``do_step``, on one FMU
    instance."""

    def __init__(self, fmu, fmi3: bool, inputs_vr: list[int], outputs_vr: list[int], co_simulation: bool = True):
        self.component, self.fmi3 = fmu.component, fmi3
        self.n_in, self.n_out = len(inputs_vr), len(outputs_vr)
        self._in_vr = (ctypes.c_uint32 * self.n_in)(*inputs_vr)
        self._out_vr = (ctypes.c_uint32 * self.n_out)(*outputs_vr)
        prefix = "fmi3" if fmi3 else "fmi2"
        self._set_name, self._get_name = (f"{prefix}SetFloat64", f"{prefix}GetFloat64") if fmi3 else \
            ("fmi2SetReal", "fmi2GetReal")
        # FMI 3.0 passes the number of values too (arrays); FMI 2.0 one value per reference
        extra = [_N] if fmi3 else []
        self._set = _function(fmu.dll, self._set_name, [_P, _P, _N, _P, *extra])
        self._get = _function(fmu.dll, self._get_name, [_P, _P, _N, _P, *extra])
        self._step_name = f"{prefix}DoStep"
        if not co_simulation:  # a Model Exchange library has no doStep
            self._do_step = None
        elif fmi3:  # event handling needed, terminate, early return, last successful time: kept, not reallocated
            self._flags = (ctypes.c_bool * 3)()
            self._last_s = ctypes.c_double()
            base = ctypes.addressof(self._flags)
            self._out_args = (base, base + 1, base + 2, ctypes.addressof(self._last_s))
            self._do_step = _function(fmu.dll, self._step_name, [_P, _D, _D, ctypes.c_bool, _P, _P, _P, _P])
        else:
            self._do_step = _function(fmu.dll, self._step_name, [_P, _D, _D, ctypes.c_int])

    def set_inputs_at(self, address: int) -> None:
        """The inputs from ``n_in`` doubles at ``address`` (a row of a C-ordered float64 array)."""
        n = self.n_in
        status = self._set(self.component, self._in_vr, n, address, n) if self.fmi3 else \
            self._set(self.component, self._in_vr, n, address)
        if status > _WARNING:
            raise _failed(self._set_name, status)

    def get_outputs_at(self, address: int) -> None:
        """The outputs into ``n_out`` doubles at ``address``."""
        n = self.n_out
        status = self._get(self.component, self._out_vr, n, address, n) if self.fmi3 else \
            self._get(self.component, self._out_vr, n, address)
        if status > _WARNING:
            raise _failed(self._get_name, status)

    def set_inputs(self, values: np.ndarray) -> None:
        values = np.ascontiguousarray(values, dtype=float)
        if values.shape != (self.n_in,):  # the FMU reads n_in doubles from the pointer, whatever was given
            raise ValueError(f"{self.n_in} input values expected, got an array of shape {values.shape}")
        self.set_inputs_at(values.ctypes.data)

    def get_outputs(self) -> np.ndarray:
        out = np.empty(self.n_out)
        self.get_outputs_at(out.ctypes.data)
        return out

    def do_step(self, t_s: float, h_s: float) -> None:
        """One communication step from ``t_s`` over ``h_s``; an FMU asking to terminate raises."""
        if self.fmi3:
            self._flags[1] = False  # as FMPy's fresh flag: an FMU that leaves it unwritten does not terminate
            status = self._do_step(self.component, t_s, h_s, True, *self._out_args)
        else:
            status = self._do_step(self.component, t_s, h_s, 1)
        if status > _WARNING:
            raise _failed(self._step_name, status)
        if self.fmi3 and self._flags[1]:
            raise RuntimeError(f"the FMU asked to terminate at t = {t_s:.3f} s")

    def march(self, t_s: list[float], h_s: list[float], inputs: np.ndarray, outputs: np.ndarray,
              every: int) -> None:
        """Step k from ``t_s[k]`` over ``h_s[k]`` with ``inputs[k]`` set first; after every ``every``-th step
        the outputs into the next row of ``outputs`` (both C-ordered float64, rows of n_in and n_out)."""
        if inputs.shape != (len(t_s), self.n_in) or outputs.shape != (len(t_s) // every, self.n_out) or \
                not (inputs.flags.c_contiguous and outputs.flags.c_contiguous):
            raise ValueError("inputs and outputs must be C-ordered rows of the FMU's inputs and outputs")
        u, u_row = inputs.ctypes.data, inputs.strides[0]
        y, y_row = outputs.ctypes.data, outputs.strides[0]
        set_at, step, get_at = self.set_inputs_at, self.do_step, self.get_outputs_at
        row = 0
        for k in range(len(t_s)):
            set_at(u + k * u_row)
            step(t_s[k], h_s[k])
            if (k + 1) % every == 0:
                get_at(y + row * y_row)
                row += 1


__all__ = ["StepCalls"]
