/* A toy vehicle FMU (FMI 2.0 Co-Simulation) for crosswind's import tests, built by tests/fmi/toys.py.
 *
 * Wheel loads: the windward ones Q0 (1 - s), the leeward ones Q0 (1 + s), where the unloading s follows
 * A * wind^2 with a first-order lag (TAU_S): quasi-static, so its CWC is known in closed form.  The file
 * resources/fault.txt picks a misbehaviour once t > FAULT_T_S: nan (NaN loads), segv (a segfault), hang
 * (a step that never returns), error (fmi2Error from fmi2DoStep).  Value reference 0 is the wind speed, or, in
 * the load-input variant (toys.toy_loads_xml), M_x; 14-17 hold the other four loads, unused.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

#define Q0_N 60000.0
#define A_PER_MS2 0.00144
#define TAU_S 0.1
#define FAULT_T_S 4.0
enum { V_WIND, V_ANGLE, V_Q1, V_Q8 = V_Q1 + 7, V_SPEED, V_ANC, V_CANT, V_LENGTH, V_LOADS, N_VARS = V_LOADS + 4 };

typedef struct { double v[N_VARS]; double s, t; char fault[16]; } Toy;

static void outputs(Toy *m) {
    for (int k = 0; k < 8; k++)  /* odd rows (1a, 2a, ...) leeward, even ones windward */
        m->v[V_Q1 + k] = Q0_N * (k % 2 ? 1.0 - m->s : 1.0 + m->s);
    if (m->t > FAULT_T_S && !strcmp(m->fault, "nan"))
        for (int k = 0; k < 8; k++) m->v[V_Q1 + k] = NAN;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *f, fmi2Boolean visible, fmi2Boolean logging) {
    (void)name; (void)type; (void)guid; (void)f; (void)visible; (void)logging;
    Toy *m = calloc(1, sizeof(Toy));
    m->v[V_SPEED] = 83.3333; m->v[V_LENGTH] = 20.0; m->v[V_ANGLE] = 1.5707963;
    char path[4096];
    const char *p = resources && !strncmp(resources, "file://", 7) ? resources + 7 : resources;
    snprintf(path, sizeof path, "%s/fault.txt", p ? p : ".");
    FILE *in = fopen(path, "r");
    if (in) { if (fscanf(in, "%15s", m->fault) != 1) m->fault[0] = 0; fclose(in); }
    outputs(m);
    return m;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Toy *m = c;
    outputs(m);
    for (size_t i = 0; i < n; i++) value[i] = m->v[vr[i]];
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Toy *m = c;
    for (size_t i = 0; i < n; i++) m->v[vr[i]] = value[i];
    return fmi2OK;
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_set_state) {
    Toy *m = c;
    (void)no_set_state;
    if (t > FAULT_T_S) {
        if (!strcmp(m->fault, "segv")) { volatile int *null = NULL; *null = 1; }
        if (!strcmp(m->fault, "hang")) for (volatile int spin = 1; spin;) {}
        if (!strcmp(m->fault, "error")) return fmi2Error;
    }
    double target = A_PER_MS2 * m->v[V_WIND] * m->v[V_WIND];
    m->s += (target - m->s) * (1.0 - exp(-h / TAU_S));
    m->t = t + h;
    return fmi2OK;
}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Toy *m = c;
    m->s = A_PER_MS2 * m->v[V_WIND] * m->v[V_WIND];  /* at rest under the start wind */
    return fmi2OK;
}

/* the rest of the API: nothing to do */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
#define OK1(name, ...) fmi2Status name(fmi2Component c, ##__VA_ARGS__) { (void)c; return fmi2OK; }
OK1(fmi2SetDebugLogging, fmi2Boolean a, size_t b, const fmi2String d[])
OK1(fmi2SetupExperiment, fmi2Boolean a, fmi2Real b, fmi2Real d, fmi2Boolean e, fmi2Real f)
OK1(fmi2EnterInitializationMode)
OK1(fmi2Terminate)
OK1(fmi2Reset)
OK1(fmi2GetInteger, const fmi2ValueReference a[], size_t b, fmi2Integer d[])
OK1(fmi2GetBoolean, const fmi2ValueReference a[], size_t b, fmi2Boolean d[])
OK1(fmi2GetString, const fmi2ValueReference a[], size_t b, fmi2String d[])
OK1(fmi2SetInteger, const fmi2ValueReference a[], size_t b, const fmi2Integer d[])
OK1(fmi2SetBoolean, const fmi2ValueReference a[], size_t b, const fmi2Boolean d[])
OK1(fmi2SetString, const fmi2ValueReference a[], size_t b, const fmi2String d[])
OK1(fmi2GetFMUstate, fmi2FMUstate *a)
OK1(fmi2SetFMUstate, fmi2FMUstate a)
OK1(fmi2FreeFMUstate, fmi2FMUstate *a)
OK1(fmi2SerializedFMUstateSize, fmi2FMUstate a, size_t *b)
OK1(fmi2SerializeFMUstate, fmi2FMUstate a, fmi2Byte b[], size_t d)
OK1(fmi2DeSerializeFMUstate, const fmi2Byte a[], size_t b, fmi2FMUstate *d)
OK1(fmi2GetDirectionalDerivative, const fmi2ValueReference a[], size_t b, const fmi2ValueReference d[], size_t e,
    const fmi2Real f[], fmi2Real g[])
OK1(fmi2SetRealInputDerivatives, const fmi2ValueReference a[], size_t b, const fmi2Integer d[], const fmi2Real e[])
OK1(fmi2GetRealOutputDerivatives, const fmi2ValueReference a[], size_t b, const fmi2Integer d[], fmi2Real e[])
OK1(fmi2CancelStep)
OK1(fmi2GetStatus, const fmi2StatusKind a, fmi2Status *b)
OK1(fmi2GetRealStatus, const fmi2StatusKind a, fmi2Real *b)
OK1(fmi2GetIntegerStatus, const fmi2StatusKind a, fmi2Integer *b)
OK1(fmi2GetBooleanStatus, const fmi2StatusKind a, fmi2Boolean *b)
OK1(fmi2GetStringStatus, const fmi2StatusKind a, fmi2String *b)
