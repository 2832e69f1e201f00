/* Logic3: Int32 and Boolean signals, the maths of logic.c: count = number
 * of steps done and odd = count is odd (no feedthrough); twice = 2 k and
 * negated = !flag (direct feedthrough); and the arrays pair = {count,
 * twice} (Int32[2]) and mask (Boolean[2] input) -> inverted = !mask
 * (Boolean[2], direct feedthrough of mask). */
#define NR 0
#define NI 5
#define NB 7
enum { K, COUNT, TWICE, PAIR };
enum { FLAG, ODD, NEGATED, MASK, INVERTED = 5 };
#define VARIABLES {{'i', 1, K, 1}, {'i', 2, COUNT, 1}, {'i', 3, TWICE, 1},\
                  {'b', 4, FLAG, 1}, {'b', 5, ODD, 1}, {'b', 6, NEGATED, 1},\
                  {'i', 7, PAIR, 2}, {'b', 8, MASK, 2}, {'b', 9, INVERTED, 2}}
#include "fmu3_core.h"

static void model_start(Model *m) { }
static void model_outputs(Model *m) {
    m->i[TWICE] = 2 * m->i[K];
    m->b[NEGATED] = !m->b[FLAG];
    m->i[PAIR] = m->i[COUNT];
    m->i[PAIR + 1] = m->i[TWICE];
    for (int e = 0; e < 2; e++) m->b[INVERTED + e] = !m->b[MASK + e];
}
static fmi3Status model_step(Model *m, double t, double h, Step *s) {
    m->i[COUNT] += 1;
    m->b[ODD] = m->i[COUNT] % 2;
    return fmi3OK;
}
static fmi3Status model_access(Model *m, const char *function) { return fmi3OK; }
