/*
 * rf_rigid.h: the quaternion rigid body's steps every native vehicle shares: the Multirotor
 * and MultirotorPlant (through rf_body.h) and the Aerosonde. Include it after
 * <id>_equations.h and <id>_vars.h (RF_SZ_W, RF_SZ_IW).
 *
 * The state is 13 contiguous values (position, velocity, the attitude quaternion
 * (qx, qy, qz, qw) at 6..9, rates), as are their initial values: a nonzero q0 is
 * required, normalised at the start; a doStep is `substeps` RK4 sub-steps
 * of the model's generated sub-step function (arguments v, y, s0, dt) with the inputs
 * held, then its finish function (the quaternion renormalised).
 */
#ifndef RF_RIGID_H
#define RF_RIGID_H

#include <math.h>

#define RF_RIGID 13 /* position, velocity, q, rates */

typedef int (*rf_casadi)(const double **, double **, int *, double *, int);

/* RF_ERROR naming q0 if the quaternion q0 is zero */
static int rf_rigid_check_q0(rf_instance *inst, const double q[4]) {
    if (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] == 0) {
        rf_log(inst, RF_ERROR, "q0 = [0.0, 0.0, 0.0, 0.0] violates q0 is a nonzero quaternion");
        return RF_ERROR;
    }
    return RF_OK;
}

/* the state at vr `state` from the initial values at vr `initial` (13 contiguous values each), q0 normalised */
static void rf_rigid_start(double *v, int initial, int state) {
    const double *q0 = &v[initial + 6];
    double norm = sqrt(0.0 + q0[0] * q0[0] + q0[1] * q0[1] + q0[2] * q0[2] + q0[3] * q0[3]);
    int i;
    for (i = 0; i < RF_RIGID; i++) v[state + i] = v[initial + i];
    for (i = 0; i < 4; i++) v[state + 6 + i] /= norm;
}

/* y1: `substeps` sub-steps of length h / substeps from y (overwritten), then finish(y) */
static void rf_rigid_integrate(rf_casadi substep, rf_casadi finish, const double *v, double y[RF_RIGID],
                               double y1[RF_RIGID], int substeps, double h) {
    double s0, dt = h / substeps, w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1], k, i;
    const double *arg[4];
    double *res[1];
    arg[0] = v;
    arg[1] = y;
    arg[2] = &s0;
    arg[3] = &dt;
    res[0] = y1;
    for (k = 0; k < substeps; k++) {
        s0 = k * dt;
        substep(arg, res, iw, w, 0);
        for (i = 0; i < RF_RIGID; i++) y[i] = y1[i];
    }
    arg[0] = y;
    finish(arg, res, iw, w, 0);
}

/* RF_ERROR (logged at t) unless every element of y is finite */
static int rf_rigid_finite(rf_instance *inst, const double y[RF_RIGID], double t) {
    int i;
    for (i = 0; i < RF_RIGID; i++)
        if (!isfinite(y[i])) {
            rf_log(inst, RF_ERROR, "doStep at t = %.17g: the state is no longer finite", t);
            return RF_ERROR;
        }
    return RF_OK;
}

#endif
