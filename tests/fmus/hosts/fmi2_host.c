/* A minimal FMI 2.0 co-simulation host with no Python in the process.
 *
 *   fmi2_host DIR ID GUID N H OUTPUTS [[i]VR=VALUE ...]
 *
 * dlopens DIR/binaries/PLATFORM/ID.EXT of the FMU extracted into the
 * absolute folder DIR (ID its modelIdentifier; PLATFORM and EXT those of
 * the machine it is compiled for: linux64 .so, aarch64-linux .so, win64
 * .dll with LoadLibrary, so that it runs under Wine and qemu-user too),
 * instantiates it with GUID
 * and resources file://DIR/resources, sets each VR=VALUE (value reference = Real value;
 * iVR=VALUE an Integer) before initialization, and prints one CSV line per communication point
 * t_k = k H, k = 0..N: "t_k,y_1,...,y_m" with y the Real values of the
 * comma-separated value references OUTPUTS, read before stepping from t_k.
 * Any fmi2 status other than fmi2OK ends it with exit code 1.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define MAX_VARIABLES 256

#ifdef _WIN32
#include <windows.h>
#define PLATFORM "win64"
#define EXT "dll"
static HMODULE library;
static void *load(const char *path) { return library = LoadLibraryA(path); }
static void *find(const char *name) { return (void *)GetProcAddress(library, name); }
static const char *load_error(void) { return "LoadLibrary failed"; }
static void unload(void) { FreeLibrary(library); }
#else
#include <dlfcn.h>
#if defined(__aarch64__)
#define PLATFORM "aarch64-linux"
#else
#define PLATFORM "linux64"
#endif
#define EXT "so"
static void *library;
static void *load(const char *path) { return library = dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *find(const char *name) { return dlsym(library, name); }
static const char *load_error(void) { return dlerror(); }
static void unload(void) { dlclose(library); }
#endif

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list args;
    (void)env;
    fprintf(stderr, "[%s] %s (status %d): ", category, instance, (int)status);
    va_start(args, message);
    vfprintf(stderr, message, args);
    va_end(args);
    fputc('\n', stderr);
}

static void *symbol(const char *name) {
    void *f = find(name);
    if (!f) {
        fprintf(stderr, "missing %s: %s\n", name, load_error());
        exit(2);
    }
    return f;
}

#define CHECK(call)                                                   \
    do {                                                              \
        fmi2Status status_ = (call);                                  \
        if (status_ != fmi2OK) {                                      \
            fprintf(stderr, "%s returned status %d\n", #call, status_); \
            exit(1);                                                  \
        }                                                             \
    } while (0)

int main(int argc, char **argv) {
    fmi2ValueReference out[MAX_VARIABLES];
    fmi2Real y[MAX_VARIABLES];
    size_t n_out = 0;
    char *list, *item, binary[4096], resources[4096];
    if (argc < 7) {
        fprintf(stderr, "usage: %s DIR ID GUID N H OUTPUTS [[i]VR=VALUE ...]\n", argv[0]);
        return 2;
    }
    snprintf(binary, sizeof binary, "%s/binaries/" PLATFORM "/%s." EXT, argv[1], argv[2]);
    snprintf(resources, sizeof resources, "file://%s/resources", argv[1]);
    long n = strtol(argv[4], NULL, 10);
    double h = strtod(argv[5], NULL);
    list = argv[6];
    for (item = strtok(list, ","); item && n_out < MAX_VARIABLES; item = strtok(NULL, ","))
        out[n_out++] = (fmi2ValueReference)strtoul(item, NULL, 10);

    if (!load(binary)) {
        fprintf(stderr, "cannot load %s: %s\n", binary, load_error());
        return 2;
    }
    fmi2InstantiateTYPE *instantiate = (fmi2InstantiateTYPE *)symbol("fmi2Instantiate");
    fmi2SetupExperimentTYPE *setup = (fmi2SetupExperimentTYPE *)symbol("fmi2SetupExperiment");
    fmi2EnterInitializationModeTYPE *enter =
        (fmi2EnterInitializationModeTYPE *)symbol("fmi2EnterInitializationMode");
    fmi2ExitInitializationModeTYPE *leave =
        (fmi2ExitInitializationModeTYPE *)symbol("fmi2ExitInitializationMode");
    fmi2SetRealTYPE *set_real = (fmi2SetRealTYPE *)symbol("fmi2SetReal");
    fmi2GetRealTYPE *get_real = (fmi2GetRealTYPE *)symbol("fmi2GetReal");
    fmi2SetIntegerTYPE *set_integer = (fmi2SetIntegerTYPE *)symbol("fmi2SetInteger");
    fmi2DoStepTYPE *do_step = (fmi2DoStepTYPE *)symbol("fmi2DoStep");
    fmi2TerminateTYPE *terminate = (fmi2TerminateTYPE *)symbol("fmi2Terminate");
    fmi2FreeInstanceTYPE *free_instance = (fmi2FreeInstanceTYPE *)symbol("fmi2FreeInstance");

    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c = instantiate("host", fmi2CoSimulation, argv[3], resources, &callbacks, fmi2False,
                                  fmi2False);
    if (!c) {
        fprintf(stderr, "fmi2Instantiate failed\n");
        return 1;
    }
    CHECK(setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    for (int i = 7; i < argc; i++) {
        int integer = argv[i][0] == 'i';
        fmi2ValueReference vr = (fmi2ValueReference)strtoul(argv[i] + integer, &item, 10);
        fmi2Real value = strtod(item + 1, NULL);
        fmi2Integer whole = (fmi2Integer)strtol(item + 1, NULL, 10);
        if (integer)
            CHECK(set_integer(c, &vr, 1, &whole));
        else
            CHECK(set_real(c, &vr, 1, &value));
    }
    CHECK(enter(c));
    CHECK(leave(c));
    for (long k = 0; k <= n; k++) {
        double t = (double)k * h; /* t_k = k h, never summed */
        CHECK(get_real(c, out, n_out, y));
        printf("%.17g", t);
        for (size_t j = 0; j < n_out; j++) printf(",%.17g", y[j]);
        putchar('\n');
        if (k < n) CHECK(do_step(c, t, h, fmi2True));
    }
    CHECK(terminate(c));
    free_instance(c);
    unload();
    return 0;
}
