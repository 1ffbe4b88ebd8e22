/*
 * wind_ukf_model.c: the native WindUKF (twin: fmus/wind_ukf_fmu.py). It samples by time
 * at sampling_rate (rf_sampling.h): the outputs at a communication point that takes a
 * sample are the estimate corrected with that point's measurements (WindUKF_spread,
 * _innovation, _correct); doStep latches it, and the doStep reaching the next point that
 * takes samples predicts it over them, n / f_s (WindUKF_predict_held, or _averaged when
 * tau_m > 0, with the rotor accelerations of the sample); between samples the outputs hold. Restated here from
 * rotorfmu/models, because it branches on numbers or casadi would round it otherwise: the
 * sigma points' spread and weights (ukf.SigmaPoints), -m g and 1 / m, the Cholesky factorisation with its
 * repair by diagonal loading (linalg.cholesky, ukf.robust_cholesky) and the rejection of
 * a non-finite result (wind_estimation.WindUKF.corrected, .predict). Hidden state: the
 * filter's mean and covariance, its repair count and the last correction with the
 * measurements it was made with.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "WindUKF_equations.h"
#include "WindUKF_vars.h"
#include "rf_sampling.h"
#include "rf_vehicle.h"

#define NN (RF_N * RF_N)
#define N_POINTS ((2 * RF_N + 1) * RF_N)
#define N_MEASURED (N_q + N_w + N_v + N_accel + N_rotor_speeds)

typedef int (*rf_casadi)(const double **, double **, int *, double *, int);

typedef struct {
    double weights[6];                /* n + lambda, 1 / (2 (n + lambda)), W_0^m, W_0^c, -m g, 1 / m */
    double mean[RF_N], P[NN];
    int64_t repairs;
    int corrected;                    /* the last correction is valid for `measured` */
    double measured[N_MEASURED];      /* q, w, v, accel, the rotor speeds in use */
    double mean1[RF_N], P1[NN];       /* the last correction */
    rf_clock clock;
    int live;                         /* the current point took a sample */
    int latched;                      /* mean1, P1 and speeds_dot are the last sample's, to predict from */
    double speeds_dot[RF_MAX_ROTORS];
} ukf_state;

static int call(rf_casadi f, const double **arg, double **res) {
    double w[RF_SZ_W + 1];
    int iw[RF_SZ_IW + 1];
    return f(arg, res, iw, w, 0);
}

/* linalg.cholesky: 1 with L (rows) if M is positive definite, 0 at the first pivot that is not */
static int cholesky(const double *M, double *L) {
    int i, j, k;
    memset(L, 0, NN * sizeof *L);
    for (j = 0; j < RF_N; j++) {
        double s = 0.0, d;
        for (k = 0; k < j; k++) s += L[RF_N * j + k] * L[RF_N * j + k];
        s = M[RF_N * j + j] - s;
        if (!(s > 0.0) || !isfinite(s)) return 0;
        d = sqrt(s);
        L[RF_N * j + j] = d;
        for (i = j + 1; i < RF_N; i++) {
            double t = 0.0;
            for (k = 0; k < j; k++) t += L[RF_N * i + k] * L[RF_N * j + k];
            L[RF_N * i + j] = (M[RF_N * i + j] - t) / d;
        }
    }
    return 1;
}

/* ukf.robust_cholesky: returns 1 if the diagonal had to be loaded */
static int robust_cholesky(const double *M, double *L) {
    double loaded[NN], size, load;
    int i, tries;
    if (cholesky(M, L)) return 0;
    size = fabs(M[0]);
    for (i = 1; i < RF_N; i++)
        if (fabs(M[RF_N * i + i]) > size) size = fabs(M[RF_N * i + i]);
    if (size == 0.0) size = 1.0;
    load = 1e-12 * size;
    for (tries = 0; tries < 30; tries++) {
        memcpy(loaded, M, sizeof loaded);
        for (i = 0; i < RF_N; i++) loaded[RF_N * i + i] = M[RF_N * i + i] + load;
        if (cholesky(loaded, L)) return 1;
        load *= 10.0;
    }
    memset(loaded, 0, sizeof loaded);
    for (i = 0; i < RF_N; i++) loaded[RF_N * i + i] = size;
    cholesky(loaded, L);
    return 1;
}

static int all_finite(const double *a, int n) {
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(a[i])) return 0;
    return 1;
}

/* SigmaPoints.points: the 2n + 1 points of (mean, P), from the factor of spread P */
static int sigma_points(rf_instance *inst, const double *mean, const double *P, double *X) {
    ukf_state *s = (ukf_state *)inst->state;
    double M[NN], L[NN];
    int repaired;
    {
        const double *arg[2] = {s->weights, P};
        double *res[1] = {M};
        call(WindUKF_spread, arg, res);
    }
    repaired = robust_cholesky(M, L);
    {
        const double *arg[2] = {mean, L};
        double *res[1] = {X};
        call(WindUKF_points, arg, res);
    }
    return repaired;
}

static void measurements(rf_instance *inst, double *out) {
    int n = (int)inst->v[VR_num_rotors];
    memset(out, 0, N_MEASURED * sizeof *out);
    memcpy(out, &inst->v[VR_q], N_q * sizeof *out);
    memcpy(out + N_q, &inst->v[VR_w], N_w * sizeof *out);
    memcpy(out + N_q + N_w, &inst->v[VR_v], N_v * sizeof *out);
    memcpy(out + N_q + N_w + N_v, &inst->v[VR_accel], N_accel * sizeof *out);
    memcpy(out + N_q + N_w + N_v + N_accel, &inst->v[VR_rotor_speeds], (size_t)n * sizeof *out);
}

static int check(rf_instance *inst) {
    double alpha = inst->v[VR_alpha], kappa = inst->v[VR_kappa], spread;
    char text[40];
    if (rf_check_vehicle(inst, VR_mass) || rf_check_drag(inst, VR_c_Dx)) return RF_ERROR;
    if (rf_check_each_finite(inst, VR_wind0, N_wind0, "wind0") || rf_check_finite(inst, VR_beta)) return RF_ERROR;
    if (rf_check_positive(inst, VR_sampling_rate)) return RF_ERROR;
    if (pow(alpha, 2.0) * (RF_N + kappa) <= 0)
        return rf_violates(inst, "kappa", kappa, RF_REAL, "alpha^2 (6 + kappa) > 0");
    spread = RF_N + (alpha * alpha * (RF_N + kappa) - RF_N); /* ukf.SigmaPoints */
    if (spread <= 0) {
        rf_repr(spread, RF_REAL, text, sizeof text);
        rf_log(inst, RF_ERROR,
               "exitInitializationMode: ValueError: alpha^2 (n + kappa) = %s violates alpha^2 (n + kappa) > 0", text);
        return RF_ERROR;
    }
    return RF_OK;
}

static void start(rf_instance *inst) {
    ukf_state *s = (ukf_state *)inst->state;
    int i;
    double alpha = inst->v[VR_alpha], lam = alpha * alpha * (RF_N + inst->v[VR_kappa]) - RF_N;
    memset(s, 0, sizeof *s);
    s->weights[0] = RF_N + lam;
    s->weights[1] = 0.5 / s->weights[0];
    s->weights[2] = lam / s->weights[0];
    s->weights[3] = lam / s->weights[0] + 1.0 - alpha * alpha + inst->v[VR_beta];
    s->weights[4] = -inst->v[VR_mass] * inst->v[VR_g]; /* MultirotorParams.weight */
    s->weights[5] = 1.0 / inst->v[VR_mass];             /* HeldInputForce's inv_m */
    for (i = 0; i < 3; i++) {
        s->mean[3 + i] = inst->v[VR_wind0 + i];
        s->P[RF_N * i + i] = inst->v[VR_P0_velocity];
        s->P[RF_N * (3 + i) + 3 + i] = inst->v[VR_P0_wind];
    }
    s->clock.start_time = inst->time;
    s->clock.rate = inst->v[VR_sampling_rate];
    rf_clock_advance(&s->clock, s->clock.start_time);
    s->live = 1;
}

/* WindUKF.corrected with the current measurements, kept as the last correction */
static void outputs(rf_instance *inst) {
    ukf_state *s = (ukf_state *)inst->state;
    double X[N_POINTS], L_S[NN], S[NN];
    int repaired, i;
    const double *arg[6] = {inst->v, s->weights, s->mean, s->P, X, L_S};
    if (!s->live) return;
    repaired = sigma_points(inst, s->mean, s->P, X);
    {
        double *res[1] = {S};
        call(WindUKF_innovation, arg, res);
    }
    robust_cholesky(S, L_S); /* ukf.update does not report this repair */
    {
        double *res[2] = {s->mean1, s->P1};
        call(WindUKF_correct, arg, res);
    }
    if (!all_finite(s->mean1, RF_N) || !all_finite(s->P1, NN)) {
        memcpy(s->mean1, s->mean, sizeof s->mean);
        memcpy(s->P1, s->P, sizeof s->P);
        repaired = 1;
    }
    if (repaired)
        rf_log(inst, RF_WARNING, "WindUKF: covariance repaired or a non-finite update rejected in the correction");
    measurements(inst, s->measured);
    s->corrected = 1;
    memcpy(&inst->v[VR_filter_state], s->mean1, sizeof s->mean1);
    memcpy(&inst->v[VR_wind_estimate], s->mean1 + 3, 3 * sizeof(double));
    for (i = 0; i < RF_N; i++) inst->v[VR_covariance + i] = s->P1[RF_N * i + i];
    memcpy(&inst->v[VR_covariance_matrix], s->P1, sizeof s->P1);
}

/* Latch the correction of a sample; predict it when the next point takes samples */
static int step(rf_instance *inst, double t, double h) {
    ukf_state *s = (ukf_state *)inst->state;
    double now[N_MEASURED], X[N_POINTS], mean2[RF_N], P2[NN], dt;
    int repaired, n = (int)inst->v[VR_num_rotors];
    int64_t samples;
    if (s->live) {
        measurements(inst, now);
        if (!s->corrected || memcmp(now, s->measured, sizeof now) != 0) outputs(inst);
        memset(s->speeds_dot, 0, sizeof s->speeds_dot);
        memcpy(s->speeds_dot, &inst->v[VR_rotor_speeds_dot], (size_t)n * sizeof(double));
        s->latched = 1;
    }
    s->corrected = 0;
    samples = rf_clock_advance(&s->clock, t + h);
    s->live = samples > 0;
    if (!samples || !s->latched) return RF_OK;
    dt = (double)samples / s->clock.rate;
    repaired = sigma_points(inst, s->mean1, s->P1, X);
    {
        /* the prediction reads the inputs of the sample (q, w, the rotor speeds and accelerations), not now's */
        double sampled[RF_N_VARIABLES];
        const double *arg[6] = {sampled, s->weights, s->mean1, s->P1, X, &dt};
        double *res[2] = {mean2, P2};
        const double *m = s->measured;
        memcpy(sampled, inst->v, sizeof sampled);
        memcpy(&sampled[VR_q], m, N_q * sizeof *m);
        memcpy(&sampled[VR_w], m + N_q, N_w * sizeof *m);
        memcpy(&sampled[VR_v], m + N_q + N_w, N_v * sizeof *m);
        memcpy(&sampled[VR_accel], m + N_q + N_w + N_v, N_accel * sizeof *m);
        memcpy(&sampled[VR_rotor_speeds], m + N_q + N_w + N_v + N_accel, (size_t)n * sizeof *m);
        memcpy(&sampled[VR_rotor_speeds_dot], s->speeds_dot, (size_t)n * sizeof(double));
        call(inst->v[VR_tau_m] > 0 ? WindUKF_predict_averaged : WindUKF_predict_held, arg, res);
    }
    if (all_finite(mean2, RF_N) && all_finite(P2, NN)) {
        memcpy(s->mean, mean2, sizeof mean2);
        memcpy(s->P, P2, sizeof P2);
    } else {
        memcpy(s->mean, s->mean1, sizeof s->mean1);
        memcpy(s->P, s->P1, sizeof s->P1);
        repaired = 1;
    }
    s->repairs += repaired;
    if (repaired) {
        char text[40];
        rf_repr(t, RF_REAL, text, sizeof text);
        rf_log(inst, RF_WARNING, "WindUKF: covariance repaired in the prediction at t = %s", text);
    }
    s->latched = 0;
    return RF_OK;
}

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, sizeof(ukf_state),
    0, 0, 0,
    check, start, step, outputs, 0, 0};
