/*
 * autopilot_model.c: the native Autopilot (twin: fmus/autopilot_fmu.py).
 *
 * The surfaces, the throttle and the inner loops' references are feedthrough outputs of
 * the measured inputs at the FMU's time (Autopilot_outputs); a step advances the
 * integrators and the washout by the errors at the step's start (Autopilot_advance) and
 * writes the commands of its end (Autopilot_references). The integrators are the output
 * `integrators`, so there is no hidden state.
 */
#include "Autopilot_equations.h"
#include "Autopilot_vars.h"

#define AUTOPILOT_OUTPUTS 6

static void references(rf_instance *inst, double t) {
    double out[3], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1];
    const double *arg[2] = {inst->v, &t};
    double *res[1] = {out};
    Autopilot_references(arg, res, iw, w, 0);
    inst->v[VR_airspeed_c] = out[0];
    inst->v[VR_altitude_c] = out[1];
    inst->v[VR_course_c] = out[2];
}

static void start(rf_instance *inst) {
    int i;
    for (i = 0; i < N_integrators; i++) inst->v[VR_integrators + i] = 0.0;
    references(inst, inst->time);
}

static int step(rf_instance *inst, double t, double h) {
    double next[N_integrators], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i;
    const double *arg[3] = {inst->v, &t, &h};
    double *res[1] = {next};
    Autopilot_advance(arg, res, iw, w, 0);
    for (i = 0; i < N_integrators; i++) inst->v[VR_integrators + i] = next[i];
    references(inst, t + h);
    return RF_OK;
}

static void outputs(rf_instance *inst) {
    static const int vrs[AUTOPILOT_OUTPUTS] = {VR_elevator, VR_aileron, VR_rudder, VR_throttle, VR_phi_c, VR_theta_c};
    double out[AUTOPILOT_OUTPUTS], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i;
    const double *arg[2] = {inst->v, &inst->time};
    double *res[1] = {out};
    Autopilot_outputs(arg, res, iw, w, 0);
    for (i = 0; i < AUTOPILOT_OUTPUTS; i++) inst->v[vrs[i]] = out[i];
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, 0,
    0, 0, 0,
    0, start, step, outputs, 0, 0};
