/*
 * wind_model.c: the native Wind (twin: fmus/wind_fmu.py), kinds none, constant and
 * sinusoid: the profile is evaluated at the communication point plus lead_time
 * (Wind_profile) and the output is mean + profile (Wind_outputs). Ladder, Dryden and
 * tunnel are refused by name (the pythonfmu Wind has them).
 */
#include "Wind_equations.h"
#include "Wind_vars.h"

typedef struct {
    double profile[3];
} wind_state;

static int check(rf_instance *inst) {
    int kind;
    if (rf_check_integer_between(inst, VR_kind, 0, 5)) return RF_ERROR;
    if (rf_check_each_finite(inst, VR_mean, 3, 0) || rf_check_finite(inst, VR_lead_time)) return RF_ERROR;
    kind = (int)inst->v[VR_kind];
    if (kind == 2 && (rf_check_each_finite(inst, VR_amplitudes, 3, 0) || rf_check_each_finite(inst, VR_frequencies, 3, 0) ||
                      rf_check_each_finite(inst, VR_phase, 3, 0)))
        return RF_ERROR;
    if (kind > 2)
        return rf_violates(inst, "kind", kind, RF_INTEGER,
                           "kind in (0, 1, 2) for the native Wind (none, constant, sinusoid; ladder, Dryden and "
                           "wind tunnel: the pythonfmu Wind)");
    return RF_OK;
}

static void profile(rf_instance *inst, double t) {
    wind_state *s = (wind_state *)inst->state;
    double w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1];
    const double *arg[2] = {inst->v, &t};
    double *res[1] = {s->profile};
    Wind_profile(arg, res, iw, w, 0);
}

static void start(rf_instance *inst) { profile(inst, inst->time); }

static int step(rf_instance *inst, double t, double h) {
    profile(inst, t + h);
    return RF_OK;
}

static void outputs(rf_instance *inst) {
    wind_state *s = (wind_state *)inst->state;
    double w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1];
    const double *arg[2] = {inst->v, s->profile};
    double *res[1] = {&inst->v[VR_wind]};
    Wind_outputs(arg, res, iw, w, 0);
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, sizeof(wind_state),
    0, 0, 0,
    check, start, step, outputs, 0, 0};
