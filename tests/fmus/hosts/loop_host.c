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

#include "fmi2Functions.h"
#include "loop_common.h"

#ifdef _WIN32
#define FOLDER "win64"
#elif defined(__aarch64__)
#define FOLDER "aarch64-linux"
#else
#define FOLDER "linux64"
#endif

typedef struct {
    fmi2Component c;
    fmi2GetRealTYPE *get;
    fmi2SetRealTYPE *set;
    fmi2DoStepTYPE *step;
} Slave;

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

static void ok(fmi2Status status, const char *what) {
    if (status != fmi2OK) {
        fprintf(stderr, "%s: status %d\n", what, (int)status);
        exit(1);
    }
}

int main(int argc, char **argv) {
    static fmi2CallbackFunctions callbacks = {log_message, calloc, free, NULL, NULL};
    Slave slaves[MAX_FMUS];
    static Loop loop;
    loop_arguments(argc, argv, &loop);
    for (int j = 0; j < loop.m; j++) {
        char resources[4096];
        const char *dir = argv[4 + 3 * j], *id = argv[5 + 3 * j], *guid = argv[6 + 3 * j];
        snprintf(resources, sizeof resources, "file://%s/resources", dir);
        void *lib = load(dir, FOLDER, id);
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
    for (long k = 0; k <= loop.n; k++) {
        double t = (double)k * loop.h, value;
        for (int i = 0; i < loop.links; i++) {
            const Port *a = &loop.src[i], *b = &loop.dst[i];
            ok(slaves[a->fmu].get(slaves[a->fmu].c, &a->vr, 1, &value), "get");
            ok(slaves[b->fmu].set(slaves[b->fmu].c, &b->vr, 1, &value), "set");
        }
        printf("%.17g", t);
        for (int i = 0; i < loop.outputs; i++) {
            const Port *a = &loop.shown[i];
            ok(slaves[a->fmu].get(slaves[a->fmu].c, &a->vr, 1, &value), "get");
            printf(",%.17g", value);
        }
        putchar('\n');
        for (int j = 0; k < loop.n && j < loop.m; j++)
            ok(slaves[j].step(slaves[j].c, t, loop.h, fmi2True), "step");
    }
    return 0;
}
