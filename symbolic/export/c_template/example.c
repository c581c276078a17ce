/* Command-line use of the exported vehicle.
 *
 *   ./example SPEED_KMH WIND_ANGLE_DEG ANC_MS2 GUST_MS   ->  max_dq_q0=<value> bogie=<1|2>
 *   ./example --cwc SPEED_KMH WIND_ANGLE_DEG ANC_MS2     ->  cwc_ms=<value>
 *
 * In curves (a_nc != 0) the exported wind file's default cant is used, as
 * `crosswind simulate` does.  Exit status: 0 ok, 1 the point has no result
 * (the status is printed instead), 2 bad arguments. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crosswind_vehicle.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static int number(const char *text, double *value)
{
    char *end;
    *value = strtod(text, &end);
    return end != text && *end == '\0' && isfinite(*value);
}

static int usage(void)
{
    fprintf(stderr, "usage: example SPEED_KMH WIND_ANGLE_DEG ANC_MS2 GUST_MS\n"
                    "       example --cwc SPEED_KMH WIND_ANGLE_DEG ANC_MS2\n");
    return 2;
}

int main(int argc, char **argv)
{
    const int cwc = argc > 1 && strcmp(argv[1], "--cwc") == 0;
    const int first = cwc ? 2 : 1, needed = cwc ? 3 : 4;
    double v[4] = {0, 0, 0, 0}, p[CW_N_PARAMETERS], speed_ms, angle_rad, cant_m;
    cw_result r;
    cw_status status;
    int i;
    if (argc != first + needed)
        return usage();
    for (i = 0; i < needed; i++)
        if (!number(argv[first + i], &v[i]))
            return usage();
    cw_default_parameters(p);
    speed_ms = v[0] / 3.6;
    angle_rad = v[1] * (M_PI / 180.0);
    cant_m = v[2] != 0.0 ? CW_DEFAULT_CANT_M : 0.0;
    if (cwc) {
        status = cw_cwc(p, speed_ms, angle_rad, v[2], cant_m, 0.0, CW_DEFAULT_TOLERANCE_MS, &r);
        if (status == CW_OK)
            printf("cwc_ms=%.12g\n", r.cwc_ms);
        else
            printf("status=%s\n", cw_status_text(status));
    } else {
        status = cw_max_unloading(p, speed_ms, angle_rad, v[2], cant_m, v[3], &r);
        if (status == CW_OK)
            printf("max_dq_q0=%.12g bogie=%d\n", r.max_dq_q0, r.bogie);
        else if (status == CW_NO_EQUILIBRIUM)
            printf("max_dq_q0=%.12g bogie=0 status=%s\n", r.max_dq_q0, cw_status_text(status));
        else
            printf("status=%s\n", cw_status_text(status));
    }
    if (status == CW_BAD_ARGUMENT)
        return 2;
    return status == CW_OK ? 0 : 1;
}
