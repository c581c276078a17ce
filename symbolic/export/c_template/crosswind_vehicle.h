/* crosswind_vehicle.h — public API of the exported crosswind vehicle.
 *
 * @FIRST_LINE@
 *
 * Vehicle: @VEHICLE_NAME@ — exported by crosswind @CROSSWIND_VERSION@.
 *
 * The library assesses the windward wheel unloading dQ/Q0 of the vehicle
 * running through the Chinese-hat gust (EN 14067-6 form, constants of the
 * exported wind file), exactly as the crosswind Python path does:
 * equilibrium under the mean wind, the gust time history, a fixed-step RK4
 * time march, the zero-phase low-pass filter and the maximum per bogie; and
 * the characteristic wind (CWC): the gust peak at which dQ/Q0 reaches the
 * unloading limit.
 *
 * Units: SI throughout (m, s, rad, N); speeds in m/s.
 * Threads: no global mutable state; every call allocates its work memory
 * and frees it before returning, so threads may assess points at once.
 * The library never prints and never exits: every outcome is a status.
 */
#ifndef CROSSWIND_VEHICLE_H
#define CROSSWIND_VEHICLE_H

#ifdef __cplusplus
extern "C" {
#endif

#define CW_VERSION @CROSSWIND_VERSION_STRING@
#define CW_VEHICLE_NAME @VEHICLE_NAME_STRING@
/** number of entries of the parameter vector */
#define CW_N_PARAMETERS @N_PARAMETERS@
/** the unloading limit dQ/Q0 a CWC is the root of (from the exported wind file) */
#define CW_UNLOADING_LIMIT @UNLOADING_LIMIT@
/** cant [m] the exported wind file gives curves (a_nc != 0); straight track has none */
#define CW_DEFAULT_CANT_M @DEFAULT_CANT_M@
/** default CWC tolerance [m/s] (the crosswind cwc table's) */
#define CW_DEFAULT_TOLERANCE_MS @TOLERANCE_MS@

/** outcome of a call */
typedef enum {
    CW_OK = 0,
    /** the vehicle overturns under the mean wind: beyond the limit (max_dq_q0 = 1, a result) */
    CW_NO_EQUILIBRIUM = 1,
    /** a numerical failure: equilibrium not found, non-finite response, or the CWC search did not converge */
    CW_NOT_CONVERGED = 2,
    /** an argument outside what the model covers (speed below 30 m/s, angle outside 0..pi, NaN, ...) */
    CW_BAD_ARGUMENT = 3,
    /** the relative wind's yaw angle passes the end of the coefficient table: not assessed */
    CW_BEYOND_TABLE = 4,
    /** CWC search: dQ/Q0 exceeds the limit already without wind (no CWC) */
    CW_EXCEEDS_WITHOUT_WIND = 5,
    /** CWC search: dQ/Q0 stays below the limit at the bracket top (80 m/s) (no CWC) */
    CW_BELOW_AT_TOP = 6,
    /** work memory could not be allocated */
    CW_NO_MEMORY = 7
} cw_status;

/** the result of one assessment or one CWC search */
typedef struct {
    double max_dq_q0;     /**< filtered maximum dQ/Q0 (last simulation for cw_cwc); 1 when no equilibrium */
    int bogie;            /**< governing bogie: 1 front, 2 rear, 0 none */
    double t_max_s;       /**< time of the maximum [s] */
    double gust_peak_ms;  /**< gust peak of the (last) simulation [m/s] */
    double mean_wind_ms;  /**< mean wind of that gust [m/s] */
    double cwc_ms;        /**< cw_cwc only: the critical gust peak [m/s] (NaN when there is none) */
    int simulations;      /**< cw_cwc only: gust simulations the search ran */
} cw_result;

/** number of parameters (CW_N_PARAMETERS) */
int cw_parameter_count(void);
/** writes the exported vehicle's parameter vector (CW_N_PARAMETERS values) into p */
void cw_default_parameters(double *p);
/** name of parameter i (dotted path, e.g. "car_body.mass_kg"; vector entries as "bump_stop.force_n[3]"), NULL outside 0..n-1 */
const char *cw_parameter_name(int i);
/** unit of parameter i ("kg", "N/m", "1", ...), NULL outside 0..n-1 */
const char *cw_parameter_unit(int i);
/** provenance status of parameter i (published / assumed / illustrative / reconstructed / set per call), NULL outside */
const char *cw_parameter_status(int i);
/** index of the parameter called name, -1 when there is none */
int cw_parameter_index(const char *name);

/** Max filtered dQ/Q0 of the vehicle p at one operating point and gust peak.
 *  The entries op.* of p are ignored: the operating point is given here
 *  (speed [m/s], wind angle to the track [rad], a_nc [m/s2], cant [m]; on
 *  straight track, a_nc = 0, the cant is ignored as in crosswind).
 *  Returns CW_OK, CW_NO_EQUILIBRIUM (out->max_dq_q0 = 1), CW_NOT_CONVERGED,
 *  CW_BEYOND_TABLE, CW_BAD_ARGUMENT or CW_NO_MEMORY. */
cw_status cw_max_unloading(const double *p, double speed_ms, double wind_angle_rad, double anc_ms2,
                           double cant_m, double gust_peak_ms, cw_result *out);

/** The CWC at one operating point: the gust peak [m/s] at which max dQ/Q0
 *  reaches CW_UNLOADING_LIMIT, by crosswind's safeguarded secant / Illinois
 *  search from guess_ms (<= 0: the quasi-static estimate) to tolerance_ms
 *  (<= 0: CW_DEFAULT_TOLERANCE_MS).  out->cwc_ms holds the root.
 *  Returns CW_OK, CW_EXCEEDS_WITHOUT_WIND, CW_BELOW_AT_TOP, CW_BEYOND_TABLE,
 *  CW_NOT_CONVERGED, CW_BAD_ARGUMENT or CW_NO_MEMORY. */
cw_status cw_cwc(const double *p, double speed_ms, double wind_angle_rad, double anc_ms2, double cant_m,
                 double guess_ms, double tolerance_ms, cw_result *out);

/** The quasi-static three-mass estimate of the CWC [m/s] (the gust peak as a
 *  steady wind), the search's first guess; half the bracket top when the
 *  quasi-static balance has no root below it. */
double cw_quasi_static_guess_ms(const double *p, double speed_ms, double wind_angle_rad, double anc_ms2,
                                double cant_m);

/** a short text for a status ("ok", "no-equilibrium", ...) */
const char *cw_status_text(cw_status status);

#ifdef __cplusplus
}
#endif
#endif
