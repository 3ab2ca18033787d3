/* A minimal FMI 2.0 / FMI 3.0 Co-Simulation driver in plain C, for the Windows test
 * (scripts/test.d/70-windows.sh, docs/windows.md). The same file is compiled for Linux
 * (gcc, dlopen) and for Windows (x86_64-w64-mingw32-gcc, LoadLibrary), so both builds
 * of an FMU's library run the same call sequence and their outputs can be compared
 * byte for byte.
 *
 *   driver FMI LIB TOKEN H N ON OFF VR_IN VR_OUT[,VR_OUT...] [VR=VALUE ...]
 *
 * FMI 2 or 3; LIB the FMU's shared library; TOKEN its guid / instantiationToken.
 * Each VR=VALUE sets a Float64 (Real) variable after instantiation. Then N steps of
 * H seconds from t = 0 (tolerance not set: the FMU's default); before step i the input
 * VR_IN is set to 1 if ON <= i < OFF, else 0 (a pulse; e.g. the isometric twitch,
 * activation 1 from 0.1 s to 0.13 s, is H = 1e-3, ON = 100, OFF = 130). After
 * initialisation and after every step it prints t and the outputs VR_OUT, each %.17g
 * (enough digits to identify the double exactly). The FMU's log messages go to stderr
 * (through the variadic FMI 2 logger or the FMI 3 one). Exits 1 on any failed call.
 *
 * The FMI types are declared here from the standards' C headers (only what is called).
 */
#ifdef _WIN32
#define __USE_MINGW_ANSI_STDIO 1 /* C99 printf, not msvcrt's */
#include <fcntl.h>
#include <io.h>
#include <windows.h>
#else
#include <dlfcn.h>
#endif
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void *lib;

static void *load(const char *path) {
#ifdef _WIN32
    return (void *)LoadLibraryA(path);
#else
    return dlopen(path, RTLD_NOW | RTLD_LOCAL);
#endif
}

static void *sym(const char *name) {
#ifdef _WIN32
    void *f = (void *)GetProcAddress((HMODULE)lib, name);
#else
    void *f = dlsym(lib, name);
#endif
    if (!f) {
        fprintf(stderr, "driver: the library does not export %s\n", name);
        exit(1);
    }
    return f;
}

static void check(int status, const char *call) {
    if (status != 0) {
        fprintf(stderr, "driver: %s returned status %d\n", call, status);
        exit(1);
    }
}

/* ---- FMI 2.0 ---- */
typedef void (*fmi2Logger)(void *, const char *, int, const char *, const char *, ...);
typedef struct {
    fmi2Logger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, int);
    void *componentEnvironment;
} fmi2CallbackFunctions;

static void logger2(void *env, const char *name, int status, const char *category,
                 const char *message, ...) {
    va_list ap;
    (void)env;
    fprintf(stderr, "[%s] %d %s: ", name, status, category);
    va_start(ap, message);
    vfprintf(stderr, message, ap);
    va_end(ap);
    fputc('\n', stderr);
}

/* ---- FMI 3.0 ---- */
static void logger3(void *env, int status, const char *category, const char *message) {
    (void)env;
    fprintf(stderr, "[fmi3] %d %s: %s\n", status, category, message);
}

static int n_out;
static unsigned out_vr[64];

static void print_row(double t, const double *y) {
    int k;
    printf("%.17g", t);
    for (k = 0; k < n_out; k++) printf(" %.17g", y[k]);
    printf("\n");
}

/* The FMU's resources folder from the library's path (<fmu>/binaries/<platform>/<lib>):
   res_dir for FMI 3's resourcePath, res_uri (file:///...) for FMI 2's fmuResourceLocation.
   A muscle set reads its muscle table there. */
static char res_dir[4096], res_uri[4200];
static void resources_of(const char *lib) {
    int up, k, n;
    strncpy(res_dir, lib, sizeof res_dir - 16);
    res_dir[sizeof res_dir - 16] = 0;
    for (up = 0; up < 3; up++) {
        char *a = strrchr(res_dir, '/'), *b = strrchr(res_dir, '\\');
        char *p = a > b ? a : b;
        if (p) *p = 0;
    }
    strcat(res_dir, "/resources/");
    n = snprintf(res_uri, sizeof res_uri, "file://%s", res_dir[0] == '/' ? "" : "/");
    for (k = 0; res_dir[k] && n < (int)sizeof res_uri - 1; k++)
        res_uri[n++] = res_dir[k] == '\\' ? '/' : res_dir[k];
    res_uri[n] = 0;
}

/* Model Exchange: explicit Euler with step h on the FMU's states (at most 256). */
#define MAX_NX 256
static double xs[MAX_NX], dxs[MAX_NX];

/* The VR=VALUE arguments, set after instantiation. */
static int n_par;
static unsigned par_vr[64];
static double par_value[64];

typedef int (*Mode)(void *);
typedef void (*Free)(void *);
typedef int (*RealIO)(void *, const unsigned *, size_t, double *);
typedef int (*F64IO)(void *, const unsigned *, size_t, double *, size_t);

/* FMI 2, either interface: the parameters, the experiment (from 0, no tolerance, no stop
   time) and Initialization Mode. */
static void init2(void *c, RealIO set) {
    typedef int (*Setup)(void *, int, double, double, int, double);
    if (n_par) check(set(c, par_vr, (size_t)n_par, par_value), "fmi2SetReal (parameters)");
    check(((Setup)sym("fmi2SetupExperiment"))(c, 0, 0.0, 0.0, 0, 0.0),
          "fmi2SetupExperiment");
    check(((Mode)sym("fmi2EnterInitializationMode"))(c), "fmi2EnterInitializationMode");
    check(((Mode)sym("fmi2ExitInitializationMode"))(c), "fmi2ExitInitializationMode");
}

/* FMI 3, either interface: the parameters and Initialization Mode (from 0, no tolerance,
   no stop time). */
static void init3(void *c, F64IO set) {
    typedef int (*Enter)(void *, bool, double, double, bool, double);
    if (n_par)
        check(set(c, par_vr, (size_t)n_par, par_value, (size_t)n_par),
              "fmi3SetFloat64 (parameters)");
    check(((Enter)sym("fmi3EnterInitializationMode"))(c, false, 0.0, 0.0, false, 0.0),
          "fmi3EnterInitializationMode");
    check(((Mode)sym("fmi3ExitInitializationMode"))(c), "fmi3ExitInitializationMode");
}

/* Terminate and free instance c of FMI 2 or 3. */
static void finish(int fmi, void *c) {
    if (fmi == 2) {
        check(((Mode)sym("fmi2Terminate"))(c), "fmi2Terminate");
        ((Free)sym("fmi2FreeInstance"))(c);
    } else {
        check(((Mode)sym("fmi3Terminate"))(c), "fmi3Terminate");
        ((Free)sym("fmi3FreeInstance"))(c);
    }
}

int main(int argc, char **argv) {
    int fmi, n, on, off, i, k, me = 0;
    size_t nx = 0;
    double h, y[64];
    unsigned vr_in;
    const char *token;
    char *s;
    if (argc < 10) {
        fprintf(stderr,
                "usage: driver FMI LIB TOKEN H N ON OFF VR_IN VR_OUT[,VR_OUT...] [VR=VALUE ...]\n"
                "  FMI: 2 or 3 (Co-Simulation), 2me:NX or 3me (Model Exchange, explicit Euler)\n");
        return 2;
    }
    fmi = atoi(argv[1]);
    if (strncmp(argv[1] + 1, "me", 2) == 0) {
        me = 1;
        if (argv[1][3] == ':') nx = (size_t)strtoul(argv[1] + 4, NULL, 10);
    }
    token = argv[3];
    h = strtod(argv[4], NULL);
    n = atoi(argv[5]);
    on = atoi(argv[6]);
    off = atoi(argv[7]);
    vr_in = (unsigned)strtoul(argv[8], NULL, 10);
    for (s = argv[9]; *s && n_out < 64;) {
        out_vr[n_out++] = (unsigned)strtoul(s, &s, 10);
        if (*s == ',') s++;
    }
    n_par = 0;
    for (k = 10; k < argc && n_par < 64; k++) {
        char *eq = strchr(argv[k], '=');
        if (!eq) {
            fprintf(stderr, "driver: bad parameter %s (VR=VALUE)\n", argv[k]);
            return 2;
        }
        par_vr[n_par] = (unsigned)strtoul(argv[k], NULL, 10);
        par_value[n_par++] = strtod(eq + 1, NULL);
    }
#ifdef _WIN32
    /* "\n", not "\r\n": the outputs compare byte for byte with the Linux build's */
    _setmode(_fileno(stdout), _O_BINARY);
    _setmode(_fileno(stderr), _O_BINARY);
#endif
    resources_of(argv[2]);
    lib = load(argv[2]);
    if (!lib) {
#ifdef _WIN32
        fprintf(stderr, "driver: cannot load %s (error %lu)\n", argv[2], GetLastError());
#else
        fprintf(stderr, "driver: cannot load %s: %s\n", argv[2], dlerror());
#endif
        return 1;
    }

    if (fmi == 2 && me) {
        typedef void *(*Inst)(const char *, int, const char *, const char *,
                              const fmi2CallbackFunctions *, int, int);
        typedef int (*Vec)(void *, double *, size_t);
        typedef int (*Time)(void *, double);
        typedef int (*Done)(void *, int, int *, int *);
        typedef struct {
            int new_discrete_states_needed, terminate, nominals_changed, values_changed,
                next_event_time_defined;
            double next_event_time;
        } EventInfo;
        typedef int (*Discrete)(void *, EventInfo *);
        fmi2CallbackFunctions cb = {logger2, calloc, free, NULL, NULL};
        EventInfo info;
        RealIO set = (RealIO)sym("fmi2SetReal"), get = (RealIO)sym("fmi2GetReal");
        Vec get_x = (Vec)sym("fmi2GetContinuousStates"), get_dx = (Vec)sym("fmi2GetDerivatives");
        Vec set_x = (Vec)sym("fmi2SetContinuousStates");
        Time set_t = (Time)sym("fmi2SetTime");
        Done done = (Done)sym("fmi2CompletedIntegratorStep");
        void *c = ((Inst)sym("fmi2Instantiate"))("driver", 0 /* fmi2ModelExchange */, token,
                                                 res_uri, &cb, 0, 0);
        if (!c || nx == 0 || nx > MAX_NX) {
            fprintf(stderr, "driver: fmi2Instantiate (ME) returned NULL or bad NX\n");
            return 1;
        }
        init2(c, set);
        check(((Discrete)sym("fmi2NewDiscreteStates"))(c, &info), "fmi2NewDiscreteStates");
        check(((Mode)sym("fmi2EnterContinuousTimeMode"))(c), "fmi2EnterContinuousTimeMode");
        check(get_x(c, xs, nx), "fmi2GetContinuousStates");
        check(get(c, out_vr, (size_t)n_out, y), "fmi2GetReal");
        print_row(0.0, y);
        for (i = 0; i < n; i++) {
            double a = (i >= on && i < off) ? 1.0 : 0.0;
            int event = 0, stop = 0;
            size_t j;
            check(set(c, &vr_in, 1, &a), "fmi2SetReal (input)");
            check(set_t(c, i * h), "fmi2SetTime");
            check(get_dx(c, dxs, nx), "fmi2GetDerivatives");
            for (j = 0; j < nx; j++) xs[j] += h * dxs[j];
            check(set_t(c, (i + 1) * h), "fmi2SetTime");
            check(set_x(c, xs, nx), "fmi2SetContinuousStates");
            check(done(c, 1, &event, &stop), "fmi2CompletedIntegratorStep");
            check(get(c, out_vr, (size_t)n_out, y), "fmi2GetReal");
            print_row((i + 1) * h, y);
        }
        finish(2, c);
    } else if (fmi == 3 && me) {
        typedef void *(*Inst)(const char *, const char *, const char *, bool, bool, void *,
                              void (*)(void *, int, const char *, const char *));
        typedef int (*Vec)(void *, double *, size_t);
        typedef int (*Count)(void *, size_t *);
        typedef int (*Time)(void *, double);
        typedef int (*Done)(void *, bool, bool *, bool *);
        typedef int (*Discrete)(void *, bool *, bool *, bool *, bool *, bool *, double *);
        bool f1, f2, f3, f4, f5;
        double next;
        F64IO set = (F64IO)sym("fmi3SetFloat64"), get = (F64IO)sym("fmi3GetFloat64");
        Vec get_x = (Vec)sym("fmi3GetContinuousStates");
        Vec get_dx = (Vec)sym("fmi3GetContinuousStateDerivatives");
        Vec set_x = (Vec)sym("fmi3SetContinuousStates");
        Time set_t = (Time)sym("fmi3SetTime");
        Done done = (Done)sym("fmi3CompletedIntegratorStep");
        void *c = ((Inst)sym("fmi3InstantiateModelExchange"))(
            "driver", token, res_dir, false, false, NULL, logger3);
        if (!c) {
            fprintf(stderr, "driver: fmi3InstantiateModelExchange returned NULL\n");
            return 1;
        }
        check(((Count)sym("fmi3GetNumberOfContinuousStates"))(c, &nx),
              "fmi3GetNumberOfContinuousStates");
        if (nx == 0 || nx > MAX_NX) {
            fprintf(stderr, "driver: %lu continuous states\n", (unsigned long)nx);
            return 1;
        }
        init3(c, set);
        check(((Discrete)sym("fmi3UpdateDiscreteStates"))(c, &f1, &f2, &f3, &f4, &f5, &next),
              "fmi3UpdateDiscreteStates");
        check(((Mode)sym("fmi3EnterContinuousTimeMode"))(c), "fmi3EnterContinuousTimeMode");
        check(get_x(c, xs, nx), "fmi3GetContinuousStates");
        check(get(c, out_vr, (size_t)n_out, y, (size_t)n_out), "fmi3GetFloat64");
        print_row(0.0, y);
        for (i = 0; i < n; i++) {
            double a = (i >= on && i < off) ? 1.0 : 0.0;
            bool event = false, stop = false;
            size_t j;
            check(set(c, &vr_in, 1, &a, 1), "fmi3SetFloat64 (input)");
            check(set_t(c, i * h), "fmi3SetTime");
            check(get_dx(c, dxs, nx), "fmi3GetContinuousStateDerivatives");
            for (j = 0; j < nx; j++) xs[j] += h * dxs[j];
            check(set_t(c, (i + 1) * h), "fmi3SetTime");
            check(set_x(c, xs, nx), "fmi3SetContinuousStates");
            check(done(c, true, &event, &stop), "fmi3CompletedIntegratorStep");
            check(get(c, out_vr, (size_t)n_out, y, (size_t)n_out), "fmi3GetFloat64");
            print_row((i + 1) * h, y);
        }
        finish(3, c);
    } else if (fmi == 2) {
        typedef void *(*Inst)(const char *, int, const char *, const char *,
                              const fmi2CallbackFunctions *, int, int);
        typedef int (*Step)(void *, double, double, int);
        fmi2CallbackFunctions cb = {logger2, calloc, free, NULL, NULL};
        Inst inst = (Inst)sym("fmi2Instantiate");
        RealIO set = (RealIO)sym("fmi2SetReal"), get = (RealIO)sym("fmi2GetReal");
        Step step = (Step)sym("fmi2DoStep");
        void *c = inst("driver", 1 /* fmi2CoSimulation */, token, res_uri,
                       &cb, 0, 0);
        if (!c) {
            fprintf(stderr, "driver: fmi2Instantiate returned NULL\n");
            return 1;
        }
        init2(c, set);
        check(get(c, out_vr, (size_t)n_out, y), "fmi2GetReal");
        print_row(0.0, y);
        for (i = 0; i < n; i++) {
            double a = (i >= on && i < off) ? 1.0 : 0.0;
            check(set(c, &vr_in, 1, &a), "fmi2SetReal (input)");
            check(step(c, i * h, h, 1), "fmi2DoStep");
            check(get(c, out_vr, (size_t)n_out, y), "fmi2GetReal");
            print_row((i + 1) * h, y);
        }
        finish(2, c);
    } else if (fmi == 3) {
        typedef void *(*Inst)(const char *, const char *, const char *, bool, bool, bool, bool,
                              const unsigned *, size_t, void *,
                              void (*)(void *, int, const char *, const char *), void *);
        typedef int (*Step)(void *, double, double, bool, bool *, bool *, bool *, double *);
        Inst inst = (Inst)sym("fmi3InstantiateCoSimulation");
        F64IO set = (F64IO)sym("fmi3SetFloat64"), get = (F64IO)sym("fmi3GetFloat64");
        Step step = (Step)sym("fmi3DoStep");
        void *c = inst("driver", token, res_dir, false, false, false, false, NULL,
                       0, NULL, logger3, NULL);
        if (!c) {
            fprintf(stderr, "driver: fmi3InstantiateCoSimulation returned NULL\n");
            return 1;
        }
        init3(c, set);
        check(get(c, out_vr, (size_t)n_out, y, (size_t)n_out), "fmi3GetFloat64");
        print_row(0.0, y);
        for (i = 0; i < n; i++) {
            double a = (i >= on && i < off) ? 1.0 : 0.0, last = 0.0;
            bool event = false, terminate = false, early = false;
            check(set(c, &vr_in, 1, &a, 1), "fmi3SetFloat64 (input)");
            check(step(c, i * h, h, true, &event, &terminate, &early, &last), "fmi3DoStep");
            check(get(c, out_vr, (size_t)n_out, y, (size_t)n_out), "fmi3GetFloat64");
            print_row((i + 1) * h, y);
        }
        finish(3, c);
    } else {
        fprintf(stderr, "driver: FMI must be 2 or 3\n");
        return 2;
    }
    return 0;
}
