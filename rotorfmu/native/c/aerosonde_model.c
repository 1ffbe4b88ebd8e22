/*
 * aerosonde_model.c: the native Aerosonde (twin: fmus/aerosonde_fmu.py).
 *
 * doStep: the control inputs checked against their declared bounds, the rigid body's step
 * of rf_rigid.h (`substeps` RK4 sub-steps of the generated Aerosonde_substep with the
 * inputs held, the quaternion renormalised by Aerosonde_finish), the wind and gust of the
 * step kept (the hidden state) and the outputs computed (Aerosonde_outputs: Euler angles,
 * altitude, course, ground speed, the Wind FMU's position, the air data and the specific
 * force in the step's wind and gust). Model Exchange: states position, velocity, q, rates;
 * derivatives Aerosonde_derivative at the current inputs, the outputs (with the current
 * wind and gust) refreshed with them.
 */
#include <math.h>
#include "Aerosonde_equations.h"
#include "Aerosonde_vars.h"
#include "rf_rigid.h"

#define AEROSONDE_N RF_RIGID
#define AEROSONDE_OUTPUTS 15

typedef struct {
    double air[6]; /* the wind (NED) and the gust (body) of the last step */
} aerosonde_state;

/* the wind of the Wind FMU's frame in NED, then the gust */
static void air_of(const double *v, double air[6]) {
    int i;
    air[0] = v[VR_wind];
    air[1] = -v[VR_wind + 1];
    air[2] = -v[VR_wind + 2];
    for (i = 0; i < 3; i++) air[3 + i] = v[VR_gust + i];
}

static int check(rf_instance *inst) {
    const double *v = inst->v, *q = &v[VR_q0];
    if (!(v[VR_Jx] * v[VR_Jz] - v[VR_Jxz] * v[VR_Jxz] > 0))
        return rf_violates(inst, "Jxz", v[VR_Jxz], RF_REAL, "Jx Jz - Jxz^2 > 0");
    if (rf_check_each_finite(inst, VR_position0, N_position0, "position0") ||
        rf_check_each_finite(inst, VR_velocity0, N_velocity0, "velocity0") ||
        rf_check_each_finite(inst, VR_q0, N_q0, "q0") || rf_check_each_finite(inst, VR_rates0, N_rates0, "rates0"))
        return RF_ERROR;
    return rf_rigid_check_q0(inst, q);
}

static void write_outputs(rf_instance *inst, const double air[6]) {
    double out[AEROSONDE_OUTPUTS], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i;
    const double *arg[2] = {inst->v, air};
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
    for (i = 0; i < 3; i++) v[VR_specific_force + i] = out[12 + i];
}

static void start(rf_instance *inst) {
    aerosonde_state *s = (aerosonde_state *)inst->state;
    double *v = inst->v;
    rf_rigid_start(v, VR_position0, VR_position);
    air_of(v, s->air);
    write_outputs(inst, s->air);
}

static int step(rf_instance *inst, double t, double h) {
    aerosonde_state *s = (aerosonde_state *)inst->state;
    double *v = inst->v, y[AEROSONDE_N], y1[AEROSONDE_N];
    int vr, i;
    for (vr = VR_elevator; vr <= VR_throttle; vr++) {
        const rf_variable *var = &rf_variables[vr];
        double value = v[vr];
        if (!(value >= var->min && value <= var->max))
            return rf_violates(inst, var->name, value, RF_REAL, "%s", var->bound_text);
    }
    for (i = 0; i < AEROSONDE_N; i++) y[i] = v[VR_position + i];
    rf_rigid_integrate(Aerosonde_substep, Aerosonde_finish, v, y, y1, (int)v[VR_substeps], h);
    if (rf_rigid_finite(inst, y1, t)) return RF_ERROR;
    for (i = 0; i < AEROSONDE_N; i++) v[VR_position + i] = y1[i];
    air_of(v, s->air);
    write_outputs(inst, s->air);
    return RF_OK;
}

/* Model Exchange: the derivatives and, with them, the outputs in the current wind */
static void derivatives(rf_instance *inst) {
    double y_dot[AEROSONDE_N], w[RF_SZ_W + 1], air[6];
    int iw[RF_SZ_IW + 1], i;
    const double *arg[1] = {inst->v};
    double *res[1] = {y_dot};
    Aerosonde_derivative(arg, res, iw, w, 0);
    for (i = 0; i < AEROSONDE_N; i++) inst->v[VR_der + i] = y_dot[i];
    if (!inst->model_exchange) return; /* Co-Simulation: the outputs are the step's */
    air_of(inst->v, air);
    write_outputs(inst, air);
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
