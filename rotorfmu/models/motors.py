"""Motors as a first-order lag, and the rotor speed inside a coupling step.

The commanded speed is clipped to the motor's range, then the rotor follows it with
time constant tau_m:

    w_c    = clip(w_cmd, rotor_speed_min, rotor_speed_max)
    dw/dt  = (w_c - w) / tau_m

Over a step of length h with w_c held, the exact response is

    w(t + h) = w_c + (w(t) - w_c) exp(-h / tau_m).

A rigid body integrated apart from its motors sees the rotor speed between two
communication points only through what the motors hand over at the start: w_0 and
dw/dt_0. How it fills in the step is the *coupling*:

    ZERO_ORDER_HOLD   w(s) = w_0
    LINEAR            w(s) = w_0 + s dw/dt_0
    FIRST_ORDER_LAG   w(s) = w_0 + tau_m dw/dt_0 (1 - exp(-s / tau_m))

The last one is the exact motor response, so the split system integrates the same
trajectory as RotorPy's joint state.
"""

from .scalar import clip, exp, where

ZERO_ORDER_HOLD = 0
LINEAR = 1
FIRST_ORDER_LAG = 2
COUPLINGS = {ZERO_ORDER_HOLD: "zero-order hold", LINEAR: "linear", FIRST_ORDER_LAG: "first-order lag"}


def clipped_command(cmd, rotor_speed_min, rotor_speed_max):
    """The speed the motor can actually aim for."""
    return clip(cmd, rotor_speed_min, rotor_speed_max)


def motor_derivative(speed, target, tau_m):
    """dw/dt = (w_c - w) / tau_m for one motor."""
    return (target - speed) / tau_m


def motor_step(speed, target, tau_m, h):
    """Exact rotor speed after time h with the target held."""
    return target + (speed - target) * exp(-h / tau_m)


def rotor_speed_in_step(coupling, speed, speed_dot, tau_m, s):
    """Rotor speed a time s into a coupling step, as the coupling reconstructs it."""
    if coupling == FIRST_ORDER_LAG:
        return speed + tau_m * speed_dot * (1.0 - exp(-s / tau_m))
    if coupling == LINEAR:
        return speed + s * speed_dot
    return speed


PWM_FULL_SCALE = 65535.0  # the Crazyflie's PWM count of a 100 % duty cycle (16 bits)
# the coefficients of pwm_speed_command a motor map may have (the PwmMotorMap FMU's declared bounds)
PWM_MAP_RANGE = {"omega_0": (-1000.0, 2000.0), "k_pwm": (0.0, 10000.0), "k_pwm_volt": (-3000.0, 3000.0)}


def duty_cycle(pwm_counts, full_scale=PWM_FULL_SCALE):
    """The duty cycle in [0, 1] of a PWM count (0 .. ``full_scale``)."""
    return pwm_counts / full_scale


def pwm_speed_command(pwm, battery_voltage, omega_0, k_pwm, k_pwm_volt):
    """The rotor speed a brushed motor driven at duty cycle ``pwm`` settles to, rad/s.

    Forster's affine map of the Crazyflie (``w = omega_0 + k PWM``) with its slope affine
    in the battery voltage V:

        w_c = omega_0 + pwm (k_pwm + k_pwm_volt V)

    Parameters
    ----------
    pwm : float or casadi symbol
        Duty cycle in [0, 1] (the logged PWM over its full scale); 0 commands 0.
    battery_voltage : float or casadi symbol
        V, in volts.
    omega_0, k_pwm, k_pwm_volt : float or casadi symbol
        rad/s, rad/s and rad/(s V).
    """
    return where(pwm > 0, omega_0 + pwm * (k_pwm + k_pwm_volt * battery_voltage), 0.0)
