/* Equilibrium under a constant wind, step for step as crosswind's
 * symbolic/equilibrium.py: damped Newton with a force-weighted line
 * search, straight to the target wind first, then continuation in wind
 * speed, then a pseudo-transient run and a Newton polish. */
#include <math.h>
#include <string.h>

#include "cw_internal.h"

#define N CW_N_DOF

/* LU with partial pivoting (as LAPACK's dgesv); 0 when the matrix is singular */
static int lu_solve(double *a, double *b)
{
    int i, j, k;
    for (k = 0; k < N; k++) {
        int piv = k;
        double big = fabs(a[k * N + k]);
        for (i = k + 1; i < N; i++)
            if (fabs(a[i * N + k]) > big) {
                big = fabs(a[i * N + k]);
                piv = i;
            }
        if (big == 0.0)
            return 0;
        if (piv != k) {
            double t;
            for (j = 0; j < N; j++) {
                t = a[k * N + j];
                a[k * N + j] = a[piv * N + j];
                a[piv * N + j] = t;
            }
            t = b[k];
            b[k] = b[piv];
            b[piv] = t;
        }
        for (i = k + 1; i < N; i++) {
            double f = a[i * N + k] / a[k * N + k];
            a[i * N + k] = f;
            for (j = k + 1; j < N; j++)
                a[i * N + j] -= f * a[k * N + j];
            b[i] -= f * b[k];
        }
    }
    for (i = N - 1; i >= 0; i--) {
        double s = b[i];
        for (j = i + 1; j < N; j++)
            s -= a[i * N + j] * b[j];
        b[i] = s / a[i * N + i];
    }
    return 1;
}

static int all_finite(const double *v, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* max |v|, NaN when any entry is NaN (as numpy's max) */
static double max_abs(const double *v, int n)
{
    double m = 0.0;
    int i;
    for (i = 0; i < n; i++) {
        if (isnan(v[i]))
            return NAN;
        if (fabs(v[i]) > m)
            m = fabs(v[i]);
    }
    return m;
}

static double weighted_norm(const double *w, const double *v)
{
    double s = 0.0;
    int i;
    for (i = 0; i < N; i++)
        s += (w[i] * v[i]) * (w[i] * v[i]);
    return sqrt(s);
}

/* Damped Newton on the static accelerations from q (updated in place); 1 when converged.
 * The line search measures residual forces (accelerations times mass or inertia). */
int cw__newton(cw_ctx *ctx, double *q, const double *loads, const double *weights, int *iterations)
{
    double acc[N], jac[N * N], wheel[CW_N_WHEELS], dq[N], trial[N], acc_t[N], jac_t[N * N];
    int it;
    cw__statics(ctx, q, loads, acc, jac, wheel);
    for (it = 0; it < CW_NEWTON_MAX_ITER; it++) {
        double res = max_abs(acc, N), norm0, step = 1.0;
        int i, ls;
        if (!isfinite(res)) {
            *iterations += it;
            return 0;
        }
        if (res < CW_TOL_ACC) {
            *iterations += it;
            return 1;
        }
        for (i = 0; i < N; i++)
            dq[i] = -acc[i];
        if (!lu_solve(jac, dq)) {
            *iterations += it;
            return 0;
        }
        norm0 = weighted_norm(weights, acc);
        for (ls = 0; ls < 12; ls++) { /* backtracking; an accepted trial's Jacobian serves the next step */
            for (i = 0; i < N; i++)
                trial[i] = q[i] + step * dq[i];
            cw__statics(ctx, trial, loads, acc_t, jac_t, wheel);
            if (all_finite(acc_t, N) && weighted_norm(weights, acc_t) < (1 - 1e-4 * step) * norm0)
                break;
            step *= 0.5;
        }
        memcpy(q, trial, sizeof(trial));
        memcpy(acc, acc_t, sizeof(acc_t));
        memcpy(jac, jac_t, sizeof(jac_t));
    }
    *iterations += CW_NEWTON_MAX_ITER;
    return max_abs(acc, N) < CW_TOL_ACC;
}

/* integrate at constant wind from q until the motion dies out; 0 when the state blows up */
static int pseudo_transient(cw_ctx *ctx, double *q, double wind_ms)
{
    double x[CW_N_STATES], x_end[CW_N_STATES], u[CW_CHUNK_STEPS + 1];
    static const double seconds = 20.0;
    double wheel[CW_N_WHEELS * CW_CHUNK_STEPS], states[CW_N_STATES * CW_CHUNK_STEPS];
    int i, c, calls = (int)ceil(seconds / (CW_CHUNK_STEPS * CW_MACRO_DT_S));
    memcpy(x, q, sizeof(double) * N);
    memset(x + N, 0, sizeof(double) * N);
    for (i = 0; i <= CW_CHUNK_STEPS; i++)
        u[i] = wind_ms;
    for (c = 0; c < calls; c++) {
        cw__chunk(ctx, x, u, x_end, wheel, states);
        memcpy(x, x_end, sizeof(x));
        if (!all_finite(x, CW_N_STATES))
            return 0;
        if (max_abs(x + N, N) < 1e-6)
            break;
    }
    memcpy(q, x, sizeof(double) * N);
    return 1;
}

void cw__solve_equilibrium(cw_ctx *ctx, double wind_ms, cw_equilibrium *eq)
{
    double weights[N], q[N], q_try[N], loads[CW_N_LOADS], beta, acc[N], jac[N * N];
    double w, step;
    int i, ok, total = 0;
    for (i = 0; i < N; i++)
        weights[i] = ctx->p[cw_dof_inertia_index[i]];
    memset(q, 0, sizeof(q));
    /* straight to the target wind first; continuation in wind speed, halving the step where Newton fails,
     * only when that fails */
    cw__aero(ctx, wind_ms, loads, &beta);
    memcpy(q_try, q, sizeof(q));
    ok = cw__newton(ctx, q_try, loads, weights, &total);
    if (ok) {
        memcpy(q, q_try, sizeof(q));
        w = wind_ms;
    } else {
        w = 0.0;
    }
    step = (wind_ms - w > 0.0 ? wind_ms - w : 0.0) / 3.0;
    ok = 1;
    while (ok && w < wind_ms) {
        double w_next = wind_ms < w + step ? wind_ms : w + step;
        cw__aero(ctx, w_next, loads, &beta);
        memcpy(q_try, q, sizeof(q));
        if (cw__newton(ctx, q_try, loads, weights, &total)) {
            memcpy(q, q_try, sizeof(q));
            w = w_next;
            step *= 1.5;
        } else if (step > 0.02 * (wind_ms > 1.0 ? wind_ms : 1.0)) {
            step *= 0.4;
        } else {
            ok = 0;
        }
    }
    cw__aero(ctx, wind_ms, loads, &beta);
    if (!ok || wind_ms == 0.0)
        ok = cw__newton(ctx, q, loads, weights, &total);
    if (!ok) {
        double q_pt[N];
        memcpy(q_pt, q, sizeof(q));
        if (pseudo_transient(ctx, q_pt, wind_ms)) {
            memcpy(q, q_pt, sizeof(q));
            ok = cw__newton(ctx, q, loads, weights, &total);
        }
    }
    memcpy(eq->q, q, sizeof(q));
    cw__statics(ctx, q, loads, acc, jac, eq->wheel_loads_n);
    if (!ok || !all_finite(eq->wheel_loads_n, CW_N_WHEELS)) {
        eq->status = CW_NOT_CONVERGED;
        return;
    }
    if (cw__unloading(eq->wheel_loads_n, 0, ctx->q0_n) >= 1.0 || cw__unloading(eq->wheel_loads_n, 1, ctx->q0_n) >= 1.0)
        eq->status = CW_NO_EQUILIBRIUM;
    else
        eq->status = CW_OK;
}
