/* MGSTAControllerNative: the MGSTA controller (mgsta_model.h) on the
 * generic FMI 2.0 co-simulation core (fmi2_core.h). This file is the
 * model's part only: its hooks, on the variable table model_variables.h
 * generated from MGSTAController's modelDescription.xml.
 *
 *   inputs      q, dq (configuration [x, y, theta] in m, m, rad, and its
 *               rate), qd, dqd (desired ones)
 *   parameters  k1, k2, alpha, beta, b, p, Theta, Mn, kan, ran, ren, L, r
 *               (see MgstaParameters), v0 (initial v), discretization
 *               (1 explicit Euler, 2 implicit, 3 implicit-d), h (the
 *               sampling period the implicit law assumes, s)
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
 */
#include <math.h>
#include <string.h>

#include "fmi2_core.h"
#include "mgsta_model.h"

#define N_AXES 3  /* x, y, theta */
#define HAS_PREDICTION 3  /* extra[HAS_PREDICTION]: 1 once p (extra[0..2]) is set */
#define H_TOLERANCE 1e-9  /* relative: communication step = h in the implicit modes */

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

static int is_v0(fmi2ValueReference vr) { return vr >= VR_v0 && vr < VR_v0 + N_AXES; }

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
    return NULL;  /* the core has checked that the prediction extra[0..2] is finite */
}

/* The integrator starts at v = v0. */
void model_reset(ModelState *st) {
    for (int i = 0; i < N_AXES; i++) st->values[VR_v + i] = st->values[VR_v0 + i];
}

/* Setting v0 (possible before fmi2ExitInitializationMode only) sets v. */
void model_value_set(ModelState *st, fmi2ValueReference vr) {
    if (is_v0(vr)) st->values[VR_v + (vr - VR_v0)] = st->values[vr];
}

/* The implicit step at the present inputs and state. */
static void implicit_step(const ModelState *st, const MgstaParameters *par, MgstaImplicitStep *step) {
    const double *x = st->values;
    const double *prediction = st->extra[HAS_PREDICTION] == 1.0 ? st->extra : NULL;
    mgsta_implicit_step(par, &x[VR_s], &x[VR_v], prediction, x[VR_q + 2], x[VR_h],
                        (int)x[VR_discretization], step);
}

/* s = Theta (q - qd) + (dq - dqd), u of (eq:GSTA) or of the implicit step,
 * nu = E^+ u, iterations. */
void model_outputs(ModelState *st) {
    MgstaParameters par;
    MgstaOutputs out;
    double *x = st->values;
    parameters(x, &par);
    x[VR_iterations] = 0.0;
    if (x[VR_discretization] == MGSTA_EXPLICIT) {
        mgsta_outputs(&par, &x[VR_q], &x[VR_dq], &x[VR_qd], &x[VR_dqd], &x[VR_v], &out);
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
static const char *implicit_advance(ModelState *st, double h) {
    MgstaParameters par;
    MgstaImplicitStep step;
    double *x = st->values;
    if (fabs(h - x[VR_h]) > H_TOLERANCE * x[VR_h])
        return "communicationStepSize differs from h, the sampling period the implicit "
               "discretization assumes";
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

/* Explicit Euler over [t, t + h]: v <- v + h (-k2 phi2(s)), s at t; or the
 * implicit step. */
const char *model_step(ModelState *st, double t, double h) {
    MgstaParameters par;
    double rate[N_AXES];
    (void)t;
    if (st->values[VR_discretization] != MGSTA_EXPLICIT) return implicit_advance(st, h);
    parameters(st->values, &par);
    mgsta_integrator_rate(&par, &st->values[VR_s], rate);
    for (int i = 0; i < N_AXES; i++) st->values[VR_v + i] = st->values[VR_v + i] + h * rate[i];
    return NULL;
}
