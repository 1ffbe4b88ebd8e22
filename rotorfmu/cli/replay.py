"""``rotorfmu replay``: a real flight on a fitted vehicle, its accelerometer and open-loop positions ahead."""

from ..errors import UserError


def add_parser(subparsers):
    """Register ``replay`` with the command line's sub-parsers."""
    parser = subparsers.add_parser(
        "replay",
        help="predict a real flight's accelerometer and positions ahead on a fitted vehicle",
        description="For every row of a flight log: the fitted model's body-frame specific force from the "
        "logged PWM, voltage and state, and the position HORIZON seconds ahead from flying the PWM-driven "
        "plant (ssp/crazyflie_pwm.ssd: the PwmMotorMap, Motors and Multirotor FMUs with the fitted set) "
        "open loop on the logged PWM and voltage from that row's state; beside them the measured values. "
        "The flight is first trimmed on its takeoff (its first 2 s airborne give its centre of mass and "
        "accelerometer x, y bias, which move from flight to flight).",
    )
    parser.add_argument("flight", metavar="FLIGHT", help="a flight log (CSV, optionally gzipped)")
    parser.add_argument("--parameters", required=True, help="the fitted vehicle's parameter set (rotorfmu calibrate)")
    parser.add_argument("--horizon", type=float, default=0.5, metavar="H", help="seconds ahead (default: 0.5)")
    parser.add_argument("--format", default="nanobench", help="log format (default: nanobench)")
    parser.add_argument("--every", type=int, default=1, metavar="N", help="open-loop flights from every N-th row")
    parser.add_argument("--out", required=True, help="the prediction table, CSV")
    parser.add_argument("--plot", help="the simulated vs real IMU figure (PNG)")
    parser.set_defaults(run=run)


def run(args):
    """Read, replay, write, summarise."""
    from pathlib import Path

    from ..calibration import fit as fitting
    from ..calibration import logs, parameters, replay, report
    from ..cosim.files import check_output_path

    if args.every < 1:
        raise UserError(f"--every {args.every}: must be >= 1")
    if not args.horizon > 0:
        raise UserError(f"--horizon {args.horizon:g}: must be > 0 s")
    out = check_output_path(args.out, "--out")
    files = parameters.paths(Path(args.parameters))
    if not files["system"].is_file():
        raise UserError(f"--parameters {args.parameters}: not found")
    fit = parameters.read_fit(files["system"])
    log = logs.read_log(args.flight, args.format)
    fit = fitting.trim(fit, log)  # its own centre of mass and accelerometer x, y bias, from its takeoff
    table = replay.replay(fit, files, log, args.horizon, args.every)
    replay.write_csv(table, out)
    if args.plot:
        report.plot_imu(log, table, check_output_path(args.plot, "--plot"))
    accel, position = replay.errors(table, log)
    print(
        f"{log.name}: accelerometer RMSE x {accel[0]:.3f}, y {accel[1]:.3f}, z {accel[2]:.3f} m/s^2; "
        f"{args.horizon:g} s open-loop position RMSE {position:.3f} m; wrote {out}"
    )
