/*
 * linear_controller_model.c: the native LinearController (twin: fmus/linear_controller_fmu.py).
 * The rotor commands are feedthrough outputs of the state inputs at the FMU's time
 * (LinearController_outputs); a step advances the controller state xc with the error
 * at the step's start (LinearController_advance). xc is the output controller_state and
 * the reference's time is the FMU's, so both are in the FMU state; there is no hidden state.
 */
#include <math.h>

#include "LinearController_equations.h"
#include "LinearController_vars.h"

#define RF_MAX_ROTORS N_u0

static int check_finite_block(rf_instance *inst, int first, int rows, int cols) {
    int i, j;
    for (i = 0; i < rows; i++)
        for (j = 0; j < cols; j++)
            if (rf_check_finite(inst, first + i * RF_MAX_STATES + j)) return RF_ERROR;
    return RF_OK;
}

static int check(rf_instance *inst) {
    const double *v = inst->v;
    int n = (int)v[VR_num_rotors], m = (int)v[VR_num_states], nc, j;
    if ((m != RF_RIGID && m != RF_RIGID + n) || m > RF_MAX_STATES)
        return rf_violates(inst, "num_states", v[VR_num_states], RF_INTEGER,
                           "num_states is %d or %d + num_rotors = %d (and at most %d)", RF_RIGID, RF_RIGID,
                           RF_RIGID + n, RF_MAX_STATES);
    if (rf_check_integer_between(inst, VR_num_controller_states, 0, RF_MAX_STATES)) return RF_ERROR;
    nc = (int)v[VR_num_controller_states];
    if (check_finite_block(inst, VR_K, n, m) || check_finite_block(inst, VR_Ad, nc, nc) ||
        check_finite_block(inst, VR_Bd, nc, m) || check_finite_block(inst, VR_Kc, n, nc))
        return RF_ERROR;
    for (j = 0; j < m; j++)
        if (rf_check_finite(inst, VR_s0 + j)) return RF_ERROR;
    for (j = 0; j < m; j++)
        if (rf_check_finite(inst, VR_s0_dot + j)) return RF_ERROR;
    for (j = 0; j < n; j++)
        if (rf_check_finite(inst, VR_u0 + j)) return RF_ERROR;
    if (!(isfinite(v[VR_sample_period]) && v[VR_sample_period] >= 0.0))
        return rf_violates(inst, "sample_period", v[VR_sample_period], RF_REAL, "sample_period is finite and >= 0");
    return RF_OK;
}

static int step(rf_instance *inst, double t, double h) {
    double period = inst->v[VR_sample_period], next[RF_MAX_STATES], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], nc = (int)inst->v[VR_num_controller_states], i;
    const double *arg[2] = {inst->v, &t};
    double *res[1] = {next};
    if (period > 0.0 && fabs(h - period) > 1e-9 * period) {
        char a[40], b[40], c[40];
        rf_repr(t, RF_REAL, a, sizeof a);
        rf_repr(period, RF_REAL, b, sizeof b);
        rf_repr(h, RF_REAL, c, sizeof c);
        rf_log(inst, RF_ERROR,
               "doStep at t = %s: ValueError: the controller state is designed for steps of sample_period = %s s, "
               "not %s s", a, b, c);
        return RF_ERROR;
    }
    if (nc == 0) return RF_OK;
    LinearController_advance(arg, res, iw, w, 0);
    for (i = 0; i < nc; i++) inst->v[VR_controller_state + i] = next[i];
    return RF_OK;
}

static void outputs(rf_instance *inst) {
    double out[RF_MAX_ROTORS], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], n = (int)inst->v[VR_num_rotors], i;
    const double *arg[2] = {inst->v, &inst->time};
    double *res[1] = {out};
    LinearController_outputs(arg, res, iw, w, 0);
    for (i = 0; i < n; i++) inst->v[VR_cmd_motor_speeds + i] = out[i];
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, 0,
    0, 0, 0,
    check, 0, step, outputs, 0, 0};
