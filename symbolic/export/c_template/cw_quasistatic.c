/* The quasi-static three-mass roll balance (crosswind's symbolic/quasistatic.py),
 * the CWC search's first guess: coefficients read with PCHIP from the
 * table, suspension compliances per stage, the lee-rail moment balance per
 * bogie, and Brent's root search as scipy.optimize.brentq. */
#include <math.h>

#include "cw_internal.h"

#define P(name) (p[CW_P_##name])

static double sign_of(double v) { return v > 0 ? 1.0 : v < 0 ? -1.0 : 0.0; }

/* scipy's PCHIP end slope */
static double pchip_edge(double h0, double h1, double m0, double m1)
{
    double d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
    if (sign_of(d) != sign_of(m0))
        return 0.0;
    if (sign_of(m0) != sign_of(m1) && fabs(d) > 3. * fabs(m0))
        return 3. * m0;
    return d;
}

static double pchip_slope(const double *x, const double *y, int n, int i)
{
    double h0, h1, m0, m1, w1, w2;
    if (n == 2)
        return (y[1] - y[0]) / (x[1] - x[0]);
    if (i == 0)
        return pchip_edge(x[1] - x[0], x[2] - x[1], (y[1] - y[0]) / (x[1] - x[0]), (y[2] - y[1]) / (x[2] - x[1]));
    if (i == n - 1)
        return pchip_edge(x[n - 1] - x[n - 2], x[n - 2] - x[n - 3], (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2]),
                          (y[n - 2] - y[n - 3]) / (x[n - 2] - x[n - 3]));
    h0 = x[i] - x[i - 1];
    h1 = x[i + 1] - x[i];
    m0 = (y[i] - y[i - 1]) / h0;
    m1 = (y[i + 1] - y[i]) / h1;
    if (sign_of(m0) != sign_of(m1) || m0 == 0 || m1 == 0)
        return 0.0;
    w1 = 2 * h1 + h0;
    w2 = h1 + 2 * h0;
    return 1.0 / ((w1 / m0 + w2 / m1) / (w1 + w2));
}

/* PCHIP through (x, y) at xv, extrapolating the end pieces as scipy does */
static double pchip(const double *x, const double *y, int n, double xv)
{
    int i = 0;
    double h, slope, d0, d1, t, s;
    while (i < n - 2 && xv >= x[i + 1])
        i++;
    h = x[i + 1] - x[i];
    slope = (y[i + 1] - y[i]) / h;
    d0 = pchip_slope(x, y, n, i);
    d1 = pchip_slope(x, y, n, i + 1);
    t = (d0 + d1 - 2 * slope) / h;
    s = xv - x[i];
    return y[i] + d0 * s + ((slope - d0) / h - t) * s * s + (t / h) * s * s * s;
}

typedef double (*cw_fun)(double, const void *);

/* scipy.optimize.brentq (xtol, rtol = 4 eps, 100 iterations) */
static double brentq(cw_fun f, const void *data, double xa, double xb, double xtol)
{
    const double rtol = 8.881784197001252e-16;
    double xpre = xa, xcur = xb, xblk = 0., fpre, fcur, fblk = 0., spre = 0., scur = 0., sbis, delta, stry;
    int i;
    fpre = f(xpre, data);
    fcur = f(xcur, data);
    if (fpre == 0)
        return xpre;
    if (fcur == 0)
        return xcur;
    for (i = 0; i < 100; i++) {
        if (fpre != 0 && fcur != 0 && (signbit(fpre) != signbit(fcur))) {
            xblk = xpre;
            fblk = fpre;
            spre = scur = xcur - xpre;
        }
        if (fabs(fblk) < fabs(fcur)) {
            xpre = xcur; xcur = xblk; xblk = xpre;
            fpre = fcur; fcur = fblk; fblk = fpre;
        }
        delta = (xtol + rtol * fabs(xcur)) / 2;
        sbis = (xblk - xcur) / 2;
        if (fcur == 0 || fabs(sbis) < delta)
            return xcur;
        if (fabs(spre) > delta && fabs(fcur) < fabs(fpre)) {
            if (xpre == xblk) {
                stry = -fcur * (xcur - xpre) / (fcur - fpre);
            } else {
                double dpre = (fpre - fcur) / (xpre - xcur), dblk = (fblk - fcur) / (xblk - xcur);
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre));
            }
            if (2 * fabs(stry) < fmin(fabs(spre), 3 * fabs(sbis) - delta)) {
                spre = scur;
                scur = stry;
            } else {
                spre = sbis;
                scur = sbis;
            }
        } else {
            spre = sbis;
            scur = sbis;
        }
        xpre = xcur;
        fpre = fcur;
        xcur += fabs(scur) > delta ? scur : (sbis > 0 ? delta : -delta);
        fcur = f(xcur, data);
    }
    return xcur;
}

/* the bump stop's steady force (linear table, sharp clearance) */
static double bump_stop_n(const double *p, double dy)
{
    const double *xs = p + CW_P_BUMP_STOP_DEFLECTION_M, *fs = p + CW_P_BUMP_STOP_FORCE_N;
    const int n = CW_N_BUMP_STOP_DEFLECTION_M;
    double excess = fabs(dy) - P(BUMP_STOP_CLEARANCE_M), f, slope = (fs[n - 1] - fs[n - 2]) / (xs[n - 1] - xs[n - 2]);
    int j = 0;
    if (excess <= 0)
        return 0.0;
    if (excess >= xs[n - 1]) {
        f = fs[n - 1];
    } else if (excess <= xs[0]) {
        f = fs[0];
    } else {
        while (excess >= xs[j + 1])
            j++;
        f = (fs[j + 1] - fs[j]) / (xs[j + 1] - xs[j]) * (excess - xs[j]) + fs[j];
    }
    f += (excess - xs[n - 1] > 0.0 ? excess - xs[n - 1] : 0.0) * slope;
    return copysign(P(BUMP_STOP_SCALE) * f, dy);
}

typedef struct { const double *p; double k, force; } secondary_balance;

static double secondary_residual(double y, const void *data)
{
    const secondary_balance *b = data;
    return b->k * y + (0 + bump_stop_n(b->p, y)) - b->force;
}

static double secondary_shift_m(const double *p, double force_n)
{
    secondary_balance b;
    double hi;
    b.p = p;
    b.k = P(SECONDARY_LATERAL_STIFFNESS_PER_BOGIE_N_M);
    b.force = force_n;
    if (force_n == 0)
        return 0.0;
    hi = fabs(force_n) / b.k + 1e-6;
    return brentq(secondary_residual, &b, -hi, hi, 1e-9);
}

typedef struct { const double *p; double speed_ms, angle_rad, anc_ms2, cant_m; } qs_point;

static double coefficient(const double *p, int curve, int scale, double beta_deg)
{
    return p[scale] * pchip(p + CW_P_AERO_BETA_DEG, p + curve, CW_N_AERO_BETA_DEG, beta_deg);
}

static double per_bogie(const double *p, double share, double a_y, double a_z, double f_y, double m_rail,
                        double m_lee)
{
    const double g = P(ENV_GRAVITY_MS2), b0 = P(WHEELSET_CONTACT_HALF_DISTANCE_M);
    const double m_half = 0.5 * P(CAR_BODY_MASS_KG), m_b = P(BOGIE_MASS_KG), m_ws = 2 * P(WHEELSET_MASS_KG);
    const double h_c = P(CAR_BODY_CG_HEIGHT_M), h_b = P(BOGIE_CG_HEIGHT_M), r0 = P(WHEELSET_ROLLING_RADIUS_M);
    const double h_s = P(SECONDARY_HEIGHT_M);
    const double sec_roll = 0.0 + P(SECONDARY_VERTICAL_STIFFNESS_PER_BOGIE_N_M) * pow(P(SECONDARY_HALF_SPACING_M), 2)
                            + 0.0 + P(SECONDARY_ANTI_ROLL_STIFFNESS_PER_BOGIE_NM_RAD);
    const double pri_lat = 0.0 + 4 * P(PRIMARY_LATERAL_STIFFNESS_PER_AXLE_BOX_N_M);
    const double pri_roll = 0.0 + P(PRIMARY_VERTICAL_STIFFNESS_PER_BOGIE_N_M) * pow(P(PRIMARY_HALF_SPACING_M), 2);
    double f_sec = share * f_y + m_half * a_y, dy_sec = secondary_shift_m(p, f_sec);
    double m_sec = share * (m_rail - f_y * h_s) + m_half * a_y * (h_c - h_s);
    double phi_sec = m_sec / (sec_roll - m_half * (-a_z) * (h_c - h_s));
    double f_pri = f_sec + m_b * a_y, dy_pri = f_pri / pri_lat;
    double lever = m_half * (h_c - r0) + m_b * (h_b - r0);
    double m_pri = share * (m_rail - f_y * r0) + a_y * lever;
    double phi_pri = m_pri / (pri_roll - (-a_z) * lever);
    double shift_car = dy_sec + phi_sec * (h_c - h_s) + dy_pri + phi_pri * (h_c - r0);
    double shift_bogie = dy_pri + phi_pri * (h_b - r0);
    double total_mg = (0 + m_half + m_b + m_ws) * g;
    double moment = share * m_lee + (0 + m_half * a_y * h_c + m_b * a_y * h_b + m_ws * a_y * r0)
                    + (0 + m_half * (-a_z) * shift_car + m_b * (-a_z) * shift_bogie + m_ws * (-a_z) * 0.0);
    return moment / (b0 * total_mg) + (1.0 + a_z / g);
}

/* quasi-static max dQ/Q0 - limit with the gust peak as a steady wind */
static double qs_excess(double wind_ms, const void *data)
{
    const qs_point *pt = data;
    const double *p = pt->p;
    const double g = P(ENV_GRAVITY_MS2), b0 = P(WHEELSET_CONTACT_HALF_DISTANCE_M);
    const double area = P(AERO_REFERENCE_AREA_M2), d = P(AERO_REFERENCE_LENGTH_M);
    double curvature, cant, centripetal, a_y, a_z, wx, wy, beta, q, c_fy, c_fz, c_mx, c_mz, x_cp, share, a2;
    double f_y, m_rail, m_lee, front, rear;
    cw__track_case(pt->speed_ms, pt->anc_ms2, pt->cant_m, b0, g, &curvature, &cant);
    centripetal = pt->speed_ms * pt->speed_ms * curvature;
    a_y = centripetal * cos(cant) - g * sin(cant);
    a_z = -g * cos(cant) - centripetal * sin(cant);
    wx = pt->speed_ms + wind_ms * cos(pt->angle_rad);
    wy = wind_ms * sin(pt->angle_rad);
    beta = atan2(wy, wx) * (180.0 / M_PI);
    q = 0.5 * P(ENV_AIR_DENSITY_KG_M3) * (wx * wx + wy * wy) * 1.0;
    c_fy = coefficient(p, CW_P_AERO_C_FY, CW_P_AERO_SCALE_C_FY, beta);
    c_fz = coefficient(p, CW_P_AERO_C_FZ, CW_P_AERO_SCALE_C_FZ, beta);
    c_mx = coefficient(p, CW_P_AERO_C_MX, CW_P_AERO_SCALE_C_MX, beta);
    c_mz = coefficient(p, CW_P_AERO_C_MZ, CW_P_AERO_SCALE_C_MZ, beta);
    f_y = q * area * c_fy;
    m_rail = q * area * d * c_mx;
    m_lee = q * area * d * (c_mx + (b0 / d) * c_fz);
    a2 = 0.5 * P(BOGIE_CENTRE_SPACING_M);
    x_cp = fabs(c_fy) > 1e-9 ? d * c_mz / c_fy : 0.0;
    share = fmin(fmax(0.5 + x_cp / (2 * a2), 0.0), 1.0);
    front = per_bogie(p, share, a_y, a_z, f_y, m_rail, m_lee);
    rear = per_bogie(p, 1.0 - share, a_y, a_z, f_y, m_rail, m_lee);
    return (front > rear ? front : rear) - CW_UNLOADING_LIMIT;
}

double cw_quasi_static_guess_ms(const double *p, double speed_ms, double wind_angle_rad, double anc_ms2,
                                double cant_m)
{
    qs_point pt;
    pt.p = p;
    pt.speed_ms = speed_ms;
    pt.angle_rad = wind_angle_rad;
    pt.anc_ms2 = anc_ms2;
    pt.cant_m = cant_m;
    if (qs_excess(0.0, &pt) >= 0 || qs_excess(CW_BRACKET_TOP_MS, &pt) <= 0)
        return 0.5 * CW_BRACKET_TOP_MS;
    return brentq(qs_excess, &pt, 0.0, CW_BRACKET_TOP_MS, 1e-3);
}
