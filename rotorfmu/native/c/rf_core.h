/*
 * rf_core.h: what the FMI 2.0 and FMI 3.0 interfaces (rf_fmi2.c, rf_fmi3.c) share:
 * the values, the parameter checks at initialisation, the lazy outputs and the FMU
 * state and the body of rf_log, over the model of rf_model.h. Each interface delivers the
 * messages (rf_log_wanted, rf_log_send).
 */
#ifndef RF_CORE_H
#define RF_CORE_H

#include "rf_model.h"

extern const rf_model *const rf_M;

int rf_allocate(rf_instance *inst);       /* values and hidden state; 0 if out of memory */
void rf_release(rf_instance *inst);
/* An instance named `name` with env_size bytes of the interface's env, values at their start; NULL if out
   of memory. rf_delete frees it all, its FMU states too. */
rf_instance *rf_new(const char *name, size_t env_size, int model_exchange);
void rf_delete(rf_instance *inst);
void rf_reset(rf_instance *inst);         /* start values, not initialised */
void rf_refresh(rf_instance *inst);       /* recompute outputs and derivatives if dirty */
void rf_refresh_for(rf_instance *inst, const unsigned int vr[], size_t nvr);
int rf_exit_initialization(rf_instance *inst);  /* checks, start; RF_OK or worse */
int rf_do_step(rf_instance *inst, double t, double h);
/* 1 (after logging) if a value reference is not of `type` or, for set, not writable now */
int rf_bad_reference(rf_instance *inst, const unsigned int vr[], size_t nvr, char type, int set);
size_t rf_state_bytes(void);
void rf_save(const rf_instance *inst, unsigned char *blob);
int rf_restore(rf_instance *inst, const unsigned char *blob, size_t size);
/* FMU states of an instance: handed out (get, deserialise), checked (set, serialise, free) */
void *rf_state_new(rf_instance *inst);                      /* NULL (logged) if out of memory */
int rf_state_known(rf_instance *inst, const void *state, const char *call);  /* 0 after logging */
void rf_state_free(rf_instance *inst, void *state);
int rf_is_state(const unsigned char *bytes, size_t size);   /* bytes that rf_save wrote for this FMU */
/* The FMU state calls of both interfaces, `call` the function's name in messages; RF_OK or RF_ERROR */
int rf_get_fmu_state(rf_instance *inst, void **state, const char *call);
int rf_set_fmu_state(rf_instance *inst, void *state, const char *call);
int rf_free_fmu_state(rf_instance *inst, void **state, const char *call);
int rf_serialized_size(rf_instance *inst, void *state, size_t *size, const char *call);
int rf_serialize(rf_instance *inst, void *state, unsigned char bytes[], size_t size, const char *call);
int rf_deserialize(rf_instance *inst, const unsigned char bytes[], size_t size, void **state, const char *call);
/* Model Exchange: the continuous states and their derivatives, n checked against the model's count */
int rf_set_continuous_states(rf_instance *inst, const double x[], size_t n, const char *call);
int rf_get_continuous_states(rf_instance *inst, double x[], size_t n, const char *call);
int rf_get_derivatives(rf_instance *inst, double dx[], size_t n, const char *call);
/* Model Exchange events: the indicators (RF_ERROR after logging if n is not the model's count), and the
   event mode's discrete update (*states_changed: the model moved continuous states) */
int rf_event_indicators(rf_instance *inst, double z[], size_t n, const char *call);
int rf_update_discrete_states(rf_instance *inst, int *states_changed);

/* The interface's logger, under rf_log (which formats the message and picks the category by status):
   whether a message of `status` is delivered now (a logger given, and logging on or an error), and its
   delivery */
int rf_log_wanted(const rf_instance *inst, int status);
void rf_log_send(rf_instance *inst, int status, const char *category, const char *message);

#endif
