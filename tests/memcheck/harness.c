/*
 * Memory-check harness for the FMU's C ABI (issue 6, item 3), run under valgrind memcheck
 * by tests/memcheck/run.sh.
 *
 * A plain C host: dlopen()s the shared library, resolves the fmi2* functions with dlsym(),
 * and repeatedly instantiates several instances, initialises them, simulates (communication
 * steps with changing inputs), reads every output, takes FMU states, serialises them,
 * deserialises them (intact and corrupted), restores them, goes through the failure paths
 * (wrong GUID, bad values, a discarded input, a discarded step, illegal calls, a model
 * error at initialisation), resets, terminates and frees everything. Any status other than
 * the expected one is a failure (exit code 1); memory errors and leaks are valgrind's.
 *
 * Usage: harness LIBRARY.so GUID [ROUNDS]
 *
 * Negative control: compiled with -DLEAK_CONTROL it leaks one FMU state per round, which
 * valgrind must report as definitely lost (checked once by hand: see the issue report).
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef int fmi2Status;

enum { OK = 0, WARNING = 1, DISCARD = 2, ERROR = 3 };

typedef void (*fmi2CallbackLogger)(void *, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

/* Value references (src/fmi/variables.rs, module vr). */
enum {
    VR_MACH = 0, VR_Q = 1, VR_ALPHA = 2,
    VR_TIP = 100, VR_FLUTTER_MARGIN = 111, VR_MIN_DAMPING = 115, VR_X1 = 200,
    VR_THICKNESS = 304, VR_CHORDWISE = 310, VR_SPANWISE = 311, VR_MODES = 312,
    VR_FORMULATION = 402, VR_MAX_ITER = 406, VR_V0 = 409, VR_PERTURB = 410,
    VR_F1 = 500, VR_MASS = 520
};

static fmi2Component (*Instantiate)(fmi2String, int, fmi2String, fmi2String,
                                    const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
static void (*FreeInstance)(fmi2Component);
static fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real,
                                     fmi2Boolean, fmi2Real);
static fmi2Status (*EnterInit)(fmi2Component);
static fmi2Status (*ExitInit)(fmi2Component);
static fmi2Status (*Terminate)(fmi2Component);
static fmi2Status (*Reset)(fmi2Component);
static fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
static fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
static fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference *, size_t,
                                const fmi2Integer *);
static fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
static fmi2Status (*GetFMUstate)(fmi2Component, fmi2FMUstate *);
static fmi2Status (*SetFMUstate)(fmi2Component, fmi2FMUstate);
static fmi2Status (*FreeFMUstate)(fmi2Component, fmi2FMUstate *);
static fmi2Status (*SerializedSize)(fmi2Component, fmi2FMUstate, size_t *);
static fmi2Status (*Serialize)(fmi2Component, fmi2FMUstate, char *, size_t);
static fmi2Status (*DeSerialize)(fmi2Component, const char *, size_t, fmi2FMUstate *);
static fmi2Status (*SetDebugLogging)(fmi2Component, fmi2Boolean, size_t, const fmi2String *);

static long messages = 0;
static int failures = 0;

static void logger(void *env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String format, ...) {
    char buf[4096];
    va_list ap;
    (void)env;
    (void)name;
    (void)status;
    (void)category;
    va_start(ap, format);
    vsnprintf(buf, sizeof buf, format, ap);
    va_end(ap);
    messages++;
}

#define EXPECT(call, want)                                                            \
    do {                                                                              \
        fmi2Status s_ = (call);                                                       \
        if (s_ != (want)) {                                                           \
            fprintf(stderr, "%s:%d: %s returned %d, expected %d\n", __FILE__, __LINE__, \
                    #call, s_, (want));                                               \
            failures++;                                                               \
        }                                                                             \
    } while (0)

static void *sym(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "dlsym(%s): %s\n", name, dlerror());
        exit(2);
    }
    return p;
}

static const fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};

/* An initialised instance on a coarse mesh (fast under valgrind), or on the default
 * 20 x 44 mesh if `full`. */
static fmi2Component start(const char *name, const char *guid, double v0, int full) {
    fmi2Component c = Instantiate(name, 1, guid, "file:///tmp/aerofin-memcheck/resources/",
                                  &callbacks, 0, 0);
    const fmi2ValueReference ivr[] = {VR_CHORDWISE, VR_SPANWISE, VR_MODES};
    const fmi2Integer ival[] = {8, 10, 4};
    const fmi2ValueReference rvr[] = {VR_V0};
    if (!c) {
        fprintf(stderr, "fmi2Instantiate returned NULL\n");
        exit(1);
    }
    if (!full) EXPECT(SetInteger(c, ivr, 3, ival), OK);
    EXPECT(SetReal(c, rvr, 1, &v0), OK);
    EXPECT(SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
    EXPECT(EnterInit(c), OK);
    EXPECT(ExitInit(c), OK);
    return c;
}

/* Steps n times from *t with inputs that vary; reads the outputs after each step. */
static void simulate(fmi2Component c, double *t, int n) {
    const fmi2ValueReference in[] = {VR_ALPHA, VR_Q};
    fmi2ValueReference out[32];
    double v[32];
    int k;
    for (k = 0; k < 11; k++) out[k] = VR_TIP + k;          /* tip ... CH */
    for (k = 0; k < 16; k++) out[11 + k] = VR_X1 + k;      /* x[1..16] */
    out[27] = VR_F1;
    out[28] = VR_MASS;
    for (k = 0; k < n; k++) {
        double u[2];
        u[0] = (0.5 + 1.5 * (double)((k * 7) % 11) / 10.0) * 3.14159265358979 / 180.0;
        u[1] = 40e3 + 1e3 * (double)(k % 5);
        EXPECT(SetReal(c, in, 2, u), OK);
        EXPECT(DoStep(c, *t, 1e-3, 1), OK);
        *t += 1e-3;
        EXPECT(GetReal(c, out, 29, v), OK);
    }
}

/* Serialises `s`, deserialises it (new and in place), and feeds corrupted copies. */
static void round_trip(fmi2Component c, fmi2FMUstate s) {
    size_t size = 0;
    char *buf;
    fmi2FMUstate copy = NULL, same = s;
    EXPECT(SerializedSize(c, s, &size), OK);
    buf = malloc(size);
    EXPECT(Serialize(c, s, buf, size), OK);
    EXPECT(Serialize(c, s, buf, size - 1), ERROR); /* wrong size */
    EXPECT(DeSerialize(c, buf, size, &copy), OK);
    EXPECT(DeSerialize(c, buf, size, &same), OK);   /* in place */
    EXPECT(SetFMUstate(c, copy), OK);
    EXPECT(FreeFMUstate(c, &copy), OK);
    buf[size / 2] ^= 0x5a;                          /* corrupted: checksum */
    EXPECT(DeSerialize(c, buf, size, &copy), ERROR);
    EXPECT(DeSerialize(c, buf, size / 3, &copy), ERROR); /* truncated */
    EXPECT(DeSerialize(c, buf, 7, &copy), ERROR);        /* shorter than the header */
    free(buf);
}

static void one_round(const char *guid, int round) {
    fmi2Component a, b, bad;
    fmi2FMUstate s = NULL;
    double ta = 0.0, tb = 0.0, x;
    const fmi2ValueReference mach = VR_MACH, alpha = VR_ALPHA;
    const fmi2ValueReference flutter[] = {VR_FLUTTER_MARGIN, VR_FLUTTER_MARGIN + 1,
                                          VR_FLUTTER_MARGIN + 2, VR_FLUTTER_MARGIN + 3,
                                          VR_MIN_DAMPING};
    double fv[5];
    const char *cats[] = {"logAll"};

    /* Refused instantiations: wrong GUID, Model Exchange, null name. */
    bad = Instantiate("bad", 1, "{00000000-0000-0000-0000-000000000000}", NULL, &callbacks,
                      0, 0);
    if (bad) { fprintf(stderr, "wrong GUID accepted\n"); failures++; FreeInstance(bad); }
    bad = Instantiate("me", 0, guid, NULL, &callbacks, 0, 0);
    if (bad) { fprintf(stderr, "Model Exchange accepted\n"); failures++; FreeInstance(bad); }
    bad = Instantiate(NULL, 1, guid, NULL, &callbacks, 0, 0);
    if (bad) { fprintf(stderr, "null name accepted\n"); failures++; FreeInstance(bad); }

    a = start("a", guid, 0.3, 0);
    b = start("b", guid, 0.0, round == 0); /* the default mesh once */
    EXPECT(SetDebugLogging(a, 1, 1, cats), OK);
    simulate(a, &ta, 10);
    simulate(b, &tb, 5);
    if (round == 0) EXPECT(GetReal(a, flutter, 5, fv), OK);

    /* Bad values and illegal calls: errors, nothing changes. */
    x = 0.5;
    EXPECT(SetReal(a, &mach, 1, &x), ERROR);
    x = 0.5; /* rad: detaches the shock at M = 2.51 */
    EXPECT(SetReal(a, &alpha, 1, &x), DISCARD);
    EXPECT(DoStep(a, ta + 1.0, 1e-3, 1), ERROR);
    EXPECT(EnterInit(a), ERROR);

    /* FMU states. */
    EXPECT(GetFMUstate(a, &s), OK);
    simulate(a, &ta, 5);
    EXPECT(GetFMUstate(a, &s), OK); /* in place */
    round_trip(a, s);
    EXPECT(SetFMUstate(b, s), OK);  /* a state of another instance */
#ifndef LEAK_CONTROL /* -DLEAK_CONTROL: leak one state, to see that valgrind reports it */
    EXPECT(FreeFMUstate(a, &s), OK);
#endif
    EXPECT(DoStep(b, ta, 1e-3, 1), OK);

    /* A discarded step (one coupling iteration cannot converge), then terminate. */
    {
        fmi2Component c = Instantiate("c", 1, guid, NULL, &callbacks, 0, 0);
        const fmi2ValueReference ivr[] = {VR_CHORDWISE, VR_SPANWISE, VR_MAX_ITER};
        const fmi2Integer ival[] = {8, 10, 1};
        const fmi2ValueReference v0 = VR_V0;
        double v = 0.5;
        EXPECT(SetInteger(c, ivr, 3, ival), OK);
        EXPECT(SetReal(c, &v0, 1, &v), OK);
        EXPECT(EnterInit(c), OK);
        EXPECT(ExitInit(c), OK);
        EXPECT(DoStep(c, 0.0, 1e-3, 1), DISCARD);
        EXPECT(Terminate(c), OK);
        FreeInstance(c);
    }
    /* A model error at initialisation (perturb_mode beyond the modes), then reset. */
    {
        fmi2Component d = Instantiate("d", 1, guid, NULL, &callbacks, 0, 0);
        const fmi2ValueReference ivr[] = {VR_CHORDWISE, VR_SPANWISE, VR_MODES, VR_PERTURB};
        const fmi2Integer ival[] = {8, 10, 4, 9};
        EXPECT(SetInteger(d, ivr, 4, ival), OK);
        EXPECT(EnterInit(d), OK);
        EXPECT(ExitInit(d), ERROR);
        EXPECT(Reset(d), OK);
        FreeInstance(d);
    }

    EXPECT(Terminate(a), OK);
    EXPECT(Reset(a), OK);
    FreeInstance(a);
    FreeInstance(b);
    FreeInstance(NULL);
}

int main(int argc, char **argv) {
    void *lib;
    int rounds, r;
    if (argc < 3) {
        fprintf(stderr, "usage: %s LIBRARY.so GUID [ROUNDS]\n", argv[0]);
        return 2;
    }
    rounds = argc > 3 ? atoi(argv[3]) : 10;
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 2;
    }
    *(void **)&Instantiate = sym(lib, "fmi2Instantiate");
    *(void **)&FreeInstance = sym(lib, "fmi2FreeInstance");
    *(void **)&SetupExperiment = sym(lib, "fmi2SetupExperiment");
    *(void **)&EnterInit = sym(lib, "fmi2EnterInitializationMode");
    *(void **)&ExitInit = sym(lib, "fmi2ExitInitializationMode");
    *(void **)&Terminate = sym(lib, "fmi2Terminate");
    *(void **)&Reset = sym(lib, "fmi2Reset");
    *(void **)&SetReal = sym(lib, "fmi2SetReal");
    *(void **)&GetReal = sym(lib, "fmi2GetReal");
    *(void **)&SetInteger = sym(lib, "fmi2SetInteger");
    *(void **)&DoStep = sym(lib, "fmi2DoStep");
    *(void **)&GetFMUstate = sym(lib, "fmi2GetFMUstate");
    *(void **)&SetFMUstate = sym(lib, "fmi2SetFMUstate");
    *(void **)&FreeFMUstate = sym(lib, "fmi2FreeFMUstate");
    *(void **)&SerializedSize = sym(lib, "fmi2SerializedFMUstateSize");
    *(void **)&Serialize = sym(lib, "fmi2SerializeFMUstate");
    *(void **)&DeSerialize = sym(lib, "fmi2DeSerializeFMUstate");
    *(void **)&SetDebugLogging = sym(lib, "fmi2SetDebugLogging");
    for (r = 0; r < rounds; r++) one_round(argv[2], r);
    printf("memcheck harness: %d rounds, %ld log messages, %d failures\n", rounds, messages,
           failures);
    /* The library stays loaded (no dlclose), so that leak reports keep their symbols. */
    return failures == 0 ? 0 : 1;
}
