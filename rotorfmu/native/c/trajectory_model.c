/*
 * trajectory_model.c: the native Trajectory (twin: fmus/trajectory_fmu.py), kinds
 * hover, circle and Lissajous (Trajectory_flat); constant speed, minimum snap and the
 * forward yaw are refused by name (the pythonfmu Trajectory has them). The outputs
 * at a communication point are the flat outputs at that time.
 */
#include "Trajectory_equations.h"
#include "Trajectory_vars.h"

static int check(rf_instance *inst) {
    int kind;
    if (rf_check_integer_between(inst, VR_yaw_mode, 0, 2) || rf_check_non_negative(inst, VR_yaw_speed_threshold))
        return RF_ERROR;
    if (rf_check_integer_between(inst, VR_kind, 0, 4)) return RF_ERROR;
    kind = (int)inst->v[VR_kind];
    if (kind == 0 && rf_check_each_finite(inst, VR_x0, N_x0, "x0")) return RF_ERROR;
    if (kind == 1 && (rf_check_each_finite(inst, VR_center, N_center, "center") ||
                      rf_check_each_finite(inst, VR_radius, N_radius, "radius") ||
                      rf_check_each_finite(inst, VR_freq, N_freq, "freq")))
        return RF_ERROR;
    if (kind == 2) {
        int vrs[] = {VR_A, VR_B, VR_a, VR_b, VR_delta, VR_x_offset, VR_y_offset, VR_height}, i;
        for (i = 0; i < 8; i++)
            if (rf_check_finite(inst, vrs[i])) return RF_ERROR;
    }
    if (kind > 2)
        return rf_violates(inst, "kind", kind, RF_INTEGER,
                           "kind in (0, 1, 2) for the native Trajectory (hover, circle, Lissajous; constant "
                           "speed and minimum snap: the pythonfmu Trajectory)");
    if (inst->v[VR_yaw_mode] != 0)
        return rf_violates(inst, "yaw_mode", inst->v[VR_yaw_mode], RF_INTEGER,
                           "yaw_mode = 0 for the native Trajectory (forward yaw: the pythonfmu Trajectory)");
    return RF_OK;
}

static void write(rf_instance *inst, double t) {
    double out[RF_OUTPUT_COUNT], w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], i;
    const double *arg[2] = {inst->v, &t};
    double *res[1] = {out};
    Trajectory_flat(arg, res, iw, w, 0);
    for (i = 0; i < RF_OUTPUT_COUNT; i++) inst->v[RF_OUTPUT_FIRST + i] = out[i];
}

static void start(rf_instance *inst) { write(inst, inst->time); }

static int step(rf_instance *inst, double t, double h) {
    write(inst, t + h);
    return RF_OK;
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, 0,
    0, 0, 0,
    check, start, step, 0, 0, 0};
