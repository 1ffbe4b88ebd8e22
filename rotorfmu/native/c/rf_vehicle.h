/*
 * rf_vehicle.h: the checks of rotorfmu/fmu_runtime/vehicle.py and slots.py, for
 * the FMUs that declare the vehicle block (vehicle_variables(): mass, Ixx, Iyy, Izz,
 * Ixy, Ixz, Iyz, num_rotors, rotor_pos[8,3], rotor_directions[8], k_eta, k_m, g, in
 * this order from value reference vr_mass on; the generator asserts the order) and
 * the drag block (c_Dx, c_Dy, c_Dz, k_d, k_z, k_h, k_flap from vr_c_Dx on).
 */
#ifndef RF_VEHICLE_H
#define RF_VEHICLE_H

#include "rf_model.h"

#define RF_MAX_ROTORS 8
#define RF_NUM_ROTORS(vr_mass) ((vr_mass) + 7)
#define RF_ROTOR_POS(vr_mass) ((vr_mass) + 8)
#define RF_ROTOR_DIRECTIONS(vr_mass) ((vr_mass) + 32)
#define RF_K_ETA(vr_mass) ((vr_mass) + 40)
#define RF_K_M(vr_mass) ((vr_mass) + 41)

int rf_check_vehicle(rf_instance *inst, int vr_mass);
int rf_check_drag(rf_instance *inst, int vr_c_Dx);
int rf_check_speed_range(rf_instance *inst, int vr_min, int vr_max);
int rf_check_rotor_slots(rf_instance *inst, int vr_num_rotors, int vr_rotor_pos, int vr_rotor_directions);
/* 1 if the n x n matrix (rows) is singular under Gaussian elimination with partial pivoting */
int rf_singular(double *a, int n);

#endif
