"""The Storage FMU through fmpy's FMI 2.0 calls, against expectations written out by hand:
the energy of a piecewise-constant demand, the time a SoC limit is reached (inside a step),
the efficiency both ways, the power limit, and the refusal of bad parameters."""

import re

import pytest
from fmpy.fmi1 import FMICallException

from conftest import Instance

MWH = 3.6e9  # J


def storage(unzipped, **params):
    i = Instance("Storage", unzipped("Storage"), name="storage", logging_on=True)
    i.fmu.setDebugLogging(True, ["logEvents", "logStatusError"])
    i.start(0.0, None, **params)
    return i


def run(i, schedule, h):
    """Steps of h seconds through [(duration, {input: value}), ...]; returns the end time."""
    t = 0.0
    for duration, inputs in schedule:
        i.set(**inputs)
        n = round(duration / h)
        assert abs(n * h - duration) < 1e-9
        for _ in range(n):
            i.fmu.doStep(t, h)
            t += h
    return t


def test_a_piecewise_demand_moves_the_energy_as_integrated_by_hand(unzipped):
    eta, e_max, e0 = 0.9, 10 * MWH, 0.5 * 10 * MWH
    i = storage(unzipped, E_max=e_max, P_max=5e6, soc_start=0.5, eta=eta, P_mref=3e6, P_wind=1e6)
    assert i.real("P_storage") == 2e6 and i.real("P_bus") == 3e6
    # 600 s discharging 2 MW, 900 s charging 3 MW, 300 s discharging 3 MW.
    run(i, [(600, {"P_wind": 1e6}), (900, {"P_wind": 6e6}), (300, {"P_wind": 0.0})], h=10.0)
    e_end = e0 - 2e6 * 600 / eta + eta * 3e6 * 900 - 3e6 * 300 / eta
    discharged, charged = 2e6 * 600 + 3e6 * 300, 3e6 * 900
    loss = discharged * (1 / eta - 1) + charged * (1 - eta)
    assert i.real("E_stored") == pytest.approx(e_end, rel=1e-13)
    assert i.real("SoC") == pytest.approx(e_end / e_max, rel=1e-13)
    assert i.real("E_discharged") == pytest.approx(discharged, rel=1e-13)
    assert i.real("E_charged") == pytest.approx(charged, rel=1e-13)
    assert i.real("E_delivered") == pytest.approx(discharged - charged, rel=1e-12)
    assert i.real("E_loss") == pytest.approx(loss, rel=1e-12)
    # The balance: what left the store is what the grid got plus the losses.
    assert e0 - i.real("E_stored") == pytest.approx(i.real("E_delivered") + i.real("E_loss"), rel=1e-12)
    assert i.real("E_unserved") == 0.0
    i.free()


@pytest.mark.parametrize("h", [7.0, 1.0, 0.25])
def test_soc_min_is_reached_inside_a_step_at_the_analytic_time(unzipped, h):
    """0.4 MWh usable at 4 MW through eta = 0.95: empty after 0.4 * 3600 MJ * 0.95 / 4 MW =
    342 s, inside the 49th step of 7 s; the result is the same for every step size."""
    t_hit = 0.4 * MWH * 0.95 / 4e6
    i = storage(unzipped, mode=1, E_max=MWH, P_max=5e6, eta=0.95, P_request=4e6)
    t = 0.0
    means = []
    while t < 400.0 - 1e-9:
        i.fmu.doStep(t, h)
        t += h
        means.append((t, i.real("P_mean")))
    assert i.real("E_delivered") == pytest.approx(4e6 * t_hit, rel=1e-12)
    assert i.real("SoC") == pytest.approx(0.1, abs=1e-15)
    assert i.boolean("empty") and i.real("P_storage") == 0.0 and i.real("P_unserved") == 4e6
    assert i.real("E_unserved") == pytest.approx(4e6 * (t - t_hit), rel=1e-9)
    # The step holding the limit delivered for the part of it before the limit.
    k = int(t_hit // h)
    t_end, p_mean = means[k]
    assert t_end == pytest.approx((k + 1) * h)
    assert p_mean == pytest.approx(4e6 * (t_hit - k * h) / h, rel=1e-9, abs=1e-3)
    # logEvents names the time.
    hit = [m for s, c, m in i.messages if "is empty" in m]
    assert len(hit) == 1, i.messages
    assert float(re.search(r"t = ([0-9.]+) s", hit[0]).group(1)) == pytest.approx(t_hit, abs=1e-6)
    i.free()


def test_the_efficiency_applies_each_way_and_a_round_trip_returns_eta_squared(unzipped):
    eta = 0.8
    i = storage(unzipped, mode=1, E_max=10 * MWH, P_max=5e6, eta=eta, P_request=-2e6)
    e0 = i.real("E_stored")
    i.fmu.doStep(0.0, 1000.0)              # charging 2 MW for 1000 s
    assert i.real("E_stored") - e0 == pytest.approx(eta * 2e9, rel=1e-13)
    # Discharging 2 MW until the start's energy is back: eta * 2 GJ at 2 MW / eta, eta^2 1000 s.
    i.set(P_request=2e6)
    i.fmu.doStep(1000.0, eta * eta * 1000.0)
    assert i.real("E_stored") == pytest.approx(e0, rel=1e-13)
    assert i.real("E_discharged") / i.real("E_charged") == pytest.approx(eta * eta, rel=1e-13)
    assert i.real("E_loss") == pytest.approx(2e9 - eta * eta * 2e9, rel=1e-12)
    i.free()


def test_the_power_limit_binds_both_ways_and_the_rest_is_unserved(unzipped):
    i = storage(unzipped, E_max=10 * MWH, P_max=5e6, P_mref=0.0, P_wind=-8e6)
    assert i.real("P_demand") == 8e6 and i.real("P_storage") == 5e6 and i.real("P_unserved") == 3e6
    assert i.boolean("power_limited")
    i.set(P_wind=8e6)
    assert i.real("P_storage") == -5e6 and i.real("P_bus") == 3e6
    i.fmu.doStep(0.0, 10.0)
    assert i.real("E_unserved") == pytest.approx(3e6 * 10.0, rel=1e-14)
    i.set(P_wind=1e6)
    i.fmu.doStep(10.0, 10.0)
    assert not i.boolean("power_limited") and i.real("P_storage") == -1e6
    i.free()


@pytest.mark.parametrize("params, name", [
    ({"soc_min": 0.6, "soc_start": 0.7, "soc_max": 0.5}, "soc_min"),
    ({"soc_start": 0.95}, "soc_start"),
])
def test_parameters_out_of_relation_are_refused_with_their_name(unzipped, params, name):
    i = Instance("Storage", unzipped("Storage"), name="storage", logging_on=True)
    i.fmu.setupExperiment(startTime=0.0)
    i.set(**params)
    i.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        i.fmu.exitInitializationMode()
    assert any(name in m for m in i.errors()), i.messages
    i.free()


def test_values_outside_the_xml_range_are_refused_when_set(unzipped):
    i = Instance("Storage", unzipped("Storage"), name="storage", logging_on=True)
    # E_max, P_max and eta are strictly positive (the Bounds annotation), eta at most 1.
    for bad in ({"eta": 1.2}, {"eta": 0.0}, {"E_max": 0.0}, {"P_max": -1.0}, {"mode": 2}):
        with pytest.raises(FMICallException):
            i.set(**bad)
        (name,) = bad
        assert any(name in m and "modelDescription" in m for m in i.errors()), i.messages
    i.free()
