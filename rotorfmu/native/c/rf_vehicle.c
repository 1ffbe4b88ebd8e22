/* rf_vehicle.c: see rf_vehicle.h. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rf_vehicle.h"

int rf_check_rotor_slots(rf_instance *inst, int vr_n, int vr_pos, int vr_dir) {
    int n = (int)inst->v[vr_n], i;
    for (i = 1; i <= RF_MAX_ROTORS; i++) {
        double d = inst->v[vr_dir + i - 1];
        const double *r = &inst->v[vr_pos + 3 * (i - 1)];
        char text[64];
        if (i <= n && d != 1 && d != -1) {
            rf_repr(d, RF_INTEGER, text, sizeof text);
            return rf_violates(inst, "num_rotors", n, RF_INTEGER,
                               "num_rotors matches the rotor geometry (rotor %d is active, so "
                               "rotor_directions[%d] must be +1 or -1, not %s)", i, i, text);
        }
        if (i > n && (d != 0 || r[0] != 0 || r[1] != 0 || r[2] != 0)) {
            char what[256];
            if (d != 0) {
                rf_repr(d, RF_INTEGER, text, sizeof text);
                snprintf(what, sizeof what, "rotor_directions[%d] = %s", i, text);
            } else {
                char a[32], b[32], c[32];
                rf_repr(r[0], RF_REAL, a, sizeof a);
                rf_repr(r[1], RF_REAL, b, sizeof b);
                rf_repr(r[2], RF_REAL, c, sizeof c);
                snprintf(what, sizeof what, "rotor_pos[%d,:] = [%s, %s, %s]", i, a, b, c);
            }
            return rf_violates(inst, "num_rotors", n, RF_INTEGER,
                               "num_rotors matches the rotor geometry (slot %d is unused, so it needs "
                               "direction 0 and position 0, but %s)", i, what);
        }
    }
    return RF_OK;
}

int rf_singular(double *a, int n) {
    int k, i, j;
    for (k = 0; k < n; k++) {
        int pivot = k;
        for (i = k + 1; i < n; i++)
            if (fabs(a[i * n + k]) > fabs(a[pivot * n + k])) pivot = i;
        if (a[pivot * n + k] == 0.0) return 1;
        if (pivot != k)
            for (j = 0; j < n; j++) {
                double t = a[k * n + j];
                a[k * n + j] = a[pivot * n + j];
                a[pivot * n + j] = t;
            }
        for (i = k + 1; i < n; i++) {
            double f = a[i * n + k] / a[k * n + k];
            for (j = k; j < n; j++) a[i * n + j] -= f * a[k * n + j];
        }
    }
    return 0;
}

/* B = f_to_TM (4 x n), then the matrix allocation.TM_to_f inverts: B, B B^T or B^T B */
static int allocation_singular(const rf_instance *inst, int vr_mass, int n) {
    double B[4][RF_MAX_ROTORS], m[RF_MAX_ROTORS * RF_MAX_ROTORS];
    double k = inst->v[RF_K_M(vr_mass)] / inst->v[RF_K_ETA(vr_mass)];
    int i, j, l, size;
    for (i = 0; i < n; i++) {
        const double *r = &inst->v[RF_ROTOR_POS(vr_mass) + 3 * i];
        B[0][i] = 1.0;
        B[1][i] = r[1];
        B[2][i] = -r[0];
        B[3][i] = k * inst->v[RF_ROTOR_DIRECTIONS(vr_mass) + i];
    }
    if (n == 4) {
        size = 4;
        for (i = 0; i < 4; i++)
            for (j = 0; j < 4; j++) m[i * 4 + j] = B[i][j];
    } else if (n > 4) {
        size = 4;
        for (i = 0; i < 4; i++)
            for (j = 0; j < 4; j++) {
                double s = 0.0;
                for (l = 0; l < n; l++) s += B[i][l] * B[j][l];
                m[i * 4 + j] = s;
            }
    } else {
        size = n;
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                double s = 0.0;
                for (l = 0; l < 4; l++) s += B[l][i] * B[l][j];
                m[i * n + j] = s;
            }
    }
    return rf_singular(m, size);
}

static int positive_definite_inertia(rf_instance *inst, int vr_Ixx) {
    const double *I = &inst->v[vr_Ixx];
    double Ixx = I[0], Iyy = I[1], Izz = I[2], Ixy = I[3], Ixz = I[4], Iyz = I[5], minors[3], low;
    int i;
    for (i = 0; i < 6; i++)
        if (rf_check_finite(inst, vr_Ixx + i)) return RF_ERROR;
    minors[0] = Ixx;
    minors[1] = Ixx * Iyy - Ixy * Ixy;
    minors[2] = Ixx * (Iyy * Izz - Iyz * Iyz) - Ixy * (Ixy * Izz - Iyz * Ixz) + Ixz * (Ixy * Iyz - Iyy * Ixz);
    low = fmin(minors[0], fmin(minors[1], minors[2]));
    if (low <= 0) {
        char t[6][32];
        for (i = 0; i < 6; i++) rf_repr(I[i], RF_REAL, t[i], sizeof t[i]);
        rf_log(inst, RF_ERROR, "inertia (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) = (%s, %s, %s, %s, %s, %s) violates inertia is "
               "positive definite", t[0], t[1], t[2], t[3], t[4], t[5]);
        return RF_ERROR;
    }
    return RF_OK;
}

int rf_check_vehicle(rf_instance *inst, int vr_mass) {
    int n, i;
    if (rf_check_integer_between(inst, RF_NUM_ROTORS(vr_mass), 3, RF_MAX_ROTORS)) return RF_ERROR;
    n = (int)inst->v[RF_NUM_ROTORS(vr_mass)];
    if (rf_check_rotor_slots(inst, RF_NUM_ROTORS(vr_mass), RF_ROTOR_POS(vr_mass), RF_ROTOR_DIRECTIONS(vr_mass)))
        return RF_ERROR;
    for (i = 0; i < 3 * n; i++)
        if (rf_check_finite(inst, RF_ROTOR_POS(vr_mass) + i)) return RF_ERROR;
    if (rf_check_positive(inst, vr_mass)) return RF_ERROR;
    if (positive_definite_inertia(inst, vr_mass + 1)) return RF_ERROR;
    if (rf_check_positive(inst, RF_K_ETA(vr_mass))) return RF_ERROR;
    if (rf_check_non_negative(inst, RF_K_M(vr_mass))) return RF_ERROR;
    if (rf_check_positive(inst, vr_mass + 42)) return RF_ERROR;
    if (allocation_singular(inst, vr_mass, n)) {
        char list[1024] = "[", item[40];
        for (i = 0; i < 3 * n; i++) {
            rf_repr(inst->v[RF_ROTOR_POS(vr_mass) + i], RF_REAL, item, sizeof item);
            strcat(list, item);
            strcat(list, i + 1 < 3 * n ? ", " : "]");
        }
        rf_log(inst, RF_ERROR, "rotor_pos = %s violates the rotors can make every thrust and moment (allocation "
               "matrix of full rank)", list);
        return RF_ERROR;
    }
    return RF_OK;
}

int rf_check_drag(rf_instance *inst, int vr_c_Dx) {
    int i;
    for (i = 0; i < 7; i++)
        if (rf_check_non_negative(inst, vr_c_Dx + i)) return RF_ERROR;
    return RF_OK;
}

int rf_check_speed_range(rf_instance *inst, int vr_min, int vr_max) {
    double low = inst->v[vr_min], high = inst->v[vr_max];
    char text[64];
    if (rf_check_non_negative(inst, vr_min)) return RF_ERROR;
    if (rf_check_finite(inst, vr_max)) return RF_ERROR;
    if (high <= low) {
        rf_repr(low, RF_REAL, text, sizeof text);
        return rf_violates(inst, "rotor_speed_max", high, RF_REAL, "rotor_speed_max > rotor_speed_min = %s", text);
    }
    return RF_OK;
}
