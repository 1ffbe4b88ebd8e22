/*
 * motors_model.c: the native Motors (twin: fmus/motors_fmu.py).
 *
 * doStep: per active rotor the exact first-order response to the clipped command,
 * plus N(0, motor_noise_std) from the seeded generator (rf_rng, stream "Motors"),
 * then clipping (Motors_step). Output rotor_speeds_dot = (clip(cmd) - w) / tau_m
 * (Motors_outputs). The generator's state is the hidden state.
 */
#include "Motors_equations.h"
#include "Motors_vars.h"

typedef struct {
    rf_rng rng;
} motors_state;

static int check(rf_instance *inst) {
    if (rf_check_integer_between(inst, VR_num_rotors, 3, N_rotor_speeds)) return RF_ERROR;
    if (rf_check_positive(inst, VR_tau_m)) return RF_ERROR;
    if (rf_check_non_negative(inst, VR_rotor_speed_min) || rf_check_finite(inst, VR_rotor_speed_max)) return RF_ERROR;
    if (inst->v[VR_rotor_speed_max] <= inst->v[VR_rotor_speed_min]) {
        char text[64];
        rf_repr(inst->v[VR_rotor_speed_min], RF_REAL, text, sizeof text);
        return rf_violates(inst, "rotor_speed_max", inst->v[VR_rotor_speed_max], RF_REAL,
                           "rotor_speed_max > rotor_speed_min = %s", text);
    }
    if (rf_check_non_negative(inst, VR_motor_noise_std)) return RF_ERROR;
    return rf_check_each_finite(inst, VR_rotor_speeds0, N_rotor_speeds0, "rotor_speeds0");
}

static void start(rf_instance *inst) {
    motors_state *s = (motors_state *)inst->state;
    int i, n = (int)inst->v[VR_num_rotors];
    for (i = 0; i < n; i++) inst->v[VR_rotor_speeds + i] = inst->v[VR_rotor_speeds0 + i];
    rf_rng_seed(&s->rng, "Motors", (int64_t)inst->v[VR_seed]);
}

static int step(rf_instance *inst, double t, double h) {
    motors_state *s = (motors_state *)inst->state;
    double noise[N_rotor_speeds] = {0}, speeds[N_rotor_speeds], w[RF_SZ_W + 1];
    double std = inst->v[VR_motor_noise_std];
    int iw[RF_SZ_IW + 1], i, n = (int)inst->v[VR_num_rotors];
    const double *arg[3];
    double *res[1];
    (void)t;
    if (std > 0)
        for (i = 0; i < n; i++) noise[i] = rf_rng_normal(&s->rng, 0.0, std);
    arg[0] = inst->v;
    arg[1] = &h;
    arg[2] = noise;
    res[0] = speeds;
    Motors_step(arg, res, iw, w, 0);
    for (i = 0; i < n; i++) inst->v[VR_rotor_speeds + i] = speeds[i];
    return RF_OK;
}

static void outputs(rf_instance *inst) {
    double speeds_dot[N_rotor_speeds_dot], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i, n = (int)inst->v[VR_num_rotors];
    const double *arg[1] = {inst->v};
    double *res[1] = {speeds_dot};
    Motors_outputs(arg, res, iw, w, 0);
    for (i = 0; i < n; i++) inst->v[VR_rotor_speeds_dot + i] = speeds_dot[i];
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, sizeof(motors_state),
    0, 0, 0,
    check, start, step, outputs, 0, 0};
