/* A closed loop of FMI 3.0 co-simulation FMUs in C, no Python in the
 * process: loop_host.c for FMI 3.0, with arrays.
 *
 *   loop3_host N H M DIR_1 ID_1 TOKEN_1 ... DIR_M ID_M TOKEN_M LINKS OUTPUTS
 *
 * loads the M FMUs extracted into the absolute folders DIR_j (their
 * binaries/PLATFORM/ID_j.EXT for the platform it is compiled for:
 * x86_64-linux, aarch64-linux, x86_64-windows), instantiates each for
 * co-simulation without event mode and initializes it at its start values,
 * and at each communication point t_k = k H, k = 0..N, copies the Float64
 * arrays along LINKS in their order ("a.vr:n>b.vr,...": the n values of
 * FMU a's variable vr into FMU b's vr; a, b 0-based FMU indices), prints
 * "t_k,y_1,...,y_m" of OUTPUTS ("a.vr:n,...", every value of each) and,
 * before t_N, steps every FMU from t_k by H in order. Any status other
 * than fmi3OK, a step that does not end at t_k + H or asks for an event:
 * exit 1.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#ifdef _WIN32
#include <windows.h>
#define FOLDER "x86_64-windows"
#define SUFFIX ".dll"
#define OPEN(path) ((void *)LoadLibraryA(path))
#define SYM(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#else
#include <dlfcn.h>
#ifdef __aarch64__
#define FOLDER "aarch64-linux"
#else
#define FOLDER "x86_64-linux"
#endif
#define SUFFIX ".so"
#define OPEN(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define SYM(lib, name) dlsym(lib, name)
#endif

#define MAX_FMUS 8
#define MAX_LINKS 128
#define MAX_VALUES 64

typedef struct {
    fmi3Instance c;
    fmi3GetFloat64TYPE *get;
    fmi3SetFloat64TYPE *set;
    fmi3DoStepTYPE *step;
} Slave;

typedef struct { int fmu; fmi3ValueReference vr; size_t n; } Port;

static void log_message(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                        fmi3String message) {
    fprintf(stderr, "%s [%s, %d]: %s\n", (const char *)env, category, (int)status, message);
}

static void *need(void *lib, const char *name) {
    void *f = SYM(lib, name);
    if (f == NULL) {
        fprintf(stderr, "no %s\n", name);
        exit(2);
    }
    return f;
}

static void ok(fmi3Status status, const char *what) {
    if (status != fmi3OK) {
        fprintf(stderr, "%s: status %d\n", what, (int)status);
        exit(1);
    }
}

/* "a.vr:n" at text into *port; returns the character after it. */
static char *port(char *text, Port *p) {
    char *rest;
    p->fmu = (int)strtol(text, &rest, 10);
    p->vr = (fmi3ValueReference)strtoul(rest + 1, &rest, 10);
    p->n = *rest == ':' ? (size_t)strtoul(rest + 1, &rest, 10) : 1;
    if (p->n < 1 || p->n > MAX_VALUES) {
        fprintf(stderr, "bad port %s\n", text);
        exit(2);
    }
    return rest;
}

static int ports(char *text, Port *from, Port *to, int max) {
    int n = 0;
    for (char *item = strtok(text, ","); item && n < max; item = strtok(NULL, ",")) {
        char *rest = port(item, &from[n]);
        if (to) port(rest + 1, &to[n]);
        n++;
    }
    return n;
}

int main(int argc, char **argv) {
    Slave slaves[MAX_FMUS];
    Port src[MAX_LINKS], dst[MAX_LINKS], shown[MAX_LINKS];
    double values[MAX_VALUES];
    if (argc < 4) return 2;
    long n = strtol(argv[1], NULL, 10);
    double h = strtod(argv[2], NULL);
    int m = atoi(argv[3]);
    if (m < 1 || m > MAX_FMUS || argc != 6 + 3 * m) {
        fprintf(stderr, "usage: %s N H M DIR ID TOKEN ... LINKS OUTPUTS\n", argv[0]);
        return 2;
    }
    for (int j = 0; j < m; j++) {
        char path[4096], resources[4096];
        const char *dir = argv[4 + 3 * j], *id = argv[5 + 3 * j], *token = argv[6 + 3 * j];
        snprintf(path, sizeof path, "%s/binaries/" FOLDER "/%s" SUFFIX, dir, id);
        snprintf(resources, sizeof resources, "%s/resources/", dir);
        void *lib = OPEN(path);
        if (lib == NULL) {
            fprintf(stderr, "cannot load %s\n", path);
            return 2;
        }
        fmi3InstantiateCoSimulationTYPE *instantiate =
            (fmi3InstantiateCoSimulationTYPE *)need(lib, "fmi3InstantiateCoSimulation");
        slaves[j].get = (fmi3GetFloat64TYPE *)need(lib, "fmi3GetFloat64");
        slaves[j].set = (fmi3SetFloat64TYPE *)need(lib, "fmi3SetFloat64");
        slaves[j].step = (fmi3DoStepTYPE *)need(lib, "fmi3DoStep");
        slaves[j].c = instantiate(id, token, resources, fmi3False, fmi3False, fmi3False, fmi3False,
                                  NULL, 0, (fmi3InstanceEnvironment)id, log_message, NULL);
        if (slaves[j].c == NULL) return 1;
        ok(((fmi3EnterInitializationModeTYPE *)need(lib, "fmi3EnterInitializationMode"))(
               slaves[j].c, fmi3False, 0.0, 0.0, fmi3False, 0.0), "enter initialization");
        ok(((fmi3ExitInitializationModeTYPE *)need(lib, "fmi3ExitInitializationMode"))(
               slaves[j].c), "exit initialization");
    }
    int links = ports(argv[4 + 3 * m], src, dst, MAX_LINKS);
    int outputs = ports(argv[5 + 3 * m], shown, NULL, MAX_LINKS);
    for (long k = 0; k <= n; k++) {
        double t = (double)k * h;
        for (int i = 0; i < links; i++) {
            ok(slaves[src[i].fmu].get(slaves[src[i].fmu].c, &src[i].vr, 1, values, src[i].n), "get");
            ok(slaves[dst[i].fmu].set(slaves[dst[i].fmu].c, &dst[i].vr, 1, values, src[i].n), "set");
        }
        printf("%.17g", t);
        for (int i = 0; i < outputs; i++) {
            ok(slaves[shown[i].fmu].get(slaves[shown[i].fmu].c, &shown[i].vr, 1, values,
                                        shown[i].n), "get");
            for (size_t e = 0; e < shown[i].n; e++) printf(",%.17g", values[e]);
        }
        putchar('\n');
        for (int j = 0; k < n && j < m; j++) {
            fmi3Boolean event, terminate, early;
            fmi3Float64 reached;
            ok(slaves[j].step(slaves[j].c, t, h, fmi3True, &event, &terminate, &early, &reached),
               "step");
            if (event || terminate || early || reached != t + h) {
                fprintf(stderr, "step from %g: event %d, terminate %d, early %d, reached %.17g\n",
                        t, event, terminate, early, reached);
                return 1;
            }
        }
    }
    return 0;
}
