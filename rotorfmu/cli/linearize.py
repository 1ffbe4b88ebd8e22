"""``rotorfmu linearize``: trim a vehicle and print the operating point and the modes."""

import json
import math

from ..errors import UserError


def add_parser(subparsers):
    """Register ``linearize`` with the command line's sub-parsers."""
    from ..vehicles import VEHICLES

    parser = subparsers.add_parser(
        "linearize", help="trim a vehicle and print its linear modes",
        description="Trim a vehicle (hover, forward flight or steady wind), linearise the "
                    "equations there and print the operating point and the modes.")
    parser.add_argument("--vehicle", default="crazyflie", choices=sorted(VEHICLES),
                        help="vehicle parameter set (default: crazyflie)")
    parser.add_argument("--speed", type=float, default=0.0, metavar="V",
                        help="forward speed along the heading, m/s (default: 0, hover)")
    parser.add_argument("--wind", type=float, nargs=3, default=(0.0, 0.0, 0.0),
                        metavar=("WX", "WY", "WZ"), help="steady wind in the world frame, m/s")
    parser.add_argument("--yaw", type=float, default=0.0, metavar="DEG", help="heading, deg")
    parser.add_argument("--no-motors", action="store_true",
                        help="12-state model (rotor speeds as inputs) instead of 12 + n states")
    parser.add_argument("--json", action="store_true", help="print JSON instead of text")
    parser.set_defaults(run=run)
    return parser


def _finite(value):
    return value if isinstance(value, (int, float)) and math.isfinite(value) else None


def _mode_dict(mode):
    return {
        "eigenvalue": [mode.eigenvalue.real, mode.eigenvalue.imag],
        "multiplicity": mode.multiplicity, "kind": mode.kind,
        "time_constant": _finite(mode.time_constant),
        "natural_frequency": _finite(mode.natural_frequency), "damping": _finite(mode.damping),
        "label": mode.label, "participation": mode.participation,
    }


def run(args):
    """Trim, linearise, print; raise UserError if there is no trim."""
    from ..linear import linearize, trim
    from ..linear.analysis import controllability, modes

    for name, value in (("--speed", args.speed), ("--yaw", args.yaw), ("--wind", sum(args.wind))):
        if not math.isfinite(value):
            raise UserError(f"{name} must be finite")
    yaw = math.radians(args.yaw)
    velocity = (args.speed * math.cos(yaw), args.speed * math.sin(yaw), 0.0)
    op = trim(args.vehicle, velocity=velocity, wind=tuple(args.wind), yaw=yaw)
    motors = not args.no_motors
    sys = linearize(args.vehicle, op, motors=motors)
    found = modes(sys)
    ctrb = controllability(sys)
    if args.json:
        print(json.dumps({"operating_point": op.as_dict(), "states": list(sys.state_labels),
                          "inputs": list(sys.input_labels), "modes": [_mode_dict(m) for m in found],
                          "controllable_rank": ctrb.rank}, indent=2))
        return
    print(f"{args.vehicle}: velocity ({', '.join(f'{c:g}' for c in op.v)}) m/s, "
          f"wind ({', '.join(f'{c:g}' for c in op.wind)}) m/s  [{op.method}, residual {op.residual:.1e}]")
    print(f"  roll {math.degrees(op.roll):.4f} deg, pitch {math.degrees(op.pitch):.4f} deg, "
          f"yaw {math.degrees(op.yaw):.4f} deg, tilt {math.degrees(op.tilt):.4f} deg")
    print("  rotor speeds " + ", ".join(f"{s:.4f}" for s in op.rotor_speeds) + " rad/s")
    print(f"  q [qx, qy, qz, qw] = [{', '.join(f'{c:.6f}' for c in op.q)}]")
    print(f"modes of the {sys.nstates}-state model ({'commanded' if motors else 'actual'} rotor speeds in; "
          f"controllable rank {ctrb.rank}/{ctrb.n}):")
    for mode in found:
        print("  " + mode.describe())
