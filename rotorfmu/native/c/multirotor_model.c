/*
 * multirotor_model.c: the native Multirotor (twin: fmus/multirotor_fmu.py).
 *
 * doStep: `substeps` RK4 sub-steps of the generated Multirotor_substep_<n> (the rotor
 * speed inside the step per rotor_coupling), then the quaternion renormalised, as
 * rotorfmu.models.multirotor.step. Outputs v_dot, w_dot and, for Model Exchange, the
 * derivatives of the states x, v, q, w come from Multirotor_derivative_<n> at the
 * rotor speed inputs. Ground contact (enable_ground, rf_ground.h): the normal force is in
 * the generated derivatives; after a step that ends at z <= 0.001 m the vehicle is put on
 * the ground as rotorfmu.models.multirotor.ground_contact (level at its heading by
 * Multirotor_level). In Model Exchange the contact is an event (the indicator
 * ground_indicator, the discrete state landed).
 */
#include <math.h>

#include "Multirotor_equations.h"
#include "Multirotor_vars.h"
#include "rf_ground.h"
#include "rf_vehicle.h"

typedef int (*rf_casadi)(const double **, double **, int *, double *, int);

static const rf_casadi substep[RF_MAX_ROTORS + 1] = {
    0, 0, 0, Multirotor_substep_3, Multirotor_substep_4, Multirotor_substep_5, Multirotor_substep_6,
    Multirotor_substep_7, Multirotor_substep_8};
static const rf_casadi derivative[RF_MAX_ROTORS + 1] = {
    0, 0, 0, Multirotor_derivative_3, Multirotor_derivative_4, Multirotor_derivative_5, Multirotor_derivative_6,
    Multirotor_derivative_7, Multirotor_derivative_8};

static int check(rf_instance *inst) {
    const double *v = inst->v;
    double beta;
    if (rf_check_vehicle(inst, VR_mass) || rf_check_drag(inst, VR_c_Dx)) return RF_ERROR;
    if (rf_check_positive(inst, VR_tau_m)) return RF_ERROR;
    if (rf_check_speed_range(inst, VR_rotor_speed_min, VR_rotor_speed_max)) return RF_ERROR;
    if (rf_check_finite(inst, VR_ground_friction_beta)) return RF_ERROR;
    beta = v[VR_ground_friction_beta];
    if (!(beta >= 0.0 && beta <= 1.0))
        return rf_violates(inst, "ground_friction_beta", beta, RF_REAL, "0 <= ground_friction_beta <= 1");
    if (rf_check_integer_between(inst, VR_substeps, 1, 10000)) return RF_ERROR;
    if (rf_check_integer_between(inst, VR_rotor_coupling, 0, 2)) return RF_ERROR;
    if (rf_check_each_finite(inst, VR_x0, N_x0, "x0") || rf_check_each_finite(inst, VR_v0, N_v0, "v0") ||
        rf_check_each_finite(inst, VR_q0, N_q0, "q0") || rf_check_each_finite(inst, VR_w0, N_w0, "w0"))
        return RF_ERROR;
    {
        const double *q = &v[VR_q0];
        if (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] == 0) {
            rf_log(inst, RF_ERROR, "q0 = [0.0, 0.0, 0.0, 0.0] violates q0 is a nonzero quaternion");
            return RF_ERROR;
        }
    }
    return RF_OK;
}

static void start(rf_instance *inst) {
    double *v = inst->v;
    const double *q0 = &v[VR_q0];
    double norm = sqrt(0.0 + q0[0] * q0[0] + q0[1] * q0[1] + q0[2] * q0[2] + q0[3] * q0[3]);
    int i;
    for (i = 0; i < 3; i++) {
        v[VR_x + i] = v[VR_x0 + i];
        v[VR_v + i] = v[VR_v0 + i];
        v[VR_w + i] = v[VR_w0 + i];
    }
    for (i = 0; i < 4; i++) v[VR_q + i] = q0[i] / norm;
}

static void level(const double q[4], double q_level[4]) {
    double w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1];
    const double *arg[1] = {q};
    double *res[1] = {q_level};
    Multirotor_level(arg, res, iw, w, 0);
}

static int landed(const rf_instance *inst) {
#ifdef VR_landed
    return inst->v[VR_landed] != 0.0;
#else
    (void)inst;
    return 0;
#endif
}

static int step(rf_instance *inst, double t, double h) {
    double *v = inst->v, y[13], y1[13], s0, w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], n = (int)v[VR_num_rotors], substeps = (int)v[VR_substeps], k, i;
    const double *arg[4];
    double *res[1];
    double dt = h / substeps;
    (void)t;
    for (i = 0; i < 13; i++) y[i] = v[VR_x + i]; /* x, v, q, w are contiguous */
    arg[0] = v;
    arg[1] = y;
    arg[2] = &s0;
    arg[3] = &dt;
    res[0] = y1;
    for (k = 0; k < substeps; k++) {
        s0 = k * dt;
        substep[n](arg, res, iw, w, 0);
        for (i = 0; i < 13; i++) y[i] = y1[i];
    }
    arg[0] = y;
    Multirotor_finish(arg, res, iw, w, 0);
    if (v[VR_enable_ground] != 0 && y1[2] <= RF_GROUND_HEIGHT) {
        double q_level[4];
        level(&y1[6], q_level);
        rf_ground_put(y1, v[VR_ground_friction_beta], q_level);
    }
    for (i = 0; i < 13; i++) v[VR_x + i] = y1[i];
    for (i = 0; i < 13; i++)
        if (!isfinite(y1[i])) {
            rf_log(inst, RF_ERROR, "doStep at t = %.17g: the state is no longer finite", t);
            return RF_ERROR;
        }
    return RF_OK;
}

/* y_dot: the 13 body derivatives, then the vertical acceleration without the ground's normal force */
static void evaluate(rf_instance *inst, double y_dot[14]) {
    double w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1];
    const double *arg[1] = {inst->v};
    double *res[1] = {y_dot};
    derivative[(int)inst->v[VR_num_rotors]](arg, res, iw, w, 0);
}

static void outputs(rf_instance *inst) {
    double *v = inst->v, y_dot[14];
    int i;
    evaluate(inst, y_dot);
    if (landed(inst)) rf_ground_rest(&v[VR_x], v[VR_ground_friction_beta], y_dot);
    for (i = 0; i < 3; i++) {
        v[VR_v_dot + i] = y_dot[3 + i];
        v[VR_w_dot + i] = y_dot[10 + i];
    }
#ifdef VR_der
    for (i = 0; i < 13; i++) v[VR_der + i] = y_dot[i];
#endif
#ifdef VR_ground_indicator
    v[VR_ground_indicator] = landed(inst) ? y_dot[13] : v[VR_x + 2] - RF_GROUND_HEIGHT;
#endif
}

#ifdef VR_ground_indicator
static void event_indicators(rf_instance *inst, double z[]) { z[0] = inst->v[VR_ground_indicator]; }

static int event(rf_instance *inst) {
    double *v = inst->v;
    if (v[VR_enable_ground] == 0) return 0;
    return rf_ground_event(inst, &v[VR_x], &v[VR_landed], v[VR_ground_friction_beta], evaluate, level);
}
#define N_EVENT_INDICATORS 1
#else
#define event_indicators 0
#define event 0
#define N_EVENT_INDICATORS 0
#endif

#ifdef VR_der
static const int state_vrs[13] = {VR_x, VR_x + 1, VR_x + 2, VR_v, VR_v + 1, VR_v + 2, VR_q, VR_q + 1,
                                  VR_q + 2, VR_q + 3, VR_w, VR_w + 1, VR_w + 2};
static const int derivative_vrs[13] = {VR_der, VR_der + 1, VR_der + 2, VR_der + 3, VR_der + 4,
                                       VR_der + 5, VR_der + 6, VR_der + 7, VR_der + 8, VR_der + 9,
                                       VR_der + 10, VR_der + 11, VR_der + 12};
#define N_STATES 13
#else
#define state_vrs 0
#define derivative_vrs 0
#define N_STATES 0
#endif

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, 0,
    N_STATES, state_vrs, derivative_vrs,
    check, start, step, outputs, 0, 0,
    N_EVENT_INDICATORS, event_indicators, event};
