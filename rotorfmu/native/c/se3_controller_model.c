/*
 * se3_controller_model.c: the native SE3Controller (twin: fmus/se3_controller_fmu.py).
 * No state: every output is a feedthrough, the block cmd_motor_speeds .. cmd_acc
 * computed at once by SE3Controller_outputs_<n>.
 */
#include "SE3Controller_equations.h"
#include "SE3Controller_vars.h"
#include "rf_vehicle.h"

typedef int (*rf_casadi)(const double **, double **, int *, double *, int);

static const rf_casadi command[RF_MAX_ROTORS + 1] = {
    0, 0, 0, SE3Controller_outputs_3, SE3Controller_outputs_4, SE3Controller_outputs_5, SE3Controller_outputs_6,
    SE3Controller_outputs_7, SE3Controller_outputs_8};

static int check(rf_instance *inst) {
    if (rf_check_vehicle(inst, VR_mass)) return RF_ERROR;
    if (rf_check_each_non_negative(inst, VR_kp_pos, N_kp_pos) || rf_check_each_non_negative(inst, VR_kd_pos, N_kd_pos))
        return RF_ERROR;
    if (rf_check_non_negative(inst, VR_kp_att) || rf_check_non_negative(inst, VR_kd_att)) return RF_ERROR;
    return RF_OK;
}

static int step(rf_instance *inst, double t, double h) {
    (void)inst; (void)t; (void)h;
    return RF_OK;
}

static void outputs(rf_instance *inst) {
    double out[RF_OUTPUT_COUNT], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i;
    const double *arg[1] = {inst->v};
    double *res[1] = {out};
    command[(int)inst->v[VR_num_rotors]](arg, res, iw, w, 0);
    for (i = 0; i < RF_OUTPUT_COUNT; i++) inst->v[RF_OUTPUT_FIRST + i] = out[i];
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, 0,
    0, 0, 0,
    check, 0, step, outputs, 0, 0};
