"""The C package's README: what it is, its provenance, the API, how to build and run."""

from __future__ import annotations

from ..parameters import Environment, Vehicle
from ..wind import WindModel
from .provenance import ExportInfo

_API = """\
## API (`crosswind_vehicle.h`)

| call | what |
|---|---|
| `cw_parameter_count()`, `cw_default_parameters(p)` | the parameter vector of the exported vehicle |
| `cw_parameter_name(i)`, `cw_parameter_unit(i)`, `cw_parameter_status(i)`, `cw_parameter_index(name)` | what entry `i` is: dotted name, unit, provenance status |
| `cw_max_unloading(p, speed_ms, wind_angle_rad, anc_ms2, cant_m, gust_peak_ms, &r)` | one gust simulation: `r.max_dq_q0` (2 Hz filtered), `r.bogie` (1 front, 2 rear), `r.t_max_s` |
| `cw_cwc(p, speed_ms, wind_angle_rad, anc_ms2, cant_m, guess_ms, tolerance_ms, &r)` | the CWC `r.cwc_ms`: gust peak at which max ΔQ/Q0 reaches the limit; `guess_ms <= 0`: the quasi-static estimate |
| `cw_quasi_static_guess_ms(p, speed_ms, wind_angle_rad, anc_ms2, cant_m)` | the quasi-static three-mass estimate of the CWC |
| `cw_status_text(s)` | a short text for a status |

Statuses: `CW_OK`; `CW_NO_EQUILIBRIUM` (the vehicle overturns under the mean
wind: beyond the limit, `max_dq_q0 = 1`); `CW_NOT_CONVERGED` (numerical
failure); `CW_BAD_ARGUMENT`; `CW_BEYOND_TABLE` (the relative wind's yaw
passes the coefficient table); for `cw_cwc` also `CW_EXCEEDS_WITHOUT_WIND`
and `CW_BELOW_AT_TOP` (no root in 0-80 m/s); `CW_NO_MEMORY`.

The entries `op.*` of the parameter vector are the operating point: every
call sets them from its arguments. On straight track (`anc_ms2 = 0`) the
cant is ignored, as in crosswind. Change any other entry (a calibrated
mass, a coefficient) to assess another variant of the vehicle.

The library has no global mutable state: threads may assess different
points at once. It never prints and never exits; every call allocates its
work memory and frees it before it returns.
"""

_BUILD = """\
## Build and run

    make                      # libcrosswind_vehicle.a, libcrosswind_vehicle.so, example
    ./example 300 90 0 30     # max_dq_q0=<value> bogie=<1|2>
    ./example --cwc 300 90 0  # cwc_ms=<value>

or with CMake: `cmake -S . -B build && cmake --build build`.
`./example SPEED_KMH WIND_ANGLE_DEG ANC_MS2 GUST_MS`; in curves (a_nc != 0)
the example uses the wind file's default cant, as `crosswind simulate`.

## Files

- `crosswind_model.c`, `crosswind_model.h`: CasADi's code generation of the model functions (right-hand side,
  RK4 chunk, equilibrium residual and Jacobian, aerodynamic loads) - the same sources crosswind compiles into
  its cache (a pragma silencing `-Wunused-parameter` is the only addition);
- `crosswind_vehicle.h`: the API; `crosswind_config.h`: constants and parameter indices;
- `parameters.c`: the parameter vector (name, unit, value, provenance per row);
- `cw_*.c`: the assessment (equilibrium, gust, time march, filter, CWC search, quasi-static guess);
- `example.c`, `Makefile`, `CMakeLists.txt`.
"""


def readme(vehicle: Vehicle, env: Environment, wind: WindModel, info: ExportInfo, n_parameters: int) -> str:
    lines = info.lines()
    filt = "none" if env.filter_hz is None else f"{env.filter_hz:g} Hz Butterworth order {env.filter_order}"
    out = [lines[0], "", f"# Crosswind vehicle '{vehicle.name}' as a C package", "",
           "The vehicle model and the crosswind assessment of the crosswind workbench as plain C: it builds and runs",
           "without crosswind, Python or CasADi and gives the results of the Python path (max ΔQ/Q0 within 1e-9).",
           "", "## Provenance", ""]
    out += [f"- {line}" for line in lines[1:]]
    out += ["", "## The assessment", "",
            f"- wind model: {wind.describe()}",
            f"- unloading limit ΔQ/Q0 = {env.unloading_limit:g}; filter: {filt} (zero phase);",
            f"- default cant in curves: {env.default_cant_m * 1000:g} mm; {n_parameters} parameters.", "",
            _API, _BUILD]
    return "\n".join(out)
