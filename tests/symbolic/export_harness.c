/* Test harness for the exported C package: reads commands on stdin, prints results with %.17g.
 *   u SPEED_MS ANGLE_RAD ANC_MS2 CANT_M GUST_MS       -> status max_dq_q0 bogie t_max_s
 *   c SPEED_MS ANGLE_RAD ANC_MS2 CANT_M GUESS TOL     -> status cwc_ms simulations bogie
 *   q SPEED_MS ANGLE_RAD ANC_MS2 CANT_M               -> quasi-static guess
 *   p                                                 -> one line per parameter: name unit status value
 *   t                                                 -> two points in two threads, then one after the other */
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "crosswind_vehicle.h"

typedef struct {
    double a[6];
    int cwc;
    cw_status status;
    cw_result r;
} job;

static double P[CW_N_PARAMETERS];

static void *run(void *arg)
{
    job *j = arg;
    if (j->cwc)
        j->status = cw_cwc(P, j->a[0], j->a[1], j->a[2], j->a[3], j->a[4], j->a[5], &j->r);
    else
        j->status = cw_max_unloading(P, j->a[0], j->a[1], j->a[2], j->a[3], j->a[4], &j->r);
    return 0;
}

static int same(const job *a, const job *b)
{
    return a->status == b->status && memcmp(&a->r, &b->r, sizeof(cw_result)) == 0;
}

static void threads(void)
{
    job par[2] = {{{83.333333333333329, 1.5707963267948966, 0, 0, 30, 0}, 0, 0, {0}},
                  {{69.444444444444443, 1.5707963267948966, 0.5, 0.15, 0, 0.05}, 1, 0, {0}}};
    job seq[2];
    pthread_t th[2];
    int i;
    memcpy(seq, par, sizeof(par));
    for (i = 0; i < 2; i++)
        pthread_create(&th[i], 0, run, &par[i]);
    for (i = 0; i < 2; i++)
        pthread_join(th[i], 0);
    for (i = 0; i < 2; i++)
        run(&seq[i]);
    printf("%s %.17g %.17g\n", same(&par[0], &seq[0]) && same(&par[1], &seq[1]) ? "same" : "differ",
           par[0].r.max_dq_q0, par[1].r.cwc_ms);
}

int main(void)
{
    char cmd[8];
    job j;
    int i;
    cw_default_parameters(P);
    while (scanf("%7s", cmd) == 1) {
        memset(&j, 0, sizeof(j));
        if (cmd[0] == 'u' || cmd[0] == 'c') {
            int n = cmd[0] == 'u' ? 5 : 6;
            for (i = 0; i < n; i++)
                if (scanf("%lf", &j.a[i]) != 1)
                    return 2;
            j.cwc = cmd[0] == 'c';
            run(&j);
            if (j.cwc)
                printf("%s %.17g %d %d\n", cw_status_text(j.status), j.r.cwc_ms, j.r.simulations, j.r.bogie);
            else
                printf("%s %.17g %d %.17g\n", cw_status_text(j.status), j.r.max_dq_q0, j.r.bogie, j.r.t_max_s);
        } else if (cmd[0] == 'q') {
            for (i = 0; i < 4; i++)
                if (scanf("%lf", &j.a[i]) != 1)
                    return 2;
            printf("%.17g\n", cw_quasi_static_guess_ms(P, j.a[0], j.a[1], j.a[2], j.a[3]));
        } else if (cmd[0] == 'p') {
            for (i = 0; i < cw_parameter_count(); i++)
                printf("%s\t%s\t%s\t%.17g\n", cw_parameter_name(i), cw_parameter_unit(i), cw_parameter_status(i), P[i]);
        } else if (cmd[0] == 't') {
            threads();
        }
        fflush(stdout);
    }
    return 0;
}
