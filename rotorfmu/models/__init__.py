"""The equations of rotorfmu, written once.

Every module here is plain scalar Python: it needs only the standard library and
evaluates on floats (inside the FMUs) and on casadi ``SX`` symbols (in
:mod:`rotorfmu.linear`). The few elementary functions that differ between the two
come from :mod:`.scalar`. Imports inside this package are relative, so the FMU
builder can copy the folder into an FMU's ``resources/`` under another name.

Modules
-------
scalar      sqrt, sin, cos, exp, atan2, floor_mod, a norm with a finite derivative at zero
vec3        3-vectors and 3x3 matrices as tuples
rotation    quaternions [qx, qy, qz, qw] and rotation matrices
multirotor  Newton-Euler rigid body with RotorPy's aerodynamic wrench, n rotors
motors      first-order motor lag, command clipping, the within-step rotor speed
integrators fixed-step Runge-Kutta 4
checks      physical bounds on parameters, shared by vehicles and FMUs
allocation  rotor thrusts <-> collective thrust and moments, n rotors; a small linear solver
control_abstractions  RotorPy's vehicle command levels (motor speeds ... cmd_acc) -> motor speeds
se3_control RotorPy 3.0.0's geometric SE(3) tracking controller
trajectories  flat outputs of hover, 3-D circle, 2-D Lissajous, constant speed
minsnap     minimum-snap piecewise 7th-order polynomials through waypoints
wind        RotorPy's wind profiles and MIL-F-8785C Dryden turbulence, exactly discretised
linear_control  a linear controller about an operating point: state error, rotor commands, controller state
"""
