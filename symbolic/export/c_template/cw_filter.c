/* The zero-phase low-pass filter as scipy.signal.sosfiltfilt with its
 * defaults: odd extension of 3·(2·sections + 1) samples at each end (fewer
 * when a section is first order), each pass started from sosfilt_zi scaled
 * by its first sample; second-order sections in scipy's arithmetic order.
 * Coefficients and initial states were computed by scipy at export. */
#include "cw_internal.h"

#if CW_FILTER_SECTIONS > 0
static void sosfilt(double *x, int n, double first)
{
    double zi[CW_FILTER_SECTIONS][2];
    int s, k;
    for (s = 0; s < CW_FILTER_SECTIONS; s++) {
        zi[s][0] = cw_filter_zi[s][0] * first;
        zi[s][1] = cw_filter_zi[s][1] * first;
    }
    for (k = 0; k < n; k++) {
        double x_cur = x[k];
        for (s = 0; s < CW_FILTER_SECTIONS; s++) {
            const double *c = cw_filter_sos[s];
            double x_new = c[0] * x_cur + zi[s][0];
            zi[s][0] = c[1] * x_cur - c[4] * x_new + zi[s][1];
            zi[s][1] = c[2] * x_cur - c[5] * x_new;
            x_cur = x_new;
        }
        x[k] = x_cur;
    }
}

static void reverse(double *x, int n)
{
    int i;
    for (i = 0; i < n / 2; i++) {
        double t = x[i];
        x[i] = x[n - 1 - i];
        x[n - 1 - i] = t;
    }
}
#endif

int cw__filtfilt(double *x, int n, double *work)
{
#if CW_FILTER_SECTIONS > 0
    const int pad = CW_FILTER_PADLEN, m = n + 2 * pad;
    int i;
    if (n <= pad) /* scipy refuses signals not longer than the padding */
        return 0;
    for (i = 0; i < pad; i++) {
        work[i] = 2 * x[0] - x[pad - i];
        work[pad + n + i] = 2 * x[n - 1] - x[n - 2 - i];
    }
    for (i = 0; i < n; i++)
        work[pad + i] = x[i];
    sosfilt(work, m, work[0]);
    reverse(work, m);
    sosfilt(work, m, work[0]);
    reverse(work, m);
    for (i = 0; i < n; i++)
        x[i] = work[pad + i];
    return 1;
#else
    (void)x;
    (void)n;
    (void)work;
    return 1; /* the wind file asks for no filter */
#endif
}
