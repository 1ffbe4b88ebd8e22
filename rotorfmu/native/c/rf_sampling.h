/*
 * rf_sampling.h: the sample clock of rotorfmu/fmu_runtime/sampling.py. Samples are
 * due at t0 + j / f_s; a communication point t takes the samples that fell due in
 * (previous point, t], counted in integers with a relative slack of 1e-7.
 */
#ifndef RF_SAMPLING_H
#define RF_SAMPLING_H

#include <math.h>
#include <stdint.h>

typedef struct {
    double start_time, rate;
    int64_t taken;
} rf_clock;

static int64_t rf_clock_advance(rf_clock *clock, double t) {
    int64_t due = (int64_t)floor((t - clock->start_time) * clock->rate + 1e-7), fresh = due - clock->taken;
    if (fresh < 0) fresh = 0;
    clock->taken += fresh;
    return fresh;
}

#endif
