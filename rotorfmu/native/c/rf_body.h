/*
 * rf_body.h: the rigid body of rotorfmu.models.multirotor as the native Multirotor and
 * MultirotorPlant model files share it. Include it after <id>_equations.h and <id>_vars.h:
 * it reads the variables both tables have (the vehicle and drag blocks, tau_m, the speed
 * range, x0 .. w0, the state x, v, q, w contiguous, v_dot, w_dot, enable_ground,
 * ground_friction_beta, the derivatives der, landed and ground_indicator) and calls the
 * generated Multirotor_derivative_<n>, Multirotor_finish and Multirotor_level.
 *
 * A step: `substeps` RK4 sub-steps of the model's own sub-step function, the quaternion
 * renormalised, the ground reset (rf_ground.h). The derivatives: Multirotor_derivative_<n>
 * at the rotor speeds of the table (the Multirotor's inputs, the plant's states), zero for
 * a landed vehicle (Model Exchange).
 */
#ifndef RF_BODY_H
#define RF_BODY_H

#include <math.h>

#include "rf_ground.h"
#include "rf_rigid.h"
#include "rf_vehicle.h"

#define RF_BODY RF_RIGID /* x, v, q, w */

static const rf_casadi rf_body_derivative[RF_MAX_ROTORS + 1] = {
    0, 0, 0, Multirotor_derivative_3, Multirotor_derivative_4, Multirotor_derivative_5, Multirotor_derivative_6,
    Multirotor_derivative_7, Multirotor_derivative_8};

/* the checks of the body's parameters, in the twin's order */
static int rf_body_check(rf_instance *inst) {
    const double *v = inst->v, *q = &v[VR_q0];
    double beta;
    if (rf_check_vehicle(inst, VR_mass) || rf_check_drag(inst, VR_c_Dx)) return RF_ERROR;
    if (rf_check_positive(inst, VR_tau_m)) return RF_ERROR;
    if (rf_check_speed_range(inst, VR_rotor_speed_min, VR_rotor_speed_max)) return RF_ERROR;
    if (rf_check_finite(inst, VR_ground_friction_beta)) return RF_ERROR;
    beta = v[VR_ground_friction_beta];
    if (!(beta >= 0.0 && beta <= 1.0))
        return rf_violates(inst, "ground_friction_beta", beta, RF_REAL, "0 <= ground_friction_beta <= 1");
    if (rf_check_integer_between(inst, VR_substeps, 1, 10000)) return RF_ERROR;
    if (rf_check_each_finite(inst, VR_x0, N_x0, "x0") || rf_check_each_finite(inst, VR_v0, N_v0, "v0") ||
        rf_check_each_finite(inst, VR_q0, N_q0, "q0") || rf_check_each_finite(inst, VR_w0, N_w0, "w0"))
        return RF_ERROR;
    return rf_rigid_check_q0(inst, q);
}

/* the initial state: x0, v0, w0 and q0 normalised */
static void rf_body_start(rf_instance *inst) { rf_rigid_start(inst->v, VR_x0, VR_x); }

static void rf_body_level(const double q[4], double q_level[4]) {
    double w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1];
    const double *arg[1] = {q};
    double *res[1] = {q_level};
    Multirotor_level(arg, res, iw, w, 0);
}

/* one doStep of the body by substep[num_rotors] (arguments v, y, s0, dt); RF_ERROR if the state is not finite */
static int rf_body_step(rf_instance *inst, double t, double h, const rf_casadi substep[]) {
    double *v = inst->v, y[RF_BODY], y1[RF_BODY];
    int i;
    for (i = 0; i < RF_BODY; i++) y[i] = v[VR_x + i];
    rf_rigid_integrate(substep[(int)v[VR_num_rotors]], Multirotor_finish, v, y, y1, (int)v[VR_substeps], h);
    if (v[VR_enable_ground] != 0 && y1[2] <= RF_GROUND_HEIGHT) {
        double q_level[4];
        rf_body_level(&y1[6], q_level);
        rf_ground_put(y1, v[VR_ground_friction_beta], q_level);
    }
    for (i = 0; i < RF_BODY; i++) v[VR_x + i] = y1[i];
    return rf_rigid_finite(inst, y1, t);
}

/* y_dot: the 13 body derivatives, then the vertical acceleration without the ground's normal force */
static void rf_body_evaluate(rf_instance *inst, double y_dot[14]) {
    double w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1];
    const double *arg[1] = {inst->v};
    double *res[1] = {y_dot};
    rf_body_derivative[(int)inst->v[VR_num_rotors]](arg, res, iw, w, 0);
}

/* v_dot, w_dot, the body's derivatives der[0..12] and the ground's event indicator */
static void rf_body_outputs(rf_instance *inst) {
    double *v = inst->v, y_dot[14];
    int i, landed = v[VR_landed] != 0.0;
    rf_body_evaluate(inst, y_dot);
    if (landed) rf_ground_rest(&v[VR_x], v[VR_ground_friction_beta], y_dot);
    for (i = 0; i < 3; i++) {
        v[VR_v_dot + i] = y_dot[3 + i];
        v[VR_w_dot + i] = y_dot[10 + i];
    }
    for (i = 0; i < RF_BODY; i++) v[VR_der + i] = y_dot[i];
    v[VR_ground_indicator] = landed ? y_dot[13] : v[VR_x + 2] - RF_GROUND_HEIGHT;
}

static void rf_body_event_indicators(rf_instance *inst, double z[]) { z[0] = inst->v[VR_ground_indicator]; }

static int rf_body_event(rf_instance *inst) {
    double *v = inst->v;
    if (v[VR_enable_ground] == 0) return 0;
    return rf_ground_event(inst, &v[VR_x], &v[VR_landed], v[VR_ground_friction_beta], rf_body_evaluate,
                           rf_body_level);
}

#endif
