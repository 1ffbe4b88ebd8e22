/*
 * rf_ground.h: the ground contact of rotorfmu.models.multirotor for the native vehicle
 * FMUs (Multirotor, MultirotorPlant), on the body state y = x, v, q, w (13 doubles).
 *
 * Co-Simulation: after a step that ends at z <= RF_GROUND_HEIGHT, rf_ground_put applies
 * models.multirotor.ground_contact (z = 0, v_z >= 0, v_xy damped by 1 - beta, w = 0,
 * level at the heading).
 *
 * Model Exchange: the same contact as an event. The step's reset repeated every
 * communication step h damps v_xy by (1 - beta)^k; as h -> 0 it stops the vehicle at
 * once, so the event puts the vehicle down stopped (rf_ground_land: v_xy = 0 for
 * beta > 0, kept for a frictionless ground, beta = 0) and the vehicle then rests, its
 * body derivatives zero (v_xy kept for beta = 0), until the vertical acceleration
 * without the ground's normal force turns positive: lift-off. One event indicator:
 * z - RF_GROUND_HEIGHT in flight, that acceleration while landed.
 */
#ifndef RF_GROUND_H
#define RF_GROUND_H

#include "rf_model.h"

#define RF_GROUND_HEIGHT 0.001 /* m, models.multirotor.GROUND_HEIGHT */
/* an event located at the crossing may leave z a hair above the ground height */
#define RF_GROUND_SLACK 1e-9

static void rf_ground_put(double y[13], double beta, const double q_level[4]) {
    int i;
    y[2] = 0.0;
    y[3] = (1.0 - beta) * y[3];
    y[4] = (1.0 - beta) * y[4];
    y[5] = y[5] >= 0.0 ? y[5] : 0.0;
    for (i = 0; i < 4; i++) y[6 + i] = q_level[i];
    y[10] = y[11] = y[12] = 0.0;
}

static void rf_ground_land(double y[13], double beta, const double q_level[4]) {
    double vx = y[3], vy = y[4];
    rf_ground_put(y, beta, q_level);
    y[3] = beta > 0.0 ? 0.0 : vx;
    y[4] = beta > 0.0 ? 0.0 : vy;
}

/* the body derivatives of a landed vehicle (y_dot: 13): at rest, or sliding on a frictionless ground */
static void rf_ground_rest(const double y[13], double beta, double y_dot[13]) {
    int i;
    for (i = 0; i < 13; i++) y_dot[i] = 0.0;
    if (beta == 0.0) {
        y_dot[0] = y[3];
        y_dot[1] = y[4];
    }
}

/* 1 if a vehicle in flight has come down to the ground (an event in Model Exchange) */
static int rf_ground_touches(const double y[13]) { return y[2] <= RF_GROUND_HEIGHT + RF_GROUND_SLACK && y[5] <= 0.0; }

/* The model's body derivatives (y_dot[0..12]) and the vertical acceleration without the normal force (y_dot[13]) */
typedef void (*rf_ground_evaluate)(rf_instance *inst, double y_dot[14]);
typedef void (*rf_ground_level)(const double q[4], double q_level[4]);

/* Event mode: touch-down (put down stopped; landed while pressed down) and lift-off, on the body state
   y and the discrete state *landed; 1 if the continuous state moved */
static int rf_ground_event(rf_instance *inst, double y[13], double *landed, double beta, rf_ground_evaluate evaluate,
                           rf_ground_level level) {
    double y_dot[14], q_level[4];
    evaluate(inst, y_dot);
    if (*landed != 0.0) {
        if (y_dot[13] > 0.0) *landed = 0.0;
        return 0;
    }
    if (!rf_ground_touches(y)) return 0;
    level(&y[6], q_level);
    rf_ground_land(y, beta, q_level);
    evaluate(inst, y_dot);
    *landed = y_dot[13] <= 0.0 ? 1.0 : 0.0;
    return 1;
}

#endif
