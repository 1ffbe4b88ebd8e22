"""``rotorfmu linearize --vehicle aerosonde``: trim a fixed wing; its trim, modes, transfer functions.

``--speed`` is the airspeed (m/s), ``--gamma`` the flight-path angle (deg), ``--radius``
the turn radius (m). ``--json`` carries the operating point (``alpha``, ``elevator``,
``throttle``, ...), the 12-state A, B, C, D with their names, the book's longitudinal and
lateral parts, the transfer-function coefficients and the autopilot gains.
"""

import json
import math
import sys

from ..errors import UserError


def _part(sys_):
    return {
        "states": list(sys_.state_labels),
        "inputs": list(sys_.input_labels),
        "A": sys_.A.tolist(),
        "B": sys_.B.tolist(),
    }


def run(args, emit):
    """Trim and linearise an aircraft; ``emit`` prints (the caller's, quiet on a closed pipe)."""
    from ..linear import aircraft as ac

    if args.speed == 0.0:
        raise UserError(f"--speed is the airspeed of {args.vehicle} and must be given (e.g. --speed 25 m/s)")
    if (
        any(args.wind)
        or args.yaw
        or args.no_motors
        or getattr(args, "wind_inputs", False)
        or getattr(args, "mat", None)
    ):
        raise UserError(
            f"--wind, --yaw, --no-motors, --wind-inputs and --mat apply to multirotors, not to {args.vehicle}"
        )
    for name, value in (("--speed", args.speed), ("--gamma", args.gamma or 0.0), ("--radius", args.radius or 1.0)):
        if not math.isfinite(value):
            raise UserError(f"{name} must be finite")
    gamma = math.radians(args.gamma or 0.0)
    radius = math.inf if args.radius is None else args.radius
    from .linearize import _captured

    chatter = []
    try:
        with _captured(chatter):  # casadi's solvers write to the C file descriptors
            try:
                op = ac.trim(args.vehicle, args.speed, gamma=gamma, radius=radius)
            except ac.AircraftTrimError as error:  # the numerical library's ValueError: here the user's request
                raise UserError(f"--vehicle {args.vehicle}: {error}") from None
            sys_ = ac.linearize(args.vehicle, op)
    finally:
        if getattr(args, "verbose", False) and chatter and chatter[0].strip():
            sys.stderr.write("casadi:\n" + chatter[0])
    found = ac.modes(sys_)
    tf = ac.transfer_coefficients(args.vehicle, op)
    gains = ac.design_autopilot(args.vehicle, op)
    if args.json:
        emit(
            json.dumps(
                {
                    "operating_point": op.as_dict(),
                    "states": list(sys_.state_labels),
                    "inputs": list(sys_.input_labels),
                    "modes": [m.as_dict() for m in found],
                    "A": sys_.A.tolist(),
                    "B": sys_.B.tolist(),
                    "C": sys_.C.tolist(),
                    "D": sys_.D.tolist(),
                    "outputs": list(sys_.output_labels),
                    "longitudinal": _part(ac.longitudinal(sys_)),
                    "lateral": _part(ac.lateral(sys_)),
                    "transfer_functions": tf,
                    "autopilot": gains.as_dict(),
                },
                indent=2,
            )
            + "\n"
        )
        return
    turn = "straight" if math.isinf(radius) else f"turn radius {radius:g} m"
    lines = [
        f"{args.vehicle}: Va {op.Va:g} m/s, gamma {math.degrees(op.gamma):g} deg, {turn}  [residual {op.residual:.1e}]",
        f"  alpha {math.degrees(op.alpha):.4f} deg, beta {math.degrees(op.beta):.4f} deg, "
        f"phi {math.degrees(op.phi):.4f} deg, theta {math.degrees(op.theta):.4f} deg",
        f"  elevator {math.degrees(op.elevator):.4f} deg, aileron {math.degrees(op.aileron):.4f} deg, "
        f"rudder {math.degrees(op.rudder):.4f} deg, throttle {op.throttle:.6f}",
        "modes (12-state model, longitudinal u w q theta h, lateral v p r phi psi):",
        *("  " + m.describe() for m in found),
        "transfer functions (Beard & McLain ch. 5): " + ", ".join(f"{name} {value:.6g}" for name, value in tf.items()),
    ]
    emit("\n".join(lines) + "\n")
