"""The Aerosonde: casadi's exact trim against the book's optimiser, and the system on native FMUs.

Run: python benchmarks/bench_aircraft.py [--repeats 5] [--stop-time 10]

1. Trim at 25 m/s straight and level: ``rotorfmu.linear.aircraft.trim`` (casadi Newton
   on the twelve trim equations, the solver built once per parameter set) against the
   book's method as mavsim implements it, scipy's SLSQP minimising |f(x, u) - x_dot*|^2
   over the state and inputs with |v| = Va, v = 0 and wings level as constraints, on the
   same equations (:func:`slsqp_trim`). Medians of alternating runs, and the largest
   derivative each leaves.
2. ``ssp/aerosonde.ssd`` for ``--stop-time`` s (aircraft, autopilot, Dryden wind, sensors)
   on the pythonfmu FMUs and with the aircraft, the autopilot and the wind on their native
   twins (``rotorfmu.provision.resolve_native``; the sensors have none), medians of
   alternating runs through rotorfmu's master.
"""

import argparse
import math
import statistics
import time

import numpy as np


def slsqp_trim(p, Va=25.0):
    """The book's (mavsim's) trim: SLSQP on |f - x_dot*|^2, state and inputs free; (seconds, largest |f|)."""
    from scipy.optimize import minimize

    from rotorfmu.models import fixed_wing

    def residual(z):
        state = [0.0, 0.0, 0.0, z[0], 0.0, z[1], 0.0, z[2], 0.0, z[3], z[4], z[5]]
        return np.array(fixed_wing.derivatives_euler(p, state, tuple(z[6:10]))[2:])

    constraints = [{"type": "eq", "fun": lambda z: z[0] ** 2 + z[1] ** 2 - Va**2}]
    start = time.perf_counter()
    result = minimize(
        lambda z: float(residual(z) @ residual(z)),
        [Va, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5],
        method="SLSQP",
        constraints=constraints,
        options={"ftol": 1e-10, "maxiter": 1000},
    )
    return time.perf_counter() - start, float(np.max(np.abs(residual(result.x)))), result.x


def trims(repeats):
    from rotorfmu.linear import aircraft as ac
    from rotorfmu.models import fixed_wing
    from rotorfmu.parameters import aerosonde

    p = fixed_wing.FixedWingParams.from_dict(aerosonde)
    ac.trim("aerosonde", 25.0)  # builds the solver
    ours, theirs = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        op = ac.trim("aerosonde", 25.0)
        ours.append(time.perf_counter() - start)
        seconds, left, z = slsqp_trim(p)
        theirs.append(seconds)
    print(f"trim, casadi Newton: {1e3 * statistics.median(ours):.2f} ms, largest derivative left {op.residual:.1e}")
    print(
        f"trim, SLSQP (the book's method): {1e3 * statistics.median(theirs):.2f} ms, largest derivative left {left:.1e}"
    )
    print(f"  ratio {statistics.median(ours) / statistics.median(theirs):.3f}")
    print(f"  SLSQP's alpha {math.atan2(z[1], z[0]):.7f} rad against {op.alpha:.7f}")


def systems(repeats, stop_time):
    from rotorfmu.cosim import load_system, simulate
    from rotorfmu.paths import systems_dir
    from rotorfmu.provision import build_on_demand, resolve_native

    path = systems_dir() / "aerosonde.ssd"
    loaded = {
        "pythonfmu": load_system(path, stop_time=stop_time, resolve_fmu=build_on_demand),
        "native aircraft, autopilot and wind": load_system(path, stop_time=stop_time, resolve_fmu=resolve_native),
    }
    times = {name: [] for name in loaded}
    for system in loaded.values():
        simulate(system)  # warm-up
    for _ in range(repeats):
        for name, system in loaded.items():
            start = time.perf_counter()
            run = simulate(system)
            times[name].append(time.perf_counter() - start)
    base = statistics.median(times["pythonfmu"])
    for name, t in times.items():
        median = statistics.median(t)
        print(f"ssp/aerosonde.ssd {stop_time:g} s, {name}: {median:.3f} s ({median / base:.3f})")
    print(f"  final altitude {run['aircraft.altitude'][-1]:.3f} m")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--stop-time", type=float, default=10.0)
    args = parser.parse_args(argv)
    trims(args.repeats)
    systems(args.repeats, args.stop_time)


if __name__ == "__main__":
    main()
