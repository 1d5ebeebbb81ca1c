"""Drive the coupled system one communication step at a time from Python: the
stepping API of hsspfc_cosim.Simulator, which an external engine (a grid
simulator, a HELICS federate, a loop of your own) uses.

    cargo xtask bundle --host-only           # the FMUs into target/fmu
    .venv/bin/python examples/stepping.py

Here the "external engine" is a gust: from t = 20 s the turbine's wind input
is held at 10 m/s for 10 s (the controller keeps measuring the turbulent wind),
then released back to its connection. Stepping a whole run without any set()
gives bit for bit what Simulator.run gives (tests/test_stepping.py).
"""

import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import hsspfc_cosim  # noqa: E402
from study import coupling  # noqa: E402


def main() -> None:
    desc = coupling.reference_description(fmu_dir=str(ROOT / "target" / "fmu"), stop=60.0)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "system.toml"
        path.write_text(coupling.description_text(desc, "examples/stepping.py"))
        sim = hsspfc_cosim.Simulator(path)
        sim.initialize()                      # parameters and stop as for run()
        sim.step_until(20.0)                  # steps of the description's size (10 ms)
        print(f"t = {sim.time:5.1f} s  P_e = {sim.get('wt.P_e') / 1e3:6.1f} kW (turbulent wind)")
        sim.set("wt.v", 10.0)                 # hold a connected input: a constant source
        while sim.time < 30.0 - 1e-9:
            sim.step()                        # one communication step
        print(f"t = {sim.time:5.1f} s  P_e = {sim.get('wt.P_e') / 1e3:6.1f} kW (10 s of 10 m/s)")
        sim.release("wt.v")                   # back to the wind connection
        sim.step_until(60.0)
        print(f"t = {sim.time:5.1f} s  P_e = {sim.get('wt.P_e') / 1e3:6.1f} kW")
        signals = sim.terminate()             # the [record] rows since initialize()
        print(f"{len(signals['time'])} rows recorded; omega_r peak {signals['wt.omega_r'].max():.3f} rad/s")


if __name__ == "__main__":
    main()
