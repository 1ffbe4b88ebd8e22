/*
 * multirotor_model.c: the native Multirotor (twin: fmus/multirotor_fmu.py).
 *
 * doStep: `substeps` RK4 sub-steps of the generated Multirotor_substep_<n> (the rotor
 * speed inside the step per rotor_coupling), then the quaternion renormalised, as
 * rotorfmu.models.multirotor.step. Outputs v_dot, w_dot and, for Model Exchange, the
 * derivatives of the states x, v, q, w come from Multirotor_derivative_<n> at the
 * rotor speed inputs (rf_body.h). Ground contact (enable_ground, rf_ground.h): the normal
 * force is in the generated derivatives; after a step that ends at z <= 0.001 m the vehicle
 * is put on the ground as rotorfmu.models.multirotor.ground_contact (level at its heading by
 * Multirotor_level). In Model Exchange the contact is an event (the indicator
 * ground_indicator, the discrete state landed).
 */
#include "Multirotor_equations.h"
#include "Multirotor_vars.h"
#include "rf_body.h"

static const rf_casadi substep[RF_MAX_ROTORS + 1] = {
    0, 0, 0, Multirotor_substep_3, Multirotor_substep_4, Multirotor_substep_5, Multirotor_substep_6,
    Multirotor_substep_7, Multirotor_substep_8};

static int check(rf_instance *inst) {
    if (rf_body_check(inst)) return RF_ERROR;
    return rf_check_integer_between(inst, VR_rotor_coupling, 0, 2);
}

static int step(rf_instance *inst, double t, double h) { return rf_body_step(inst, t, h, substep); }

static const int state_vrs[RF_BODY] = {VR_x, VR_x + 1, VR_x + 2, VR_v, VR_v + 1, VR_v + 2, VR_q,
                                       VR_q + 1, VR_q + 2, VR_q + 3, VR_w, VR_w + 1, VR_w + 2};
static const int derivative_vrs[RF_BODY] = {VR_der,     VR_der + 1, VR_der + 2, VR_der + 3,  VR_der + 4,
                                            VR_der + 5, VR_der + 6, VR_der + 7, VR_der + 8,  VR_der + 9,
                                            VR_der + 10, VR_der + 11, VR_der + 12};

const rf_model rf_the_model = {
    RF_IDENTIFIER, RF_GUID, RF_N_VARIABLES, rf_variables, 0,
    RF_BODY, state_vrs, derivative_vrs,
    check, rf_body_start, step, rf_body_outputs, 0, 0,
    1, rf_body_event_indicators, rf_body_event};
