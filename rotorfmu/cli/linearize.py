"""``rotorfmu linearize``: trim a vehicle and print the operating point and the modes.

``--json`` adds the matrices A, B, C, D with the names of the states, inputs and
outputs; ``--mat FILE`` writes them with the operating point as a MATLAB file
(``scipy.io.savemat``). Whatever casadi's solvers print (they write to the C file
descriptors, not to Python's streams) is captured and shown only with ``--verbose``.
A reader that closes the pipe early (``| head``) ends the command quietly.
"""

import contextlib
import json
import math
import os
import sys
import tempfile

from ..errors import UserError
from ..parsing import real


def add_parser(subparsers):
    """Register ``linearize`` with the command line's sub-parsers."""
    from ..parameters import AIRCRAFT, VEHICLES

    parser = subparsers.add_parser(
        "linearize",
        help="trim a vehicle and print its linear modes",
        description="Trim a vehicle (hover, forward flight or steady wind), linearise the "
        "equations there and print the operating point and the modes.",
    )
    parser.add_argument(
        "--vehicle",
        default="crazyflie",
        choices=sorted(VEHICLES) + sorted(AIRCRAFT),
        help="vehicle parameter set (default: crazyflie; aerosonde is a fixed wing)",
    )
    parser.add_argument(
        "--speed", type=real, default=0.0, metavar="V", help="forward speed along the heading, m/s (default: 0, hover)"
    )
    parser.add_argument(
        "--wind",
        type=real,
        nargs=3,
        default=(0.0, 0.0, 0.0),
        metavar=("WX", "WY", "WZ"),
        help="steady wind in the world frame, m/s",
    )
    parser.add_argument(
        "--gamma",
        type=real,
        default=None,
        metavar="DEG",
        help="an aircraft's flight-path angle, deg (climb > 0)",
    )
    parser.add_argument(
        "--radius",
        type=real,
        default=None,
        metavar="R",
        help="an aircraft's turn radius, m (> 0 right)",
    )
    parser.add_argument("--yaw", type=real, default=0.0, metavar="DEG", help="heading, deg")
    parser.add_argument(
        "--no-motors", action="store_true", help="12-state model (rotor speeds as inputs) instead of 12 + n states"
    )
    parser.add_argument(
        "--json", action="store_true", help="print JSON instead of text: the operating point, the modes and A, B, C, D"
    )
    parser.add_argument(
        "--mat",
        metavar="FILE",
        help="also write A, B, C, D, the signal names and the operating point to a MATLAB .mat file",
    )
    parser.add_argument(
        "--wind-inputs",
        action="store_true",
        help="append the wind (wind_x, wind_y, wind_z) as inputs: B_w as the last columns of B",
    )
    parser.add_argument("--verbose", action="store_true", help="show what casadi's solvers printed")
    parser.set_defaults(run=run)
    return parser


def _finite(value):
    return value if isinstance(value, (int, float)) and math.isfinite(value) else None


def _mode_dict(mode):
    return {
        "eigenvalue": [mode.eigenvalue.real + 0.0, mode.eigenvalue.imag + 0.0],
        "multiplicity": mode.multiplicity,
        "kind": mode.kind,
        "time_constant": _finite(mode.time_constant),
        "natural_frequency": _finite(mode.natural_frequency),
        "damping": _finite(mode.damping),
        "label": mode.label,
        "participation": mode.participation,
    }


@contextlib.contextmanager
def _captured(into):
    """Send what C code writes to file descriptors 1 and 2 into the list ``into`` (one string)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    with tempfile.TemporaryFile(mode="w+b") as sink:
        try:
            os.dup2(sink.fileno(), 1)
            os.dup2(sink.fileno(), 2)
            yield
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
            sink.seek(0)
            into.append(sink.read().decode(errors="replace"))


def _matrices(sys_):
    return {
        "A": sys_.A.tolist(),
        "B": sys_.B.tolist(),
        "C": sys_.C.tolist(),
        "D": sys_.D.tolist(),
        "states": list(sys_.state_labels),
        "inputs": list(sys_.input_labels),
        "outputs": list(sys_.output_labels),
    }


def write_mat(path, sys_, op):
    """A, B, C, D, the names and the operating point as a MATLAB file (scipy.io.savemat)."""
    import numpy as np
    import scipy.io

    point = {
        k: (np.asarray(v, dtype=float) if isinstance(v, list) else v) for k, v in op.as_dict().items() if v is not None
    }
    names = {
        key: np.array(getattr(sys_, f"{key[:-1]}_labels"), dtype=object) for key in ("states", "inputs", "outputs")
    }
    try:
        scipy.io.savemat(
            path,
            {
                "A": np.asarray(sys_.A),
                "B": np.asarray(sys_.B),
                "C": np.asarray(sys_.C),
                "D": np.asarray(sys_.D),
                **names,
                "operating_point": point,
                "x0": op.state(motors=sys_.nstates > 12),
                "u0": np.asarray(op.rotor_speeds),
            },
            oned_as="column",
        )
    except OSError as error:
        raise UserError(f"--mat {path}: cannot write it ({error.strerror or error})") from None


def _emit(text):
    """Print ``text``; if the reader has gone (closed pipe), stop quietly."""
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    except BrokenPipeError:
        # nobody reads any more: point stdout at /dev/null so the exit flush is silent too
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


def run(args):
    """Trim, linearise, print; raise UserError if there is no trim."""
    if getattr(args, "mat", None):
        from .outputs import guard_outputs

        guard_outputs({"--mat": args.mat}, {})  # before the trim: a path it cannot write is refused at once
    from ..linear import TrimError, linearize, trim
    from ..linear.analysis import controllability, modes
    from ..parameters import AIRCRAFT

    if args.vehicle in AIRCRAFT:
        from .linearize_aircraft import run as run_aircraft

        return run_aircraft(args, _emit)
    for name in ("gamma", "radius"):
        if getattr(args, name, None) is not None:
            raise UserError(f"--{name} applies to an aircraft ({', '.join(AIRCRAFT)}), not to {args.vehicle}")
    for name, value in (("--speed", args.speed), ("--yaw", args.yaw), ("--wind", sum(args.wind))):
        if not math.isfinite(value):
            raise UserError(f"{name} must be finite")
    yaw = math.radians(args.yaw)
    velocity = (args.speed * math.cos(yaw), args.speed * math.sin(yaw), 0.0)
    motors = not args.no_motors
    chatter = []
    try:
        with _captured(chatter):
            try:
                op = trim(args.vehicle, velocity=velocity, wind=tuple(args.wind), yaw=yaw)
            except TrimError as error:  # the numerical library's ValueError: here the user's request
                raise UserError(str(error)) from None
            sys_ = linearize(args.vehicle, op, motors=motors, wind_input=getattr(args, "wind_inputs", False))
    finally:
        if getattr(args, "verbose", False) and chatter and chatter[0].strip():
            sys.stderr.write("casadi:\n" + chatter[0])
    found = modes(sys_)
    ctrb = controllability(sys_)
    if getattr(args, "mat", None):
        write_mat(args.mat, sys_, op)
    if args.json:
        _emit(
            json.dumps(
                {
                    "operating_point": op.as_dict(),
                    "states": list(sys_.state_labels),
                    "inputs": list(sys_.input_labels),
                    "modes": [_mode_dict(m) for m in found],
                    "controllable_rank": ctrb.rank,
                    **_matrices(sys_),
                },
                indent=2,
            )
            + "\n"
        )
        return
    lines = [
        f"{args.vehicle}: velocity ({', '.join(f'{c:g}' for c in op.v)}) m/s, "
        f"wind ({', '.join(f'{c:g}' for c in op.wind)}) m/s  [{op.method}, residual {op.residual:.1e}]",
        f"  roll {math.degrees(op.roll):.4f} deg, pitch {math.degrees(op.pitch):.4f} deg, "
        f"yaw {math.degrees(op.yaw):.4f} deg, tilt {math.degrees(op.tilt):.4f} deg",
        "  rotor speeds " + ", ".join(f"{s:.4f}" for s in op.rotor_speeds) + " rad/s",
        f"  q [qx, qy, qz, qw] = [{', '.join(f'{c:.6f}' for c in op.q)}]",
        f"modes of the {sys_.nstates}-state model ({'commanded' if motors else 'actual'} rotor speeds in; "
        f"controllable rank {ctrb.rank}/{ctrb.n}):",
    ]
    lines += ["  " + mode.describe() for mode in found]
    if getattr(args, "mat", None):
        lines.append(f"wrote {args.mat}")
    _emit("\n".join(lines) + "\n")
