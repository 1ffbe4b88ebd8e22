/*
 * pwm_motor_map_model.c: the native PwmMotorMap (twin: fmus/pwm_motor_map_fmu.py).
 *
 * cmd_motor_speeds is the map of a drive (pwm[1..8], vbat): the inputs, or with
 * pwm_delay > 0 the drive latched round(pwm_delay / h) doSteps before (the first one
 * before there are that many: the drive before the start held). doStep checks the
 * inputs against their declared bounds, as the twin does, then latches them. The delay
 * line is the hidden state.
 */
#include <math.h>
#include "PwmMotorMap_equations.h"
#include "PwmMotorMap_vars.h"

#define LINE 128 /* the twin's LINE */
#define DRIVE (N_pwm + 1)

typedef int (*rf_casadi)(const double **, double **, int *, double *, int);

typedef struct {
    int lag;         /* steps of delay, round(pwm_delay / h) of the latest doStep */
    int count;       /* drives latched, at most LINE */
    int next;        /* where the next one goes */
    double line[LINE][DRIVE];
} pwm_map_state;

static const rf_casadi command[N_pwm + 1] = {
    0, 0, 0, PwmMotorMap_outputs_3, PwmMotorMap_outputs_4, PwmMotorMap_outputs_5,
    PwmMotorMap_outputs_6, PwmMotorMap_outputs_7, PwmMotorMap_outputs_8};

static int check(rf_instance *inst) { return rf_check_integer_between(inst, VR_num_rotors, 3, N_pwm); }

static void start(rf_instance *inst) {
    pwm_map_state *s = (pwm_map_state *)inst->state;
    s->lag = s->count = s->next = 0;
}

static int check_input(rf_instance *inst, int vr) {
    const rf_variable *var = &rf_variables[vr];
    double value = inst->v[vr];
    if (!(value >= var->min && value <= var->max))
        return rf_violates(inst, var->name, value, RF_REAL, "%s", var->bound_text);
    return RF_OK;
}

static int step(rf_instance *inst, double t, double h) {
    pwm_map_state *s = (pwm_map_state *)inst->state;
    double delay = inst->v[VR_pwm_delay], lag;
    int i, n = (int)inst->v[VR_num_rotors];
    (void)t;
    for (i = 0; i < n; i++)
        if (check_input(inst, VR_pwm + i)) return RF_ERROR;
    if (check_input(inst, VR_vbat)) return RF_ERROR;
    lag = nearbyint(delay / h); /* Python's round: half to even */
    if (lag > LINE) {
        char text[64];
        rf_repr(h, RF_REAL, text, sizeof text);
        return rf_violates(inst, "pwm_delay", delay, RF_REAL, "round(pwm_delay / h) <= %d (h = %s s)", LINE, text);
    }
    s->lag = (int)lag;
    if (s->lag) {
        for (i = 0; i < N_pwm; i++) s->line[s->next][i] = inst->v[VR_pwm + i];
        s->line[s->next][N_pwm] = inst->v[VR_vbat];
        s->next = (s->next + 1) % LINE;
        if (s->count < LINE) s->count++;
    }
    return RF_OK;
}

static void outputs(rf_instance *inst) {
    const pwm_map_state *s = (const pwm_map_state *)inst->state;
    double out[N_cmd_motor_speeds], drive[DRIVE], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i, n = (int)inst->v[VR_num_rotors];
    const double *arg[2] = {inst->v, drive};
    double *res[1] = {out};
    if (s->lag == 0 || s->count == 0) {
        for (i = 0; i < N_pwm; i++) drive[i] = inst->v[VR_pwm + i];
        drive[N_pwm] = inst->v[VR_vbat];
    } else {
        /* the lag-th latest, or the oldest kept */
        int back = s->lag <= s->count ? s->lag : s->count;
        arg[1] = s->line[(s->next - back + LINE) % LINE];
    }
    command[n](arg, res, iw, w, 0);
    for (i = 0; i < n; i++) inst->v[VR_cmd_motor_speeds + i] = out[i];
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, sizeof(pwm_map_state),
    0, 0, 0,
    check, start, step, outputs, 0, 0};
