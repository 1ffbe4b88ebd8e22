"""A process that ran the FMUs exits cleanly.

pythonfmu 0.7.0's wrapper destroys its global interpreter state twice at process exit;
the heap corruption showed when a library with its own Fortran runtime (cvxopt, which
python-control imports) was loaded after a run: 'corrupted double-linked list', exit
134, in two runs out of three. The status gate lets that state go while the host runs
Python; this test runs the default system in fresh processes and wants exit code 0.
The master does the same for an FMU built by pythonfmu alone, which has no gate; valgrind
checks that nothing touches freed memory at exit there (glibc notices only now and then).
"""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

SYSTEM = Path(__file__).resolve().parents[1] / "ssp" / "quadrotor.ssd"
SCRIPT = f"""
from rotorfmu.cosim import Master
from rotorfmu.provision import build_on_demand
with Master({str(SYSTEM)!r}, resolve_fmu=build_on_demand) as master:
    master.run(0.5)
import cvxopt  # loads a second Fortran runtime after the run
print("done")
"""


@pytest.mark.parametrize("attempt", range(3))
def test_exit_code_is_zero_after_a_run(attempt):
    done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "done"


# A bare pythonfmu 0.7.0 FMU (no status gate, like the test toys or a user's own): its
# wrapper's static shared_ptr to the interpreter state is destroyed at exit, then its fini
# function finalizePythonInterpreter releases it again and decrements a count inside the
# freed block. Whether glibc notices depends on what reused that block (a flaky
# 'corrupted double-linked list' after a passing run); valgrind sees the write every time.
BARE_SCRIPTS = {
    "the master's FMU host": """
import sys
from rotorfmu.cosim.fmu import FmuInstance, load_model_description
folder, description = load_model_description(sys.argv[1])
for i in range(2):  # freed at once, as the master frees them at the end of a run or on a signal
    instance = FmuInstance(f"lag{i}", folder, description)
    instance.instantiate()
    instance.close()
print("done")
""",
    "fmpy.simulate_fmu": """
import sys
import fmpy
import rotorfmu  # its exit hook lets go of the state of whatever wrapper is loaded
fmpy.simulate_fmu(sys.argv[1], stop_time=0.3, output_interval=0.1)
print("done")
""",
}


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not installed")
@pytest.mark.parametrize("host", BARE_SCRIPTS)
def test_a_bare_pythonfmu_wrapper_touches_no_freed_memory_at_exit(host):
    from support.systems import toy_dir

    done = subprocess.run(
        [
            "valgrind",
            "--undef-value-errors=no",
            "--num-callers=8",
            sys.executable,
            "-c",
            BARE_SCRIPTS[host],
            str(toy_dir() / "ToyLag.fmu"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0 and done.stdout.strip() == "done", done.stderr[-3000:]
    reports = re.split(r"^==\d+== $", done.stderr, flags=re.M)  # valgrind ends each report with a bare prefix
    at_exit = [r for r in reports if "Invalid" in r and ("finalizePythonInterpreter" in r or "_dl_fini" in r)]
    assert not at_exit, "".join(at_exit)[:3000]
