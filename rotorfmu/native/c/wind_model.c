/*
 * wind_model.c: the native Wind (twin: fmus/wind_fmu.py), every kind. The profile is
 * evaluated at the communication point plus lead_time and the output is mean +
 * profile (Wind_outputs; zero for kind none).
 *
 * The sinusoid is generated from the equations (Wind_profile). The ladder (timers and
 * levels), the wind tunnel (a branch on the position) and the Dryden filter
 * (rotorfmu.models.wind: MIL-F-8785C scale lengths, the exact discretisation of the
 * first- and second-order shaping filters, whose moments are a series evaluated to
 * convergence for small steps) branch and loop on numbers, which casadi cannot trace;
 * they are restated here line for line from rotorfmu/models/wind.py. Draws come from
 * rf_rng (stream "Wind"): N(0, 1) for Dryden, uniform levels for the random ladder.
 */
#include <math.h>
#include <stdio.h>

#include "Wind_equations.h"
#include "Wind_vars.h"

enum { NONE, CONSTANT, SINUSOID, LADDER, DRYDEN, TUNNEL };

#define FOOT 0.3048
#define MAX_LEVELS 1000000

typedef struct {
    rf_rng rng;
    double profile[3];
    /* ladder */
    int64_t index[3];
    double timer[3];
    int timer_set[3];
    /* Dryden: (x_u, z1_v, z2_v, z1_w, z2_w), time constants */
    double dryden[5], time_constant[3];
} wind_state;

static int check(rf_instance *inst) {
    const double *v = inst->v;
    int kind = (int)v[VR_kind], i;
    if (rf_check_integer_between(inst, VR_kind, NONE, TUNNEL)) return RF_ERROR;
    if (rf_check_each_finite(inst, VR_mean, 3, 0) || rf_check_finite(inst, VR_lead_time)) return RF_ERROR;
    if (kind == SINUSOID && (rf_check_each_finite(inst, VR_amplitudes, 3, 0) ||
                             rf_check_each_finite(inst, VR_frequencies, 3, 0) || rf_check_each_finite(inst, VR_phase, 3, 0)))
        return RF_ERROR;
    if (kind == LADDER) {
        if (rf_check_each_finite(inst, VR_min, 3, 0) || rf_check_each_finite(inst, VR_max, 3, 0) ||
            rf_check_each_positive(inst, VR_duration, 3))
            return RF_ERROR;
        for (i = 0; i < 3; i++)
            if (v[VR_max + i] < v[VR_min + i]) {
                char name[16], low[64];
                snprintf(name, sizeof name, "max[%d]", i + 1);
                rf_repr(v[VR_min + i], RF_REAL, low, sizeof low);
                return rf_violates(inst, name, v[VR_max + i], RF_REAL, "max[%d] >= min[%d] = %s", i + 1, i + 1, low);
            }
        for (i = 0; i < 3; i++)
            if (rf_check_integer_between(inst, VR_nsteps + i, 1, MAX_LEVELS)) return RF_ERROR;
    }
    if (kind == DRYDEN) {
        if (rf_check_each_non_negative(inst, VR_sigma, 3) || rf_check_positive(inst, VR_airspeed) ||
            rf_check_positive(inst, VR_altitude) || rf_check_finite(inst, VR_heading))
            return RF_ERROR;
    }
    if (kind == TUNNEL) {
        if (rf_check_finite(inst, VR_mag) || rf_check_each_finite(inst, VR_direction, 3, 0)) return RF_ERROR;
        if (v[VR_direction] == 0 && v[VR_direction + 1] == 0 && v[VR_direction + 2] == 0) {
            char d[3][32];
            for (i = 0; i < 3; i++) rf_repr(v[VR_direction + i], RF_REAL, d[i], sizeof d[i]);
            rf_log(inst, RF_ERROR, "direction = [%s, %s, %s] violates direction is a nonzero vector", d[0], d[1], d[2]);
            return RF_ERROR;
        }
        if (rf_check_non_negative(inst, VR_radius)) return RF_ERROR;
    }
    return RF_OK;
}

/* --- ladder: rotorfmu.models.wind.LadderWind ------------------------------------------ */

static int64_t random_index(rf_rng *rng, int64_t n) {
    int64_t k = (int64_t)(rf_rng_uniform(rng) * (double)n);
    return k < n ? k : n - 1;
}

static double level(const double *v, int k, int64_t index) {
    double low = v[VR_min + k], high = v[VR_max + k];
    int64_t n = (int64_t)v[VR_nsteps + k];
    if (n == 1) return low;
    if (index == n - 1) return high;
    return (double)index * ((high - low) / (double)(n - 1)) + low;
}

static void ladder_update(rf_instance *inst, double t, double *out) {
    wind_state *s = (wind_state *)inst->state;
    const double *v = inst->v;
    int k;
    for (k = 0; k < 3; k++) {
        int64_t n = (int64_t)v[VR_nsteps + k];
        if (!s->timer_set[k]) {
            s->timer[k] = t;
            s->timer_set[k] = 1;
        }
        if (t - s->timer[k] >= v[VR_duration + k]) {
            s->index[k] = v[VR_random_flag] != 0 ? random_index(&s->rng, n) : (s->index[k] + 1) % n;
            s->timer[k] = t;
        }
        out[k] = level(v, k, s->index[k]);
    }
}

/* --- Dryden: rotorfmu.models.wind.DrydenTurbulence -------------------------------------- */

static void scale_lengths(double altitude, double *lengths) {
    double h = altitude / FOOT, low[3];
    int k;
    double h_low = h <= 1000.0 ? h : 1000.0;
    double L_uv = h_low / pow(0.177 + 0.000823 * h_low, 1.2);
    low[0] = low[1] = L_uv;
    low[2] = h_low;
    for (k = 0; k < 3; k++) {
        if (h <= 1000.0) lengths[k] = low[k];
        else if (h >= 2000.0) lengths[k] = 1750.0;
        else {
            double s = (h - 1000.0) / 1000.0;
            lengths[k] = (1 - s) * low[k] + s * 1750.0;
        }
        lengths[k] *= FOOT;
    }
}

static void exp_moments(double eta, double *out) {
    int n;
    if (eta < 0.5) {
        for (n = 0; n < 3; n++) {
            double total = 0.0, term = pow(eta, n + 1);
            int k = 0;
            for (;;) {
                double add = term / (n + k + 1);
                total += add;
                if (fabs(add) < 1e-18 * fabs(total)) break;
                k += 1;
                term *= -2.0 * eta / k;
            }
            out[n] = total;
        }
        return;
    }
    {
        double e2 = exp(-2.0 * eta);
        out[0] = -0.5 * expm1(-2.0 * eta);
        out[1] = 0.25 * (1.0 - e2 * (1.0 + 2.0 * eta));
        out[2] = 0.25 * (1.0 - e2 * (1.0 + 2.0 * eta + 2.0 * eta * eta));
    }
}

/* z_k+1 = Phi z_k + L n for the transverse filter: Phi = ((e, 0), (eta e, e)), L lower triangular */
static void second_order_step(double T, double h, double *phi, double *l) {
    double eta = h / T, e = exp(-eta), i[3], l11, l21;
    exp_moments(eta, i);
    l11 = sqrt(i[0]);
    l21 = i[1] / l11;
    phi[0] = e, phi[1] = eta * e, phi[2] = e;
    l[0] = l11, l[1] = l21, l[2] = sqrt(fmax(i[2] - l21 * l21, 0.0));
}

static void dryden_wind(rf_instance *inst, double *out) {
    const double *v = inst->v, *z = ((wind_state *)inst->state)->dryden;
    double sqrt3 = sqrt(3.0), u, lateral, vertical, c = cos(v[VR_heading]), s = sin(v[VR_heading]);
    u = v[VR_sigma] * z[0];
    lateral = v[VR_sigma + 1] * (sqrt3 * z[1] + (1.0 - sqrt3) * z[2]);
    vertical = v[VR_sigma + 2] * (sqrt3 * z[3] + (1.0 - sqrt3) * z[4]);
    out[0] = 0.0 + c * u - s * lateral;
    out[1] = 0.0 + s * u + c * lateral;
    out[2] = 0.0 + vertical;
}

static void dryden_advance(rf_instance *inst, double h) {
    wind_state *s = (wind_state *)inst->state;
    double *z = s->dryden, a = exp(-h / s->time_constant[0]), b = sqrt(-expm1(-2.0 * h / s->time_constant[0]));
    double pv[3], lv[3], pw[3], lw[3], n[5];
    int k;
    second_order_step(s->time_constant[1], h, pv, lv);
    second_order_step(s->time_constant[2], h, pw, lw);
    for (k = 0; k < 5; k++) n[k] = rf_rng_normal(&s->rng, 0.0, 1.0);
    {
        double x = z[0], v1 = z[1], v2 = z[2], w1 = z[3], w2 = z[4];
        z[0] = a * x + b * n[0];
        z[1] = pv[0] * v1 + lv[0] * n[1];
        z[2] = pv[1] * v1 + pv[2] * v2 + lv[1] * n[1] + lv[2] * n[2];
        z[3] = pw[0] * w1 + lw[0] * n[3];
        z[4] = pw[1] * w1 + pw[2] * w2 + lw[1] * n[3] + lw[2] * n[4];
    }
}

/* --- the FMU ---------------------------------------------------------------------------- */

static void profile_at(rf_instance *inst, double t, double *out) {
    int kind = (int)inst->v[VR_kind];
    if (kind == SINUSOID) {
        double w[RF_SZ_W + 1];
        int iw[RF_SZ_IW + 1];
        const double *arg[2] = {inst->v, &t};
        double *res[1] = {out};
        Wind_profile(arg, res, iw, w, 0);
    } else if (kind == LADDER) {
        ladder_update(inst, t + inst->v[VR_lead_time], out);
    } else {
        out[0] = out[1] = out[2] = 0.0;
    }
}

static void start(rf_instance *inst) {
    wind_state *s = (wind_state *)inst->state;
    const double *v = inst->v;
    int kind = (int)v[VR_kind], k;
    rf_rng_seed(&s->rng, "Wind", (int64_t)v[VR_seed]);
    if (kind == LADDER && v[VR_random_flag] != 0)
        for (k = 0; k < 3; k++) s->index[k] = random_index(&s->rng, (int64_t)v[VR_nsteps + k]);
    if (kind == DRYDEN) {
        double lengths[3], n[5], r = 0.5 * sqrt(2.0);
        scale_lengths(v[VR_altitude], lengths);
        for (k = 0; k < 3; k++) s->time_constant[k] = lengths[k] / v[VR_airspeed];
        for (k = 0; k < 5; k++) n[k] = rf_rng_normal(&s->rng, 0.0, 1.0);
        s->dryden[0] = n[0];
        s->dryden[1] = r * n[1];
        s->dryden[2] = 0.5 * r * (n[1] + n[2]);
        s->dryden[3] = r * n[3];
        s->dryden[4] = 0.5 * r * (n[3] + n[4]);
        dryden_wind(inst, s->profile);
        return;
    }
    if (kind == LADDER && v[VR_lead_time] != 0.0) {
        double ignored[3];
        ladder_update(inst, inst->time, ignored);  /* RotorPy's first call, at t0 */
    }
    profile_at(inst, inst->time, s->profile);
}

static int step(rf_instance *inst, double t, double h) {
    wind_state *s = (wind_state *)inst->state;
    if ((int)inst->v[VR_kind] == DRYDEN) {
        dryden_advance(inst, h);
        dryden_wind(inst, s->profile);
    } else {
        profile_at(inst, t + h, s->profile);
    }
    return RF_OK;
}

static void tunnel(const double *v, double *out) {
    double d[3] = {v[VR_direction], v[VR_direction + 1], v[VR_direction + 2]}, c[3];
    const double *x = &v[VR_x];
    double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), mag = v[VR_mag];
    int k;
    if (n > 1)
        for (k = 0; k < 3; k++) d[k] = d[k] / n;
    c[0] = x[1] * d[2] - x[2] * d[1];
    c[1] = x[2] * d[0] - x[0] * d[2];
    c[2] = x[0] * d[1] - x[1] * d[0];
    if (sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) <= v[VR_radius])
        for (k = 0; k < 3; k++) out[k] = mag * d[k];
    else
        out[0] = out[1] = out[2] = 0.0;
}

static void outputs(rf_instance *inst) {
    wind_state *s = (wind_state *)inst->state;
    double w[RF_SZ_W + 1], profile[3];
    int iw[RF_SZ_IW + 1];
    const double *arg[2] = {inst->v, s->profile};
    double *res[1] = {&inst->v[VR_wind]};
    if ((int)inst->v[VR_kind] == TUNNEL) {
        tunnel(inst->v, profile);
        arg[1] = profile;
    }
    Wind_outputs(arg, res, iw, w, 0);
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, sizeof(wind_state),
    0, 0, 0,
    check, start, step, outputs, 0, 0};
