/* MGSTAControllerNative: the MGSTA controller (mgsta_model.h) on the
 * generic co-simulation core (model_core.h). This file is the
 * model's part only: its hooks, on the variable table model_variables.h
 * generated from MGSTAController's modelDescription.xml.
 *
 *   inputs      q, dq (configuration [x, y, theta] in m, m, rad, and its
 *               rate), qd, dqd (desired ones)
 *   parameters  k1, k2, alpha, beta, b, p, Theta, Mn, kan, ran, ren, L, r
 *               (see MgstaParameters), v0 (initial v), discretization
 *               (1 explicit Euler, 2 implicit, 3 implicit-d), h (the
 *               sampling period the implicit law assumes, s), sample_steps
 *               (N >= 1, the controller's sample period in communication
 *               steps), structure (1 the paper's law (eq:GSTA), 2 the
 *               G0-normalised u = G0^-1 (-k1 phi1(s) + b v))
 *   outputs     nu (armature voltages, V), u (eq:GSTA), s (sliding
 *               variable), v (the integrator state of (eq:GSTA)),
 *               iterations (of the implicit scalar solve, 0 if explicit)
 *
 * nu, u and s are direct feedthrough of the inputs and v; v is the state,
 * v = v0 until the first step, then advanced by explicit Euler over each
 * communication step: v <- v + h (-k2 phi2(s)), (eq:GSTA) and (eq:ST2);
 * in the implicit modes by mgsta_implicit_step at the period h, which then
 * must equal the communication step, with the prediction p in extra[0..2]
 * and extra[3] = 1 once p exists (0 before the first step: p_0 = s_0).
 *
 * Sampled (sample_steps N > 1, issue 20 item 3): extra[4] is the phase
 * k mod N of communication point k (counted by the steps from the start;
 * 0 after a reset); at phase 0 (a sample) the outputs are computed as
 * above, and the doStep from there keeps nu, u, s, iterations in
 * extra[5..15] and advances v (and p) over T = N h in one step: v <- v +
 * T (-k2 phi2(s_j)), or the implicit step at h = T, which then needs
 * N h_c = h at every step. At other phases the outputs are the held ones
 * and v stays. N = 1 is the unsampled law above, with the same operations.
 *
 * Explicit mode with N h_c != h (issue 22 item 4; h is the sample period
 * in every mode, the implicit ones refuse such a step): the first such
 * doStep of an instance is a warning (fmi2Warning, fmi3Warning) with the warning logged
 * (model_step_warning, the same text as the pythonfmu twin's).
 *
 * Structure 2 (issue 21 item 4; mgsta.control_input) changes u only; v,
 * the sampling and the hold are those above. In the implicit modes it is
 * the implicit step with G0 replaced by I in the solve and u = G0^-1
 * (-k1 phi1(y) + b v_{k+1}) (implicit.implicit_step).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model_core.h"
#include "mgsta_model.h"

#define N_AXES 3  /* x, y, theta */
#define HAS_PREDICTION 3  /* extra[HAS_PREDICTION]: 1 once p (extra[0..2]) is set */
#define H_TOLERANCE 1e-9  /* relative: N x communication step = h in the implicit modes (mgsta.H_TOLERANCE) */
#define PHASE 4           /* extra[PHASE]: k mod N, 0 at a sample instant */
#define HELD 5            /* extra[HELD..HELD + 10]: the held nu[4], u[3], s[3], iterations */

/* The parameter values of values[] as the equations take them. */
static void parameters(const double *x, MgstaParameters *par) {
    par->k1 = x[VR_k1]; par->k2 = x[VR_k2]; par->alpha = x[VR_alpha]; par->beta = x[VR_beta];
    par->b = x[VR_b]; par->p = x[VR_p]; par->kan = x[VR_kan]; par->ran = x[VR_ran];
    par->ren = x[VR_ren]; par->L = x[VR_L]; par->r = x[VR_r];
    for (int i = 0; i < N_AXES; i++) {
        par->Theta[i] = x[VR_Theta + i];
        par->Mn[i] = x[VR_Mn + i];
    }
}

static int is_v0(ValueReference vr) { return vr >= VR_v0 && vr < VR_v0 + N_AXES; }

/* v0 is free; k1, k2, alpha, beta, b, Theta, Mn, kan, ran, ren, L, r must
 * be > 0, p in (0, 0.5]; every input finite. */
const char *model_check(const Variable *var, double value) {
    if (var->causality == CAUSALITY_PARAMETER) return mgsta_check_parameter(var->vector, value);
    return mgsta_check_input(value);
}

/* A restored state's integrator v (kept in the outputs v[1..3]) must be
 * finite: a non-finite v would make u and nu NaN from then on. */
const char *model_check_state(const ModelState *st) {
    static const char *const NOT_FINITE[N_AXES] = {"integrator state v[1] is not finite",
                                                   "integrator state v[2] is not finite",
                                                   "integrator state v[3] is not finite"};
    for (int i = 0; i < N_AXES; i++)
        if (!isfinite(st->values[VR_v + i])) return NOT_FINITE[i];
    if (st->extra[HAS_PREDICTION] != 0.0 && st->extra[HAS_PREDICTION] != 1.0)
        return "prediction flag extra[3] must be 0 or 1";
    double phase = st->extra[PHASE];
    if (!(phase >= 0.0 && phase < st->values[VR_sample_steps] && phase == floor(phase)))
        return "sampling phase extra[4] must be a whole number in [0, sample_steps - 1]";
    return NULL;  /* the core has checked that the prediction extra[0..2] is finite */
}

/* The integrator starts at v = v0. */
void model_reset(ModelState *st) {
    for (int i = 0; i < N_AXES; i++) st->values[VR_v + i] = st->values[VR_v0 + i];
}

/* Setting v0 (possible before ExitInitializationMode only) sets v. */
void model_value_set(ModelState *st, ValueReference vr) {
    if (is_v0(vr)) st->values[VR_v + (vr - VR_v0)] = st->values[vr];
}

/* The implicit step at the present inputs and state. */
static void implicit_step(const ModelState *st, const MgstaParameters *par, MgstaImplicitStep *step) {
    const double *x = st->values;
    const double *prediction = st->extra[HAS_PREDICTION] == 1.0 ? st->extra : NULL;
    mgsta_implicit_step(par, &x[VR_s], &x[VR_v], prediction, x[VR_q + 2], x[VR_h],
                        (int)x[VR_discretization], (int)x[VR_structure], step);
}

/* s = Theta (q - qd) + (dq - dqd), u of (eq:GSTA) or of the implicit step,
 * nu = E^+ u, iterations. */
void model_outputs(ModelState *st) {
    MgstaParameters par;
    MgstaOutputs out;
    double *x = st->values;
    if (st->extra[PHASE] != 0.0) {  /* between samples: the zero-order hold */
        memcpy(&x[VR_nu], &st->extra[HELD], 4 * sizeof(double));
        memcpy(&x[VR_u], &st->extra[HELD + 4], 3 * sizeof(double));
        memcpy(&x[VR_s], &st->extra[HELD + 7], 3 * sizeof(double));
        x[VR_iterations] = st->extra[HELD + 10];
        return;
    }
    parameters(x, &par);
    x[VR_iterations] = 0.0;
    if (x[VR_discretization] == MGSTA_EXPLICIT) {
        mgsta_outputs_structure(&par, &x[VR_q], &x[VR_dq], &x[VR_qd], &x[VR_dqd], &x[VR_v],
                                (int)x[VR_structure], &out);
        memcpy(&x[VR_s], out.s, sizeof out.s);
    } else {
        MgstaImplicitStep step;
        mgsta_sliding(&par, &x[VR_q], &x[VR_dq], &x[VR_qd], &x[VR_dqd], &x[VR_s]);
        implicit_step(st, &par, &step);
        memcpy(out.u, step.u, sizeof out.u);
        mgsta_voltages(&par, out.u, out.nu);
        x[VR_iterations] = step.iterations;
    }
    memcpy(&x[VR_nu], out.nu, sizeof out.nu);
    memcpy(&x[VR_u], out.u, sizeof out.u);
}

/* The implicit step at period h: v <- v_{k+1}, p <- p_{k+1}. */
static const char *implicit_advance(ModelState *st) {
    MgstaParameters par;
    MgstaImplicitStep step;
    double *x = st->values;
    parameters(x, &par);
    implicit_step(st, &par, &step);
    if (step.status != MGSTA_OK)
        return "implicit MGSTA step: no bracket for the scalar solve (Sym(G0) is not >= 0, "
               "|theta| >= pi/2?)";
    memcpy(&x[VR_v], step.v_next, sizeof step.v_next);
    memcpy(st->extra, step.p_next, sizeof step.p_next);
    st->extra[HAS_PREDICTION] = 1.0;
    return NULL;
}

/* Keep the outputs of the sample (phase 0) for the hold. */
static void hold_outputs(ModelState *st) {
    const double *x = st->values;
    memcpy(&st->extra[HELD], &x[VR_nu], 4 * sizeof(double));
    memcpy(&st->extra[HELD + 4], &x[VR_u], 3 * sizeof(double));
    memcpy(&st->extra[HELD + 7], &x[VR_s], 3 * sizeof(double));
    st->extra[HELD + 10] = x[VR_iterations];
}

/* At a sample (phase 0): explicit Euler over the sample period T = N h,
 * v <- v + T (-k2 phi2(s)), s at the sample; or the implicit step at h = T
 * (N h must equal h at every step). Between samples only the phase moves. */
const char *model_step(ModelState *st, double t, double h) {
    MgstaParameters par;
    double rate[N_AXES];
    double n = st->values[VR_sample_steps];
    double period = n * h;  /* mgsta.sample_period: N = 1 gives h exactly */
    int explicit_mode = st->values[VR_discretization] == MGSTA_EXPLICIT;
    (void)t;
    if (!explicit_mode && fabs(period - st->values[VR_h]) > H_TOLERANCE * st->values[VR_h])
        return "communicationStepSize times sample_steps differs from h, the sampling period "
               "the implicit discretization assumes";
    if (st->extra[PHASE] == 0.0) {
        if (explicit_mode) {
            parameters(st->values, &par);
            mgsta_integrator_rate(&par, &st->values[VR_s], rate);
            for (int i = 0; i < N_AXES; i++)
                st->values[VR_v + i] = st->values[VR_v + i] + period * rate[i];
        } else {
            const char *reason = implicit_advance(st);
            if (reason) return reason;
        }
        if (n > 1.0) hold_outputs(st);
    }
    st->extra[PHASE] = st->extra[PHASE] + 1.0 == n ? 0.0 : st->extra[PHASE] + 1.0;
    return NULL;
}

/* The explicit mode with N h_c != h (within H_TOLERANCE): the law runs at
 * the host's sample period N h_c, not at h. The text is the pythonfmu
 * twin's (MGSTAController.step_warning), printf's %g as Python's :g. */
int model_step_warning(const ModelState *st, double h, char *text, size_t size) {
    const double *x = st->values;
    double n = x[VR_sample_steps];
    double period = n * h;
    if (x[VR_discretization] != MGSTA_EXPLICIT || fabs(period - x[VR_h]) <= H_TOLERANCE * x[VR_h])
        return 0;
    snprintf(text, size, "communication step %g s times sample_steps %d is %g s, not h = %g s: "
             "the explicit law runs at the host's sample period; set the host's step to "
             "h / sample_steps = %g s (or h to the period)", h, (int)n, period, x[VR_h],
             x[VR_h] / n);
    return 1;
}
