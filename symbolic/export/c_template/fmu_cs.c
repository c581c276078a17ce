/* fmu_cs.c — the FMI 3.0 Co-Simulation interface of the exported crosswind vehicle.
 *
 * Value references: 0 time; 1-3 train speed, a_nc, cant; from 10 the inputs;
 * from 20 the outputs (eight wheel loads, dQ/Q0 per bogie, car-body roll);
 * 1000 + i entry i of the vehicle's parameter vector.  The start state is
 * solved when initialisation ends (or when an output is asked for during
 * it): the equilibrium under the inputs at the start time.  Where the
 * vehicle overturns under them (crosswind's "no equilibrium", a result
 * beyond the limit) initialisation ends with fmi3Warning and the outputs
 * show dQ/Q0 >= 1; where Newton fails, with fmi3Error.  Each doStep
 * marches in RK4 steps of at most CW_FMU_DT_S with the inputs held at their
 * values at the step's start (FMI 3.0 Co-Simulation gives no input
 * derivatives). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_cs.h"

static const double INPUT_START[CW_FMU_N_INPUTS] = CW_FMU_INPUT_START;

static void say(cw_fmu *fmu, fmi3Status status, const char *format, ...)
{
    char text[512];
    va_list args;
    if (!fmu->log || (status == fmi3OK && !fmu->logging))
        return;
    va_start(args, format);
    vsnprintf(text, sizeof(text), format, args);
    va_end(args);
    fmu->log(fmu->environment, status, status == fmi3OK ? "logAll" : "logStatusError", text);
}

static void defaults(cw_fmu *fmu)
{
    cw_default_parameters(fmu->p);
    fmu->speed_ms = CW_FMU_START_SPEED_MS;
    fmu->anc_ms2 = CW_FMU_START_ANC_MS2;
    fmu->cant_m = CW_FMU_START_CANT_M;
    memcpy(fmu->u, INPUT_START, sizeof(fmu->u));
    memset(fmu->x, 0, sizeof(fmu->x));
    memset(fmu->wheel_loads_n, 0, sizeof(fmu->wheel_loads_n));
    fmu->started = 0;
    fmu->time_s = 0.0;
}

static void close_context(cw_fmu *fmu)
{
    if (fmu->ctx.p)
        cw__close(&fmu->ctx);
}

static double wind_angle_rad(const cw_fmu *fmu)
{
    /* the load-input FMU has no wind: the angle only enters the aerodynamic loads */
    return CW_FMU_LOAD_INPUTS ? M_PI / 2 : fmu->u[1];
}

void cw_fmu__loads(cw_fmu *fmu, double *loads)
{
    double beta_deg;
    if (CW_FMU_LOAD_INPUTS) {
        memcpy(loads, fmu->u, sizeof(double) * CW_N_LOADS);
        return;
    }
    fmu->ctx.p[CW_P_OP_WIND_ANGLE_RAD] = fmu->u[1];
    cw__aero(&fmu->ctx, fmu->u[0], loads, &beta_deg);
}

int cw_fmu__step(cw_fmu *fmu, const double *loads, double h_s)
{
    const double *in[4] = {fmu->x, loads, fmu->ctx.p, &h_s};
    double *out[2] = {fmu->x, fmu->wheel_loads_n}, x_next[CW_N_STATES];
    casadi_int n_arg, n_res, n_iw, n_w, i;
    cw_fmu_step_work(&n_arg, &n_res, &n_iw, &n_w);
    out[0] = x_next;
    for (i = 0; i < n_arg; i++)
        fmu->arg[i] = i < 4 ? in[i] : 0;
    for (i = 0; i < n_res; i++)
        fmu->res[i] = i < 2 ? out[i] : 0;
    cw_fmu_step(fmu->arg, fmu->res, fmu->iw, fmu->w, 0);
    memcpy(fmu->x, x_next, sizeof(x_next));
    for (i = 0; i < CW_N_STATES; i++)
        if (!isfinite(fmu->x[i]))
            return 0;
    return 1;
}

/* the equilibrium under the inputs now, as the state; an error status when there is none */
static fmi3Status start(cw_fmu *fmu)
{
    cw_equilibrium eq;
    if (fmu->started)
        return fmi3OK;
    close_context(fmu);
    if (!cw__check_point(fmu->speed_ms, wind_angle_rad(fmu), fmu->anc_ms2, fmu->cant_m)) {
        say(fmu, fmi3Error, "operating point outside the model: speed %g m/s (>= %g), wind angle %g rad (0..pi)",
            fmu->speed_ms, CW_MIN_SPEED_MS, wind_angle_rad(fmu));
        return fmi3Error;
    }
    if (cw__open(&fmu->ctx, fmu->p, fmu->speed_ms, wind_angle_rad(fmu), fmu->anc_ms2, fmu->cant_m) != CW_OK)
        return fmi3Error;
    if (CW_FMU_LOAD_INPUTS)
        cw_fmu__start_under_loads(fmu, &eq);
    else
        cw__solve_equilibrium(&fmu->ctx, fmu->u[0], &eq);
    if (eq.status != CW_OK && eq.status != CW_NO_EQUILIBRIUM) {
        say(fmu, fmi3Error, "no start state: Newton found no equilibrium under the inputs at the start time (%s)",
            cw_status_text(eq.status));
        return fmi3Error;
    }
    memcpy(fmu->x, eq.q, sizeof(eq.q));
    memset(fmu->x + CW_N_DOF, 0, sizeof(double) * CW_N_DOF);
    memcpy(fmu->wheel_loads_n, eq.wheel_loads_n, sizeof(eq.wheel_loads_n));
    fmu->started = 1;
    if (eq.status == CW_NO_EQUILIBRIUM) {
        /* crosswind's "no equilibrium" is a result (beyond the limit), not a failure: the balance Newton found
         * has the windward wheels unloaded (dQ/Q0 >= 1), and the outputs say so from the start */
        say(fmu, fmi3Warning, "the vehicle overturns under the inputs at the start time: dQ/Q0 >= 1 at rest");
        return fmi3Warning;
    }
    return fmi3OK;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    (void)nCategories;
    (void)categories;
    ((cw_fmu *)instance)->logging = loggingOn;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    cw_fmu *fmu;
    casadi_int n_arg, n_res, n_iw, n_w;
    (void)resourcePath, (void)visible, (void)earlyReturnAllowed, (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables, (void)intermediateUpdate;
    if (eventModeUsed || !instantiationToken || strcmp(instantiationToken, CW_FMU_TOKEN) != 0) {
        if (logMessage)
            logMessage(instanceEnvironment, fmi3Error, "logStatusError", eventModeUsed
                       ? "this FMU has no event mode" : "instantiation token does not match this FMU's");
        return NULL;
    }
    fmu = calloc(1, sizeof(*fmu));
    if (!fmu)
        return NULL;
    cw_fmu_step_work(&n_arg, &n_res, &n_iw, &n_w);
    fmu->arg = calloc((size_t)n_arg + 1, sizeof(*fmu->arg));
    fmu->res = calloc((size_t)n_res + 1, sizeof(*fmu->res));
    fmu->iw = calloc((size_t)n_iw + 1, sizeof(*fmu->iw));
    fmu->w = calloc((size_t)n_w + 1, sizeof(*fmu->w));
    fmu->name = malloc(strlen(instanceName ? instanceName : "") + 1);
    if (!fmu->arg || !fmu->res || !fmu->iw || !fmu->w || !fmu->name) {
        fmi3FreeInstance(fmu);
        return NULL;
    }
    strcpy(fmu->name, instanceName ? instanceName : "");
    fmu->environment = instanceEnvironment;
    fmu->log = logMessage;
    fmu->logging = loggingOn;
    defaults(fmu);
    return fmu;
}

void fmi3FreeInstance(fmi3Instance instance)
{
    cw_fmu *fmu = instance;
    if (!fmu)
        return;
    close_context(fmu);
    free((void *)fmu->arg);
    free(fmu->res);
    free(fmu->iw);
    free(fmu->w);
    free(fmu->name);
    free(fmu);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    cw_fmu *fmu = instance;
    (void)toleranceDefined, (void)tolerance, (void)stopTimeDefined, (void)stopTime;
    if (fmu->mode != CW_FMU_INSTANTIATED)
        return fmi3Error;
    fmu->mode = CW_FMU_INITIALIZATION;
    fmu->time_s = startTime;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    cw_fmu *fmu = instance;
    fmi3Status status;
    if (fmu->mode != CW_FMU_INITIALIZATION)
        return fmi3Error;
    status = start(fmu);
    if (status == fmi3OK || status == fmi3Warning)
        fmu->mode = CW_FMU_STEP;
    return status;
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    (void)instance;
    return fmi3Error; /* no event mode: step mode starts when initialisation ends */
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    ((cw_fmu *)instance)->mode = CW_FMU_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    cw_fmu *fmu = instance;
    close_context(fmu);
    defaults(fmu);
    fmu->mode = CW_FMU_INSTANTIATED;
    return fmi3OK;
}

static int is_operating_point(size_t i)
{
    return i == CW_P_OP_SPEED_MS || i == CW_P_OP_WIND_ANGLE_RAD || i == CW_P_OP_CURVATURE_1_M
           || i == CW_P_OP_CANT_ANGLE_RAD;
}

/* the address of a settable variable, or NULL (with the reason logged) */
static double *settable(cw_fmu *fmu, fmi3ValueReference vr)
{
    int parameters_open = fmu->mode == CW_FMU_INSTANTIATED || fmu->mode == CW_FMU_INITIALIZATION;
    if (vr >= CW_FMU_VR_INPUT && vr < CW_FMU_VR_INPUT + CW_FMU_N_INPUTS && fmu->mode != CW_FMU_TERMINATED)
        return &fmu->u[vr - CW_FMU_VR_INPUT];
    if (parameters_open && vr == CW_FMU_VR_SPEED)
        return &fmu->speed_ms;
    if (parameters_open && vr == CW_FMU_VR_ANC)
        return &fmu->anc_ms2;
    if (parameters_open && vr == CW_FMU_VR_CANT)
        return &fmu->cant_m;
    if (parameters_open && vr >= CW_FMU_VR_PARAMETER && vr < CW_FMU_VR_PARAMETER + CW_N_PARAMETERS
        && !is_operating_point(vr - CW_FMU_VR_PARAMETER))
        return &fmu->p[vr - CW_FMU_VR_PARAMETER];
    say(fmu, fmi3Error, "variable %u cannot be set now (parameters are fixed once initialisation ends)", vr);
    return NULL;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    cw_fmu *fmu = instance;
    size_t i;
    if (nValues != nValueReferences)
        return fmi3Error;
    for (i = 0; i < nValueReferences; i++) {
        double *slot = settable(fmu, valueReferences[i]);
        if (!slot)
            return fmi3Error;
        *slot = values[i];
    }
    if (fmu->mode != CW_FMU_STEP)
        fmu->started = 0; /* the start state follows the parameters and inputs until initialisation ends */
    return fmi3OK;
}

static int value(cw_fmu *fmu, fmi3ValueReference vr, double *out)
{
    const double q0_n = (fmu->p[CW_P_CAR_BODY_MASS_KG] + 2 * fmu->p[CW_P_BOGIE_MASS_KG]
                         + 4 * fmu->p[CW_P_WHEELSET_MASS_KG]) * CW_STANDARD_GRAVITY_MS2 / 8.0;
    if (vr == CW_FMU_VR_TIME)
        *out = fmu->time_s;
    else if (vr == CW_FMU_VR_SPEED)
        *out = fmu->speed_ms;
    else if (vr == CW_FMU_VR_ANC)
        *out = fmu->anc_ms2;
    else if (vr == CW_FMU_VR_CANT)
        *out = fmu->cant_m;
    else if (vr >= CW_FMU_VR_INPUT && vr < CW_FMU_VR_INPUT + CW_FMU_N_INPUTS)
        *out = fmu->u[vr - CW_FMU_VR_INPUT];
    else if (vr >= CW_FMU_VR_WHEEL && vr < CW_FMU_VR_WHEEL + CW_N_WHEELS)
        *out = fmu->wheel_loads_n[vr - CW_FMU_VR_WHEEL];
    else if (vr == CW_FMU_VR_DQ || vr == CW_FMU_VR_DQ + 1)
        *out = cw__unloading(fmu->wheel_loads_n, (int)(vr - CW_FMU_VR_DQ), q0_n);
    else if (vr == CW_FMU_VR_ROLL)
        *out = fmu->x[CW_FMU_ROLL_STATE];
    else if (vr >= CW_FMU_VR_PARAMETER && vr < CW_FMU_VR_PARAMETER + CW_N_PARAMETERS)
        *out = fmu->p[vr - CW_FMU_VR_PARAMETER];
    else
        return 0;
    return 1;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    cw_fmu *fmu = instance;
    size_t i;
    if (nValues != nValueReferences)
        return fmi3Error;
    for (i = 0; i < nValueReferences; i++) {
        fmi3ValueReference vr = valueReferences[i];
        if (vr >= CW_FMU_VR_WHEEL && vr < CW_FMU_VR_PARAMETER && fmu->mode == CW_FMU_INITIALIZATION
            && start(fmu) > fmi3Warning)
            return fmi3Error;
        if (!value(fmu, vr, &values[i])) {
            say(fmu, fmi3Error, "no Float64 variable has value reference %u", vr);
            return fmi3Error;
        }
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime)
{
    cw_fmu *fmu = instance;
    double loads[CW_N_LOADS], h = communicationStepSize;
    int n, k;
    (void)noSetFMUStatePriorToCurrentPoint;
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = fmu->time_s;
    if (fmu->mode != CW_FMU_STEP || !(h > 0.0) || !isfinite(h))
        return fmi3Error;
    if (fabs(currentCommunicationPoint - fmu->time_s) > 1e-9 * (1.0 + fabs(fmu->time_s)))
        say(fmu, fmi3Warning, "doStep at t = %.9g s, the FMU is at %.9g s", currentCommunicationPoint, fmu->time_s);
    /* steps of at most CW_FMU_DT_S: a communication step of CW_FMU_DT_S is one step of crosswind's march */
    n = (int)ceil(h / CW_FMU_DT_S - 1e-9);
    cw_fmu__loads(fmu, loads);
    for (k = 0; k < n; k++)
        if (!cw_fmu__step(fmu, loads, h / n)) {
            say(fmu, fmi3Error, "the state is no longer finite at t = %.6g s", currentCommunicationPoint + h);
            *terminateSimulation = fmi3True;
            return fmi3Error;
        }
    fmu->time_s = currentCommunicationPoint + h;
    *lastSuccessfulTime = fmu->time_s;
    return fmi3OK;
}
