"""Driving one FMU instance through time with FMPy: FMI 2.0 and 3.0, Model Exchange and Co-Simulation.

The wind (or load) inputs are a function of time.  Model Exchange integrates with FMPy's CVode and sets the
inputs inside every right-hand-side evaluation (interpolated, as crosswind's own march takes its loads),
so the output interval adds no hold error; given Newton settings, it starts from the FMU's own rest under its
start inputs (``steady``: Newton on the continuous states) where that converges.  Co-Simulation holds each
input over a communication step at the step's midpoint (second order in the step).  This module loads native
code: call it only in a process that may die (``scenarios.execution.fmu_sandbox``).

The Co-Simulation steps and the inputs and outputs go straight to the FMU's C functions (``step_calls``);
``march`` takes the whole input history of a run at once, so no Python function is called per step.
"""

from __future__ import annotations

import ctypes
import functools
from collections.abc import Callable

import numpy as np

from .description import FmuInfo
from .loaded import instantiate, model_description, release, unpacked
from .steady import NewtonSettings, SteadyStart, newton_rest
from .step_calls import StepCalls

Inputs = Callable[[float], np.ndarray]  # time [s] -> input values in the FMU's units
#: times [s] (n,) -> the input values at each, rows (n, inputs) in the FMU's units
InputHistory = Callable[[np.ndarray], np.ndarray]
#: CVode's largest step [s]: the output interval.  CVode (CV_NORMAL) steps past each output time and interpolates
#: back, and the gust is switched on only once the settling has ended: unbounded, CVode's steps grow at rest and it
#: is 2.8 s ahead when the settling ends (one gust on the profile-pair baseline's FMU: max ΔQ/Q0 0.64 for native's
#: 0.87).  At 50 ms five gusts at calibration points are 7.9e-4 off native (1.2e-4 at 10 ms) for 10 % fewer
#: derivative calls: not worth it
CVODE_MAX_STEP_S = 0.01
#: steps between CVode's Jacobian evaluations (its default: 51).  The Jacobian only serves CVode's Newton
#: iteration (the local error test sets the accuracy), and CVode still re-evaluates it whenever that iteration
#: fails to converge; each evaluation is nx derivative calls (46 on crosswind's FMU), half of all of them at 51.
#: At 1000 the five gusts above took 17-30 % fewer derivative calls and moved max ΔQ/Q0 by under 3e-5.
CVODE_JACOBIAN_STEPS = 1000


def _marks_fault(method):
    """An exception out of ``method`` (an FMI call failed, or the FMU asked to stop) marks the instance faulted:
    its library is unloaded when it closes, so the next simulation loads it anew."""
    @functools.wraps(method)
    def wrapped(self, *args, **kwargs):
        try:
            return method(self, *args, **kwargs)
        except BaseException:
            self.faulted = True
            raise

    return wrapped


class FmuInstance:
    """One instantiated FMU: parameters set, initialised, then ``advance`` to later times."""

    def __init__(self, info: FmuInfo, kind: str, inputs: list[str], outputs: list[str], relative_tolerance: float,
                 cs_substeps: int):
        self.info, self.kind = info, kind
        self.fmi3 = info.fmi_version.startswith("3")
        self.md = model_description(info)  # shared within the process: read it, do not change it
        self._fmi_type = "ModelExchange" if kind == "model-exchange" else "CoSimulation"
        self.fmu = instantiate(info, self._fmi_type)
        self._in = [info.variables[n].value_reference for n in inputs]
        self._out = [info.variables[n].value_reference for n in outputs]
        self._set = self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal
        self._calls = StepCalls(self.fmu, self.fmi3, self._in, self._out, kind == "co-simulation")
        self.rtol, self.cs_substeps = relative_tolerance, cs_substeps
        self.inputs: Inputs | None = None
        self.time_s = 0.0
        self.solver = None
        self.faulted = False  # see _marks_fault

    @_marks_fault
    def set_values(self, values: dict[str, float]) -> None:
        if values:
            self._set([self.info.variables[n].value_reference for n in values], [float(v) for v in values.values()])

    @_marks_fault
    def outputs(self) -> np.ndarray:
        return self._calls.get_outputs()

    def _apply(self, t_s: float) -> None:
        self._calls.set_inputs(self.inputs(t_s))

    @_marks_fault
    def start(self, parameters: dict[str, float], inputs: Inputs, newton: NewtonSettings | None = None) -> None:
        """Parameters set, initialised at t = 0 with ``inputs``, ready to advance.  Model Exchange with ``newton``:
        the continuous states then moved to the FMU's rest under ``inputs(0)`` where Newton converges, else left
        at the FMU's own start (``steady_start`` says which)."""
        self.inputs, self._newton = inputs, newton
        self.set_values(parameters)
        if self.fmi3:
            self.fmu.enterInitializationMode(startTime=0.0)
        else:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        self.set_values(parameters)
        self._apply(0.0)
        self.fmu.exitInitializationMode()
        if self.kind == "model-exchange":
            self._enter_continuous_time()

    #: Model Exchange: how the states the integration starts from were found (None: no Newton asked, or CS)
    steady_start: SteadyStart | None = None
    _newton: NewtonSettings | None = None

    def _enter_continuous_time(self) -> None:
        update = self.fmu.updateDiscreteStates if self.fmi3 else self.fmu.newDiscreteStates
        needed = True
        while needed:
            needed, terminate, *_ = update()
            if terminate:
                raise RuntimeError("the FMU asked to terminate during its initial event update")
        self.fmu.enterContinuousTimeMode()
        if self._newton is not None:  # before CVode is made: it takes the Newton's states as its initial values
            states = _States(self.fmu, self.fmi3, self.md.numberOfContinuousStates)
            self.steady_start = newton_rest(states, self._newton)
        self.solver = self._cvode()

    def _cvode(self):
        from fmpy.sundials import CVodeSolver  # CVode's library: loaded for Model Exchange FMUs only
        from fmpy.sundials.cvode import sundials_cvode

        def set_time(t):
            self.fmu.setTime(t)
            self._apply(t)

        nx = self.md.numberOfContinuousStates
        solver = CVodeSolver(nx=nx, nz=self.md.numberOfEventIndicators, get_x=self.fmu.getContinuousStates,
                             set_x=self.fmu.setContinuousStates,
                             get_dx=self.fmu.getContinuousStateDerivatives if self.fmi3 else self.fmu.getDerivatives,
                             get_z=self.fmu.getEventIndicators, get_nominals=self.fmu.getNominalsOfContinuousStates,
                             set_time=set_time, input=_NoInput(), startTime=0.0, maxStep=CVODE_MAX_STEP_S,
                             relativeTolerance=self.rtol, maxNumSteps=100_000)
        jacobian_every = sundials_cvode.CVodeSetJacEvalFrequency
        jacobian_every.argtypes, jacobian_every.restype = [ctypes.c_void_p, ctypes.c_long], ctypes.c_int
        if jacobian_every(solver.cvode_mem, CVODE_JACOBIAN_STEPS) != 0:
            raise RuntimeError("CVodeSetJacEvalFrequency failed")
        return solver

    @_marks_fault
    def advance(self, t_end_s: float) -> None:
        """From the current time to ``t_end_s``; the outputs are then those at ``t_end_s``."""
        if self.kind == "model-exchange":
            self._integrate(t_end_s)
            return
        h = (t_end_s - self.time_s) / self.cs_substeps
        for k in range(self.cs_substeps):
            t = self.time_s + k * h
            self._apply(t + 0.5 * h)
            self._calls.do_step(t, h)  # raises on an error status or the FMU's asking to terminate
        self.time_s = t_end_s

    @_marks_fault
    def march(self, t_end_s: np.ndarray, history: InputHistory | None = None) -> np.ndarray:
        """``advance`` to each of ``t_end_s`` in turn: the outputs after each, rows (len(t_end_s), outputs).

        Co-Simulation with ``history`` (the inputs at many times at once): the communication steps are
        those ``advance`` takes, their midpoint inputs asked for in one call, so the steps run without a
        Python function per step.  Model Exchange (inputs inside CVode's steps), or no ``history``: one
        ``advance`` at a time with ``inputs``."""
        t_end_s = np.asarray(t_end_s, dtype=float)
        if self.kind == "model-exchange" or history is None:
            rows = []
            for t in t_end_s:
                self.advance(float(t))
                rows.append(self.outputs())
            return np.array(rows).reshape(len(t_end_s), len(self._out))
        n = self.cs_substeps
        before = np.concatenate([[self.time_s], t_end_s[:-1]])
        h = np.repeat((t_end_s - before) / n, n)  # as advance computes them, step by step
        t = np.repeat(before, n) + np.tile(np.arange(n), len(t_end_s)) * h
        inputs = np.ascontiguousarray(history(t + 0.5 * h), dtype=float).reshape(len(t), len(self._in))
        out = np.empty((len(t_end_s), len(self._out)))
        self._calls.march(t.tolist(), h.tolist(), inputs, out, n)
        if len(t_end_s):
            self.time_s = float(t_end_s[-1])
        return out

    def _integrate(self, t_end_s: float) -> None:
        """CVode to ``t_end_s``, through the FMU's state and step events (event mode, then on)."""
        while self.time_s < t_end_s - 1e-12:
            state_event, _, t = self.solver.step(self.time_s, t_end_s)
            self.fmu.setTime(t)
            self._apply(t)
            step_event = False
            if self.md.modelExchange.needsCompletedIntegratorStep:
                step_event, terminate = self.fmu.completedIntegratorStep()
                if terminate:
                    raise RuntimeError(f"the FMU asked to terminate at t = {t:.3f} s")
            self.time_s = t
            if state_event or step_event:
                self._event(t)

    def _event(self, t_s: float) -> None:
        self.fmu.enterEventMode()
        update = self.fmu.updateDiscreteStates if self.fmi3 else self.fmu.newDiscreteStates
        needed = True
        while needed:
            needed, terminate, *_ = update()
            if terminate:
                raise RuntimeError(f"the FMU asked to terminate at an event at t = {t_s:.3f} s")
        self.fmu.enterContinuousTimeMode()
        self.solver.reset(t_s)

    def close(self) -> None:
        """The instance terminated and freed; its library kept loaded for the next unless an FMI call failed."""
        release(self.fmu, self.info, self._fmi_type, self.fmi3, healthy=not self.faulted)
        self.solver = None


class _States:
    """The FMU's continuous states, their derivatives and nominals as numpy arrays (``steady.States``)."""

    def __init__(self, fmu, fmi3: bool, nx: int):
        self._fmu, self._nx = fmu, nx
        self._buffer = np.zeros(nx)
        self._pointer = self._buffer.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        self._get_dx = fmu.getContinuousStateDerivatives if fmi3 else fmu.getDerivatives

    def _read(self, call) -> np.ndarray:
        call(self._pointer, self._nx)
        return self._buffer.copy()

    def get(self) -> np.ndarray:
        return self._read(self._fmu.getContinuousStates)

    def set(self, x: np.ndarray) -> None:
        self._buffer[:] = x
        self._fmu.setContinuousStates(self._pointer, self._nx)

    def derivatives(self) -> np.ndarray:
        return self._read(self._get_dx)

    def nominals(self) -> np.ndarray:
        return self._read(self._fmu.getNominalsOfContinuousStates)


class _NoInput:
    """CVode's root function applies an input object: ours are applied by ``set_time``."""

    def apply(self, *args, **kwargs) -> None:
        return None


__all__ = ["FmuInstance", "InputHistory", "Inputs", "unpacked"]
