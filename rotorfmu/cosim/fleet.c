/* A fleet's communication step: the per-step sweeps (sweep.c's rf_sweep) of many systems,
 * one after the other, in one foreign call (rotorfmu/cosim/fleet.py builds the arrays).
 * Host-side code, compiled together with sweep.c. */

#include <stddef.h>
#include <stdint.h>

#if defined _WIN32
#define RF_EXPORT __declspec(dllexport)
#else
#define RF_EXPORT __attribute__((visibility("default")))
#endif

int rf_sweep(const void *ops, size_t count, double t, size_t *failed);

/* Runs the operations of systems active[0 .. n), active[i] at its communication point t[i]:
 * system s has count[s] operations at ops[s]. A system whose sweep fails stops there; the others go
 * on. status[i] is the result of active[i] (0, or its first status worse than fmi2Warning
 * with the index of the operation in failed[i]). Returns how many failed. */
RF_EXPORT size_t rf_fleet(const void *const *ops, const size_t *count, const int64_t *active, size_t n,
                          const double *t, int32_t *status, size_t *failed) {
    size_t failures = 0;
    for (size_t i = 0; i < n; i++) {
        int64_t s = active[i];
        status[i] = rf_sweep(ops[s], count[s], t[i], &failed[i]);
        if (status[i]) failures++;
    }
    return failures;
}
