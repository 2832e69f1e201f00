/* A closed loop of FMI 2.0 co-simulation FMUs in C, no Python in the process.
 *
 *   loop_host N H M DIR_1 ID_1 GUID_1 ... DIR_M ID_M GUID_M LINKS OUTPUTS
 *
 * loads the M FMUs extracted into the absolute folders DIR_j (their
 * binaries/PLATFORM/ID_j.EXT for the platform it is compiled for: linux64,
 * aarch64-linux, win64), instantiates and initializes each with its start
 * values, and at each communication point t_k = k H, k = 0..N, copies the
 * Real outputs to the inputs along LINKS in their order ("a.vr>b.vr,...",
 * a and b 0-based FMU indices), prints "t_k,y_1,...,y_m" of OUTPUTS
 * ("a.vr,...") and, before t_N, steps every FMU from t_k by H in order.
 * Links into an FMU with direct feedthrough must come before its outputs
 * are read by later links. Any status other than fmi2OK: exit 1.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#ifdef _WIN32
#include <windows.h>
#define FOLDER "win64"
#define SUFFIX ".dll"
#define OPEN(path) ((void *)LoadLibraryA(path))
#define SYM(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#else
#include <dlfcn.h>
#ifdef __aarch64__
#define FOLDER "aarch64-linux"
#else
#define FOLDER "linux64"
#endif
#define SUFFIX ".so"
#define OPEN(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define SYM(lib, name) dlsym(lib, name)
#endif

#define MAX_FMUS 8
#define MAX_LINKS 128

typedef struct {
    fmi2Component c;
    fmi2GetRealTYPE *get;
    fmi2SetRealTYPE *set;
    fmi2DoStepTYPE *step;
} Slave;

typedef struct { int fmu; fmi2ValueReference vr; } Port;

static void log_message(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                        fmi2String category, fmi2String message, ...) {
    char text[2048];
    va_list ap;
    va_start(ap, message);
    vsnprintf(text, sizeof text, message, ap);
    va_end(ap);
    fprintf(stderr, "%s [%s, %d]: %s\n", name, category, (int)status, text);
    (void)env;
}

static void *need(void *lib, const char *name) {
    void *f = SYM(lib, name);
    if (f == NULL) {
        fprintf(stderr, "no %s\n", name);
        exit(2);
    }
    return f;
}

static void ok(fmi2Status status, const char *what) {
    if (status != fmi2OK) {
        fprintf(stderr, "%s: status %d\n", what, (int)status);
        exit(1);
    }
}

static int ports(char *text, Port *from, Port *to, int max) {
    int n = 0;
    for (char *item = strtok(text, ","); item && n < max; item = strtok(NULL, ",")) {
        char *rest;
        from[n].fmu = (int)strtol(item, &rest, 10);
        from[n].vr = (fmi2ValueReference)strtoul(rest + 1, &rest, 10);
        if (to) {
            to[n].fmu = (int)strtol(rest + 1, &rest, 10);
            to[n].vr = (fmi2ValueReference)strtoul(rest + 1, &rest, 10);
        }
        n++;
    }
    return n;
}

int main(int argc, char **argv) {
    static fmi2CallbackFunctions callbacks = {log_message, calloc, free, NULL, NULL};
    Slave slaves[MAX_FMUS];
    Port src[MAX_LINKS], dst[MAX_LINKS], shown[MAX_LINKS];
    if (argc < 4) return 2;
    long n = strtol(argv[1], NULL, 10);
    double h = strtod(argv[2], NULL);
    int m = atoi(argv[3]);
    if (m < 1 || m > MAX_FMUS || argc != 6 + 3 * m) {
        fprintf(stderr, "usage: %s N H M DIR ID GUID ... LINKS OUTPUTS\n", argv[0]);
        return 2;
    }
    for (int j = 0; j < m; j++) {
        char path[4096], resources[4096];
        const char *dir = argv[4 + 3 * j], *id = argv[5 + 3 * j], *guid = argv[6 + 3 * j];
        snprintf(path, sizeof path, "%s/binaries/" FOLDER "/%s" SUFFIX, dir, id);
        snprintf(resources, sizeof resources, "file://%s/resources", dir);
        void *lib = OPEN(path);
        if (lib == NULL) {
            fprintf(stderr, "cannot load %s\n", path);
            return 2;
        }
        fmi2InstantiateTYPE *instantiate = (fmi2InstantiateTYPE *)need(lib, "fmi2Instantiate");
        slaves[j].get = (fmi2GetRealTYPE *)need(lib, "fmi2GetReal");
        slaves[j].set = (fmi2SetRealTYPE *)need(lib, "fmi2SetReal");
        slaves[j].step = (fmi2DoStepTYPE *)need(lib, "fmi2DoStep");
        slaves[j].c = instantiate(id, fmi2CoSimulation, guid, resources, &callbacks, fmi2False,
                                  fmi2False);
        if (slaves[j].c == NULL) return 1;
        ok(((fmi2SetupExperimentTYPE *)need(lib, "fmi2SetupExperiment"))(
               slaves[j].c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "setup");
        ok(((fmi2EnterInitializationModeTYPE *)need(lib, "fmi2EnterInitializationMode"))(
               slaves[j].c), "enter initialization");
        ok(((fmi2ExitInitializationModeTYPE *)need(lib, "fmi2ExitInitializationMode"))(
               slaves[j].c), "exit initialization");
    }
    int links = ports(argv[4 + 3 * m], src, dst, MAX_LINKS);
    int outputs = ports(argv[5 + 3 * m], shown, NULL, MAX_LINKS);
    for (long k = 0; k <= n; k++) {
        double t = (double)k * h, value;
        for (int i = 0; i < links; i++) {
            ok(slaves[src[i].fmu].get(slaves[src[i].fmu].c, &src[i].vr, 1, &value), "get");
            ok(slaves[dst[i].fmu].set(slaves[dst[i].fmu].c, &dst[i].vr, 1, &value), "set");
        }
        printf("%.17g", t);
        for (int i = 0; i < outputs; i++) {
            ok(slaves[shown[i].fmu].get(slaves[shown[i].fmu].c, &shown[i].vr, 1, &value), "get");
            printf(",%.17g", value);
        }
        putchar('\n');
        for (int j = 0; k < n && j < m; j++) ok(slaves[j].step(slaves[j].c, t, h, fmi2True), "step");
    }
    return 0;
}
