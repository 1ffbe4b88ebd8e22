/*
 * rf_runtime.c: what every native model file uses besides the FMI calls: parameter
 * checks worded as rotorfmu.models.checks words them, and the noise generator.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rf_model.h"

/* Python's repr of a number: the shortest decimal that reads back to the same double,
   in fixed notation for exponents -4..15 and in Python's exponent notation otherwise. */
void rf_repr(double value, char type, char *out, size_t size) {
    char buffer[40], digits[20], *p;
    int precision, exponent, n = 0, i;
    if (type == RF_INTEGER) {
        snprintf(out, size, "%.0f", value);
        return;
    }
    if (type == RF_BOOLEAN) {
        snprintf(out, size, "%s", value != 0.0 ? "True" : "False");
        return;
    }
    if (isnan(value) || isinf(value)) {
        snprintf(out, size, "%s", isnan(value) ? "nan" : value > 0 ? "inf" : "-inf");
        return;
    }
    if (value == 0.0) {
        snprintf(out, size, "%s", signbit(value) ? "-0.0" : "0.0");
        return;
    }
    for (precision = 0; precision < 17; precision++) {
        snprintf(buffer, sizeof buffer, "%.*e", precision, value);
        if (strtod(buffer, NULL) == value) break;
    }
    for (p = buffer; *p && *p != 'e'; p++)
        if (*p >= '0' && *p <= '9') digits[n++] = *p;
    digits[n] = '\0';
    exponent = atoi(p + 1);
    p = out;
#define PUT(c) do { if ((size_t)(p - out) + 1 < size) *p++ = (c); } while (0)
    if (value < 0) PUT('-');
    if (exponent >= -4 && exponent < 16) {
        if (exponent < 0) {
            PUT('0');
            PUT('.');
            for (i = 0; i < -exponent - 1; i++) PUT('0');
            for (i = 0; i < n; i++) PUT(digits[i]);
        } else {
            for (i = 0; i <= exponent; i++) PUT(i < n ? digits[i] : '0');
            PUT('.');
            if (n > exponent + 1)
                for (i = exponent + 1; i < n; i++) PUT(digits[i]);
            else
                PUT('0');
        }
        *p = '\0';
    } else {
        PUT(digits[0]);
        if (n > 1) {
            PUT('.');
            for (i = 1; i < n; i++) PUT(digits[i]);
        }
        *p = '\0';
        snprintf(p, size - (size_t)(p - out), "e%+03d", exponent);
    }
#undef PUT
}

int rf_violates(rf_instance *inst, const char *name, double value, char type, const char *bound_format, ...) {
    char text[64], bound[512];
    va_list args;
    va_start(args, bound_format);
    vsnprintf(bound, sizeof bound, bound_format, args);
    va_end(args);
    rf_repr(value, type, text, sizeof text);
    rf_log(inst, RF_ERROR, "%s = %s violates %s", name, text, bound);
    return RF_ERROR;
}

static const rf_variable *var(rf_instance *inst, int vr) { return &inst->model->variables[vr]; }

int rf_check_finite_named(rf_instance *inst, const char *name, double value) {
    if (!isfinite(value)) return rf_violates(inst, name, value, RF_REAL, "%s is a finite number", name);
    return RF_OK;
}

int rf_check_finite(rf_instance *inst, int vr) { return rf_check_finite_named(inst, var(inst, vr)->name, inst->v[vr]); }

int rf_check_declared_bounds(rf_instance *inst) {
    int vr;
    for (vr = 0; vr < inst->model->n_variables; vr++) {
        const rf_variable *v = var(inst, vr);
        double value = inst->v[vr];
        int low_ok, high_ok;
        if (!v->has_min && !v->has_max) continue;
        if (v->type == RF_REAL && !isfinite(value))
            return rf_violates(inst, v->name, value, v->type, "%s is a finite number", v->name);
        low_ok = !v->has_min || (v->min_strict ? value > v->min : value >= v->min);
        high_ok = !v->has_max || (v->max_strict ? value < v->max : value <= v->max);
        if (!low_ok || !high_ok) return rf_violates(inst, v->name, value, v->type, "%s", v->bound_text);
    }
    return RF_OK;
}

int rf_check_positive(rf_instance *inst, int vr) {
    const char *name = var(inst, vr)->name;
    if (rf_check_finite(inst, vr)) return RF_ERROR;
    if (!(inst->v[vr] > 0)) return rf_violates(inst, name, inst->v[vr], RF_REAL, "%s > 0", name);
    return RF_OK;
}

int rf_check_non_negative(rf_instance *inst, int vr) {
    const char *name = var(inst, vr)->name;
    if (rf_check_finite(inst, vr)) return RF_ERROR;
    if (inst->v[vr] < 0) return rf_violates(inst, name, inst->v[vr], RF_REAL, "%s >= 0", name);
    return RF_OK;
}

int rf_check_integer_between(rf_instance *inst, int vr, int lower, int upper) {
    const char *name = var(inst, vr)->name;
    double value = inst->v[vr];
    if (!(value >= lower && value <= upper))
        return rf_violates(inst, name, value, RF_INTEGER, "%d <= %s <= %d", lower, name, upper);
    return RF_OK;
}

int rf_check_each_finite(rf_instance *inst, int first_vr, int count, const char *base) {
    int i;
    (void)base;
    for (i = 0; i < count; i++)
        if (rf_check_finite(inst, first_vr + i)) return RF_ERROR;
    return RF_OK;
}

int rf_check_each_non_negative(rf_instance *inst, int first_vr, int count) {
    int i;
    for (i = 0; i < count; i++)
        if (rf_check_non_negative(inst, first_vr + i)) return RF_ERROR;
    return RF_OK;
}

int rf_check_each_positive(rf_instance *inst, int first_vr, int count) {
    int i;
    for (i = 0; i < count; i++)
        if (rf_check_positive(inst, first_vr + i)) return RF_ERROR;
    return RF_OK;
}

/* --- xoshiro256** seeded by splitmix64 ---------------------------------------------- */

static uint64_t splitmix64(uint64_t *x) {
    uint64_t z = (*x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

static uint64_t next(rf_rng *rng) {
    uint64_t *s = rng->s;
    uint64_t result = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

void rf_rng_seed(rf_rng *rng, const char *stream, int64_t seed) {
    /* FNV-1a of the stream name, then the seed: "<stream>:<seed>" as in fmu_runtime/noise.py */
    uint64_t x = 0xcbf29ce484222325ull;
    const unsigned char *c;
    int i;
    for (c = (const unsigned char *)stream; *c; c++) x = (x ^ *c) * 0x100000001b3ull;
    x ^= (uint64_t)seed * 0x9e3779b97f4a7c15ull;
    for (i = 0; i < 4; i++) rng->s[i] = splitmix64(&x);
    rng->has_spare = 0;
    rng->spare = 0.0;
}

double rf_rng_uniform(rf_rng *rng) { return (double)(next(rng) >> 11) * 0x1.0p-53; }

double rf_rng_normal(rf_rng *rng, double mean, double std) {
    double u, v, s, f;
    if (rng->has_spare) {
        rng->has_spare = 0;
        return mean + std * rng->spare;
    }
    do {
        u = 2.0 * rf_rng_uniform(rng) - 1.0;
        v = 2.0 * rf_rng_uniform(rng) - 1.0;
        s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    f = sqrt(-2.0 * log(s) / s);
    rng->spare = v * f;
    rng->has_spare = 1;
    return mean + std * u * f;
}
