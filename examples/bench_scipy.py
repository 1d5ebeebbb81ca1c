#!/usr/bin/env python3
"""What a researcher would otherwise run: the OMIB + UPFC equations of the
OmibUpfc FMU (paper Eqs. 12-13; its start values, read from its modelDescription:
the default gains and the faulted start delta = 1.8 rad; feedback only) integrated by SciPy's solve_ivp (LSODA) over 600 s, driven by
the wind turbine's power P_m(t) as the Rust master's coupled run recorded it
(held over each 10 ms step, as the FMU sees it), output every 10 ms.

It is put side by side with the Rust master's figures of the coupled scenario
(target/bench/rust.json and coupled.csv, written by `cargo bench -p cosim`);
`cargo xtask bench` runs both. The SciPy run covers the OMIB alone, the Rust
run the whole chain wind -> controller <-> turbine -> OMIB, so the ratio is
conservative."""

import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from study import coupling  # noqa: E402

OMIB = coupling.repository_variables("OmibUpfc")
P = {name: coupling.start(OMIB, name) for name, v in OMIB.items() if v["causality"] == "parameter" and v["type"] == "Real"}
W0 = 2 * math.pi * P["f_0"]
J, B, PMAX, PMREF = 2 * P["H_inertia"] / W0, P["B_damping"], P["E_prime"] * P["V_inf"] / P["x_L"], P["P_mref"]
DS = math.asin(PMREF / PMAX)
KPE, KDE, KIE = P["K_Pe"], P["K_De"], P["K_Ie"]


def make_rhs(t_grid, p_m, h):
    n = len(p_m)

    def rhs(t, y):
        d, w, z, _e, _wd, _wi = y
        # held over the step; the master steps the turbine first (Gauss-Seidel), so during
        # step k the OMIB sees the turbine output at t_(k+1)
        pm = p_m[min(int(t / h + 1e-9) + 1, n - 1)]
        absorbed = PMAX * (KPE * math.sin(d - DS) + KDE * w + KIE * z)
        return [w, (-B * w + pm - PMAX * math.sin(d) - absorbed) / J, d - DS, -absorbed,
                (B + PMAX * KDE) * w * w, PMAX * KIE * z * w]

    return rhs


def main():
    bench = ROOT / "target" / "bench"
    if not (bench / "rust.json").exists():
        print(f"{bench / 'rust.json'} missing: run `cargo bench -p cosim` first", file=sys.stderr)
        return 2
    r = json.loads((bench / "rust.json").read_text())
    data = np.genfromtxt(bench / "coupled.csv", delimiter=",", names=True, deletechars="")
    t_grid = data["time"]
    h = float(t_grid[1] - t_grid[0])
    # the OMIB input during step k (t_k -> t_k+1) is the turbine output at t_k
    p_m = data["wt.P_e_pu"]
    rhs = make_rhs(t_grid, p_m, h)
    walls = []
    for _ in range(3):
        t0 = time.perf_counter()
        sol = solve_ivp(rhs, (0.0, float(t_grid[-1])), [P["delta_start"], P["ddelta_start"], 0, 0, 0, 0], method="LSODA",
                        t_eval=t_grid, rtol=1e-6, atol=1e-8, max_step=h)
        walls.append(time.perf_counter() - t0)
    assert sol.success, sol.message
    scipy_wall = min(walls)
    diff = float(np.max(np.abs(sol.y[0] - data["grid.delta"])))
    print(f"SciPy solve_ivp (LSODA, rtol 1e-6, max_step = the 10 ms input hold), OMIB+UPFC over 600 s "
          f"driven by the recorded turbine power: {scipy_wall * 1e3:.0f} ms ({sol.nfev} rhs evaluations); "
          f"its delta differs from the FMU's by at most {diff:.1e} rad")
    coupled = r["coupled_wall_s"]
    print(f"Rust master, the whole coupled scenario (4 FMUs), 600 s at 10 ms: {coupled * 1e3:.1f} ms, "
          f"{r['coupled_dosteps'] / coupled:.0f} doSteps/s, real-time factor {600 / coupled:.0f}")
    if "coupled_20ms_wall_s" in r:
        w20 = r["coupled_20ms_wall_s"]
        print(f"Rust master, the same scenario at a 20 ms step: {w20 * 1e3:.1f} ms, "
              f"{scipy_wall / w20:.0f}x faster than SciPy")
    print(f"ratio: the Rust coupled run is {scipy_wall / coupled:.0f}x faster than SciPy on the OMIB alone "
          f"(target >= 100x: {'met' if scipy_wall / coupled >= 100 else 'NOT met'}); "
          f"coupled run under 100 ms: {'met' if coupled < 0.1 else 'NOT met'}")
    per = r["per_dostep_ns"]
    print("per-doStep cost relative to the trivial Gain FMU (the export layer's own overhead): "
          + ", ".join(f"{k} {v / per['Gain']:.1f}x ({v:.0f} ns)" for k, v in per.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
