/* One gust simulation, step for step as crosswind's Simulator.simulate:
 * the Chinese-hat history, the sample grid aligned with the gust peak, the
 * chunked RK4 march with padding and early stop, the zero-phase low-pass
 * filter and the governing maximum. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cw_internal.h"

static double mean_wind_ms(double gust_peak_ms)
{
    return gust_peak_ms / (1.0 + CW_GUST_PEAK_FACTOR * CW_GUST_TURBULENCE_INTENSITY);
}

static double decay_length_m(double gust_peak_ms)
{
    return mean_wind_ms(gust_peak_ms) / (CW_GUST_DECAY_CONSTANT * CW_GUST_FREQUENCY_HZ);
}

/* distance from the car's middle to the gust centre at t = 0 */
static double lead_distance_m(double gust_peak_ms)
{
    double ubar = mean_wind_ms(gust_peak_ms), excess;
    if (ubar <= 0.0)
        return 0.0;
    excess = (gust_peak_ms - ubar) / (CW_GUST_START_FRACTION * ubar);
    return decay_length_m(gust_peak_ms) * log(excess > 1.0 ? excess : 1.0);
}

/* wind seen by the car at time t, averaged over the evaluation points along it */
static double wind_at_ms(double gust_peak_ms, double speed_ms, double s0_m, const double *offsets_m, double t_s)
{
    double ubar = mean_wind_ms(gust_peak_ms), sum = 0.0;
    int i;
    if (gust_peak_ms <= 0.0)
        return 0.0;
    for (i = 0; i < CW_WIND_POINTS; i++) {
        double s = s0_m + speed_ms * t_s + offsets_m[i];
        sum += ubar + (gust_peak_ms - ubar) * exp(-fabs(s) / decay_length_m(gust_peak_ms));
    }
    return sum / CW_WIND_POINTS;
}

static void evaluation_offsets_m(double car_length_m, double *offsets_m)
{
    int i;
    if (CW_WIND_POINTS <= 1) {
        offsets_m[0] = 0.0;
        return;
    }
    for (i = 0; i < CW_WIND_POINTS; i++)
        offsets_m[i] = cw_wind_linspace[i] * car_length_m * (1.0 - 1.0 / CW_WIND_POINTS);
}

/* the relative wind's largest yaw angle passes the coefficient table's end */
static int beyond_table(cw_ctx *ctx, double gust_peak_ms, double mean_ms)
{
    double loads[CW_N_LOADS], beta_gust, beta_mean, top = ctx->p[CW_P_AERO_BETA_DEG + CW_N_AERO_BETA_DEG - 1];
    cw__aero(ctx, gust_peak_ms, loads, &beta_gust);
    cw__aero(ctx, mean_ms, loads, &beta_mean);
    return (beta_gust > beta_mean ? beta_gust : beta_mean) > top + 1e-9;
}

/* march from the equilibrium through the wind samples; returns the samples kept (early stop on blow-up) */
static int march(cw_ctx *ctx, const cw_equilibrium *eq, const double *wind, int n_samples, double *wheel)
{
    const int n_steps = n_samples - 1, n_calls = (n_steps + CW_CHUNK_STEPS - 1) / CW_CHUNK_STEPS;
    double x[CW_N_STATES], x_end[CW_N_STATES], u[CW_CHUNK_STEPS + 1];
    double *chunk_wheel = malloc(sizeof(double) * CW_N_WHEELS * CW_CHUNK_STEPS);
    double *states = malloc(sizeof(double) * CW_N_STATES * CW_CHUNK_STEPS);
    int c, i, kept = 1;
    if (!chunk_wheel || !states) {
        free(chunk_wheel);
        free(states);
        return -1;
    }
    memcpy(x, eq->q, sizeof(double) * CW_N_DOF);
    memset(x + CW_N_DOF, 0, sizeof(double) * CW_N_DOF);
    memcpy(wheel, eq->wheel_loads_n, sizeof(double) * CW_N_WHEELS);
    for (c = 0; c < n_calls; c++) {
        for (i = 0; i <= CW_CHUNK_STEPS; i++) { /* the last chunk is padded with the last sample */
            int k = c * CW_CHUNK_STEPS + i;
            u[i] = wind[k < n_samples ? k : n_samples - 1];
        }
        cw__chunk(ctx, x, u, x_end, chunk_wheel, states);
        memcpy(x, x_end, sizeof(x));
        for (i = 0; i < CW_CHUNK_STEPS && kept < n_samples; i++, kept++)
            memcpy(wheel + (size_t)kept * CW_N_WHEELS, chunk_wheel + (size_t)i * CW_N_WHEELS,
                   sizeof(double) * CW_N_WHEELS);
        for (i = 0; i < CW_N_STATES; i++)
            if (!isfinite(x[i]))
                c = n_calls; /* stop: the loads of this chunk show the blow-up */
    }
    free(chunk_wheel);
    free(states);
    return kept;
}

/* filtered dQ/Q0 per bogie and its maximum (first occurrence, front bogie first, as numpy's argmax) */
static cw_status assess(cw_ctx *ctx, const double *wheel, int n, double t0_s, cw_result *out)
{
    double *dq = malloc(sizeof(double) * 2 * (size_t)n), *work = malloc(sizeof(double) * ((size_t)n + 2 * CW_FILTER_PADLEN + 1));
    int j, k, best_j = 0, best_k = 0;
    if (!dq || !work) {
        free(dq);
        free(work);
        return CW_NO_MEMORY;
    }
    for (j = 0; j < 2; j++)
        for (k = 0; k < n; k++) {
            dq[j * n + k] = cw__unloading(wheel + (size_t)k * CW_N_WHEELS, j, ctx->q0_n);
            if (!isfinite(dq[j * n + k])) {
                free(dq);
                free(work);
                return CW_NOT_CONVERGED;
            }
        }
    for (j = 0; j < 2; j++)
        if (!cw__filtfilt(dq + j * n, n, work)) {
            free(dq);
            free(work);
            return CW_NOT_CONVERGED;
        }
    for (j = 0; j < 2; j++)
        for (k = 0; k < n; k++)
            if (dq[j * n + k] > dq[best_j * n + best_k]) {
                best_j = j;
                best_k = k;
            }
    out->max_dq_q0 = dq[best_j * n + best_k];
    out->bogie = best_j + 1;
    out->t_max_s = t0_s + best_k * CW_MACRO_DT_S;
    free(dq);
    free(work);
    return CW_OK;
}

cw_status cw__simulate(cw_ctx *ctx, double gust_peak_ms, cw_result *out)
{
    const double h = CW_MACRO_DT_S, speed = ctx->p[CW_P_OP_SPEED_MS], car_m = ctx->p[CW_P_CAR_BODY_LENGTH_M];
    double offsets[CW_WIND_POINTS], lead, duration, align, t0, *wind, *wheel;
    cw_equilibrium eq;
    cw_status status;
    int n, k, kept;
    out->gust_peak_ms = gust_peak_ms;
    out->mean_wind_ms = mean_wind_ms(gust_peak_ms);
    out->max_dq_q0 = NAN;
    out->bogie = 0;
    out->t_max_s = NAN;
    if (!(isfinite(gust_peak_ms) && gust_peak_ms >= 0))
        return CW_BAD_ARGUMENT;
    lead = lead_distance_m(gust_peak_ms);
    duration = (lead + 0.5 * car_m) / speed + CW_GUST_TAIL_S;
    align = gust_peak_ms > 0 ? lead / speed : 0.0;
    if (beyond_table(ctx, gust_peak_ms, out->mean_wind_ms))
        return CW_BEYOND_TABLE;
    cw__solve_equilibrium(ctx, out->mean_wind_ms, &eq);
    if (eq.status == CW_NO_EQUILIBRIUM)
        out->max_dq_q0 = CW_NO_EQUILIBRIUM_DQ_Q0;
    if (eq.status != CW_OK)
        return eq.status;
    /* a sample falls exactly on the gust peak (a cusp): the grid starts up to one step before t = 0 */
    t0 = align - ceil(align / h - 1e-9) * h;
    n = (int)ceil((duration - t0) / h) + 1;
    evaluation_offsets_m(car_m, offsets);
    wind = malloc(sizeof(double) * (size_t)n);
    wheel = malloc(sizeof(double) * CW_N_WHEELS * (size_t)n);
    if (!wind || !wheel) {
        free(wind);
        free(wheel);
        return CW_NO_MEMORY;
    }
    for (k = 0; k < n; k++)
        wind[k] = wind_at_ms(gust_peak_ms, speed, -lead, offsets, t0 + k * h);
    kept = march(ctx, &eq, wind, n, wheel);
    status = kept < 0 ? CW_NO_MEMORY : assess(ctx, wheel, kept, t0, out);
    free(wind);
    free(wheel);
    return status;
}

cw_status cw_max_unloading(const double *p, double speed_ms, double wind_angle_rad, double anc_ms2,
                           double cant_m, double gust_peak_ms, cw_result *out)
{
    cw_ctx ctx;
    cw_status status;
    if (!p || !out)
        return CW_BAD_ARGUMENT;
    memset(out, 0, sizeof(*out));
    out->cwc_ms = NAN;
    if (!cw__check_point(speed_ms, wind_angle_rad, anc_ms2, cant_m) || !isfinite(gust_peak_ms) || gust_peak_ms < 0)
        return CW_BAD_ARGUMENT;
    status = cw__open(&ctx, p, speed_ms, wind_angle_rad, anc_ms2, cant_m);
    if (status != CW_OK)
        return status;
    status = cw__simulate(&ctx, gust_peak_ms, out);
    out->simulations = 1;
    cw__close(&ctx);
    return status;
}
