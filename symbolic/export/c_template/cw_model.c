/* Calls of the generated model functions with the call's own work memory,
 * the call context (parameter vector with the operating point), and the
 * track geometry of an operating point. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cw_internal.h"

typedef int (*cw_work_fn)(casadi_int *, casadi_int *, casadi_int *, casadi_int *);

static const cw_work_fn WORK_SIZES[] = {cw_aero_work, cw_statics_work, cw_chunk_work};

void cw__track_case(double speed_ms, double anc_ms2, double cant_m, double b0_m, double g_ms2,
                    double *curvature_1_m, double *cant_rad)
{
    /* straight track (a_nc = 0) is level: the cant belongs to the curve */
    if (anc_ms2 == 0.0) {
        *curvature_1_m = 0.0;
        *cant_rad = 0.0;
        return;
    }
    *curvature_1_m = (anc_ms2 + g_ms2 * cant_m / (2.0 * b0_m)) / (speed_ms * speed_ms);
    *cant_rad = asin(cant_m / (2.0 * b0_m));
}

int cw__check_point(double speed_ms, double wind_angle_rad, double anc_ms2, double cant_m)
{
    if (!isfinite(speed_ms) || !isfinite(wind_angle_rad) || !isfinite(anc_ms2) || !isfinite(cant_m))
        return 0;
    if (speed_ms < CW_MIN_SPEED_MS)
        return 0;
    /* crosswind checks 0..180 deg; radians(180) may round one ulp either side of pi */
    if (wind_angle_rad < 0.0 || wind_angle_rad > M_PI * (1.0 + 1e-15))
        return 0;
    return 1;
}

cw_status cw__open(cw_ctx *ctx, const double *p, double speed_ms, double wind_angle_rad, double anc_ms2,
                   double cant_m)
{
    casadi_int n_arg = 0, n_res = 0, n_iw = 0, n_w = 0;
    size_t k;
    memset(ctx, 0, sizeof(*ctx));
    for (k = 0; k < sizeof(WORK_SIZES) / sizeof(WORK_SIZES[0]); k++) {
        casadi_int a, r, i, w;
        WORK_SIZES[k](&a, &r, &i, &w);
        if (a > n_arg) n_arg = a;
        if (r > n_res) n_res = r;
        if (i > n_iw) n_iw = i;
        if (w > n_w) n_w = w;
    }
    ctx->n_arg = n_arg;
    ctx->n_res = n_res;
    ctx->arg = calloc((size_t)n_arg, sizeof(*ctx->arg));
    ctx->res = calloc((size_t)n_res, sizeof(*ctx->res));
    ctx->iw = calloc((size_t)n_iw + 1, sizeof(*ctx->iw));
    ctx->w = calloc((size_t)n_w + 1, sizeof(*ctx->w));
    ctx->p = malloc(sizeof(double) * CW_N_PARAMETERS);
    ctx->jac_nz = malloc(sizeof(double) * CW_N_DOF * CW_N_DOF);
    if (!ctx->arg || !ctx->res || !ctx->iw || !ctx->w || !ctx->p || !ctx->jac_nz) {
        cw__close(ctx);
        return CW_NO_MEMORY;
    }
    memcpy(ctx->p, p, sizeof(double) * CW_N_PARAMETERS);
    ctx->p[CW_P_OP_SPEED_MS] = speed_ms;
    ctx->p[CW_P_OP_WIND_ANGLE_RAD] = wind_angle_rad;
    cw__track_case(speed_ms, anc_ms2, cant_m, p[CW_P_WHEELSET_CONTACT_HALF_DISTANCE_M], p[CW_P_ENV_GRAVITY_MS2],
                   &ctx->p[CW_P_OP_CURVATURE_1_M], &ctx->p[CW_P_OP_CANT_ANGLE_RAD]);
    /* Q0 on straight track without wind, with standard gravity as crosswind's Vehicle has it */
    ctx->q0_n = (p[CW_P_CAR_BODY_MASS_KG] + 2 * p[CW_P_BOGIE_MASS_KG] + 4 * p[CW_P_WHEELSET_MASS_KG])
                * CW_STANDARD_GRAVITY_MS2 / 8.0;
    return CW_OK;
}

void cw__close(cw_ctx *ctx)
{
    free((void *)ctx->arg);
    free(ctx->res);
    free(ctx->iw);
    free(ctx->w);
    free(ctx->p);
    free(ctx->jac_nz);
    memset(ctx, 0, sizeof(*ctx));
}

static int call(cw_ctx *ctx, int (*f)(const casadi_real **, casadi_real **, casadi_int *, casadi_real *, int),
                const double **in, int n_in, double **out, int n_out)
{
    int i;
    for (i = 0; i < ctx->n_arg; i++)
        ctx->arg[i] = i < n_in ? in[i] : 0;
    for (i = 0; i < ctx->n_res; i++)
        ctx->res[i] = i < n_out ? out[i] : 0;
    return f(ctx->arg, ctx->res, ctx->iw, ctx->w, 0);
}

int cw__aero(cw_ctx *ctx, double wind_ms, double *loads, double *beta_deg)
{
    const double *in[2] = {&wind_ms, ctx->p};
    double *out[2] = {loads, beta_deg};
    return call(ctx, cw_aero, in, 2, out, 2);
}

int cw__statics(cw_ctx *ctx, const double *q, const double *loads, double *acc, double *jac, double *wheel)
{
    /* the Jacobian comes out sparse (column compressed): densify it, row-major jac[r*n + c] */
    const casadi_int *sp = cw_statics_sparsity_out(1);
    const casadi_int ncol = sp[1], *colind = sp + 2, *row = sp + 3 + ncol;
    const double *in[3] = {q, loads, ctx->p};
    double *out[3] = {acc, ctx->jac_nz, wheel};
    casadi_int c, k;
    int flag = call(ctx, cw_statics, in, 3, out, 3);
    memset(jac, 0, sizeof(double) * CW_N_DOF * CW_N_DOF);
    if (colind[0] == 1) { /* CasADi's compact form of a dense pattern: column-major values */
        for (c = 0; c < ncol; c++)
            for (k = 0; k < CW_N_DOF; k++)
                jac[k * CW_N_DOF + c] = ctx->jac_nz[c * CW_N_DOF + k];
        return flag;
    }
    for (c = 0; c < ncol; c++)
        for (k = colind[c]; k < colind[c + 1]; k++)
            jac[row[k] * CW_N_DOF + c] = ctx->jac_nz[k];
    return flag;
}

int cw__chunk(cw_ctx *ctx, const double *x0, const double *wind_ms, double *x_end, double *wheel, double *states)
{
    const double *in[3] = {x0, wind_ms, ctx->p};
    double *out[3] = {x_end, wheel, states};
    return call(ctx, cw_chunk, in, 3, out, 3);
}

double cw__unloading(const double *wheel_loads_n, int j, double q0_n)
{
    const double *q = wheel_loads_n + 4 * j; /* wheelsets 2j+1, 2j+2: (a, b) each; b is windward */
    return 1.0 - (q[CW_WINDWARD_SIDE] + q[2 + CW_WINDWARD_SIDE]) / (2.0 * q0_n);
}
