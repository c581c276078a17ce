"""A vehicle delivered as an FMU, as the CWC jobs carry it to the workers (plain, picklable data)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from ..parameters import Vehicle
from .binding import CROSSWIND_BINDING, Binding
from .description import FmuInfo, FmuRefused, check_binding, read_fmu
from .steady import NewtonSettings


@dataclass(frozen=True)
class SettleSettings:
    """The FMU's own start: it runs under the mean wind until its wheel loads are steady.

    A Model Exchange FMU is first placed at its rest under the start inputs by Newton on its continuous states
    (``newton``; ``steady.newton_rest``): where a stable rest lives beside a limit cycle (the profile-pair
    baseline hunts at high speed once kicked), settling by simulation depends on where the FMU starts, and an
    FMU built at another point is kicked onto the cycle.  The settling check below then runs from Newton's
    states, so the rest is the FMU's own (its dynamics keep it there for the window).  Where Newton fails (no
    isolated rest, no convergence) the settling runs by simulation from the FMU's own start; the result's
    backend says which.  On by default: on crosswind's ME FMU of the real baseline it is what makes it settle
    at all (B12: at none of the 16 calibration points without it; with it, CWCs within 0.005 m/s of native),
    and on the linearised twin, which settles either way, its CWCs are within 0.0011 m/s of plain settling's,
    in a fifth of the time (0.19 s per simulation against 0.92: no seconds of settling from the export's rest);
    ``newton=None`` turns it off.

    Steady: over the last ``window_s`` no bogie's windward ΔQ/Q0 moved by more than ``tolerance`` (0.002 of
    ΔQ/Q0 is about 0.05 m/s of CWC; the default is twenty times finer).  The mean wind is there from the
    start (``ramp_s`` 0), so an FMU that solves its own rest under its start inputs (crosswind's Co-Simulation
    FMU does) is steady at once; ``ramp_s`` > 0 ramps it in (the standard's ramp and hold), which only helps an
    FMU that is stable once disturbed.  Not steady after ``time_limit_s`` of simulated time: the simulation
    fails, saying so.
    """

    tolerance: float = 1e-4
    window_s: float = 1.0
    ramp_s: float = 0.0
    time_limit_s: float = 30.0
    #: Co-Simulation: communication steps per output sample (the input is held over each at its midpoint); on
    #: crosswind's CS FMU one step per 10 ms sample is closest to the native march (max ΔQ/Q0 within 3e-5; ten
    #: 1 ms steps make it take 1 ms RK4 steps, 2e-4 off the native 10 ms ones) and ten times faster
    cs_substeps: int = 1
    #: Model Exchange: CVode's relative tolerance (the wind input is interpolated inside its steps); on crosswind's
    #: own FMU 1e-6 and 1e-8 give the same max ΔQ/Q0 within 1.5e-5 (both within 6e-5 of the native model's), 1e-6
    #: in 0.44 of the time
    relative_tolerance: float = 1e-6
    #: Model Exchange: Newton's settings for the rest the settling starts from; None: settle by simulation only
    newton: NewtonSettings | None = NewtonSettings()


@dataclass(frozen=True)
class FmuVehicle:
    """``info`` and ``binding`` checked against each other; ``guess_vehicle`` gives the CWC search's first guess
    (its quasi-static estimate): an FMU has no quasi-static model.  ``kind``: the interface used."""

    name: str
    info: FmuInfo
    binding: Binding
    kind: str
    factors: dict[str, float] = field(compare=False)
    guess_vehicle: Vehicle = field(repr=False)
    settle: SettleSettings = SettleSettings()
    #: the process an FMU simulation runs in (the application layer's sandbox); None: this one
    runner: Callable | None = field(default=None, compare=False, repr=False)

    @property
    def car_body_length_m(self) -> float:
        if self.binding.car_body_length_m is not None:
            return self.binding.car_body_length_m
        v = self.info.variables.get("car_body.length_m")
        if v is None or v.start is None:
            raise FmuRefused(self.info.path, "car_body_length_m in the binding (the gust's length needs it) or a "
                             "parameter car_body.length_m", "neither")
        return float(v.start)

    @property
    def contact_half_distance_m(self) -> float:
        """Half the distance between the wheels' contact points, which turns a line's cant into its angle and a_nc
        into a curve radius: the binding's, else (an FMU states no gauge) the guess vehicle's (standard gauge, 1.5 m
        between the contact points)."""
        if self.binding.contact_half_distance_m is not None:
            return self.binding.contact_half_distance_m
        return self.guess_vehicle.wheelset.contact_half_distance_m

    def content(self) -> tuple:
        """What decides this vehicle's results (a cache key's part): the FMU's bytes, binding, interface and
        settling, not its file name or path, nor the guess vehicle (first guesses only)."""
        return ("fmu", self.info.sha256, self.binding, self.kind, self.settle)

    def __hash__(self) -> int:
        return hash((self.name, *self.content()))


def load_fmu_vehicle(path: Path, binding: Binding | None, guess_vehicle: Vehicle, binding_file: str = "",
                     kind: str | None = None, settle: SettleSettings = SettleSettings(),
                     runner: Callable | None = None) -> FmuVehicle:
    """The FMU at ``path`` with its binding (None: crosswind's own names), checked before anything runs."""
    info = read_fmu(path)
    binding = binding or CROSSWIND_BINDING
    if binding is CROSSWIND_BINDING:
        missing = [n for b in binding.bogies for n in (*b.windward, *b.leeward) if n not in info.variables]
        if missing:
            raise FmuRefused(info.path, "wheel-load outputs under crosswind's names (wheel_load_1_n ... "
                             "wheel_load_8_n) or a binding naming its own (--binding FILE, or "
                             f"{info.path.stem}.binding.yaml beside it)",
                             f"no {', '.join(missing[:2])}{' ...' if len(missing) > 2 else ''}")
    factors = check_binding(info, binding, binding_file)
    chosen = kind or ("co-simulation" if "co-simulation" in info.kinds else info.kinds[0])
    if chosen not in info.kinds:
        raise FmuRefused(info.path, f"a {chosen} interface", f"only {', '.join(info.kinds)}")
    name = info.path.stem
    return FmuVehicle(name, info, binding, chosen, factors, guess_vehicle, settle, runner)
