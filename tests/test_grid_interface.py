"""The wind plant as a grid participant, through fmpy: synthetic inertia, speed
recovery, LFSM-O, fault ride-through and the power reference, with scripted
grid signals (the stimuli of examples/grid_interface/)."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException

from conftest import Instance, fmu_path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from study.grid_interface import STIMULI, Experiment, Stimulus, optimal_speed, run

P_RATED = 600e3
J_T, K_T = 3.9e5, 400.0  # WindTurbine's start values


def at(cols, name, t):
    return cols[name][int(np.searchsorted(cols["time"], t - 1e-9))]


@pytest.fixture(scope="module")
def ramp():
    """9 m/s, frequency support on, 60 Hz, -0.5 Hz/s for 2 s from t = 5 s."""
    return run(Experiment("frequency_ramp", "frequency_ramp.csv", stop=75.0,
                          pfc={"frequency_support": 1, "f_n": 60.0}))


def expected_support(t_after, k_inertia=10.0, slope=0.5, f_n=60.0, tau=0.1, tau_g=0.05,
                     rate=1e5, omega=optimal_speed(9.0), h=0.01):
    """The power added [W] t_after seconds into a ramp, from the controller's blocks
    written out independently: the sampled df/dt filter (exact for a ramp from rest,
    a - a e^(-t/tau)), the command held over each 10 ms step, and the torque
    actuator tau_g with its rate limit."""
    dp_final = k_inertia * P_RATED * slope / f_n
    torque = 0.0
    n = int(round(t_after / h))
    for k in range(n):
        # Sample k is taken at the start of the step; the ramp starts at sample 0,
        # so the filter has seen k steps of it.
        command = dp_final * (1.0 - math.exp(-k * h / tau)) / omega
        # Exact rate-limited lag over the step, as the controller's actuator.
        gap = command - torque
        limited = abs(gap) > rate * tau_g
        if limited:
            t_lim = (abs(gap) - rate * tau_g) / rate
            if t_lim >= h:
                torque += math.copysign(rate * h, gap)
                continue
            torque += math.copysign(rate * t_lim, gap)
            remaining = h - t_lim
        else:
            remaining = h
        torque = command + (torque - command) * math.exp(-remaining / tau_g)
    return torque * omega


def test_a_frequency_ramp_raises_the_power_by_the_inertia_gain_through_the_filter(ramp):
    p0 = at(ramp, "wt.P_e", 5.0)
    # 200 ms into the ramp: the prediction of K_inertia, the filter and the actuator.
    dp_200 = at(ramp, "wt.P_e", 5.2) - p0
    predicted = expected_support(0.2)
    assert dp_200 > 0.5 * 10.0 * P_RATED * 0.5 / 60.0, dp_200
    assert dp_200 == pytest.approx(predicted, rel=0.05), (dp_200, predicted)
    # 1.5 s in, the filter has settled: exactly K_inertia P_rated (df/dt)/f_n on top of
    # the pre-event power (the power command is held during the support).
    dp = at(ramp, "wt.P_e", 6.5) - p0
    assert dp == pytest.approx(10.0 * P_RATED * 0.5 / 60.0, rel=0.01)
    assert at(ramp, "pfc.support_phase", 6.5) == 1
    # The rotor gives the energy: it slows.
    assert at(ramp, "wt.omega_r", 7.0) < at(ramp, "wt.omega_r", 5.0) - 0.01


def test_the_energy_of_the_support_comes_from_the_rotor_eq_1(ramp):
    t = ramp["time"]
    sel = (t >= 5.0) & (t <= 30.0)
    tt = t[sel]
    w = ramp["wt.omega_r"][sel]
    integrand = ramp["wt.P_e"][sel] - ramp["wt.P_aero"][sel] + K_T * w ** 2
    lhs = np.trapezoid(integrand, tt)
    d_kin = 0.5 * J_T * (w[-1] ** 2 - w[0] ** 2)
    # The kinetic energy given up during the support phase and recovered after it.
    i_end = int(np.argmin(w))
    lhs_down = np.trapezoid(integrand[: i_end + 1], tt[: i_end + 1])
    d_kin_down = 0.5 * J_T * (w[i_end] ** 2 - w[0] ** 2)
    assert d_kin_down < -5e4, d_kin_down
    assert lhs_down == pytest.approx(-d_kin_down, rel=0.01)
    assert lhs == pytest.approx(-d_kin, abs=0.01 * abs(d_kin_down))


def test_the_rotor_recovers_within_a_minute_without_a_deep_second_dip(ramp):
    t = ramp["time"]
    w = ramp["wt.omega_r"]
    w0 = at(ramp, "wt.omega_r", 5.0)
    outside = np.nonzero(np.abs(w - w0) > 0.01 * w0)[0]
    assert len(outside) > 0, "the support moved the rotor speed by more than 1 %"
    recovered_at = t[outside[-1] + 1]
    assert recovered_at - 5.0 < 60.0, recovered_at
    # The recovery dip stays within recovery_dip_max = 5 % of P_rated below the
    # pre-event power (a 0.5 % margin for the actuator's lag).
    p0 = at(ramp, "wt.P_e", 5.0)
    lowest = ramp["wt.P_e"][t >= 5.0].min()
    assert lowest >= p0 - 0.055 * P_RATED, (p0, lowest)
    assert lowest < p0 - 0.01 * P_RATED, "the rotor was re-accelerated"
    assert at(ramp, "pfc.support_phase", 74.0) == 0


def test_over_frequency_lowers_the_power_by_the_lfsm_o_droop():
    cols = run(Experiment("overfrequency", "overfrequency.csv", stop=30.0,
                          pfc={"frequency_support": 1, "f_n": 50.0}, conv={"f_n": 50.0}))
    p_before = at(cols, "wt.P_e", 4.99)
    # 50.5 Hz: 0.3 Hz beyond 50.2 Hz at 5 % droop on 50 Hz = 12 % of P_rated below the
    # tracking law's power at the threshold, which is the pre-event power plus what the
    # rotor's speed-up adds while the rising frequency's inertial response lowers the
    # delivered power (about 5 kW here); that transient lowering is not latched.
    expected = p_before - 0.12 * P_RATED
    assert at(cols, "pfc.P_cap", 29.0) == pytest.approx(expected, abs=0.02 * P_RATED)
    assert at(cols, "wt.P_e", 29.0) == pytest.approx(at(cols, "pfc.P_cap", 29.0), rel=1e-3)
    # The droop's dead band (0.036 Hz about f_n) keeps 50 Hz at the tracking law's power.
    assert at(cols, "pfc.P_cap", 4.0) == P_RATED


@pytest.mark.parametrize("wind, p_ref", [(9.0, 200e3), (15.0, 400e3)])
def test_power_reference_steps_are_followed_below_and_above_rated(wind, p_ref, tmp_path):
    stim = tmp_path / "p_ref.csv"
    stim.write_text(f"time,P_ref\n0,600000\n10,600000\n10,{p_ref}\n60,{p_ref}\n")
    cols = run(Experiment("step", stim.name, wind=wind, stop=60.0), stimulus_dir=tmp_path)
    before = at(cols, "wt.P_e", 9.9)
    assert before > p_ref + 50e3
    assert at(cols, "wt.P_e", 59.0) == pytest.approx(p_ref, rel=0.01)
    assert at(cols, "pfc.P_cap", 59.0) == p_ref


def test_a_dip_to_a_fifth_gives_the_limited_reactive_current_and_a_ramped_recovery():
    stim = Stimulus(STIMULI / "voltage_dip.csv")
    signal = np.array(list(zip(stim.time, stim.values[:, 0])), dtype=[("time", float), ("V_t", float)])
    r = simulate_fmu(str(fmu_path("GridConverter")), stop_time=3.0, output_interval=0.01,
                     start_values={"N_turbines": 100, "P_e": 600e3}, input=signal,
                     output=["P_inj", "Q_inj", "I_p", "I_q", "P_plant", "P_chopper", "E_chopper", "frt_active"])
    t = r["time"]
    dip = (t > 1.005) & (t < 1.145)
    # k_frt (V_pre - V) = 2 x 0.8 = 1.6 pu asks more than I_max = 1.1: limited, all reactive.
    assert np.all(r["I_q"][dip] == pytest.approx(1.1))
    assert np.all(r["P_inj"][dip] == 0.0)
    assert np.all(r["frt_active"][dip])
    # 100 turbines at 600 kW, rating 66.67 MVA: P recovers at 1 pu/s of the rating,
    # 0.6667 pu/s on 100 MVA, to 0.6 pu in 0.9 s.
    rec = (t > 1.2) & (t < 1.9)
    slope = np.polyfit(t[rec], r["P_inj"][rec], 1)[0]
    assert slope == pytest.approx(66.67e6 / 100e6, rel=0.01)
    assert r["P_inj"][-1] == pytest.approx(0.6)
    # Nothing lost: what the grid did not take went to the chopper, 60 MW for the
    # 15 steps of the dip, then 60 MW - 66.67 MW x p_lim while p_lim ramps from 0 by
    # 0.01 pu per 10 ms step, up to 60/66.67 = 0.89996 pu.
    rating = 100 * 666.7e3
    recovery = sum((60e6 - 0.01 * k * rating) * 0.01 for k in range(90))
    assert r["E_chopper"][-1] == pytest.approx(60e6 * 0.15 + recovery, rel=1e-9)


def test_a_shallow_dip_gives_k_frt_times_the_voltage_drop(tmp_path):
    signal = np.array([(0.0, 1.0), (0.5, 1.0), (0.5, 0.7), (1.0, 0.7), (1.0, 1.0), (2.0, 1.0)],
                      dtype=[("time", float), ("V_t", float)])
    r = simulate_fmu(str(fmu_path("GridConverter")), stop_time=2.0, output_interval=0.01,
                     start_values={"P_e": 300e3, "k_frt": 2.5}, input=signal, output=["I_q", "I_p"])
    i = np.searchsorted(r["time"], 0.75)
    assert r["I_q"][i] == pytest.approx(2.5 * 0.3)
    assert r["I_p"][i] == pytest.approx(300e3 / 666.7e3 / 0.7)


@pytest.mark.parametrize("value", [float("nan"), -50.0, 0.0])
def test_a_bad_grid_frequency_is_refused_with_its_name(unzipped, value):
    pfc = Instance("PowerFlowController", unzipped("PowerFlowController"), logging_on=True)
    pfc.start()
    with pytest.raises(FMICallException):
        pfc.set(f_grid=value)
    assert any("f_grid" in m and "modelDescription" in m for m in pfc.errors()), pfc.errors()
    pfc.fmu.doStep(0.0, 0.01)  # the run goes on with the grid frequency it had


def test_zero_turbines_and_an_unconnected_frequency_are_refused_clearly(unzipped):
    conv = Instance("GridConverter", unzipped("GridConverter"), logging_on=True)
    with pytest.raises(FMICallException):
        conv.set(N_turbines=0)
    assert any("N_turbines" in m and "minimum 1" in m for m in conv.errors()), conv.errors()
    # Frequency support on a 50 Hz system with f_grid left at its 60 Hz start.
    pfc = Instance("PowerFlowController", unzipped("PowerFlowController"), logging_on=True)
    with pytest.raises(FMICallException):
        pfc.start(frequency_support=1, f_n=50.0)
    assert any("connect f_grid" in m for m in pfc.errors()), pfc.errors()
