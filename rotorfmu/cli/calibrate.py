"""``rotorfmu calibrate``: fit a vehicle to real flight logs and write its SSP parameter sets."""

from ..errors import UserError


def add_parser(subparsers):
    """Register ``calibrate`` with the command line's sub-parsers."""
    parser = subparsers.add_parser(
        "calibrate",
        help="fit a vehicle to real flight logs; write its SSP parameter sets",
        description="Fit the motor map, lag, drag, centre of mass, inertia and IMU biases to real flight "
        "logs (least squares over all of them at once) and write the parameter set of the PWM-driven plant "
        "ssp/crazyflie_pwm.ssd (OUT: esc.*, motors.*, vehicle.*), beside it the Multirotor, Motors and IMU "
        "sets (OUT_vehicle.ssv, OUT_motors.ssv, OUT_imu.ssv), a JSON record with the uncertainties and a "
        "residual figure.",
    )
    parser.add_argument("flights", nargs="+", metavar="FLIGHT", help="flight logs (CSV, optionally gzipped)")
    parser.add_argument("--vehicle", default="crazyflie", help="vehicle whose layout and scale are held (crazyflie)")
    parser.add_argument("--format", default="nanobench", help="log format (default: nanobench)")
    parser.add_argument("--every", type=int, default=1, metavar="N", help="fit every N-th flying row (default: 1)")
    parser.add_argument("--out", required=True, help="the fitted system's parameter set, e.g. fitted.ssv")
    parser.add_argument("--plot", help="residual figure (default: beside --out, <name>_residuals.png)")
    parser.set_defaults(run=run)


def run(args):
    """Read, fit, write, report."""
    from pathlib import Path

    from ..calibration import fit, logs, model, parameters, report
    from ..cosim.files import check_output_path

    if args.vehicle not in model.VEHICLES:
        raise UserError(f"--vehicle {args.vehicle}: choose one of {', '.join(model.VEHICLES)}")
    if args.every < 1:
        raise UserError(f"--every {args.every}: must be >= 1")
    out = check_output_path(args.out, "--out")
    files = parameters.paths(out)
    plot = Path(args.plot) if args.plot else out.with_name(out.stem + "_residuals.png")
    flights = logs.read_logs(args.flights, args.format)
    result = fit.fit(flights, model.VEHICLES[args.vehicle](), every=args.every)
    parameters.write_parameter_sets(result, out)
    rows = report.residual_table(result, flights)
    report.plot_residuals(rows, plot)
    print(report.format_table(result, rows))
    written = [files["system"], *(files[key].name for key in ("vehicle", "motors", "imu", "report")), plot]
    print(f"wrote {', '.join(map(str, written))}")
