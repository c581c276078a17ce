/* The CWC at one operating point, as crosswind's symbolic/cwc.py: a
 * safeguarded secant iteration that becomes Illinois regula falsi once the
 * root is bracketed; no equilibrium counts as beyond the limit (1.0). */
#include <math.h>
#include <string.h>

#include "cw_internal.h"

typedef struct {
    double u[CW_MAX_SIMULATIONS], y[CW_MAX_SIMULATIONS];
    int bogie[CW_MAX_SIMULATIONS];
    int n;
} history;

/* max dQ/Q0 - limit at gust peak u (NaN: failed); *stop set for statuses that end the search */
static double response(cw_ctx *ctx, history *h, double u, cw_result *last, cw_status *stop)
{
    cw_status s = cw__simulate(ctx, u, last);
    double y = s == CW_OK || s == CW_NO_EQUILIBRIUM ? last->max_dq_q0 : NAN;
    if (s == CW_BEYOND_TABLE || s == CW_NO_MEMORY || s == CW_BAD_ARGUMENT)
        *stop = s;
    h->u[h->n] = u;
    h->y[h->n] = y;
    h->bogie[h->n] = s == CW_OK ? last->bogie : 0;
    h->n++;
    return y - CW_UNLOADING_LIMIT;
}

/* the governing bogie of the simulation nearest the root (the first of equals, as Python's min) */
static int nearest_bogie(const history *h, double cwc)
{
    int i, best = -1;
    for (i = 0; i < h->n; i++) {
        int seen = 0, k;
        for (k = 0; k < i; k++) /* a repeated u keeps its last bogie, listed at its first place (a dict) */
            if (h->u[k] == h->u[i])
                seen = 1;
        if (seen)
            continue;
        if (best < 0 || fabs(h->u[i] - cwc) < fabs(h->u[best] - cwc))
            best = i;
    }
    if (best < 0)
        return 0;
    for (i = h->n - 1; i >= 0; i--)
        if (h->u[i] == h->u[best])
            return h->bogie[i];
    return 0;
}

static cw_status done(const history *h, double cwc, cw_status status, cw_result *out)
{
    out->simulations = h->n;
    out->cwc_ms = status == CW_OK ? cwc : NAN;
    out->bogie = status == CW_OK ? nearest_bogie(h, cwc) : 0;
    return status;
}

/* the step of the unbracketed phase: secant on the last two points, else a power-law step */
static double free_step(const history *h, double u, double fu, double tol)
{
    double step;
    if (h->n >= 2 && h->y[h->n - 1] != h->y[h->n - 2] && !isnan(h->y[h->n - 2])) {
        double u1 = h->u[h->n - 2], y1 = h->y[h->n - 2], u2 = h->u[h->n - 1], y2 = h->y[h->n - 1];
        step = 1.1 * (CW_UNLOADING_LIMIT - y2) * (u2 - u1) / (y2 - y1); /* 10 % long: a tight next bracket */
    } else {
        double y = fu + CW_UNLOADING_LIMIT;
        step = y > 0 ? u * (pow(CW_UNLOADING_LIMIT / y, 0.7) - 1.0) : u; /* dQ/Q0 grows like u^1.4 */
    }
    {
        double size = fabs(step) > tol ? fabs(step) : tol, cap = 0.3 * (u > 5.0 ? u : 5.0);
        double sign = step != 0.0 ? step : (fu < 0 ? 1 : -1);
        step = copysign(size < cap ? size : cap, sign);
    }
    if ((fu < 0 && step < 0) || (fu >= 0 && step > 0)) /* monotone response: move towards the limit */
        step = -step;
    return step;
}

static cw_status search(cw_ctx *ctx, double guess_ms, double tol, cw_result *out)
{
    history h;
    cw_status stop = CW_OK;
    double lo_u = 0, lo_f = 0, hi_u = 0, hi_f = 0, u;
    int have_lo = 0, have_hi = 0, prev = 0; /* prev: 0 none, 1 lo, 2 hi */
    memset(&h, 0, sizeof(h));
    u = guess_ms > tol ? guess_ms : tol;
    u = u < CW_BRACKET_TOP_MS ? u : CW_BRACKET_TOP_MS;
    while (h.n < CW_MAX_SIMULATIONS) {
        double fu = response(ctx, &h, u, out, &stop), a_u, a_f, b_u, b_f, nxt, step, u_next;
        if (stop != CW_OK)
            return done(&h, 0, stop, out);
        if (isnan(fu))
            return done(&h, 0, CW_NOT_CONVERGED, out);
        if (fu < 0) {
            if (!have_lo || u > lo_u) { lo_u = u; lo_f = fu; have_lo = 1; }
        } else {
            if (!have_hi || u < hi_u) { hi_u = u; hi_f = fu; have_hi = 1; }
        }
        if (have_lo && have_hi) {
            if (hi_u - lo_u <= tol)
                return done(&h, lo_u - lo_f * (hi_u - lo_u) / (hi_f - lo_f), CW_OK, out);
            /* Illinois: halve the value of an end point that is retained twice */
            a_u = lo_u; a_f = lo_f; b_u = hi_u; b_f = hi_f;
            if (prev == 1 && fu < 0) {
                b_f = 0.5 * hi_f;
                hi_f = b_f;
            } else if (prev == 2 && fu >= 0) {
                a_f = 0.5 * lo_f;
                lo_f = a_f;
            }
            prev = fu < 0 ? 1 : 2;
            nxt = a_u - a_f * (b_u - a_u) / (b_f - a_f);
            nxt = nxt > a_u + 0.1 * tol ? nxt : a_u + 0.1 * tol;
            nxt = nxt < b_u - 0.1 * tol ? nxt : b_u - 0.1 * tol;
            if (fabs(nxt - u) < 0.5 * tol)
                return done(&h, nxt, CW_OK, out);
            u = nxt;
            continue;
        }
        step = free_step(&h, u, fu, tol);
        u_next = u + step;
        if (u_next >= CW_BRACKET_TOP_MS) {
            if (u >= CW_BRACKET_TOP_MS)
                return done(&h, 0, CW_BELOW_AT_TOP, out);
            u_next = CW_BRACKET_TOP_MS;
        }
        if (u_next <= 0.0) {
            if (u <= 0.0)
                return done(&h, 0, CW_EXCEEDS_WITHOUT_WIND, out);
            u_next = 0.0;
        }
        u = u_next;
    }
    return done(&h, 0, CW_NOT_CONVERGED, out);
}

cw_status cw_cwc(const double *p, double speed_ms, double wind_angle_rad, double anc_ms2, double cant_m,
                 double guess_ms, double tolerance_ms, cw_result *out)
{
    cw_ctx ctx;
    cw_status status;
    if (!p || !out)
        return CW_BAD_ARGUMENT;
    memset(out, 0, sizeof(*out));
    out->cwc_ms = NAN;
    if (!cw__check_point(speed_ms, wind_angle_rad, anc_ms2, cant_m) || isnan(guess_ms) || isnan(tolerance_ms))
        return CW_BAD_ARGUMENT;
    if (tolerance_ms <= 0)
        tolerance_ms = CW_DEFAULT_TOLERANCE_MS;
    if (guess_ms <= 0)
        guess_ms = cw_quasi_static_guess_ms(p, speed_ms, wind_angle_rad, anc_ms2, cant_m);
    status = cw__open(&ctx, p, speed_ms, wind_angle_rad, anc_ms2, cant_m);
    if (status != CW_OK)
        return status;
    status = search(&ctx, guess_ms, tolerance_ms, out);
    cw__close(&ctx);
    return status;
}

const char *cw_status_text(cw_status status)
{
    switch (status) {
    case CW_OK: return "ok";
    case CW_NO_EQUILIBRIUM: return "no-equilibrium";
    case CW_NOT_CONVERGED: return "not-converged";
    case CW_BAD_ARGUMENT: return "bad-argument";
    case CW_BEYOND_TABLE: return "beyond-table";
    case CW_EXCEEDS_WITHOUT_WIND: return "exceeds-without-wind";
    case CW_BELOW_AT_TOP: return "below-at-top";
    case CW_NO_MEMORY: return "no-memory";
    }
    return "unknown";
}
