/*
 * rf_model.h: the interface between rotorfmu's shared native FMU framework
 * (rf_fmi2.c, rf_fmi3.c) and the one model file of each FMU (<id>_model.c).
 *
 * Every variable value lives in one array of doubles, indexed by value reference
 * (Integers and Booleans too: exact up to 2^53), the C twin of TableSlave.values.
 * The variable table itself (<id>_vars.h) is generated from the pythonfmu twin's
 * Python table, so names, value references and start values cannot drift apart.
 * A model keeps hidden state (a noise generator, a filter) in a block of
 * state_size bytes that the framework saves and restores with the values.
 */
#ifndef RF_MODEL_H
#define RF_MODEL_H

#include <stddef.h>
#include <stdint.h>

enum { RF_REAL = 'R', RF_INTEGER = 'I', RF_BOOLEAN = 'B' };
enum { RF_PARAMETER = 'p', RF_INPUT = 'i', RF_OUTPUT = 'o', RF_LOCAL = 'l' };
enum { RF_OK = 0, RF_WARNING = 1, RF_DISCARD = 2, RF_ERROR = 3, RF_FATAL = 4 };

typedef struct {
    const char *name;
    char type;          /* RF_REAL, RF_INTEGER, RF_BOOLEAN */
    char causality;     /* RF_PARAMETER, RF_INPUT, RF_OUTPUT, RF_LOCAL */
    char feedthrough;   /* an output that depends on an input */
    double start;
    /* the bounds the twin's table declares (min/max, or strict above/below) */
    char has_min, min_strict, has_max, max_strict;
    double min, max;
    const char *bound_text;  /* "mass > 0", "0 <= beta <= 1": the table's own wording, or NULL */
    /* FMI 3.0 arrays: the element count of the array this value reference stands for (its first element),
       0 for the other elements (not addressable); 1 for a scalar and in a build without arrays */
    int length;
} rf_variable;

typedef struct rf_instance rf_instance;

typedef struct {
    const char *identifier;
    const char *guid;
    int n_variables;
    const rf_variable *variables;
    size_t state_size;                       /* bytes of hidden state */
    /* Model Exchange (n_states = 0: Co-Simulation only) */
    int n_states;
    const int *state_vrs;                    /* value references of the continuous states */
    const int *derivative_vrs;               /* and of their derivatives */
    /* the model's equations; each returns RF_OK or worse after logging why */
    int (*check)(rf_instance *);             /* parameter checks, at exitInitializationMode */
    void (*start)(rf_instance *);            /* initial state and hidden state */
    int (*step)(rf_instance *, double t, double h);  /* Co-Simulation doStep */
    void (*outputs)(rf_instance *);          /* feedthrough outputs (lazily) */
    void (*derivatives)(rf_instance *);      /* Model Exchange: write the derivative variables */
    void (*after_state_change)(rf_instance *);  /* Model Exchange: states renormalised etc. (may be NULL) */
    /* Model Exchange events (n_event_indicators = 0: none; members left out of an initialiser are 0) */
    int n_event_indicators;
    void (*event_indicators)(rf_instance *, double z[]);  /* after the outputs are refreshed */
    int (*event)(rf_instance *);             /* event mode: 1 if it changed continuous states */
} rf_model;

struct rf_instance {
    const rf_model *model;
    double *v;                   /* values by value reference */
    unsigned char *state;        /* hidden state, model->state_size bytes */
    double time;
    int initialized, failed, dirty;
    void *env;                   /* framework-private: logger, callbacks, name */
    void **live_states;          /* FMU states handed out and not yet freed */
    size_t n_live, live_capacity;
    int model_exchange;          /* instantiated for Model Exchange */
    char *name;                  /* the instance name */
    double *starts;              /* start values: the table's, or those of resources/ (rf_start.h) */
    char start_error[768];       /* why resources/' start values cannot be applied, "" if they can */
    int quiet;                   /* rf_log drops messages (checks tried in Initialization Mode) */
};

/* The one model of this FMU, defined by <id>_model.c. */
extern const rf_model rf_the_model;

/* Logging: printf-style, category "logStatusError" etc. chosen by status. */
void rf_log(rf_instance *inst, int status, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Parameter checks with the messages of rotorfmu.models.checks:
   "<name> = <value> violates <bound>"; each returns RF_OK or logs and returns RF_ERROR. */
void rf_repr(double value, char type, char *out, size_t size);
int rf_violates(rf_instance *inst, const char *name, double value, char type, const char *bound_format, ...);
int rf_check_finite(rf_instance *inst, int vr);
int rf_check_declared_bounds(rf_instance *inst);  /* every parameter against its table's bounds, in order */
int rf_check_finite_named(rf_instance *inst, const char *name, double value);
int rf_check_positive(rf_instance *inst, int vr);
int rf_check_non_negative(rf_instance *inst, int vr);
int rf_check_integer_between(rf_instance *inst, int vr, int lower, int upper);
int rf_check_each_finite(rf_instance *inst, int first_vr, int count, const char *base);
int rf_check_each_non_negative(rf_instance *inst, int first_vr, int count);
int rf_check_each_positive(rf_instance *inst, int first_vr, int count);

/* The portable noise generator: xoshiro256** (Blackman and Vigna), seeded through
   splitmix64 from the FMU's seed and its stream name; normals by Marsaglia's polar
   method, the second value of each pair kept for the next draw. */
typedef struct {
    uint64_t s[4];
    double spare;
    int has_spare;
} rf_rng;

void rf_rng_seed(rf_rng *rng, const char *stream, int64_t seed);
double rf_rng_uniform(rf_rng *rng);                 /* in [0, 1) with 53 random bits */
double rf_rng_normal(rf_rng *rng, double mean, double std);

#endif
