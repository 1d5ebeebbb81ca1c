"""The HELICS federation (study/federate.py): helics_broker and the federates as separate
processes on 127.0.0.1 (TCP core), against the in-process coupling with the same one-step
exchange delay; a federate killed mid-run and a broker that is not running end the others
with a clear error and a non-zero status (timeouts everywhere: nothing can hang)."""

import importlib.util
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import FMU_DIR, ROOT

# Found, not imported: the federates run in their own processes, and helics's native
# library loaded into the test process breaks libcosim's SSP loading in later tests
# (tests/test_ssp_and_masters.py: "Unable to create execution from path").
for _package in ("helics", "andes", "hsspfc_cosim"):
    if importlib.util.find_spec(_package) is None:
        pytest.skip(f"{_package} is not installed (cargo xtask test installs it)", allow_module_level=True)

BROKER = Path(sys.executable).parent / "helics_broker"
pytestmark = pytest.mark.skipif(not (FMU_DIR / "WindTurbine.fmu").exists() or not BROKER.exists(),
                                reason="the FMUs are not built, or helics_broker is missing")

STOP = 3.0


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_broker(port):
    return subprocess.Popen([str(BROKER), "-t", "tcp", "-f", "2", "--local_interface=127.0.0.1",
                             f"--port={port}", "--loglevel=error"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def federate(role, port, *extra, timeout=20):
    return subprocess.Popen([sys.executable, "-m", "study.federate", role, f"--port={port}", f"--timeout={timeout}",
                             *extra], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def stop(*procs):
    for p in procs:
        if p.poll() is None:
            p.kill()
        p.wait(timeout=10)


def test_the_federation_equals_the_in_process_coupling_with_one_step_of_delay(tmp_path):
    from study.grid.coupled import Scenario, run

    port = free_port()
    broker = start_broker(port)
    grid = federate("grid", port, f"--stop={STOP}", f"--out={tmp_path / 'grid.npz'}")
    plant = federate("plant", port, f"--stop={STOP}", f"--out={tmp_path / 'plant.npz'}")
    try:
        for p in (grid, plant):
            out, err = p.communicate(timeout=240)
            assert p.returncode == 0, err
    finally:
        stop(grid, plant, broker)
    g, pl = np.load(tmp_path / "grid.npz"), np.load(tmp_path / "plant.npz")
    local = run(Scenario(stop=STOP), FMU_DIR, delayed=True)
    assert np.array_equal(g["time"], local.rows["time"])
    assert np.array_equal(g["f_coi"], local.rows["f_coi"])
    assert np.array_equal(pl["p_plant"], local.rows["p_plant"])
    # The delay: the grid used the plant's power of the point before.
    assert np.array_equal(g["p_used"][2:], pl["p_plant"][1:-1])
    assert np.array_equal(pl["f_used"][2:], g["f_bus"][1:-1])
    # And the load step moved the frequency (the run is not trivially equal).
    assert g["f_coi"].min() < 59.95


def test_a_killed_federate_ends_the_other_with_a_clear_error(tmp_path):
    port = free_port()
    broker = start_broker(port)
    grid = federate("grid", port, "--stop=600", timeout=10)
    plant = federate("plant", port, "--stop=600", timeout=10)
    try:
        # Both executing, then the plant dies.
        assert plant.stdout.readline().strip() == "federate plant: executing"
        time.sleep(1.0)
        os.kill(plant.pid, signal.SIGKILL)
        out, err = grid.communicate(timeout=120)
    finally:
        stop(grid, plant, broker)
    print(err)
    assert grid.returncode != 0
    assert "federate grid:" in err
    assert any(s in err for s in ("stopped", "ended", "did not complete", "left")), err


def test_a_broker_that_is_not_running_is_a_clear_error():
    port = free_port()
    p = subprocess.run([sys.executable, "-m", "study.federate", "grid", f"--port={port}", "--timeout=3"],
                       cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode != 0
    assert f"cannot join the HELICS broker at tcp://127.0.0.1:{port}" in p.stderr or \
        "did not complete" in p.stderr, p.stderr
