/*
 * pwm_motor_map_model.c: the native PwmMotorMap (twin: fmus/pwm_motor_map_fmu.py).
 * No state: cmd_motor_speeds is a feedthrough of pwm and vbat (PwmMotorMap_outputs_<n>).
 * doStep checks the inputs against their declared bounds, as the twin does.
 */
#include "PwmMotorMap_equations.h"
#include "PwmMotorMap_vars.h"

typedef int (*rf_casadi)(const double **, double **, int *, double *, int);

static const rf_casadi command[N_pwm + 1] = {
    0, 0, 0, PwmMotorMap_outputs_3, PwmMotorMap_outputs_4, PwmMotorMap_outputs_5,
    PwmMotorMap_outputs_6, PwmMotorMap_outputs_7, PwmMotorMap_outputs_8};

static int check(rf_instance *inst) { return rf_check_integer_between(inst, VR_num_rotors, 3, N_pwm); }

static int check_input(rf_instance *inst, int vr) {
    const rf_variable *var = &rf_variables[vr];
    double value = inst->v[vr];
    if (!(value >= var->min && value <= var->max))
        return rf_violates(inst, var->name, value, RF_REAL, "%s", var->bound_text);
    return RF_OK;
}

static int step(rf_instance *inst, double t, double h) {
    int i, n = (int)inst->v[VR_num_rotors];
    (void)t;
    (void)h;
    for (i = 0; i < n; i++)
        if (check_input(inst, VR_pwm + i)) return RF_ERROR;
    return check_input(inst, VR_vbat);
}

static void outputs(rf_instance *inst) {
    double out[N_cmd_motor_speeds], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i, n = (int)inst->v[VR_num_rotors];
    const double *arg[1] = {inst->v};
    double *res[1] = {out};
    command[n](arg, res, iw, w, 0);
    for (i = 0; i < n; i++) inst->v[VR_cmd_motor_speeds + i] = out[i];
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, 0,
    0, 0, 0,
    check, 0, step, outputs, 0, 0};
