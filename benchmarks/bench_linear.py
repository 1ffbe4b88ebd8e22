"""Benchmark: trim + 16-state linearisation at hover (target: median under 20 ms after the first call).

Run: python benchmarks/bench_linear.py [--vehicle crazyflie] [--repeat 200]

The first call builds and caches the casadi Functions for the parameter set; later
calls only evaluate them, so the figure of merit is the median of the later calls.
"""

import argparse
import statistics
import time

from rotorfmu.linear import linearize, trim
from rotorfmu.linear.symbolic import Vehicle


def measure(vehicle, repeat):
    """(first call s, median later call s, each of trim and linearize separately)."""
    start = time.perf_counter()
    op = trim(vehicle)
    linearize(vehicle, op)
    first = time.perf_counter() - start
    both, trims, lins = [], [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        op = trim(vehicle)
        t1 = time.perf_counter()
        linearize(vehicle, op)
        t2 = time.perf_counter()
        both.append(t2 - t0)
        trims.append(t1 - t0)
        lins.append(t2 - t1)
    return first, statistics.median(both), statistics.median(trims), statistics.median(lins)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicle", default="crazyflie")
    parser.add_argument("--repeat", type=int, default=200)
    args = parser.parse_args(argv)
    Vehicle(args.vehicle)  # import-time costs out of the first call
    first, median, trim_median, lin_median = measure(args.vehicle, args.repeat)
    print(f"{args.vehicle}: first call {first * 1e3:.1f} ms (builds the casadi Functions)")
    print(
        f"  trim + 16-state linearize, median of {args.repeat}: {median * 1e3:.2f} ms "
        f"(trim {trim_median * 1e3:.2f} ms, linearize {lin_median * 1e3:.2f} ms); target < 20 ms: "
        f"{'met' if median < 0.020 else 'MISSED'}"
    )
    return 0 if median < 0.020 else 1


if __name__ == "__main__":
    raise SystemExit(main())
