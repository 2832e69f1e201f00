/* The master's compiled step loop (see step_loop.py): steps first ... last
 * of a run over a flat plan the Python master built once. Every step:
 * fmi2DoStep of every FMU from t_k-1 over h, the algorithm's exchange
 * program (GET, TRANSFER, SEND, SET, DRIVE), the extra gets of recorded
 * variables, the row written into the recorder's table (every
 * record_every-th point and the last). A component of rate n steps from
 * every n-th point over n h (the last step shorter, ending at t_N), and its
 * gets and sets are made only at its points (its outputs held in between).
 * With a real-time factor the loop sleeps until each point's wall-clock
 * deadline and notes its slack and wake-up lateness. It returns at the
 * last step, after the step that exceeds the time budget, or at the first
 * failing status (worse than fmi2Warning) or non-finite connected value,
 * saying where in `failure`. It knows nothing of FMI headers: every
 * fmi2Get/Set<Type> has the signature of transfer_fn, fmi2Integer and
 * fmi2Boolean are C ints. An FMI 3.0 FMU (fmi3[i]) steps with fmi3DoStep
 * (do_step3_fn; its terminateSimulation or earlyReturn ends the loop as a
 * failing doStep, the master decides) and its transfers call
 * fmi3Get/Set<Type> (transfer3_fn) once per array, on a buffer of
 * fmi3Float64, fmi3Int32 or fmi3Boolean (a 1-byte C bool) values: a get
 * takes its elements from the arrays read, a set writes them into the
 * held arrays and sets those whole. */
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <time.h>
#ifdef __linux__
#include <sys/prctl.h>  /* the timer slack: how late the kernel may wake a sleep */
#endif

typedef int (*do_step_fn)(void *component, double t, double h, int no_set_prior);
typedef int (*transfer_fn)(void *component, const unsigned int *vr, size_t n, void *values);
typedef int (*do_step3_fn)(void *instance, double t, double h, bool no_set_prior,
                           bool *event_handling_needed, bool *terminate, bool *early_return,
                           double *last_successful_time);
typedef int (*transfer3_fn)(void *instance, const unsigned int *vr, size_t n_vr, void *values,
                            size_t n_values);

enum { ELEM_FLOAT64 = 0, ELEM_INT32 = 1, ELEM_BOOLEAN = 2 };

enum { OP_GET = 0, OP_TRANSFER = 1, OP_SEND = 2, OP_SET = 3, OP_DRIVE = 4 };
enum { RUN_DONE = 0, RUN_DO_STEP = 1, RUN_CALL = 2, RUN_NON_FINITE = 3, RUN_BUDGET = 4 };

typedef struct {
    transfer_fn func;
    void *component;
    const unsigned int *vr;
    size_t n;
    double *region;            /* its slice of the row */
    int *typed;                /* Integer/Boolean buffer; NULL for Real */
    const ptrdiff_t *sources;  /* row slots copied in by TRANSFER; NULL: none */
    int check;                 /* TRANSFER checks the values are finite */
    int owner;                 /* the FMU whose rate gates it; -1: none */
    int fmi3;                  /* an FMI 3.0 transfer: the fields below */
    int elem;                  /* ELEM_*: the type of `values` */
    void *values;              /* the arrays' values (a set's: the held ones) */
    const ptrdiff_t *place;    /* per row element, its position in values */
    size_t n_calls;            /* call i: count[i] value references from the sum of the
                                  counts before it, values from at[i], size[i] of them */
    const size_t *count;
    const size_t *at;
    const size_t *size;
} transfer_t;

typedef struct {
    int n_fmus;
    do_step_fn *do_step;
    void **components;
    transfer_t *transfers;
    int n_program;
    const int *program;        /* (opcode, transfer index) pairs */
    int n_driven;
    const int *driven;         /* transfer indices of the table-driven sets */
    double **drive_values;     /* per driven set: (last - first + 1) x n values */
    int n_extra;
    const int *extra;          /* transfer indices of the extra gets */
    double *row;
    int n_slots;
    const ptrdiff_t *slots;    /* row slots of the recorded columns */
    double *table;             /* the recorder's rows, n_slots + 1 wide */
    long base;                 /* row index of table's first row */
    const int *rates;          /* per FMU: it steps every rates[i]-th point */
    long n_steps;              /* N, the last point */
    long record_every;         /* a row every record_every-th point (and at N) */
    const unsigned char **drive_masks; /* per driven set: NULL (every point) or
                                          per window row, 1: set at that point */
    double rt_factor;          /* > 0: pace to the wall clock (1: real time) */
    double rt_origin;          /* wall clock (s) of t0 */
    double t0;                 /* the run's start time, s */
    double *slack;             /* per window row: deadline - time the step ended, s */
    double *wake;              /* per window row: time released - deadline, s */
    const int *fmi3;           /* per FMU: 1 for FMI 3.0 (fmi3DoStep) */
} plan_t;

typedef struct {
    long k;      /* the step that failed, or the next step to do */
    int index;   /* FMU (RUN_DO_STEP) or transfer (RUN_CALL, RUN_NON_FINITE) */
    int status;  /* the fmi2Status returned */
    long element;/* RUN_NON_FINITE: position of the value in the transfer */
    int terminate;  /* RUN_DO_STEP of FMI 3.0: terminateSimulation */
    int early;      /* RUN_DO_STEP of FMI 3.0: earlyReturn */
    double reached; /* RUN_DO_STEP of FMI 3.0: lastSuccessfulTime, s */
} failure_t;

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The loop's wall clock (s), for the master's pacing origin. */
double mgsta_now(void) { return now(); }

static void sleep_until(double deadline) {
    double left = deadline - now();
    while (left > 0) {
        struct timespec ts;
        ts.tv_sec = (time_t)left;
        ts.tv_nsec = (long)((left - (double)ts.tv_sec) * 1e9);
        nanosleep(&ts, NULL);
        left = deadline - now();
    }
}

/* Whether FMU i is at a point of its own at t_k. */
static int due(const plan_t *p, int i, long k) {
    return i < 0 || k % p->rates[i] == 0 || k == p->n_steps;
}

/* The FMI 3.0 calls of transfer `tr`, one per run of adjacent arrays; the
 * first failing status, else the worst. */
static int calls3(const transfer_t *tr) {
    size_t width = tr->elem == ELEM_FLOAT64 ? sizeof(double)
                   : tr->elem == ELEM_INT32 ? sizeof(int32_t) : sizeof(bool);
    int worst = 0;
    size_t first = 0;
    for (size_t i = 0; i < tr->n_calls; i++) {
        int status = ((transfer3_fn)tr->func)(tr->component, tr->vr + first, tr->count[i],
                                              (char *)tr->values + tr->at[i] * width, tr->size[i]);
        if (status > 1) return status;
        if (status > worst) worst = status;
        first += tr->count[i];
    }
    return worst;
}

/* Element c of an FMI 3.0 transfer's values as a double. */
static double value3(const transfer_t *tr, size_t c) {
    ptrdiff_t at = tr->place[c];
    if (tr->elem == ELEM_FLOAT64) return ((const double *)tr->values)[at];
    if (tr->elem == ELEM_INT32) return (double)((const int32_t *)tr->values)[at];
    return ((const bool *)tr->values)[at] ? 1.0 : 0.0;
}

/* Write element c of an FMI 3.0 transfer into its values from the row slice. */
static void store3(const transfer_t *tr, size_t c) {
    ptrdiff_t at = tr->place[c];
    double x = tr->region[c];
    if (tr->elem == ELEM_FLOAT64) ((double *)tr->values)[at] = x;
    else if (tr->elem == ELEM_INT32) ((int32_t *)tr->values)[at] = (int32_t)x;
    else ((bool *)tr->values)[at] = x != 0.0;
}

static int get(const transfer_t *tr) {
    if (tr->fmi3) {
        int status = calls3(tr);
        if (status <= 1)
            for (size_t c = 0; c < tr->n; c++) tr->region[c] = value3(tr, c);
        return status;
    }
    int status = tr->func(tr->component, tr->vr, tr->n, tr->typed ? (void *)tr->typed
                                                                   : (void *)tr->region);
    if (status <= 1 && tr->typed)
        for (size_t c = 0; c < tr->n; c++) tr->region[c] = (double)tr->typed[c];
    return status;
}

static int send(const transfer_t *tr) {
    if (tr->fmi3) {
        for (size_t c = 0; c < tr->n; c++) store3(tr, c);
        return calls3(tr);
    }
    if (tr->typed)
        for (size_t c = 0; c < tr->n; c++) tr->typed[c] = (int)tr->region[c];
    return tr->func(tr->component, tr->vr, tr->n, tr->typed ? (void *)tr->typed
                                                            : (void *)tr->region);
}

/* Copy the connected values in; the position of the first non-finite one
 * (if checked), else -1. */
static long transfer(const transfer_t *tr, const double *row) {
    for (size_t c = 0; c < tr->n; c++) tr->region[c] = row[tr->sources[c]];
    if (tr->check)
        for (size_t c = 0; c < tr->n; c++)
            if (!isfinite(tr->region[c])) return (long)c;
    return -1;
}

static int call_failed(failure_t *f, long k, int index, int status) {
    f->k = k; f->index = index; f->status = status;
    return RUN_CALL;
}

/* Set the table-driven inputs to their values at t_k (row j of the window). */
static int drive(const plan_t *p, long j, long k, failure_t *f) {
    for (int d = 0; d < p->n_driven; d++) {
        const transfer_t *tr = &p->transfers[p->driven[d]];
        memcpy(tr->region, p->drive_values[d] + j * (long)tr->n, tr->n * sizeof(double));
        if (p->drive_masks[d] && !p->drive_masks[d][j]) continue;
        int status = send(tr);
        if (status > 1) return call_failed(f, k, p->driven[d], status);
    }
    return RUN_DONE;
}

/* The exchange program after the step to t_k (row j of the window). */
static int exchange(const plan_t *p, long j, long k, failure_t *f) {
    for (int i = 0; i < p->n_program; i++) {
        int op = p->program[2 * i], index = p->program[2 * i + 1];
        int status = 0;
        if (op == OP_DRIVE) {
            int code = drive(p, j, k, f);
            if (code != RUN_DONE) return code;
            continue;
        }
        const transfer_t *tr = &p->transfers[index];
        if (!due(p, tr->owner, k)) continue;
        if (op == OP_TRANSFER || op == OP_SET) {
            long bad = transfer(tr, p->row);
            if (bad >= 0) {
                f->k = k; f->index = index; f->element = bad;
                return RUN_NON_FINITE;
            }
        }
        if (op == OP_GET) status = get(tr);
        else if (op == OP_SEND || op == OP_SET) status = send(tr);
        if (status > 1) return call_failed(f, k, index, status);
    }
    if (k % p->record_every && k != p->n_steps) return RUN_DONE;  /* no row at t_k */
    for (int e = 0; e < p->n_extra; e++) {
        if (!due(p, p->transfers[p->extra[e]].owner, k)) continue;
        int status = get(&p->transfers[p->extra[e]]);
        if (status > 1) return call_failed(f, k, p->extra[e], status);
    }
    return RUN_DONE;
}

static int run_steps(const plan_t *p, long first, long last, const double *times, double h,
                     double deadline, failure_t *f);

/* Steps first ... last; times[j] = t_(first - 1 + j), h the step (s);
 * budget: return after the step that ends later than this (s). */
int mgsta_run(const plan_t *p, long first, long last, const double *times, double h,
              double budget, failure_t *f) {
    double deadline = now() + budget;
#ifdef PR_SET_TIMERSLACK
    if (p->rt_factor > 0) {  /* paced: wake within 1 ns of a deadline, not 50 us */
        int slack = prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0);
        prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
        int code = run_steps(p, first, last, times, h, deadline, f);
        if (slack > 0) prctl(PR_SET_TIMERSLACK, (unsigned long)slack, 0, 0, 0);
        return code;
    }
#endif
    return run_steps(p, first, last, times, h, deadline, f);
}

/* The steps of mgsta_run, returning after the step that ends past `deadline`
 * (wall clock, s). */
static int run_steps(const plan_t *p, long first, long last, const double *times, double h,
                     double deadline, failure_t *f) {
    for (long k = first; k <= last; k++) {
        long j = k - first;
        for (int i = 0; i < p->n_fmus; i++) {
            long n = p->rates[i];
            if ((k - 1) % n) continue;
            if (n > p->n_steps - (k - 1)) n = p->n_steps - (k - 1);
            if (p->fmi3[i]) {
                bool event = false, terminate = false, early = false;
                double reached = times[j] + (double)n * h;
                int status = ((do_step3_fn)p->do_step[i])(p->components[i], times[j],
                                                          (double)n * h, true, &event,
                                                          &terminate, &early, &reached);
                if (status > 1 || terminate || early) {
                    f->k = k; f->index = i; f->status = status;
                    f->terminate = terminate; f->early = early; f->reached = reached;
                    return RUN_DO_STEP;
                }
                continue;
            }
            int status = p->do_step[i](p->components[i], times[j], (double)n * h, 1);
            if (status > 1) {
                f->k = k; f->index = i; f->status = status;
                return RUN_DO_STEP;
            }
        }
        int code = exchange(p, j, k, f);
        if (code != RUN_DONE) return code;
        if (k % p->record_every == 0 || k == p->n_steps) {
            long r = (k + p->record_every - 1) / p->record_every;
            double *line = p->table + (r - p->base) * (long)(p->n_slots + 1);
            line[0] = times[j + 1];
            for (int s = 0; s < p->n_slots; s++) line[s + 1] = p->row[p->slots[s]];
        }
        if (p->rt_factor > 0) {
            double point = p->rt_origin + (times[j + 1] - p->t0) / p->rt_factor;
            p->slack[j] = point - now();
            sleep_until(point);
            p->wake[j] = now() - point;
        }
        if (k < last && now() > deadline) {
            f->k = k + 1;
            return RUN_BUDGET;
        }
    }
    f->k = last + 1;
    return RUN_DONE;
}
