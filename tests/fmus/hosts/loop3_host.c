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
#include "fmi3Functions.h"
#include "loop_common.h"

#ifdef _WIN32
#define FOLDER "x86_64-windows"
#elif defined(__aarch64__)
#define FOLDER "aarch64-linux"
#else
#define FOLDER "x86_64-linux"
#endif

typedef struct {
    fmi3Instance c;
    fmi3GetFloat64TYPE *get;
    fmi3SetFloat64TYPE *set;
    fmi3DoStepTYPE *step;
} Slave;

static void log_message(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                        fmi3String message) {
    fprintf(stderr, "%s [%s, %d]: %s\n", (const char *)env, category, (int)status, message);
}

static void ok(fmi3Status status, const char *what) {
    if (status != fmi3OK) {
        fprintf(stderr, "%s: status %d\n", what, (int)status);
        exit(1);
    }
}

int main(int argc, char **argv) {
    Slave slaves[MAX_FMUS];
    double values[MAX_VALUES];
    static Loop loop;
    loop_arguments(argc, argv, &loop);
    for (int j = 0; j < loop.m; j++) {
        char resources[4096];
        const char *dir = argv[4 + 3 * j], *id = argv[5 + 3 * j], *token = argv[6 + 3 * j];
        snprintf(resources, sizeof resources, "%s/resources/", dir);
        void *lib = load(dir, FOLDER, id);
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
    for (long k = 0; k <= loop.n; k++) {
        double t = (double)k * loop.h;
        for (int i = 0; i < loop.links; i++) {
            const Port *a = &loop.src[i], *b = &loop.dst[i];
            ok(slaves[a->fmu].get(slaves[a->fmu].c, &a->vr, 1, values, a->n), "get");
            ok(slaves[b->fmu].set(slaves[b->fmu].c, &b->vr, 1, values, a->n), "set");
        }
        printf("%.17g", t);
        for (int i = 0; i < loop.outputs; i++) {
            const Port *a = &loop.shown[i];
            ok(slaves[a->fmu].get(slaves[a->fmu].c, &a->vr, 1, values, a->n), "get");
            for (size_t e = 0; e < a->n; e++) printf(",%.17g", values[e]);
        }
        putchar('\n');
        for (int j = 0; k < loop.n && j < loop.m; j++) {
            fmi3Boolean event, terminate, early;
            fmi3Float64 reached;
            ok(slaves[j].step(slaves[j].c, t, loop.h, fmi3True, &event, &terminate, &early, &reached),
               "step");
            if (event || terminate || early || reached != t + loop.h) {
                fprintf(stderr, "step from %g: event %d, terminate %d, early %d, reached %.17g\n",
                        t, event, terminate, early, reached);
                return 1;
            }
        }
    }
    return 0;
}
