/*
 * multirotor_plant_model.c: the native MultirotorPlant, the Multirotor and its Motors in
 * one FMU (tables of fmus/multirotor_fmu.py and fmus/motors_fmu.py, joined by
 * rotorfmu/native/models/multirotor_plant.py).
 *
 * doStep: the body by `substeps` RK4 sub-steps of MultirotorPlant_substep_<n> (the rotor
 * speeds inside the step follow the exact lag to the held command), the quaternion
 * renormalised, the ground reset (rf_ground.h); then the rotor speeds by Motors_step (the
 * exact lag, the noise of stream "Motors", clipping), as the Motors and Multirotor pair
 * step under a master. Model Exchange: states x, v, q, w and the eight rotor speeds,
 * derivatives from Multirotor_derivative_<n> and Motors_outputs; the ground contact is an
 * event; the motor noise is Co-Simulation only.
 */
#include <math.h>

#include "MultirotorPlant_equations.h"
#include "MultirotorPlant_vars.h"
#include "rf_ground.h"
#include "rf_vehicle.h"

#define N_BODY 13
#define N_STATES (N_BODY + N_rotor_speeds)

/* the state layout the tables below and the sub-steps assume */
typedef char rf_layout_check[N_rotor_speeds == RF_MAX_ROTORS && VR_v == VR_x + 3 && VR_q == VR_x + 6 &&
                                     VR_w == VR_x + 10 && VR_rotor_speeds == VR_x + N_BODY
                                 ? 1
                                 : -1];

typedef int (*rf_casadi)(const double **, double **, int *, double *, int);

typedef struct {
    rf_rng rng;
} plant_state;

static const rf_casadi substep[RF_MAX_ROTORS + 1] = {
    0, 0, 0, MultirotorPlant_substep_3, MultirotorPlant_substep_4, MultirotorPlant_substep_5,
    MultirotorPlant_substep_6, MultirotorPlant_substep_7, MultirotorPlant_substep_8};
static const rf_casadi derivative[RF_MAX_ROTORS + 1] = {
    0, 0, 0, Multirotor_derivative_3, Multirotor_derivative_4, Multirotor_derivative_5, Multirotor_derivative_6,
    Multirotor_derivative_7, Multirotor_derivative_8};

static int check(rf_instance *inst) {
    const double *v = inst->v;
    if (rf_check_vehicle(inst, VR_mass) || rf_check_drag(inst, VR_c_Dx)) return RF_ERROR;
    if (rf_check_positive(inst, VR_tau_m)) return RF_ERROR;
    if (rf_check_speed_range(inst, VR_rotor_speed_min, VR_rotor_speed_max)) return RF_ERROR;
    if (rf_check_finite(inst, VR_ground_friction_beta)) return RF_ERROR;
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
    if (rf_check_non_negative(inst, VR_motor_noise_std)) return RF_ERROR;
    if (inst->model_exchange && v[VR_motor_noise_std] != 0.0)
        return rf_violates(inst, "motor_noise_std", v[VR_motor_noise_std], RF_REAL,
                           "motor_noise_std = 0 in Model Exchange (the noise is a Co-Simulation step's)");
    return rf_check_each_finite(inst, VR_rotor_speeds0, N_rotor_speeds0, "rotor_speeds0");
}

static void start(rf_instance *inst) {
    double *v = inst->v;
    const double *q0 = &v[VR_q0];
    double norm = sqrt(0.0 + q0[0] * q0[0] + q0[1] * q0[1] + q0[2] * q0[2] + q0[3] * q0[3]);
    int i, n = (int)v[VR_num_rotors];
    for (i = 0; i < 3; i++) {
        v[VR_x + i] = v[VR_x0 + i];
        v[VR_v + i] = v[VR_v0 + i];
        v[VR_w + i] = v[VR_w0 + i];
    }
    for (i = 0; i < 4; i++) v[VR_q + i] = q0[i] / norm;
    for (i = 0; i < n; i++) v[VR_rotor_speeds + i] = v[VR_rotor_speeds0 + i];
    rf_rng_seed(&((plant_state *)inst->state)->rng, "Motors", (int64_t)v[VR_seed]);
}

static void level(const double q[4], double q_level[4]) {
    double w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1];
    const double *arg[1] = {q};
    double *res[1] = {q_level};
    Multirotor_level(arg, res, iw, w, 0);
}

static int step(rf_instance *inst, double t, double h) {
    plant_state *s = (plant_state *)inst->state;
    double *v = inst->v, y[N_BODY], y1[N_BODY], s0, w[RF_SZ_W + 1];
    double noise[N_rotor_speeds] = {0}, speeds[N_rotor_speeds], std = v[VR_motor_noise_std];
    int iw[RF_SZ_IW + 1], n = (int)v[VR_num_rotors], substeps = (int)v[VR_substeps], k, i;
    const double *arg[4];
    double *res[1];
    double dt = h / substeps;
    for (i = 0; i < N_BODY; i++) y[i] = v[VR_x + i]; /* x, v, q, w are contiguous */
    arg[0] = v;
    arg[1] = y;
    arg[2] = &s0;
    arg[3] = &dt;
    res[0] = y1;
    for (k = 0; k < substeps; k++) {
        s0 = k * dt;
        substep[n](arg, res, iw, w, 0);
        for (i = 0; i < N_BODY; i++) y[i] = y1[i];
    }
    arg[0] = y;
    Multirotor_finish(arg, res, iw, w, 0);
    if (v[VR_enable_ground] != 0 && y1[2] <= RF_GROUND_HEIGHT) {
        double q_level[4];
        level(&y1[6], q_level);
        rf_ground_put(y1, v[VR_ground_friction_beta], q_level);
    }
    /* the motors after the body, which read the rotor speeds at t */
    if (std > 0)
        for (i = 0; i < n; i++) noise[i] = rf_rng_normal(&s->rng, 0.0, std);
    arg[0] = v;
    arg[1] = &h;
    arg[2] = noise;
    res[0] = speeds;
    Motors_step(arg, res, iw, w, 0);
    for (i = 0; i < N_BODY; i++) v[VR_x + i] = y1[i];
    for (i = 0; i < n; i++) v[VR_rotor_speeds + i] = speeds[i];
    for (i = 0; i < N_BODY; i++)
        if (!isfinite(y1[i])) {
            rf_log(inst, RF_ERROR, "doStep at t = %.17g: the state is no longer finite", t);
            return RF_ERROR;
        }
    return RF_OK;
}

static void evaluate(rf_instance *inst, double y_dot[14]) {
    double w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1];
    const double *arg[1] = {inst->v};
    double *res[1] = {y_dot};
    derivative[(int)inst->v[VR_num_rotors]](arg, res, iw, w, 0);
}

static void outputs(rf_instance *inst) {
    double *v = inst->v, y_dot[14], rates[N_rotor_speeds], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i, n = (int)v[VR_num_rotors], landed = v[VR_landed] != 0.0;
    const double *arg[1] = {v};
    double *res[1] = {rates};
    evaluate(inst, y_dot);
    if (landed) rf_ground_rest(&v[VR_x], v[VR_ground_friction_beta], y_dot);
    Motors_outputs(arg, res, iw, w, 0);
    for (i = 0; i < 3; i++) {
        v[VR_v_dot + i] = y_dot[3 + i];
        v[VR_w_dot + i] = y_dot[10 + i];
    }
    for (i = 0; i < N_rotor_speeds; i++) v[VR_rotor_speeds_dot + i] = i < n ? rates[i] : 0.0;
    for (i = 0; i < N_BODY; i++) v[VR_der + i] = y_dot[i];
    for (i = 0; i < N_rotor_speeds; i++) v[VR_der + N_BODY + i] = v[VR_rotor_speeds_dot + i];
    v[VR_ground_indicator] = landed ? y_dot[13] : v[VR_x + 2] - RF_GROUND_HEIGHT;
}

static void event_indicators(rf_instance *inst, double z[]) { z[0] = inst->v[VR_ground_indicator]; }

static int event(rf_instance *inst) {
    double *v = inst->v;
    if (v[VR_enable_ground] == 0) return 0;
    return rf_ground_event(inst, &v[VR_x], &v[VR_landed], v[VR_ground_friction_beta], evaluate, level);
}

static const int state_vrs[N_STATES] = {
    VR_x,     VR_x + 1,  VR_x + 2,  VR_x + 3,  VR_x + 4,  VR_x + 5,  VR_x + 6,
    VR_x + 7, VR_x + 8,  VR_x + 9,  VR_x + 10, VR_x + 11, VR_x + 12, VR_rotor_speeds,
    VR_rotor_speeds + 1, VR_rotor_speeds + 2, VR_rotor_speeds + 3, VR_rotor_speeds + 4, VR_rotor_speeds + 5,
    VR_rotor_speeds + 6, VR_rotor_speeds + 7};
static const int derivative_vrs[N_STATES] = {
    VR_der,      VR_der + 1,  VR_der + 2,  VR_der + 3,  VR_der + 4,  VR_der + 5,  VR_der + 6,
    VR_der + 7,  VR_der + 8,  VR_der + 9,  VR_der + 10, VR_der + 11, VR_der + 12, VR_der + 13,
    VR_der + 14, VR_der + 15, VR_der + 16, VR_der + 17, VR_der + 18, VR_der + 19, VR_der + 20};

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, sizeof(plant_state),
    N_STATES, state_vrs, derivative_vrs,
    check, start, step, outputs, 0, 0,
    1, event_indicators, event};
