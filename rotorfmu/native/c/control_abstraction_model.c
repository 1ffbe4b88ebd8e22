/*
 * control_abstraction_model.c: the native ControlAbstraction (twin:
 * fmus/control_abstraction_fmu.py). No state: motor_speeds_command is a feedthrough of
 * the state and the commands (ControlAbstraction_outputs_<n>).
 */
#include "ControlAbstraction_equations.h"
#include "ControlAbstraction_vars.h"
#include "rf_vehicle.h"

typedef int (*rf_casadi)(const double **, double **, int *, double *, int);

static const rf_casadi command[RF_MAX_ROTORS + 1] = {
    0, 0, 0, ControlAbstraction_outputs_3, ControlAbstraction_outputs_4, ControlAbstraction_outputs_5,
    ControlAbstraction_outputs_6, ControlAbstraction_outputs_7, ControlAbstraction_outputs_8};

static int check(rf_instance *inst) { return rf_check_vehicle(inst, VR_mass); }

static int step(rf_instance *inst, double t, double h) {
    (void)inst; (void)t; (void)h;
    return RF_OK;
}

static void outputs(rf_instance *inst) {
    double out[N_motor_speeds_command], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i, n = (int)inst->v[VR_num_rotors];
    const double *arg[1] = {inst->v};
    double *res[1] = {out};
    command[n](arg, res, iw, w, 0);
    for (i = 0; i < n; i++) inst->v[VR_motor_speeds_command + i] = out[i];
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, 0,
    0, 0, 0,
    check, 0, step, outputs, 0, 0};
