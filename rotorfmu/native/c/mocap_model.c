/*
 * mocap_model.c: the native Mocap (twin: fmus/mocap_fmu.py). Sampled as the IMU:
 * each sample draws twelve N(0, 1) values and, with artifacts on, a velocity and a
 * rate spike (rotorfmu.models.mocap.spike: zero, or with the given probability
 * uniform in [-max, max] per axis); Mocap_outputs adds them to the inputs.
 * Generator: rf_rng, stream "Mocap".
 */
#include "Mocap_equations.h"
#include "Mocap_vars.h"
#include "rf_sampling.h"

typedef struct {
    rf_rng rng;
    rf_clock clock;
    int live;
    double noise[12], spikes[6];
} mocap_state;

static int check(rf_instance *inst) {
    int probabilities[] = {VR_vel_artifact_prob, VR_rate_artifact_prob}, i;
    if (rf_check_positive(inst, VR_sampling_rate)) return RF_ERROR;
    if (rf_check_each_non_negative(inst, VR_pos_noise_density, 3) ||
        rf_check_each_non_negative(inst, VR_vel_noise_density, 3) ||
        rf_check_each_non_negative(inst, VR_att_noise_density, 3) ||
        rf_check_each_non_negative(inst, VR_rate_noise_density, 3))
        return RF_ERROR;
    for (i = 0; i < 2; i++) {
        const char *name = inst->model->variables[probabilities[i]].name;
        if (rf_check_finite(inst, probabilities[i])) return RF_ERROR;
        if (!(inst->v[probabilities[i]] >= 0 && inst->v[probabilities[i]] <= 1))
            return rf_violates(inst, name, inst->v[probabilities[i]], RF_REAL, "0 <= %s <= 1", name);
    }
    if (rf_check_non_negative(inst, VR_vel_artifact_max) || rf_check_non_negative(inst, VR_rate_artifact_max))
        return RF_ERROR;
    return RF_OK;
}

static void spike(rf_rng *rng, double probability, double magnitude, double *out) {
    int i;
    if (rf_rng_uniform(rng) >= probability) {
        out[0] = out[1] = out[2] = 0.0;
        return;
    }
    for (i = 0; i < 3; i++) out[i] = magnitude * (2.0 * rf_rng_uniform(rng) - 1.0);
}

static void draw(rf_instance *inst) {
    mocap_state *s = (mocap_state *)inst->state;
    int i;
    for (i = 0; i < 12; i++) s->noise[i] = rf_rng_normal(&s->rng, 0.0, 1.0);
    if (inst->v[VR_with_artifacts] != 0) {
        spike(&s->rng, inst->v[VR_vel_artifact_prob], inst->v[VR_vel_artifact_max], s->spikes);
        spike(&s->rng, inst->v[VR_rate_artifact_prob], inst->v[VR_rate_artifact_max], s->spikes + 3);
    } else {
        for (i = 0; i < 6; i++) s->spikes[i] = 0.0;
    }
}

static void start(rf_instance *inst) {
    mocap_state *s = (mocap_state *)inst->state;
    rf_rng_seed(&s->rng, "Mocap", (int64_t)inst->v[VR_seed]);
    s->clock.start_time = inst->time;
    s->clock.rate = inst->v[VR_sampling_rate];
    s->clock.taken = 0;
    rf_clock_advance(&s->clock, s->clock.start_time);
    draw(inst);
    s->live = 1;
}

static void outputs(rf_instance *inst);

static int step(rf_instance *inst, double t, double h) {
    mocap_state *s = (mocap_state *)inst->state;
    if (s->live) outputs(inst); /* the sample of t, from the inputs of t, holds until the next one */
    s->live = rf_clock_advance(&s->clock, t + h) > 0;
    if (s->live) draw(inst);
    return RF_OK;
}

static void outputs(rf_instance *inst) {
    mocap_state *s = (mocap_state *)inst->state;
    double out[RF_OUTPUT_COUNT], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i;
    const double *arg[3] = {inst->v, s->noise, s->spikes};
    double *res[1] = {out};
    if (!s->live) return;
    Mocap_outputs(arg, res, iw, w, 0);
    for (i = 0; i < RF_OUTPUT_COUNT; i++) inst->v[RF_OUTPUT_FIRST + i] = out[i];
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, sizeof(mocap_state),
    0, 0, 0,
    check, start, step, outputs, 0, 0};
