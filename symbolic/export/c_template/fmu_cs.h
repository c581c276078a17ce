/* The crosswind Co-Simulation FMU: one instance's data and the parts of its driver.
 *
 * The vehicle model, equilibrium and aerodynamic loads are the C package's
 * (cw_model.c, cw_equilibrium.c); fmu_cs.c is the FMI 3.0 interface and the
 * march, fmu_cs_start.c the start state under given loads. */
#ifndef CW_FMU_CS_H
#define CW_FMU_CS_H

#include "cw_internal.h"
#include "fmi3Functions.h"
#include "fmu_cs_config.h"

typedef enum { CW_FMU_INSTANTIATED, CW_FMU_INITIALIZATION, CW_FMU_STEP, CW_FMU_TERMINATED } cw_fmu_mode;

typedef struct {
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log;
    int logging;
    char *name;
    cw_fmu_mode mode;
    double time_s;
    double p[CW_N_PARAMETERS];          /* the vehicle's parameter vector (op.* set at the start) */
    double speed_ms, anc_ms2, cant_m;   /* the operating point parameters */
    double u[CW_FMU_N_INPUTS];          /* the inputs: wind (speed, angle) or the five loads */
    double x[CW_N_STATES];              /* the state: positions then velocities */
    double wheel_loads_n[CW_N_WHEELS];  /* at the current time */
    int started;                        /* the start state is solved for the current parameters and inputs */
    cw_ctx ctx;                         /* open from the start state on */
    const casadi_real **arg;            /* the step function's work memory */
    casadi_real **res;
    casadi_int *iw;
    casadi_real *w;
} cw_fmu;

/* the aerodynamic loads on the car body now: from the wind inputs, or the load inputs themselves */
void cw_fmu__loads(cw_fmu *fmu, double *loads);
/* one RK4 step of h_s [s] under held loads; 0 when the state stops being finite */
int cw_fmu__step(cw_fmu *fmu, const double *loads, double h_s);
/* the start state under the load inputs; CW_OK, CW_NO_EQUILIBRIUM or CW_NOT_CONVERGED */
cw_status cw_fmu__start_under_loads(cw_fmu *fmu, cw_equilibrium *eq);

#endif
