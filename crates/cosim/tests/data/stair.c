/* A minimal FMI 2.0 Co-Simulation FMU for the master's tests: output y = time; fmi2DoStep
 * returns FAIL_STATUS (2 = fmi2Discard, 3 = fmi2Error, 4 = fmi2Fatal) for a step ending after
 * FAIL_AT, or crashes the process there (100: abort(), 101: a segmentation fault). fmi2Terminate and fmi2FreeInstance append "terminate" / "free" to the file MARKER.
 * Built by crates/cosim/tests/fmi_status.rs with the host's C compiler. */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

typedef void *C;
typedef int S;

typedef struct {
    double t;
} Inst;

static void mark(const char *what) {
    FILE *f = fopen(MARKER, "a");
    if (f) {
        fputs(what, f);
        fputc('\n', f);
        fclose(f);
    }
}

const char *fmi2GetTypesPlatform(void) { return "default"; }
const char *fmi2GetVersion(void) { return "2.0"; }
S fmi2SetDebugLogging(C c, int on, size_t n, const char *const *cat) { return 0; }
C fmi2Instantiate(const char *name, int type, const char *guid, const char *res,
                  const void *cb, int visible, int logging) {
    return calloc(1, sizeof(Inst));
}
void fmi2FreeInstance(C c) { mark("free"); free(c); }
S fmi2SetupExperiment(C c, int tol_defined, double tol, double start, int stop_defined,
                      double stop) {
    ((Inst *)c)->t = start;
    return 0;
}
S fmi2EnterInitializationMode(C c) { return 0; }
S fmi2ExitInitializationMode(C c) { return 0; }
S fmi2Terminate(C c) { mark("terminate"); return 0; }
S fmi2Reset(C c) { ((Inst *)c)->t = 0.0; return 0; }
S fmi2GetReal(C c, const unsigned *vr, size_t n, double *v) {
    for (size_t k = 0; k < n; k++) v[k] = ((Inst *)c)->t;
    return 0;
}
S fmi2GetInteger(C c, const unsigned *vr, size_t n, int *v) { return 0; }
S fmi2GetBoolean(C c, const unsigned *vr, size_t n, int *v) { return 0; }
S fmi2GetString(C c, const unsigned *vr, size_t n, const char **v) { return 0; }
S fmi2SetReal(C c, const unsigned *vr, size_t n, const double *v) { return 0; }
S fmi2SetInteger(C c, const unsigned *vr, size_t n, const int *v) { return 0; }
S fmi2SetBoolean(C c, const unsigned *vr, size_t n, const int *v) { return 0; }
S fmi2SetString(C c, const unsigned *vr, size_t n, const char *const *v) { return 0; }
S fmi2GetFMUstate(C c, void **s) { return 3; }
S fmi2SetFMUstate(C c, void *s) { return 3; }
S fmi2FreeFMUstate(C c, void **s) { return 3; }
S fmi2SerializedFMUstateSize(C c, void *s, size_t *n) { return 3; }
S fmi2SerializeFMUstate(C c, void *s, char *b, size_t n) { return 3; }
S fmi2DeSerializeFMUstate(C c, const char *b, size_t n, void **s) { return 3; }
S fmi2GetDirectionalDerivative(C c, const unsigned *u, size_t nu, const unsigned *k,
                               size_t nk, const double *dk, double *du) { return 3; }
S fmi2SetRealInputDerivatives(C c, const unsigned *vr, size_t n, const int *o,
                              const double *v) { return 3; }
S fmi2GetRealOutputDerivatives(C c, const unsigned *vr, size_t n, const int *o, double *v) {
    return 3;
}
S fmi2DoStep(C c, double t, double h, int no_prior) {
    if (t + h > FAIL_AT + 1e-9) {
        if (FAIL_STATUS == 100) abort();
        if (FAIL_STATUS == 101) *(volatile int *)NULL = 1; /* a real fault */
        return FAIL_STATUS;
    }
    ((Inst *)c)->t = t + h;
    return 0;
}
S fmi2CancelStep(C c) { return 0; }
S fmi2GetStatus(C c, int kind, int *v) { return 3; }
S fmi2GetRealStatus(C c, int kind, double *v) { return 3; }
S fmi2GetIntegerStatus(C c, int kind, int *v) { return 3; }
S fmi2GetBooleanStatus(C c, int kind, int *v) { return 3; }
S fmi2GetStringStatus(C c, int kind, const char **v) { return 3; }
