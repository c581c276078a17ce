/* Internal interface between the driver's parts (not installed). */
#ifndef CW_INTERNAL_H
#define CW_INTERNAL_H

#include "crosswind_vehicle.h"
#include "crosswind_config.h"
#include "crosswind_model.h"

/* One call's work memory: the generated functions' argument and work
 * arrays, sized for the largest of them, and the call's own parameter
 * vector (the caller's with the operating point filled in).  Allocated by
 * cw__open and freed by cw__close within one API call: nothing is shared. */
typedef struct {
    const casadi_real **arg;
    casadi_real **res;
    casadi_int *iw;
    casadi_real *w;
    casadi_int n_arg, n_res;
    double *p;
    double *jac_nz;      /* the statics Jacobian's nonzeros before densifying */
    double q0_n;         /* static wheel load Q0 [N] */
} cw_ctx;

typedef struct {
    double q[CW_N_DOF];
    double wheel_loads_n[CW_N_WHEELS];
    cw_status status;
} cw_equilibrium;

cw_status cw__open(cw_ctx *ctx, const double *p, double speed_ms, double wind_angle_rad, double anc_ms2,
                   double cant_m);
void cw__close(cw_ctx *ctx);
int cw__check_point(double speed_ms, double wind_angle_rad, double anc_ms2, double cant_m);

/* the generated model functions, dense in and out */
int cw__aero(cw_ctx *ctx, double wind_ms, double *loads, double *beta_deg);
int cw__statics(cw_ctx *ctx, const double *q, const double *loads, double *acc, double *jac, double *wheel);
int cw__chunk(cw_ctx *ctx, const double *x0, const double *wind_ms, double *x_end, double *wheel, double *states);

void cw__solve_equilibrium(cw_ctx *ctx, double wind_ms, cw_equilibrium *eq);
/* damped Newton on the static accelerations under fixed loads from q (in place); 1 when converged */
int cw__newton(cw_ctx *ctx, double *q, const double *loads, const double *weights, int *iterations);
/* dQ/Q0 of the windward wheels of bogie j (0 front, 1 rear) from 8 wheel loads */
double cw__unloading(const double *wheel_loads_n, int j, double q0_n);
/* (curvature [1/m], cant angle [rad]) of an operating point, as crosswind's track_case */
void cw__track_case(double speed_ms, double anc_ms2, double cant_m, double b0_m, double g_ms2,
                    double *curvature_1_m, double *cant_rad);

/* one gust simulation on an open context: the filtered maximum and its bogie (status as cw_max_unloading) */
cw_status cw__simulate(cw_ctx *ctx, double gust_peak_ms, cw_result *out);

/* the zero-phase filter (sosfiltfilt with scipy's defaults) in place on n samples; 0 when too short */
int cw__filtfilt(double *x, int n, double *work);

#endif
