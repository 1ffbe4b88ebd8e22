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
 * derivatives from Multirotor_derivative_<n> (rf_body.h) and Motors_outputs; the ground
 * contact is an event; the motor noise is Co-Simulation only.
 */
#include "MultirotorPlant_equations.h"
#include "MultirotorPlant_vars.h"
#include "rf_body.h"

#define N_STATES (RF_BODY + N_rotor_speeds)

/* the state layout the tables below and rf_body.h assume */
typedef char rf_layout_check[N_rotor_speeds == RF_MAX_ROTORS && VR_v == VR_x + 3 && VR_q == VR_x + 6 &&
                                     VR_w == VR_x + 10 && VR_rotor_speeds == VR_x + RF_BODY
                                 ? 1
                                 : -1];

typedef struct {
    rf_rng rng;
} plant_state;

static const rf_casadi substep[RF_MAX_ROTORS + 1] = {
    0, 0, 0, MultirotorPlant_substep_3, MultirotorPlant_substep_4, MultirotorPlant_substep_5,
    MultirotorPlant_substep_6, MultirotorPlant_substep_7, MultirotorPlant_substep_8};

static int check(rf_instance *inst) {
    const double *v = inst->v;
    if (rf_body_check(inst)) return RF_ERROR;
    if (rf_check_non_negative(inst, VR_motor_noise_std)) return RF_ERROR;
    if (inst->model_exchange && v[VR_motor_noise_std] != 0.0)
        return rf_violates(inst, "motor_noise_std", v[VR_motor_noise_std], RF_REAL,
                           "motor_noise_std = 0 in Model Exchange (the noise is a Co-Simulation step's)");
    return rf_check_each_finite(inst, VR_rotor_speeds0, N_rotor_speeds0, "rotor_speeds0");
}

static void start(rf_instance *inst) {
    double *v = inst->v;
    int i, n = (int)v[VR_num_rotors];
    rf_body_start(inst);
    for (i = 0; i < n; i++) v[VR_rotor_speeds + i] = v[VR_rotor_speeds0 + i];
    rf_rng_seed(&((plant_state *)inst->state)->rng, "Motors", (int64_t)v[VR_seed]);
}

/* the body, which reads the rotor speeds at t, then the motors */
static int step(rf_instance *inst, double t, double h) {
    plant_state *s = (plant_state *)inst->state;
    double *v = inst->v, noise[N_rotor_speeds] = {0}, speeds[N_rotor_speeds], w[RF_SZ_W + 1];
    double std = v[VR_motor_noise_std];
    int iw[RF_SZ_IW + 1], n = (int)v[VR_num_rotors], i;
    const double *arg[3] = {v, &h, noise};
    double *res[1] = {speeds};
    if (rf_body_step(inst, t, h, substep) >= RF_ERROR) return RF_ERROR;
    if (std > 0)
        for (i = 0; i < n; i++) noise[i] = rf_rng_normal(&s->rng, 0.0, std);
    Motors_step(arg, res, iw, w, 0);
    for (i = 0; i < n; i++) v[VR_rotor_speeds + i] = speeds[i];
    return RF_OK;
}

static void outputs(rf_instance *inst) {
    double *v = inst->v, rates[N_rotor_speeds], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i, n = (int)v[VR_num_rotors];
    const double *arg[1] = {v};
    double *res[1] = {rates};
    rf_body_outputs(inst);
    Motors_outputs(arg, res, iw, w, 0);
    for (i = 0; i < N_rotor_speeds; i++) v[VR_rotor_speeds_dot + i] = i < n ? rates[i] : 0.0;
    for (i = 0; i < N_rotor_speeds; i++) v[VR_der + RF_BODY + i] = v[VR_rotor_speeds_dot + i];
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
    1, rf_body_event_indicators, rf_body_event};
