"""A process that ran the FMUs exits cleanly.

pythonfmu 0.7.0's wrapper destroys its global interpreter state twice at process exit;
the heap corruption showed when a library with its own Fortran runtime (cvxopt, which
python-control imports) was loaded after a run: 'corrupted double-linked list', exit
134, in two runs out of three. The status gate lets that state go while the host runs
Python; this test runs the default system in fresh processes and wants exit code 0.
"""

import subprocess
import sys
from pathlib import Path

import pytest

SYSTEM = Path(__file__).resolve().parents[1] / "ssp" / "quadrotor.ssd"
SCRIPT = f"""
from rotorfmu.cosim import Master
from rotorfmu.cosim.provision import build_on_demand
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
