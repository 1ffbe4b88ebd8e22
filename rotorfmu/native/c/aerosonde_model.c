/*
 * aerosonde_model.c: the native Aerosonde (twin: fmus/aerosonde_fmu.py).
 *
 * doStep: the control inputs checked against their declared bounds, `substeps` RK4
 * sub-steps of the generated Aerosonde_substep with the inputs held, the quaternion
 * renormalised (Aerosonde_finish), the wind of the step kept (the hidden state) and the
 * outputs computed (Aerosonde_outputs: Euler angles, altitude, course, ground speed, the
 * Wind FMU's position and the air data in the step's wind). Model Exchange: states
 * position, velocity, q, rates; derivatives Aerosonde_derivative at the current inputs,
 * the outputs (with the current wind) refreshed with them.
 */
#include <math.h>
#include "Aerosonde_equations.h"
#include "Aerosonde_vars.h"

#define AEROSONDE_N 13
#define AEROSONDE_OUTPUTS 12

typedef struct {
    double air_wind[3]; /* the wind of the last step, NED */
} aerosonde_state;

static void ned(const double *wind, double out[3]) {
    out[0] = wind[0];
    out[1] = -wind[1];
    out[2] = -wind[2];
}

static int check(rf_instance *inst) {
    const double *v = inst->v, *q = &v[VR_q0];
    if (!(v[VR_Jx] * v[VR_Jz] - v[VR_Jxz] * v[VR_Jxz] > 0))
        return rf_violates(inst, "Jxz", v[VR_Jxz], RF_REAL, "Jx Jz - Jxz^2 > 0");
    if (rf_check_each_finite(inst, VR_position0, N_position0, "position0") ||
        rf_check_each_finite(inst, VR_velocity0, N_velocity0, "velocity0") ||
        rf_check_each_finite(inst, VR_q0, N_q0, "q0") || rf_check_each_finite(inst, VR_rates0, N_rates0, "rates0"))
        return RF_ERROR;
    if (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] == 0) {
        rf_log(inst, RF_ERROR, "q0 = [0.0, 0.0, 0.0, 0.0] violates q0 is a nonzero quaternion");
        return RF_ERROR;
    }
    return RF_OK;
}

static void write_outputs(rf_instance *inst, const double air_wind[3]) {
    double out[AEROSONDE_OUTPUTS], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i;
    const double *arg[2] = {inst->v, air_wind};
    double *res[1] = {out};
    double *v = inst->v;
    Aerosonde_outputs(arg, res, iw, w, 0);
    v[VR_phi] = out[0];
    v[VR_theta] = out[1];
    v[VR_psi] = out[2];
    v[VR_altitude] = out[3];
    v[VR_chi] = out[4];
    v[VR_Vg] = out[5];
    for (i = 0; i < 3; i++) v[VR_x + i] = out[6 + i];
    v[VR_Va] = out[9];
    v[VR_alpha] = out[10];
    v[VR_beta] = out[11];
}

static void start(rf_instance *inst) {
    aerosonde_state *s = (aerosonde_state *)inst->state;
    double *v = inst->v;
    const double *q0 = &v[VR_q0];
    double norm = sqrt(0.0 + q0[0] * q0[0] + q0[1] * q0[1] + q0[2] * q0[2] + q0[3] * q0[3]);
    int i;
    for (i = 0; i < 3; i++) {
        v[VR_position + i] = v[VR_position0 + i];
        v[VR_velocity + i] = v[VR_velocity0 + i];
        v[VR_rates + i] = v[VR_rates0 + i];
    }
    for (i = 0; i < 4; i++) v[VR_q + i] = q0[i] / norm;
    ned(&v[VR_wind], s->air_wind);
    write_outputs(inst, s->air_wind);
}

static int step(rf_instance *inst, double t, double h) {
    aerosonde_state *s = (aerosonde_state *)inst->state;
    double *v = inst->v, y[AEROSONDE_N], y1[AEROSONDE_N], w[RF_SZ_W + 1];
    double dt = h / v[VR_substeps];
    int iw[RF_SZ_IW + 1], vr, k, i, substeps = (int)v[VR_substeps];
    const double *arg[3];
    double *res[1];
    (void)t;
    for (vr = VR_elevator; vr <= VR_throttle; vr++) {
        const rf_variable *var = &rf_variables[vr];
        double value = v[vr];
        if (!(value >= var->min && value <= var->max))
            return rf_violates(inst, var->name, value, RF_REAL, "%s", var->bound_text);
    }
    for (i = 0; i < AEROSONDE_N; i++) y[i] = v[VR_position + i];
    arg[0] = v;
    arg[1] = y;
    arg[2] = &dt;
    res[0] = y1;
    for (k = 0; k < substeps; k++) {
        Aerosonde_substep(arg, res, iw, w, 0);
        for (i = 0; i < AEROSONDE_N; i++) y[i] = y1[i];
    }
    arg[0] = y;
    Aerosonde_finish(arg, res, iw, w, 0);
    for (i = 0; i < AEROSONDE_N; i++)
        if (!isfinite(y1[i])) {
            rf_log(inst, RF_ERROR, "doStep at t = %.17g: the state is no longer finite", t);
            return RF_ERROR;
        }
    for (i = 0; i < AEROSONDE_N; i++) v[VR_position + i] = y1[i];
    ned(&v[VR_wind], s->air_wind);
    write_outputs(inst, s->air_wind);
    return RF_OK;
}

/* Model Exchange: the derivatives and, with them, the outputs in the current wind */
static void derivatives(rf_instance *inst) {
    double y_dot[AEROSONDE_N], w[RF_SZ_W + 1], wind[3];
    int iw[RF_SZ_IW + 1], i;
    const double *arg[1] = {inst->v};
    double *res[1] = {y_dot};
    Aerosonde_derivative(arg, res, iw, w, 0);
    for (i = 0; i < AEROSONDE_N; i++) inst->v[VR_der + i] = y_dot[i];
    if (!inst->model_exchange) return; /* Co-Simulation: the outputs are the step's */
    ned(&inst->v[VR_wind], wind);
    write_outputs(inst, wind);
}

static const int state_vrs[AEROSONDE_N] = {
    VR_position, VR_position + 1, VR_position + 2, VR_velocity, VR_velocity + 1, VR_velocity + 2, VR_q,
    VR_q + 1,    VR_q + 2,        VR_q + 3,        VR_rates,    VR_rates + 1,    VR_rates + 2};
static const int derivative_vrs[AEROSONDE_N] = {VR_der,     VR_der + 1, VR_der + 2,  VR_der + 3,  VR_der + 4,
                                                VR_der + 5, VR_der + 6, VR_der + 7,  VR_der + 8,  VR_der + 9,
                                                VR_der + 10, VR_der + 11, VR_der + 12};

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, sizeof(aerosonde_state),
    AEROSONDE_N, state_vrs, derivative_vrs,
    check, start, step, 0, derivatives, 0};
