/* The master's per-step sweep: the FMI calls and value transfers of one communication
 * step, run in order from one array of operations (rotorfmu/cosim/sweep.py builds it).
 * Host-side code: it calls any FMI 2.0 Co-Simulation FMU through the function pointers
 * the master bound, on the master's own value buffers. */

#include <stddef.h>
#include <stdint.h>

enum { RF_DO_STEP = 0, RF_ARRAY_CALL = 1, RF_MOVE_REAL = 2, RF_MOVE_INT = 3 };

typedef int (*rf_do_step)(void *component, double t, double h, int no_set_prior_state);
typedef int (*rf_array_call)(void *component, const void *vr, size_t n, void *values);

typedef struct {
    int kind;
    size_t n;               /* values of a call or a transfer */
    void *function;         /* fmi2DoStep or an fmi2Get/Set function */
    void *component;
    void *a;                /* call: value references; transfer: destination buffer */
    void *b;                /* call: values; transfer: source buffer */
    double offset;          /* doStep: from the communication point */
    double h;               /* doStep: step size */
    const ptrdiff_t *a_index; /* transfer: destination indices */
    const ptrdiff_t *b_index; /* transfer: source indices */
    const double *factor;   /* transfer: unit conversion, or NULL */
    const double *shift;
} rf_op;

#if defined _WIN32
#define RF_EXPORT __declspec(dllexport)
#else
#define RF_EXPORT __attribute__((visibility("default")))
#endif

/* Runs ops[0 .. count) at communication point t. Returns 0, or the first status worse
 * than fmi2Warning with the index of its operation in *failed. */
RF_EXPORT int rf_sweep(const rf_op *ops, size_t count, double t, size_t *failed) {
    for (size_t i = 0; i < count; i++) {
        const rf_op *op = &ops[i];
        int status = 0;
        switch (op->kind) {
        case RF_DO_STEP:
            status = ((rf_do_step)op->function)(op->component, t + op->offset, op->h, 1);
            break;
        case RF_ARRAY_CALL:
            status = ((rf_array_call)op->function)(op->component, op->a, op->n, op->b);
            break;
        case RF_MOVE_REAL: {
            double *dst = op->a;
            const double *src = op->b;
            for (size_t j = 0; j < op->n; j++) {
                double value = src[op->b_index[j]];
                if (op->factor) {
                    double scaled = value * op->factor[j];
                    value = scaled + op->shift[j];
                }
                dst[op->a_index[j]] = value;
            }
            break;
        }
        case RF_MOVE_INT: {
            int32_t *dst = op->a;
            const int32_t *src = op->b;
            for (size_t j = 0; j < op->n; j++) dst[op->a_index[j]] = src[op->b_index[j]];
            break;
        }
        default:
            status = 3;
        }
        if (status > 1) {
            *failed = i;
            return status;
        }
    }
    return 0;
}
