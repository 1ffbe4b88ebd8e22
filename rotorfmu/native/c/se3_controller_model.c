/*
 * se3_controller_model.c: the native SE3Controller (twin: fmus/se3_controller_fmu.py).
 * It samples by time at sampling_rate (rf_sampling.h): at a point that takes a sample
 * every output is a feedthrough, the block cmd_motor_speeds .. cmd_acc computed at once
 * by SE3Controller_outputs_<n>; doStep latches it and the outputs hold until the next
 * point that takes a sample. Hidden state: the clock.
 */
#include "SE3Controller_equations.h"
#include "SE3Controller_vars.h"
#include "rf_sampling.h"
#include "rf_vehicle.h"

typedef struct {
    rf_clock clock;
    int live;
} se3_state;

typedef int (*rf_casadi)(const double **, double **, int *, double *, int);

static const rf_casadi command[RF_MAX_ROTORS + 1] = {
    0, 0, 0, SE3Controller_outputs_3, SE3Controller_outputs_4, SE3Controller_outputs_5, SE3Controller_outputs_6,
    SE3Controller_outputs_7, SE3Controller_outputs_8};

static int check(rf_instance *inst) {
    if (rf_check_vehicle(inst, VR_mass)) return RF_ERROR;
    if (rf_check_each_non_negative(inst, VR_kp_pos, N_kp_pos) || rf_check_each_non_negative(inst, VR_kd_pos, N_kd_pos))
        return RF_ERROR;
    if (rf_check_non_negative(inst, VR_kp_att) || rf_check_non_negative(inst, VR_kd_att)) return RF_ERROR;
    return rf_check_positive(inst, VR_sampling_rate);
}

static void start(rf_instance *inst) {
    se3_state *s = (se3_state *)inst->state;
    s->clock.start_time = inst->time;
    s->clock.rate = inst->v[VR_sampling_rate];
    s->clock.taken = 0;
    rf_clock_advance(&s->clock, s->clock.start_time);
    s->live = 1;
}

static void outputs(rf_instance *inst);

static int step(rf_instance *inst, double t, double h) {
    se3_state *s = (se3_state *)inst->state;
    if (s->live) outputs(inst); /* the sample of t, from the inputs of t, holds until the next one */
    s->live = rf_clock_advance(&s->clock, t + h) > 0;
    return RF_OK;
}

static void outputs(rf_instance *inst) {
    double out[RF_OUTPUT_COUNT], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i;
    const double *arg[1] = {inst->v};
    double *res[1] = {out};
    if (!((se3_state *)inst->state)->live) return;
    command[(int)inst->v[VR_num_rotors]](arg, res, iw, w, 0);
    for (i = 0; i < RF_OUTPUT_COUNT; i++) inst->v[RF_OUTPUT_FIRST + i] = out[i];
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, sizeof(se3_state),
    0, 0, 0,
    check, start, step, outputs, 0, 0};
