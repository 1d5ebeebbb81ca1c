"""The AEP formulas of study/aep.py against closed forms of the Rayleigh integral."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from study import aep  # noqa: E402


def rayleigh(v, v_ave):
    return 1.0 - math.exp(-math.pi / 4.0 * (v / v_ave) ** 2)


@pytest.mark.parametrize("v_ave", [7.5, 8.5, 10.0])
def test_the_method_of_bins_integrates_a_flat_power_curve_exactly(v_ave):
    # 600 kW from 4 to 25 m/s in 1 m/s bins: 8760 h x 600 kW x [F(25.5) - F(3.5)].
    v = np.arange(4.0, 26.0)
    got = aep.annual_energy_mwh(np.full(len(v), 600e3), v, 1.0, v_ave)
    expected = 8760.0 * 0.6 * (rayleigh(25.5, v_ave) - rayleigh(3.5, v_ave))
    assert got == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("v_ave", [7.5, 10.0])
@pytest.mark.parametrize("width", [0.5, 1.0])
def test_the_iec_trapezoid_is_exact_for_a_power_curve_linear_in_the_distribution(v_ave, width):
    # With P = k F(V) the trapezoid in F is exact: sum dF (P_a + P_b)/2 = k (F_N^2 - F_0^2)/2,
    # here with P_0 = k F(V_0) instead of the standard's 0 (added back below).
    k = 1e6
    v = np.arange(3.0, 25.0 + 1e-9, width)
    p = k * np.array([rayleigh(x, v_ave) for x in v])
    f0, fn = rayleigh(v[0] - 0.5, v_ave), rayleigh(v[-1], v_ave)
    closed = k * (fn ** 2 - f0 ** 2) / 2.0
    # The standard's first trapezoid starts from P_0 = 0: it lacks (F_1 - F_0) k F_0 / 2.
    f1 = rayleigh(v[0], v_ave)
    closed -= (f1 - f0) * k * f0 / 2.0
    got = aep.annual_energy_iec_mwh(p, v, v_ave)
    assert got == pytest.approx(8760.0 * closed / 1e6, rel=1e-9)
    # Extrapolated: the last bin's power held to 25 m/s adds nothing when it ends there,
    # and [F(30) - F(25)] P_N for a cut-out at 30 m/s.
    assert aep.annual_energy_iec_mwh(p, v, v_ave, cut_out=25.0) == pytest.approx(got, rel=1e-12)
    extra = 8760.0 * (rayleigh(30.0, v_ave) - fn) * p[-1] / 1e6
    assert aep.annual_energy_iec_mwh(p, v, v_ave, cut_out=30.0) == pytest.approx(got + extra, rel=1e-9)
