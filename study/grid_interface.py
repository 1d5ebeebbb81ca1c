"""Reference runs of the wind plant's grid interface, driven through fmpy.

The turbine (WindTurbine), its controller (PowerFlowController) and the
grid-side converter (GridConverter) are stepped in a Gauss-Seidel loop of
fmpy's FMU2Slave instances, in the order controller, turbine, converter (the
order of the project's coupled description), with grid signals played from
stimulus CSV files (``examples/grid_interface/*.csv``: columns ``time`` and
one or more of ``f_grid`` [Hz], ``V_t`` [pu], ``P_ref`` [W]; linear between
rows, a repeated time is a step).

    python -m study.grid_interface [--out results/grid_interface]

runs the reference experiments (a frequency ramp with synthetic inertia, an
over-frequency with LFSM-O, a voltage dip with fault ride-through, a
curtailment step) and writes a CSV and a figure of each, and ``summary.md``.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
FMU_DIR = ROOT / "target" / "fmu"
STIMULI = ROOT / "examples" / "grid_interface"

#: Which FMU each stimulus column drives.
STIMULUS_TARGETS = {"f_grid": ("pfc", "conv"), "P_ref": ("pfc",), "V_t": ("conv",)}


class Stimulus:
    """A piecewise-linear signal table read from a CSV file (``#`` lines are comments)."""

    def __init__(self, path: Path):
        path = Path(path)
        lines = [ln for ln in path.read_text(encoding="utf-8").splitlines() if ln.strip() and not ln.startswith("#")]
        if not lines:
            raise ValueError(f"{path}: no header line")
        header = [h.strip() for h in lines[0].split(",")]
        if header[0] != "time" or len(header) < 2:
            raise ValueError(f"{path}: the header must be 'time,<signal>[,...]', not {lines[0]!r}")
        unknown = [h for h in header[1:] if h not in STIMULUS_TARGETS]
        if unknown:
            raise ValueError(f"{path}: unknown signal(s) {unknown}; known: {sorted(STIMULUS_TARGETS)}")
        rows = []
        for n, ln in enumerate(lines[1:], start=2):
            cells = ln.split(",")
            if len(cells) != len(header):
                raise ValueError(f"{path}: data line {n} has {len(cells)} cells, the header {len(header)}")
            try:
                rows.append([float(c) for c in cells])
            except ValueError as e:
                raise ValueError(f"{path}: data line {n}: {e}") from None
        data = np.array(rows)
        if not np.all(np.isfinite(data)):
            raise ValueError(f"{path}: a value is not finite")
        if np.any(np.diff(data[:, 0]) < 0):
            raise ValueError(f"{path}: the times must not decrease")
        self.path = path
        self.names = header[1:]
        self.time = data[:, 0]
        self.values = data[:, 1:]

    def at(self, t: float) -> dict[str, float]:
        """The signals at ``t``: linear between rows, right-continuous at a step."""
        i = int(np.searchsorted(self.time, t, side="right")) - 1
        if i < 0:
            row = self.values[0]
        elif i >= len(self.time) - 1:
            row = self.values[-1]
        else:
            t0, t1 = self.time[i], self.time[i + 1]
            w = 0.0 if t1 == t0 else (t - t0) / (t1 - t0)
            row = self.values[i] + w * (self.values[i + 1] - self.values[i])
        return dict(zip(self.names, (float(x) for x in row)))


class Fmu:
    """One fmpy FMU2Slave instance, with variables by name."""

    def __init__(self, model_identifier: str, workdir: Path, fmu_dir: Path = FMU_DIR):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        path = Path(fmu_dir) / f"{model_identifier}.fmu"
        if not path.exists():
            raise FileNotFoundError(f"{path} is missing: run `cargo xtask bundle --host-only` first")
        unzipdir = extract(str(path), str(Path(workdir) / model_identifier))
        self.md = read_model_description(unzipdir)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=model_identifier,
            instanceName=model_identifier,
        )
        self.fmu.instantiate()
        self.name = model_identifier

    def _var(self, name):
        try:
            return self.vars[name]
        except KeyError:
            raise KeyError(f"{self.name} has no variable {name!r}") from None

    def set(self, **values):
        for name, value in values.items():
            v = self._var(name)
            if v.type == "Real":
                self.fmu.setReal([v.valueReference], [float(value)])
            elif v.type in ("Integer", "Enumeration"):
                self.fmu.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            else:
                self.fmu.setString([v.valueReference], [str(value)])

    def get(self, name):
        v = self._var(name)
        if v.type == "Real":
            return self.fmu.getReal([v.valueReference])[0]
        if v.type in ("Integer", "Enumeration"):
            return self.fmu.getInteger([v.valueReference])[0]
        if v.type == "Boolean":
            return self.fmu.getBoolean([v.valueReference])[0]
        return self.fmu.getString([v.valueReference])[0]

    def outputs(self):
        return [n for n, v in self.vars.items() if v.causality == "output" and v.type in ("Real", "Integer")]

    def start(self, stop, params):
        self.fmu.setupExperiment(startTime=0.0, stopTime=stop)
        self.set(**params)
        self.fmu.enterInitializationMode()

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


#: The CART's rated rotor speed [rad/s] (PowerFlowController.omega_rated's start).
OMEGA_RATED = 4.366813788489813


def optimal_speed(wind: float, lambda_opt: float = 7.7, radius: float = 21.65) -> float:
    """The rotor speed [rad/s] on the C_P peak at the wind speed ``wind`` [m/s]."""
    return lambda_opt * wind / radius


def start_speed(wind: float) -> float:
    """The steady rotor speed [rad/s] at ``wind``: on the C_P peak, at most rated."""
    return min(optimal_speed(wind), OMEGA_RATED)


@dataclass
class Experiment:
    """A reference run: a steady wind, parameters and a stimulus file."""

    name: str
    stimulus: str
    wind: float = 9.0
    stop: float = 60.0
    step: float = 0.01
    pfc: dict = field(default_factory=dict)
    wt: dict = field(default_factory=dict)
    conv: dict = field(default_factory=dict)
    caption: str = ""


def run(exp: Experiment, fmu_dir: Path = FMU_DIR, stimulus_dir: Path = STIMULI, progress=None) -> dict[str, np.ndarray]:
    """Steps the plant over the experiment; returns time and every Real/Integer output,
    named ``pfc.x``, ``wt.x``, ``conv.x``, plus the stimulus columns."""
    stim = Stimulus(Path(stimulus_dir) / exp.stimulus)
    workdir = Path(tempfile.mkdtemp(prefix="hsspfc-grid-interface-"))
    fmus = {}
    try:
        fmus = {k: Fmu(m, workdir, fmu_dir) for k, m in
                (("pfc", "PowerFlowController"), ("wt", "WindTurbine"), ("conv", "GridConverter"))}
        pfc, wt, conv = fmus["pfc"], fmus["wt"], fmus["conv"]
        omega0 = start_speed(exp.wind)
        s0 = stim.at(0.0)
        pfc.start(exp.stop, {"v_meas": exp.wind, "omega_r": omega0, **exp.pfc,
                             **{k: v for k, v in s0.items() if "pfc" in STIMULUS_TARGETS[k]}})
        wt.start(exp.stop, {"v": exp.wind, "omega_r_start": omega0, **exp.wt})
        conv.start(exp.stop, {**exp.conv, **{k: v for k, v in s0.items() if "conv" in STIMULUS_TARGETS[k]}})
        # Initialization in the coupled order: the controller's start torque into the turbine.
        wt.set(T_g=pfc.get("T_g"), beta=pfc.get("beta"))
        conv.set(P_e=wt.get("P_e"))
        for f in (pfc, wt, conv):
            f.fmu.exitInitializationMode()
        names = {k: f.outputs() for k, f in fmus.items()}
        n = int(round(exp.stop / exp.step))
        cols = {"time": np.empty(n + 1)}
        for k, ns in names.items():
            for nm in ns:
                cols[f"{k}.{nm}"] = np.empty(n + 1)
        for nm in stim.names:
            cols[f"stimulus.{nm}"] = np.empty(n + 1)

        def record(i, t, s):
            cols["time"][i] = t
            for k, ns in names.items():
                f = fmus[k]
                for nm in ns:
                    cols[f"{k}.{nm}"][i] = f.get(nm)
            for nm in stim.names:
                cols[f"stimulus.{nm}"][i] = s[nm]

        record(0, 0.0, s0)
        for i in range(n):
            t = i * exp.step
            s = stim.at(t)
            pfc.set(omega_r=wt.get("omega_r"), **{k: v for k, v in s.items() if "pfc" in STIMULUS_TARGETS[k]})
            pfc.fmu.doStep(t, exp.step)
            wt.set(T_g=pfc.get("T_g"), beta=pfc.get("beta"))
            wt.fmu.doStep(t, exp.step)
            conv.set(P_e=wt.get("P_e"), **{k: v for k, v in s.items() if "conv" in STIMULUS_TARGETS[k]})
            conv.fmu.doStep(t, exp.step)
            record(i + 1, (i + 1) * exp.step, stim.at((i + 1) * exp.step))
            if progress and (i + 1) % 1000 == 0:
                progress(exp.name, (i + 1) / n)
        return cols
    finally:
        for f in fmus.values():
            try:
                f.free()
            except Exception:  # a failed run leaves the instance in an error state
                pass
        shutil.rmtree(workdir, ignore_errors=True)


EXPERIMENTS = [
    Experiment(
        "frequency_ramp", "frequency_ramp.csv", stop=40.0,
        pfc={"frequency_support": 1, "f_n": 60.0},
        caption="Synthetic inertia at 9 m/s: a -0.5 Hz/s ramp from 60 to 59 Hz at t = 5 s. "
                "The power rises by K_inertia P_rated (df/dt)/f_n, the rotor gives up kinetic energy, "
                "then the speed recovers with the power ramped down and bounded below."),
    Experiment(
        "overfrequency", "overfrequency.csv", stop=40.0,
        pfc={"frequency_support": 1, "f_n": 50.0}, conv={"f_n": 50.0},
        caption="LFSM-O at 9 m/s on a 50 Hz system: 50.5 Hz lowers the power by "
                "P_rated (0.3 Hz)/(5 % 50 Hz) = 12 % of P_rated from its value at 50.2 Hz."),
    Experiment(
        "voltage_dip", "voltage_dip.csv", stop=5.0,
        conv={"N_turbines": 100},
        caption="Fault ride-through of 100 turbines at 9 m/s: a dip to 0.2 pu for 150 ms. "
                "The reactive current is k_frt dV within I_max, the active power is 0 during the dip "
                "and recovers at P_recovery_rate; the DC chopper takes what the grid cannot."),
    Experiment(
        "curtailment_step", "curtailment_step.csv", stop=140.0,
        caption="A power-reference step at 9 m/s: 600 kW (no curtailment) to 200 kW at t = 20 s "
                "and back at 80 s; the rotor speeds up and the pitch sheds the rest."),
]


def plot(exp: Experiment, cols: dict, out: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = cols["time"]
    panels = {
        "frequency_ramp": [("stimulus.f_grid", "f_grid [Hz]"), ("wt.P_e", "P_e [kW]"), ("pfc.P_support", "P_support [kW]"),
                           ("wt.omega_r", r"$\omega_r$ [rad/s]")],
        "overfrequency": [("stimulus.f_grid", "f_grid [Hz]"), ("wt.P_e", "P_e [kW]"), ("pfc.P_cap", "P_cap [kW]"),
                          ("pfc.beta", r"$\beta$ [rad]")],
        "voltage_dip": [("stimulus.V_t", "V_t [pu]"), ("conv.I_q", "I_q [pu]"), ("conv.P_inj", "P_inj [pu]"),
                        ("conv.P_chopper", "P_chopper [MW]")],
        "curtailment_step": [("stimulus.P_ref", "P_ref [kW]"), ("wt.P_e", "P_e [kW]"), ("wt.omega_r", r"$\omega_r$ [rad/s]"),
                             ("pfc.beta", r"$\beta$ [rad]")],
    }[exp.name]
    scale = {"kW": 1e-3, "MW": 1e-6}
    fig, axes = plt.subplots(len(panels), 1, figsize=(6.5, 1.6 * len(panels)), sharex=True)
    for ax, (key, label) in zip(axes, panels):
        unit = label.split("[")[-1].rstrip("]")
        ax.plot(t, cols[key] * scale.get(unit, 1.0), lw=1.0)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
    axes[-1].set_xlabel("time [s]", fontsize=8)
    fig.tight_layout()
    fig.savefig(out.with_suffix(".png"), dpi=150)
    fig.savefig(out.with_suffix(".pdf"))
    plt.close(fig)


def write_csv(cols: dict, path: Path):
    names = list(cols)
    data = np.column_stack([cols[n] for n in names])
    with open(path, "w", encoding="utf-8") as f:
        f.write(",".join(names) + "\n")
        for row in data:
            f.write(",".join(repr(float(x)) for x in row) + "\n")


def summarize(exp: Experiment, cols: dict) -> list[str]:
    t = cols["time"]
    pe = cols["wt.P_e"]
    lines = [f"## {exp.name}", "", exp.caption, "", f"![{exp.name}]({exp.name}.png)", ""]
    before = pe[np.searchsorted(t, 4.99)]
    if exp.name == "frequency_ramp":
        i0 = np.searchsorted(t, 5.0)
        i_200 = np.searchsorted(t, 5.2)
        w = cols["wt.omega_r"]
        lines += [f"- P_e before the ramp: {before / 1e3:.2f} kW; 200 ms into it: {pe[i_200] / 1e3:.2f} kW; "
                  f"peak {pe.max() / 1e3:.2f} kW",
                  f"- lowest P_e in the recovery: {pe[i0:].min() / 1e3:.2f} kW "
                  f"({(pe[i0:].min() - before) / 6e3:+.2f} % of P_rated)",
                  f"- rotor speed: {w[i0]:.4f} rad/s before, lowest {w.min():.4f} rad/s, {w[-1]:.4f} at the end",
                  f"- support energy E_support at the end: {cols['pfc.E_support'][-1] / 1e3:.1f} kJ"]
    elif exp.name == "overfrequency":
        lines += [f"- P_e before: {before / 1e3:.2f} kW; at the end: {pe[-1] / 1e3:.2f} kW "
                  f"({(pe[-1] - before) / 6e3:+.2f} % of P_rated)"]
    elif exp.name == "voltage_dip":
        i = np.searchsorted(t, 1.1)
        lines += [f"- during the dip: I_q = {cols['conv.I_q'][i]:.3f} pu, P_inj = {cols['conv.P_inj'][i]:.4f} pu",
                  f"- chopper energy: {cols['conv.E_chopper'][-1] / 1e6:.3f} MJ",
                  f"- P_inj at the end: {cols['conv.P_inj'][-1]:.4f} pu"]
    elif exp.name == "curtailment_step":
        i1, i2 = np.searchsorted(t, 75.0), np.searchsorted(t, 135.0)
        lines += [f"- P_e: {before / 1e3:.2f} kW before, {pe[i1] / 1e3:.2f} kW curtailed to 200 kW, "
                  f"{pe[i2] / 1e3:.2f} kW after"]
    return lines + [""]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(ROOT / "results" / "grid_interface"))
    ap.add_argument("--fmu-dir", default=str(FMU_DIR))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summary = ["# Grid interface: reference runs", "",
               "Written by `python -m study.grid_interface` (fmpy, steady 9 m/s wind, 10 ms steps), "
               "from the stimuli in `examples/grid_interface/`.", ""]
    for exp in EXPERIMENTS:
        print(f"grid interface: {exp.name} ({exp.stop:g} s)", file=sys.stderr, flush=True)
        cols = run(exp, Path(args.fmu_dir),
                   progress=lambda name, f: print(f"  {name}: {100 * f:.0f} %", file=sys.stderr, flush=True))
        write_csv(cols, out / f"{exp.name}.csv")
        plot(exp, cols, out / exp.name)
        summary += summarize(exp, cols)
    (out / "summary.md").write_text("\n".join(summary), encoding="utf-8")
    print(f"grid interface: results in {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
