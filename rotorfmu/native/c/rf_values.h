/*
 * rf_values.h: the get and set bodies of both FMI interfaces (rf_fmi2.c, rf_fmi3.c), written
 * once. A value reference is checked against its type and, to set, against what is writable
 * now (parameters until exitInitializationMode, inputs always); a feedthrough output read
 * after an input changed is recomputed first; every value is held as a double and converted
 * to and from the interface's C type. Each interface instantiates RF_VALUES once per type:
 *
 *     RF_VALUES(name, C type, table type, double -> C, C -> double)
 *
 * defines static rf_get_<name>(inst, vr, n, values) and rf_set_<name>(inst, vr, n, values)
 * over n scalar value references, each returning RF_OK or RF_ERROR (after logging).
 */
#ifndef RF_VALUES_H
#define RF_VALUES_H

#include "rf_core.h"

#define RF_VALUES(NAME, C, TYPE, TO_C, TO_DOUBLE)                                                            \
    static int rf_get_##NAME(rf_instance *inst, const unsigned int vr[], size_t n, C values[]) {             \
        size_t i;                                                                                            \
        if (rf_bad_reference(inst, vr, n, TYPE, 0)) return RF_ERROR;                                         \
        rf_refresh_for(inst, vr, n);                                                                         \
        for (i = 0; i < n; i++) values[i] = TO_C(inst->v[vr[i]]);                                            \
        return RF_OK;                                                                                        \
    }                                                                                                        \
    static int rf_set_##NAME(rf_instance *inst, const unsigned int vr[], size_t n, const C values[]) {       \
        size_t i;                                                                                            \
        if (rf_bad_reference(inst, vr, n, TYPE, 1)) return RF_ERROR;                                         \
        for (i = 0; i < n; i++) inst->v[vr[i]] = TO_DOUBLE(values[i]);                                       \
        inst->dirty = 1;                                                                                     \
        return RF_OK;                                                                                        \
    }

#define RF_AS_DOUBLE(x) ((double)(x))
#define RF_AS_TRUTH(x) ((x) != 0.0)
#define RF_AS_ONE_OR_ZERO(x) ((x) ? 1.0 : 0.0)

#endif
