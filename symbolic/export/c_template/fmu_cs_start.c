/* The start state of a load-input FMU: the equilibrium under the load inputs.
 *
 * The same strategy as cw_equilibrium.c's under a wind, with the loads
 * scaled instead of the wind speed: Newton straight to the full loads, then
 * continuation in the load fraction, then a pseudo-transient run at the
 * full loads and a Newton polish. */
#include <math.h>
#include <string.h>

#include "fmu_cs.h"

#define N CW_N_DOF

static int finite_all(const double *v, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

static void scaled(const double *loads, double fraction, double *out)
{
    int i;
    for (i = 0; i < CW_N_LOADS; i++)
        out[i] = fraction * loads[i];
}

/* march at the held loads for up to 20 s until the velocities die out; 0 when the state blows up */
static int settle(cw_fmu *fmu, const double *loads, double *q)
{
    int k, i, steps = (int)ceil(20.0 / CW_FMU_DT_S);
    memcpy(fmu->x, q, sizeof(double) * N);
    memset(fmu->x + N, 0, sizeof(double) * N);
    for (k = 0; k < steps; k++) {
        double fastest = 0.0;
        if (!cw_fmu__step(fmu, loads, CW_FMU_DT_S))
            return 0;
        for (i = N; i < CW_N_STATES; i++)
            fastest = fabs(fmu->x[i]) > fastest ? fabs(fmu->x[i]) : fastest;
        if (fastest < 1e-6)
            break;
    }
    memcpy(q, fmu->x, sizeof(double) * N);
    return 1;
}

/* continuation in the load fraction from 0 (q at rest) to 1; 1 when it reaches the full loads */
static int continuation(cw_fmu *fmu, const double *loads, const double *weights, double *q, int *total)
{
    double f = 0.0, step = 1.0 / 3.0, part[CW_N_LOADS], q_try[N];
    while (f < 1.0) {
        double f_next = f + step < 1.0 ? f + step : 1.0;
        scaled(loads, f_next, part);
        memcpy(q_try, q, sizeof(q_try));
        if (cw__newton(&fmu->ctx, q_try, part, weights, total)) {
            memcpy(q, q_try, sizeof(q_try));
            f = f_next;
            step *= 1.5;
        } else if (step > 0.02) {
            step *= 0.4;
        } else {
            return 0;
        }
    }
    return 1;
}

cw_status cw_fmu__start_under_loads(cw_fmu *fmu, cw_equilibrium *eq)
{
    double weights[N], q[N], acc[N], jac[N * N];
    const double *loads = fmu->u;
    int i, ok, total = 0;
    for (i = 0; i < N; i++)
        weights[i] = fmu->ctx.p[cw_dof_inertia_index[i]];
    memset(q, 0, sizeof(q));
    ok = cw__newton(&fmu->ctx, q, loads, weights, &total);
    if (!ok) {
        memset(q, 0, sizeof(q));
        ok = continuation(fmu, loads, weights, q, &total);
    }
    if (!ok && settle(fmu, loads, q))
        ok = cw__newton(&fmu->ctx, q, loads, weights, &total);
    memcpy(eq->q, q, sizeof(q));
    cw__statics(&fmu->ctx, q, loads, acc, jac, eq->wheel_loads_n);
    if (!ok || !finite_all(eq->wheel_loads_n, CW_N_WHEELS))
        return eq->status = CW_NOT_CONVERGED;
    if (cw__unloading(eq->wheel_loads_n, 0, fmu->ctx.q0_n) >= 1.0
        || cw__unloading(eq->wheel_loads_n, 1, fmu->ctx.q0_n) >= 1.0)
        return eq->status = CW_NO_EQUILIBRIUM;
    return eq->status = CW_OK;
}
