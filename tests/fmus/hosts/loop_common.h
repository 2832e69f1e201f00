/* What the C loop hosts of the tests share (loop_host.c for FMI 2.0,
 * loop3_host.c for FMI 3.0): loading a binary, the command line
 * "N H M DIR_1 ID_1 TOKEN_1 ... LINKS OUTPUTS" and its ports "a.vr" or
 * "a.vr:n" (FMU index a, value reference vr, n values: default 1). */
#ifndef LOOP_COMMON_H
#define LOOP_COMMON_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#define SUFFIX ".dll"
#define OPEN(path) ((void *)LoadLibraryA(path))
#define SYM(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#else
#include <dlfcn.h>
#define SUFFIX ".so"
#define OPEN(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define SYM(lib, name) dlsym(lib, name)
#endif

#define MAX_FMUS 8
#define MAX_LINKS 128
#define MAX_VALUES 64

typedef struct { int fmu; unsigned int vr; size_t n; } Port;

/* The function `name` of library `lib`; exit 2 without it. */
static void *need(void *lib, const char *name) {
    void *f = SYM(lib, name);
    if (f == NULL) {
        fprintf(stderr, "no %s\n", name);
        exit(2);
    }
    return f;
}

/* The binary DIR/binaries/FOLDER/ID.SUFFIX of an extracted FMU; exit 2 if
 * it does not load. */
static void *load(const char *dir, const char *folder, const char *id) {
    char path[4096];
    snprintf(path, sizeof path, "%s/binaries/%s/%s" SUFFIX, dir, folder, id);
    void *lib = OPEN(path);
    if (lib == NULL) {
        fprintf(stderr, "cannot load %s\n", path);
        exit(2);
    }
    return lib;
}

/* "a.vr[:n]" at text into *p; returns the character after it. */
static char *port(char *text, Port *p) {
    char *rest;
    p->fmu = (int)strtol(text, &rest, 10);
    p->vr = (unsigned int)strtoul(rest + 1, &rest, 10);
    p->n = *rest == ':' ? (size_t)strtoul(rest + 1, &rest, 10) : 1;
    if (p->n < 1 || p->n > MAX_VALUES) {
        fprintf(stderr, "bad port %s\n", text);
        exit(2);
    }
    return rest;
}

/* The comma-separated ports ("a.vr>b.vr" links when `to`) of text. */
static int ports(char *text, Port *from, Port *to, int max) {
    int n = 0;
    for (char *item = strtok(text, ","); item && n < max; item = strtok(NULL, ",")) {
        char *rest = port(item, &from[n]);
        if (to) port(rest + 1, &to[n]);
        n++;
    }
    return n;
}

/* The command line: N steps of H (s), M FMUs (their DIR ID TOKEN from
 * argv[4 + 3 j]), the links src[i] -> dst[i] and the printed ports. */
typedef struct {
    long n;
    double h;
    int m, links, outputs;
    Port src[MAX_LINKS], dst[MAX_LINKS], shown[MAX_LINKS];
} Loop;

/* The command line into *loop, its length checked (exit 2 with the usage). */
static void loop_arguments(int argc, char **argv, Loop *loop) {
    if (argc >= 4) {
        loop->n = strtol(argv[1], NULL, 10);
        loop->h = strtod(argv[2], NULL);
        loop->m = atoi(argv[3]);
    }
    if (argc < 4 || loop->m < 1 || loop->m > MAX_FMUS || argc != 6 + 3 * loop->m) {
        fprintf(stderr, "usage: %s N H M DIR ID TOKEN ... LINKS OUTPUTS\n", argv[0]);
        exit(2);
    }
    loop->links = ports(argv[4 + 3 * loop->m], loop->src, loop->dst, MAX_LINKS);
    loop->outputs = ports(argv[5 + 3 * loop->m], loop->shown, NULL, MAX_LINKS);
}

#endif
