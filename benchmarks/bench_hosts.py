"""Other FMI hosts flying ``rotorfmu pack``'s archives: how far from the circle, and how long.

Run: python benchmarks/bench_hosts.py [--stop-time 10]

``rotorfmu pack`` packs ``ssp/quadrotor.ssd`` (pythonfmu FMUs) and
``ssp/quadrotor_native.ssd`` (native C FMUs); each archive runs unchanged at the step it
declares (2 ms) in libcosim (``tests/support/libcosim_run.py``, its own process), in Ecos
(ecospy, its own process) and in rotorfmu's master with ``algorithm="jacobi"`` (the
scheme of both) and Gauss-Seidel. For each run: the largest distance of the vehicle from
rotorfmu's default flight (Gauss-Seidel at the system's 10 ms step) and from RotorPy
3.0.0's flight of the circle (its vehicle at rtol 1e-10), at the 10 ms samples, and the
wall time. For comparison, rotorfmu's Jacobi master at the system's own 10 ms step.
"""

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
TESTS = ROOT / "tests"
SSP = ROOT / "ssp"
NAMES = [f"vehicle.x[{i}]" for i in (1, 2, 3)]

ECOSPY = """
import json, sys
from ecospy import EcosSimulation
step, stop = float(sys.argv[2]), float(sys.argv[3])
with EcosSimulation(ssp_path=sys.argv[1], step_size=step) as sim:
    sim.init()
    for k in range(round(stop / step) + 1):
        if k:
            sim.step()
        rows.append([sim.get_time()] + [sim.get_real(f"vehicle::x[{i}]") for i in (1, 2, 3)])
print(json.dumps(rows))
"""


def pack(ssd, out):
    subprocess.run([sys.executable, "-m", "rotorfmu", "pack", str(ssd), "--out", str(out)], check=True)
    from rotorfmu.cosim.system import load_system

    return load_system(out).step_size


def ours(path, algorithm, stop, step=None):
    from rotorfmu.cosim import Master, load_system

    system = load_system(path, step_size=step, stop_time=stop)
    with Master(system, algorithm=algorithm, record=NAMES) as master:
        results = master.run()
    return np.asarray(results.time), np.column_stack([results[n] for n in NAMES])


def libcosim(ssp, step, stop):
    done = subprocess.run(
        [sys.executable, "-m", "support.libcosim_run", str(ssp), str(round(stop / step)), *NAMES],
        cwd=TESTS,
        capture_output=True,
        text=True,
        check=True,
    )
    series = json.loads(done.stdout)
    return np.array(series[NAMES[0]][1]), np.column_stack([series[n][2] for n in NAMES])


def ecos(ssp, step, stop, cwd):
    done = subprocess.run(
        [sys.executable, "-c", ECOSPY, str(ssp), str(step), str(stop)],
        cwd=cwd,
        capture_output=True,
        text=True,
        check=True,
    )
    rows = np.array(json.loads(done.stdout.splitlines()[-1]))
    return rows[:, 0], rows[:, 1:]


def rotorpy_circle(stop):
    sys.path.insert(0, str(TESTS))
    from support.flights import rotorpy_flight

    return rotorpy_flight(stop)


def distances(times, positions, default, rotorpy):
    reference_t, reference_x = default
    index = np.searchsorted(times, reference_t - 1e-9)
    keep = index < len(times)
    flown = positions[index[keep]]
    n = len(flown)
    return (
        float(np.max(np.linalg.norm(flown - reference_x[:n], axis=1))),
        float(np.max(np.linalg.norm(flown - rotorpy[:n], axis=1))),
        float(times[index[keep][-1]]),
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop-time", type=float, default=10.0)
    args = parser.parse_args()
    stop = args.stop_time
    rotorpy = rotorpy_circle(stop)
    with tempfile.TemporaryDirectory() as tmp:
        for ssd in ("quadrotor.ssd", "quadrotor_native.ssd"):
            ssp = Path(tmp) / ssd.replace(".ssd", ".ssp")
            step = pack(SSP / ssd, ssp)
            default = ours(SSP / ssd, "gauss-seidel", stop)
            runs = {
                "rotorfmu jacobi at 10 ms": (ours, SSP / ssd, "jacobi", stop),
                "rotorfmu gauss-seidel": (ours, ssp, "gauss-seidel", stop),
                "rotorfmu jacobi": (ours, ssp, "jacobi", stop),
                "libcosim": (libcosim, ssp, step, stop),
                "Ecos (ecospy)": (ecos, ssp, step, stop, tmp),
            }
            for host, (run, *arguments) in runs.items():
                began = time.perf_counter()
                times, positions = run(*arguments)
                wall = time.perf_counter() - began
                from_default, from_rotorpy, end = distances(times, positions, default, rotorpy)
                h = 0.01 if "10 ms" in host else step
                print(
                    f"{host:26s} {ssd:22s} step {h * 1e3:4g} ms: {from_default:9.3g} m from the default flight, "
                    f"{from_rotorpy:9.3g} m from RotorPy's, to t = {end:g} s, {wall:6.2f} s wall",
                    flush=True,
                )


if __name__ == "__main__":
    main()
