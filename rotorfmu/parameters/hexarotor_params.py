"""A 550 mm class hexarotor of rotorfmu's own (not in RotorPy).

A worked set for a six-rotor frame in the class of the DJI Flame Wheel F550 with
10 x 4.5 in propellers. The numbers are engineering estimates, not a system
identification; each is derived here so a student can redo it:

- Geometry: motor axes on a circle of radius 0.275 m (F550: 550 mm motor to motor),
  rotor 1 at 30 deg (front left), then every 60 deg counter-clockwise, spin
  directions alternating +1, -1.
- Mass 1.5 kg: frame, six 2212-class motors and ESCs, a 4S 3300 mAh battery, a flight
  controller and a small payload.
- Inertia by lumped masses: six 0.075 kg motor+arm lumps at 0.275 m give
  6 * 0.075 * 0.275^2 = 0.0340 kg m^2 about z and half that about x and y; a
  0.95 kg central box of 0.15 x 0.15 x 0.08 m adds 0.0023 (x, y) and 0.0036 (z).
  Ixx = Iyy = 0.0193, Izz = 0.0376 kg m^2.
- Thrust coefficient: a 10 x 4.5 propeller gives about 8.8 N static thrust at
  8000 rpm (837 rad/s), k_eta = 8.8 / 837^2 = 1.26e-5 N/(rad/s)^2. Hover per rotor
  m g / 6 = 2.45 N, i.e. 441 rad/s.
- Yaw moment: a torque-to-thrust ratio of 0.016 m for that propeller class,
  k_m = 0.016 k_eta = 2.0e-7 N m/(rad/s)^2.
- Rotor drag k_d, k_z, translational lift k_h and parasitic drag c_D: the
  Hummingbird's values (8 in rotors) scaled by the rotor disc area ratio
  (10/8)^2 = 1.56 and, for c_D, by a frontal area about 2.5 times larger.
- Motor time constant 0.04 s (10 in propellers on 920 kV motors), speed range
  0 to 1000 rad/s, a thrust-to-weight ratio of 6 * 1.26e-5 * 1000^2 / 14.7 = 5.1.
- Attitude gains for the SE(3) law (normalised by the inertia, as RotorPy's are)
  chosen for a well damped attitude loop with that motor lag.
"""

import numpy as np

from ._geometry import ring

quad_params = {
    "mass": 1.5,
    "Ixx": 0.0193,
    "Iyy": 0.0193,
    "Izz": 0.0376,
    "Ixy": 0.0,
    "Iyz": 0.0,
    "Ixz": 0.0,
    "num_rotors": 6,
    "rotor_radius": 0.127,
    "rotor_pos": ring(0.275, 6, np.pi / 6),
    "rotor_directions": np.array([1, -1, 1, -1, 1, -1]),
    "rI": np.array([0, 0, 0]),
    "c_Dx": 1.25e-2,
    "c_Dy": 1.25e-2,
    "c_Dz": 2.5e-2,
    "k_eta": 1.26e-05,
    "k_m": 2.0e-07,
    "k_d": 1.86e-04,
    "k_z": 3.62e-04,
    "k_h": 5.3e-3,
    "k_flap": 0.0,
    "tau_m": 0.04,
    "rotor_speed_min": 0,
    "rotor_speed_max": 1000,
    "motor_noise_std": 0.0,
    "k_w": 5,
    "k_v": 10,
    "kp_att": 150,
    "kd_att": 20.0,
}
