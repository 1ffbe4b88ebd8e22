/*
 * imu_model.c: the native IMU (twin: fmus/imu_fmu.py). At initialisation sample 0 is
 * taken; a communication point that takes samples walks each bias once per sample
 * (IMU_walk, six draws) and draws six fresh N(0, 1) values; the outputs (IMU_outputs)
 * follow the inputs with that sample's noise; doStep latches them and they hold between
 * samples. Generator: rf_rng, stream "IMU".
 */
#include <math.h>
#include <stdio.h>

#include "IMU_equations.h"
#include "IMU_vars.h"
#include "rf_sampling.h"

typedef struct {
    rf_rng rng;
    rf_clock clock;
    int live;
    double noise[6], bias[6];
} imu_state;

static int check_rotation(rf_instance *inst) {
    const double *R = &inst->v[VR_R_BS];
    double worst = 0.0, det;
    int i, j, k;
    for (i = 0; i < 9; i++)
        if (rf_check_finite(inst, VR_R_BS + i)) return RF_ERROR;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double s = 0.0;
            for (k = 0; k < 3; k++) s += R[3 * k + i] * R[3 * k + j];
            s = fabs(s - (i == j ? 1.0 : 0.0));
            if (s > worst) worst = s;
        }
    det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) + R[2] * (R[3] * R[7] - R[4] * R[6]);
    if (worst > 1e-6 || det < 0) {
        char e[9][32];
        for (i = 0; i < 9; i++) rf_repr(R[i], RF_REAL, e[i], sizeof e[i]);
        rf_log(inst, RF_ERROR,
               "R_BS = [[%s, %s, %s], [%s, %s, %s], [%s, %s, %s]] violates R_BS is a rotation matrix "
               "(|R_BS^T R_BS - I| <= 1e-06, det = +1; here %.3g and %.6g)",
               e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8], worst, det);
        return RF_ERROR;
    }
    return RF_OK;
}

static int check(rf_instance *inst) {
    if (rf_check_positive(inst, VR_sampling_rate)) return RF_ERROR;
    if (rf_check_each_non_negative(inst, VR_accel_noise_density, 3) ||
        rf_check_each_non_negative(inst, VR_accel_random_walk, 3) ||
        rf_check_each_non_negative(inst, VR_gyro_noise_density, 3) ||
        rf_check_each_non_negative(inst, VR_gyro_random_walk, 3))
        return RF_ERROR;
    if (rf_check_each_finite(inst, VR_accel_bias0, 3, 0) || rf_check_each_finite(inst, VR_gyro_bias0, 3, 0) ||
        rf_check_each_finite(inst, VR_p_BS, 3, 0) || rf_check_each_finite(inst, VR_gravity, 3, 0))
        return RF_ERROR;
    return check_rotation(inst);
}

static void draw(imu_state *s) {
    int i;
    for (i = 0; i < 6; i++) s->noise[i] = rf_rng_normal(&s->rng, 0.0, 1.0);
}

static void start(rf_instance *inst) {
    imu_state *s = (imu_state *)inst->state;
    int i;
    rf_rng_seed(&s->rng, "IMU", (int64_t)inst->v[VR_seed]);
    s->clock.start_time = inst->time;
    s->clock.rate = inst->v[VR_sampling_rate];
    s->clock.taken = 0;
    for (i = 0; i < 3; i++) {
        s->bias[i] = inst->v[VR_accel_bias0 + i];
        s->bias[3 + i] = inst->v[VR_gyro_bias0 + i];
    }
    rf_clock_advance(&s->clock, s->clock.start_time);
    draw(s);
    s->live = 1;
}

static void outputs(rf_instance *inst);

static int step(rf_instance *inst, double t, double h) {
    imu_state *s = (imu_state *)inst->state;
    int64_t fresh, k;
    double draws[6], walked[6], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i;
    const double *arg[3] = {inst->v, s->bias, draws};
    double *res[1] = {walked};
    if (s->live) outputs(inst); /* the sample of t, from the inputs of t, holds until the next one */
    fresh = rf_clock_advance(&s->clock, t + h);
    s->live = fresh > 0;
    for (k = 0; k < fresh; k++) {
        for (i = 0; i < 6; i++) draws[i] = rf_rng_normal(&s->rng, 0.0, 1.0);
        IMU_walk(arg, res, iw, w, 0);
        for (i = 0; i < 6; i++) s->bias[i] = walked[i];
    }
    if (fresh) draw(s);
    return RF_OK;
}

static void outputs(rf_instance *inst) {
    imu_state *s = (imu_state *)inst->state;
    double out[RF_OUTPUT_COUNT], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i;
    const double *arg[3] = {inst->v, s->bias, s->noise};
    double *res[1] = {out};
    if (!s->live) return;
    IMU_outputs(arg, res, iw, w, 0);
    for (i = 0; i < RF_OUTPUT_COUNT; i++) inst->v[RF_OUTPUT_FIRST + i] = out[i];
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, sizeof(imu_state),
    0, 0, 0,
    check, start, step, outputs, 0, 0};
