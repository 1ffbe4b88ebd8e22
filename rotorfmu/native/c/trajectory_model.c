/*
 * trajectory_model.c: the native Trajectory (twin: fmus/trajectory_fmu.py), every kind and
 * yaw mode. The outputs at a communication point are the flat outputs at that time.
 *
 * Hover, circle, Lissajous and constant speed are generated (Trajectory_flat). Minimum
 * snap (rotorfmu.models.minsnap.MinSnapTrajectory) is prepared here at
 * exitInitializationMode: the waypoints closer than 0.1 m to the previous kept one are
 * dropped, the segment times are length / v_avg, the knot system H d_P = -H_PF d_F is
 * assembled from the generated segment terms (Trajectory_minsnap_element), and each axis
 * solves its KKT systems in the active-set loop of the midpoint rate bounds, each a
 * Gaussian elimination with partial pivoting as rotorfmu.models.linalg.solve, with the
 * same pivots and the same order of operations. The segments are evaluated by the
 * generated Trajectory_minsnap_segment from the knot derivatives kept in the hidden
 * state. The forward yaw (rotorfmu.models.trajectories.ForwardYaw) holds its heading
 * and the previous call in the hidden state; its exact rates are generated
 * (Trajectory_forward).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "Trajectory_equations.h"
#include "Trajectory_vars.h"

#define MAX_POINTS N_yaw_angles
#define AXES 4 /* x, y, z, yaw */
#define KNOT 4 /* p, v, a, j */
#define MAX_ITERATIONS 200 /* of the active-set loop, as minsnap._active_set_qp */
#define FEASIBLE 1e-12     /* relative violation accepted, as minsnap._active_set_qp */
#define PI 3.141592653589793

typedef struct {
    /* forward yaw */
    double heading, previous_t, previous_yaw;
    int has_previous;
    /* minimum snap: the kept waypoints' times and knot derivatives */
    int segments;
    double delta_t[MAX_POINTS], t_keyframes[MAX_POINTS], ends[MAX_POINTS];
    double knots[MAX_POINTS][AXES][KNOT];
} trajectory_state;

/* --- generated functions ------------------------------------------------------------- */

#define CALL(f, ...)                                                             \
    do {                                                                         \
        double w_[RF_SZ_W + 1];                                                  \
        int iw_[RF_SZ_IW + 1];                                                   \
        const double *arg_[] = {__VA_ARGS__};                                    \
        f(arg_, res_, iw_, w_, 0);                                               \
    } while (0)

static void element(double T, double *Q, double *rate, double *snap_end, double *snap_start) {
    double *res_[4] = {Q, rate, snap_end, snap_start};
    CALL(Trajectory_minsnap_element, &T);
}

/* --- Gaussian elimination with partial pivoting: rotorfmu.models.linalg.solve ---------- */

/* M: n rows of n + 1 (the right-hand side last), overwritten; x: the solution. 0 if singular. */
static int gauss(double *M, int n, double *x) {
    int width = n + 1, i, j, k;
    for (k = 0; k < n; k++) {
        int p = k;
        double best = fabs(M[k * width + k]), *pivot_row;
        for (i = k + 1; i < n; i++)
            if (fabs(M[i * width + k]) > best) best = fabs(M[i * width + k]), p = i;
        if (M[p * width + k] == 0.0) return 0;
        if (p != k)
            for (j = 0; j < width; j++) {
                double swap = M[k * width + j];
                M[k * width + j] = M[p * width + j];
                M[p * width + j] = swap;
            }
        pivot_row = M + k * width;
        for (i = k + 1; i < n; i++) {
            double *row = M + i * width, factor = row[k] / pivot_row[k];
            if (factor != 0.0)
                for (j = k; j < width; j++) row[j] -= factor * pivot_row[j];
        }
    }
    for (i = n - 1; i >= 0; i--) {
        double *row = M + i * width, s = row[n];
        for (j = i + 1; j < n; j++) s -= row[j] * x[j];
        x[i] = s / row[i];
    }
    return 1;
}

/* --- minimum snap: MinSnapTrajectory ---------------------------------------------------- */

enum { SOLVED, SINGULAR, NOT_CONVERGED, NO_MEMORY };

typedef struct {
    int m, n;                      /* segments, free unknowns (v, a, j at the interior knots) */
    double values[MAX_POINTS][AXES];  /* kept waypoints and their yaw */
    double boundary[2][AXES];      /* velocity at the first and last knot (yaw: 0) */
    double bounds[AXES];           /* v_max (x, y, z), yaw_rate_max */
} problem;

/* index of knot derivative (k, r) in the free vector, or -1 when fixed */
static int free_index(const problem *P, int k, int r) {
    return (k >= 1 && k < P->m && r >= 1) ? (k - 1) * 3 + (r - 1) : -1;
}

static double fixed_value(const problem *P, int k, int r, int axis) {
    if (r == 0) return P->values[k][axis];
    if (r == 1 && (k == 0 || k == P->m)) return P->boundary[k == 0 ? 0 : 1][axis];
    return 0.0;
}

/* argmin x^T H x - 2 b^T x s.t. G x <= h, E x = e: minsnap._active_set_qp, line for line */
static int active_set(int n, const double *H, const double *b, int nG, const double *G, const double *h, int nE,
                      const double *E, const double *e, double *K, double *sol, double *x) {
    int working[MAX_POINTS], nw = 0, iteration, i, j, c;
    double scale = 1.0;
    for (c = 0; c < nG; c++)
        if (fabs(h[c]) > scale) scale = fabs(h[c]);
    for (iteration = 0; iteration < MAX_ITERATIONS; iteration++) {
        int k = nE + nw, dim = n + k, width = dim + 1, worst = 0, in_working = 0;
        double *multipliers = sol + n + nE, lowest = 0.0;
        memset(K, 0, sizeof(double) * (size_t)dim * (size_t)width);
        for (i = 0; i < n; i++) {
            for (j = 0; j < n; j++) K[i * width + j] = 2.0 * H[i * n + j];
            K[i * width + dim] = 2.0 * b[i];
        }
        for (c = 0; c < k; c++) {
            const double *row = c < nE ? E + c * n : G + working[c - nE] * n;
            for (i = 0; i < n; i++) K[i * width + n + c] = K[(n + c) * width + i] = row[i];
            K[(n + c) * width + dim] = c < nE ? e[c] : h[working[c - nE]];
        }
        if (!gauss(K, dim, sol)) return SINGULAR;
        for (i = 0; i < n; i++) x[i] = sol[i];
        if (nw > 0) {
            int argmin = 0;
            for (i = 0; i < nw; i++)
                if (multipliers[i] < multipliers[argmin]) argmin = i;
            lowest = multipliers[argmin];
            if (lowest < 0.0) {
                for (i = argmin; i < nw - 1; i++) working[i] = working[i + 1];
                nw--;
                continue;
            }
        }
        {
            double worst_violation = 0.0;
            for (c = 0; c < nG; c++) {
                double violation = 0.0;
                for (i = 0; i < n; i++) violation += G[c * n + i] * x[i];
                violation -= h[c];
                if (c == 0 || violation > worst_violation) worst_violation = violation, worst = c;
            }
            for (i = 0; i < nw; i++) in_working |= working[i] == worst;
            if (worst_violation <= FEASIBLE * scale || in_working) return SOLVED;
        }
        working[nw++] = worst;
    }
    return NOT_CONVERGED;
}

/* The knot derivatives of every kept knot into the hidden state. */
static int solve_knots(const problem *P, trajectory_state *s) {
    int m = P->m, n = P->n, nG = m, nE = m - 1, dim = n + nE + nG, status = SOLVED, i, a, bb, axis, k;
    double *H = calloc((size_t)n * n + 1, sizeof(double)), *rhs = calloc((size_t)n * AXES + 1, sizeof(double));
    double *G = calloc((size_t)nG * n + 1, sizeof(double)), *h = calloc((size_t)nG + 1, sizeof(double));
    double *E = calloc((size_t)nE * n + 1, sizeof(double)), *e = calloc((size_t)nE + 1, sizeof(double));
    double *K = calloc((size_t)dim * (dim + 1) + 1, sizeof(double)), *sol = calloc((size_t)dim + 1, sizeof(double));
    double *b = calloc((size_t)n + 1, sizeof(double)), *x = calloc((size_t)AXES * n + 1, sizeof(double));
    double Q[64], rate[8], snap[2][8];
    if (!H || !rhs || !G || !h || !E || !e || !K || !sol || !b || !x) {
        status = NO_MEMORY;
        goto done;
    }
    /* H and -H_PF d_F, summed segment by segment as the twin sums them */
    for (i = 0; i < m; i++) {
        element(s->delta_t[i], Q, rate, snap[0], snap[1]);
        for (a = 0; a < 8; a++) {
            int row = free_index(P, i + a / 4, a % 4);
            if (row < 0) continue;
            for (bb = 0; bb < 8; bb++) {
                int col = free_index(P, i + bb / 4, bb % 4);
                double q = Q[a * 8 + bb];
                if (col >= 0)
                    H[row * n + col] += q;
                else
                    for (axis = 0; axis < AXES; axis++) rhs[row * AXES + axis] -= q * fixed_value(P, i + bb / 4, bb % 4, axis);
            }
        }
    }
    for (axis = 0; axis < AXES && n > 0; axis++) {
        for (i = 0; i < n; i++) b[i] = rhs[i * AXES + axis];
        memset(G, 0, sizeof(double) * (size_t)nG * n);
        memset(E, 0, sizeof(double) * (size_t)nE * n);
        /* midpoint rate rows: p'(t_i + T_i / 2) <= bound */
        for (i = 0; i < m; i++) {
            double limit = P->bounds[axis];
            element(s->delta_t[i], Q, rate, snap[0], snap[1]);
            for (a = 0; a < 8; a++) {
                int col = free_index(P, i + a / 4, a % 4);
                if (col >= 0)
                    G[i * n + col] += rate[a];
                else
                    limit -= rate[a] * fixed_value(P, i + a / 4, a % 4, axis);
            }
            h[i] = limit;
        }
        /* snap continuity rows at the interior knots */
        for (k = 1; k < m; k++) {
            double value = 0.0;
            int side;
            for (side = 0; side < 2; side++) {
                int seg = k - 1 + side;
                double sign = side == 0 ? 1.0 : -1.0;
                element(s->delta_t[seg], Q, rate, snap[0], snap[1]);
                for (a = 0; a < 8; a++) {
                    int col = free_index(P, seg + a / 4, a % 4);
                    double w = sign * snap[side][a];
                    if (col >= 0)
                        E[(k - 1) * n + col] += w;
                    else
                        value -= w * fixed_value(P, seg + a / 4, a % 4, axis);
                }
            }
            e[k - 1] = value;
        }
        status = active_set(n, H, b, nG, G, h, nE, E, e, K, sol, x + axis * n);
        if (status != SOLVED) goto done;
    }
    for (k = 0; k <= m; k++)
        for (axis = 0; axis < AXES; axis++)
            for (a = 0; a < KNOT; a++) {
                int f = free_index(P, k, a);
                s->knots[k][axis][a] = f >= 0 ? x[axis * n + f] : fixed_value(P, k, a, axis);
            }
done:
    free(H), free(rhs), free(G), free(h), free(E), free(e), free(K), free(sol), free(b), free(x);
    return status;
}

/* Kept waypoints, segment times and knots; RF_OK or the twin's message. */
static int prepare_minimum_snap(rf_instance *inst) {
    const double *v = inst->v;
    trajectory_state *s = (trajectory_state *)inst->state;
    problem P;
    int count = (int)v[VR_num_waypoints], i, axis, m = 0;
    memset(&P, 0, sizeof P);
    for (i = 0; i < count; i++) {
        const double *p = v + VR_waypoints + 3 * i;
        if (i > 0) {
            double dx = p[0] - P.values[m][0], dy = p[1] - P.values[m][1], dz = p[2] - P.values[m][2];
            if (!(sqrt(dx * dx + dy * dy + dz * dz) > RF_MIN_SEGMENT_LENGTH)) continue;
            m++;
        }
        for (axis = 0; axis < 3; axis++) P.values[m][axis] = p[axis];
        P.values[m][3] = v[VR_yaw_angles + i];
    }
    P.m = s->segments = m;
    P.n = m > 1 ? 3 * (m - 1) : 0;
    s->t_keyframes[0] = 0.0;
    for (i = 0; i < m; i++) {
        double dx = P.values[i + 1][0] - P.values[i][0], dy = P.values[i + 1][1] - P.values[i][1],
               dz = P.values[i + 1][2] - P.values[i][2];
        s->delta_t[i] = sqrt(dx * dx + dy * dy + dz * dz) / v[VR_v_avg];
        s->t_keyframes[i + 1] = s->t_keyframes[i] + s->delta_t[i];
        s->ends[i] = s->t_keyframes[i] + s->delta_t[i];
    }
    for (axis = 0; axis < 3; axis++) {
        P.boundary[0][axis] = v[VR_v_start + axis];
        P.boundary[1][axis] = v[VR_v_end + axis];
        P.bounds[axis] = v[VR_v_max];
    }
    P.bounds[3] = v[VR_yaw_rate_max];
    for (axis = 0; axis < AXES; axis++) s->knots[0][axis][0] = P.values[0][axis];
    if (m == 0) return RF_OK;
    switch (solve_knots(&P, s)) {
    case SINGULAR:
        rf_log(inst, RF_ERROR, "exitInitializationMode: ZeroDivisionError: singular matrix in solve()");
        return RF_ERROR;
    case NOT_CONVERGED:
        return rf_violates(inst, "v_max", v[VR_v_max], RF_REAL,
                           "a trajectory through the waypoints within the rate bounds (minimum snap: the "
                           "active-set loop did not converge)");
    case NO_MEMORY:
        rf_log(inst, RF_ERROR, "exitInitializationMode: MemoryError: out of memory for the minimum-snap system");
        return RF_ERROR;
    }
    return RF_OK;
}

static void minimum_snap(rf_instance *inst, double t, double *out) {
    const trajectory_state *s = (const trajectory_state *)inst->state;
    int m = s->segments, i = 0, k;
    double tau, T;
    if (m == 0) { /* one waypoint kept: hold it */
        for (k = 0; k < 18; k++) out[k] = 0.0;
        for (k = 0; k < 3; k++) out[k] = s->knots[0][k][0];
        out[15] = s->knots[0][3][0];
        return;
    }
    if (0.0 > t) t = 0.0;
    if (s->t_keyframes[m] < t) t = s->t_keyframes[m];
    while (i < m - 1 && s->ends[i] < t) i++; /* bisect_left on the segment ends */
    T = s->delta_t[i];
    tau = (t - s->t_keyframes[i]) / T;
    {
        double *res_[1] = {out};
        CALL(Trajectory_minsnap_segment, &s->knots[i][0][0], &T, &tau);
    }
}

/* --- forward yaw: ForwardYaw.apply ------------------------------------------------------ */

static double python_mod(double a, double b) { /* a % b of Python floats (the sign of b) */
    double r = fmod(a, b);
    if (r != 0.0) {
        if ((b < 0) != (r < 0)) r += b;
    } else
        r = copysign(0.0, b);
    return r;
}

static void forward_yaw(rf_instance *inst, double t, double *out) {
    trajectory_state *s = (trajectory_state *)inst->state;
    double vx = out[3], vy = out[4], s2 = vx * vx + vy * vy, threshold = inst->v[VR_yaw_speed_threshold];
    double heading[3] = {0.0, 0.0, 0.0}, yaw_dot = 0.0, yaw_ddot = 0.0;
    int moving = s2 > threshold * threshold;
    if (moving) {
        double *res_[1] = {heading};
        CALL(Trajectory_forward, out);
        s->heading = heading[0];
    }
    if (inst->v[VR_yaw_mode] == 2) {
        yaw_dot = heading[1];
        yaw_ddot = heading[2];
    } else {
        if (s->has_previous && t > s->previous_t) {
            double turn = python_mod(s->heading - s->previous_yaw + PI, 2.0 * PI) - PI;
            yaw_dot = turn / (t - s->previous_t);
        }
        s->previous_t = t;
        s->previous_yaw = s->heading;
        s->has_previous = 1;
    }
    out[15] = s->heading;
    out[16] = yaw_dot;
    out[17] = yaw_ddot;
}

/* --- the FMU ---------------------------------------------------------------------------- */

static int check(rf_instance *inst) {
    const double *v = inst->v;
    int kind, i;
    if (rf_check_integer_between(inst, VR_yaw_mode, 0, 2) || rf_check_non_negative(inst, VR_yaw_speed_threshold))
        return RF_ERROR;
    if (rf_check_integer_between(inst, VR_kind, 0, RF_MINIMUM_SNAP)) return RF_ERROR;
    kind = (int)v[VR_kind];
    if (kind == 0 && rf_check_each_finite(inst, VR_x0, N_x0, "x0")) return RF_ERROR;
    if (kind == 1 && (rf_check_each_finite(inst, VR_center, N_center, "center") ||
                      rf_check_each_finite(inst, VR_radius, N_radius, "radius") ||
                      rf_check_each_finite(inst, VR_freq, N_freq, "freq")))
        return RF_ERROR;
    if (kind == 2) {
        int vrs[] = {VR_A, VR_B, VR_a, VR_b, VR_delta, VR_x_offset, VR_y_offset, VR_height};
        for (i = 0; i < 8; i++)
            if (rf_check_finite(inst, vrs[i])) return RF_ERROR;
    }
    if (kind == 3 && (rf_check_each_finite(inst, VR_init_pos, N_init_pos, "init_pos") ||
                      rf_check_positive(inst, VR_dist) || rf_check_positive(inst, VR_speed) ||
                      rf_check_integer_between(inst, VR_axis, 0, 2)))
        return RF_ERROR;
    if (kind == RF_MINIMUM_SNAP) {
        int count;
        if (rf_check_integer_between(inst, VR_num_waypoints, 1, MAX_POINTS)) return RF_ERROR;
        count = (int)v[VR_num_waypoints];
        if (rf_check_each_finite(inst, VR_waypoints, 3 * count, "waypoints") ||
            rf_check_each_finite(inst, VR_yaw_angles, count, "yaw_angles") ||
            rf_check_each_finite(inst, VR_v_start, N_v_start, "v_start") ||
            rf_check_each_finite(inst, VR_v_end, N_v_end, "v_end") || rf_check_positive(inst, VR_v_avg) ||
            rf_check_positive(inst, VR_v_max) || rf_check_positive(inst, VR_yaw_rate_max))
            return RF_ERROR;
        return prepare_minimum_snap(inst);
    }
    return RF_OK;
}

static void write(rf_instance *inst, double t) {
    double out[RF_OUTPUT_COUNT];
    int i;
    if ((int)inst->v[VR_kind] == RF_MINIMUM_SNAP)
        minimum_snap(inst, t, out);
    else {
        double *res_[1] = {out};
        CALL(Trajectory_flat, inst->v, &t);
    }
    if (inst->v[VR_yaw_mode] != 0) forward_yaw(inst, t, out);
    for (i = 0; i < RF_OUTPUT_COUNT; i++) inst->v[RF_OUTPUT_FIRST + i] = out[i];
}

static void start(rf_instance *inst) { write(inst, inst->time); }

static int step(rf_instance *inst, double t, double h) {
    write(inst, t + h);
    return RF_OK;
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, sizeof(trajectory_state),
    0, 0, 0,
    check, start, step, 0, 0, 0,
    0, 0, 0};
