"""The wind plant coupled with ANDES (study/grid), short runs: the full studies are in
`cargo xtask grid`. ANDES itself is real (andes==2.0.0); its first import generates code
(about 15 s)."""

import math

import numpy as np
import pytest

from conftest import FMU_DIR

pytest.importorskip("andes")
pytest.importorskip("hsspfc_cosim", reason="cargo xtask test installs crates/cosim_py")

from study.grid.andes_grid import S_BASE, Grid, GridError, case  # noqa: E402
from study.grid.coupled import Scenario, run  # noqa: E402
from study.grid.plant import PlantError  # noqa: E402

pytestmark = pytest.mark.skipif(not (FMU_DIR / "WindTurbine.fmu").exists(),
                                reason="the FMUs are not built (cargo xtask bundle)")


def has_support():
    from study.grid.plant import WindPlant

    return WindPlant(FMU_DIR, 1, stop=1.0).has_frequency_input


@pytest.fixture(scope="module")
def kundur_load_step():
    """Kundur, +100 MW at bus 8 at t = 1 s, 8 s: the four machines, machine 4 replaced by
    the wind plant (10 m/s, constant), and, when the build has it, the plant with its
    frequency support."""
    short = dict(case="kundur", event="load_step", stop=8.0)
    out = {p: run(Scenario(plant=p, **short), FMU_DIR) for p in ("machine", "wind")}
    if has_support():
        out["support"] = run(Scenario(plant="wind", support=True, reserve=0.1, **short), FMU_DIR)
    return out


def test_losing_a_machines_inertia_deepens_the_nadir(kundur_load_step):
    machine, wind = kundur_load_step["machine"].metrics, kundur_load_step["wind"].metrics
    # The four-machine nadir of this case (59.781 Hz, measured independently with ANDES
    # alone) and a deeper one with three machines left.
    assert 59.75 < machine["nadir_hz"] < 59.80
    assert wind["nadir_hz"] < machine["nadir_hz"] - 0.03
    # The plant is the 700 MW the machine gave.
    assert wind["p_plant_mean_mw"] == pytest.approx(700.0, rel=1e-3)
    # Before the event nothing moves (the plant's warm-up settled it).
    r = kundur_load_step["wind"].rows
    assert np.all(np.abs(r["f_coi"][r["time"] < 1.0] - 60.0) < 1e-6)


def test_energy_across_the_interface_agrees_on_both_sides(kundur_load_step):
    m = kundur_load_step["wind"].metrics
    assert abs(m["energy_mismatch"]) < 0.005
    assert m["energy_plant_j"] == pytest.approx(700e6 * 8.0, rel=1e-3)


def test_the_plant_responds_to_the_grid_only_with_its_frequency_support(kundur_load_step):
    """Support off (the paper's controller), the plant's power ignores the frequency: a
    constant injection to 0.01 MW (what the grid-interface issue reports). On, with 10 %
    of reserve (P_ref), it rises after the load step (inertia and droop; at most +10 % of
    rating) and the nadir is higher, above even the four machines'."""
    p = kundur_load_step["wind"].rows["p_plant"] * 100.0   # MW
    assert np.ptp(p) < 0.01
    if "support" not in kundur_load_step:
        pytest.skip("this build's controller has no frequency support")
    s = kundur_load_step["support"]
    ps = s.rows["p_plant"] * 100.0
    after = s.rows["time"] > 1.0
    assert ps[after].max() > p[0] + 5.0
    assert ps.max() < p[0] * 1.12
    assert s.metrics["nadir_hz"] > kundur_load_step["wind"].metrics["nadir_hz"] + 0.05
    assert s.metrics["nadir_hz"] > kundur_load_step["machine"].metrics["nadir_hz"]


def test_unknown_case_event_and_buses_are_refused():
    with pytest.raises(GridError, match=r"unknown grid case 'kundr' \(the cases: kundur, ieee39\)"):
        case("kundr")
    with pytest.raises(GridError, match="bus 7 has no generator to replace"):
        Grid(case("kundur"), replace=(7,)).build([1.0])
    with pytest.raises(GridError, match="bus 1 is the slack"):
        Grid(case("kundur"), replace=(1,)).build([1.0])
    with pytest.raises(GridError, match="unknown event 'quake'"):
        Grid(case("kundur"), event="quake").build([])
    with pytest.raises(GridError, match="unknown plant"):
        run(Scenario(plant="nuclear"), FMU_DIR)


@pytest.fixture(scope="module")
def kundur_storage():
    """Kundur under 12 s of turbulent wind (the study's smoothed class A wind, shortened) with
    the Storage FMU at the wind bus: as good as unlimited, and a small one (2 MW, 0.5 MWh used
    between SoC 0.1 and 0.9 from 0.1004, so that it empties within the run)."""
    turb = dict(case="kundur", event="turbulence", plant="wind", stop=12.0, i_ref=0.16, v_hub=10.0,
                comm_step=0.2, wind_diameter=2000.0)
    free = run(Scenario(**turb), FMU_DIR)
    p_mref = float(np.mean(free.plant["P_plant"]))
    out = {"free": free, "p_mref": p_mref}
    out["unlimited"] = run(Scenario(**turb, storage={"P_mref": p_mref}), FMU_DIR)
    out["small"] = run(Scenario(**turb, storage={"P_mref": p_mref, "P_max": 2e6, "E_max": 0.625 * 3.6e9,
                                                 "soc_start": 0.1004, "eta": 0.9}), FMU_DIR)
    return out


def test_unlimited_storage_gives_the_grid_p_mref_and_holds_the_frequency(kundur_storage):
    free, unl, p_mref = kundur_storage["free"], kundur_storage["unlimited"], kundur_storage["p_mref"]
    # Without storage the turbulence moves the plant's power by megawatts, and the frequency.
    assert np.ptp(free.rows["p_plant"]) * 100.0 > 1.0
    assert np.ptp(free.rows["f_coi"]) > 2e-3
    # With it, every communication point sends P_mref (from t = 0: the power flow starts from it).
    assert np.allclose(unl.rows["p_plant"] * S_BASE, p_mref, rtol=0, atol=1e-3)
    assert np.max(np.abs(unl.rows["f_coi"] - 60.0)) < 1e-5
    # The storage's power is the wind's shortfall at every plant step, and what it delivered is
    # the sum of those held over the plant's steps of 0.01 s (each step takes the plant's power
    # at its end, the Gauss-Seidel order of the description).
    p = unl.plant
    assert np.allclose(p["storage.P_storage"], p_mref - p["P_plant"], rtol=0, atol=1e-3)
    delivered = p["storage.E_delivered"][-1] - p["storage.E_delivered"][0]
    assert delivered == pytest.approx(0.01 * np.sum(p_mref - p["P_plant"][1:]), rel=1e-9, abs=1.0)
    assert abs(unl.metrics["storage_balance_j"]) < 1e-6 * 3.6e9
    assert unl.metrics["storage_p_max_mw"] > 1.0
    # Both sides of the interface count the same energy.
    assert abs(unl.metrics["energy_mismatch"]) < 0.005


def test_a_small_storage_hits_its_limits_and_leaves_the_rest_to_the_grid(kundur_storage):
    small, unl = kundur_storage["small"], kundur_storage["unlimited"]
    p = small.plant
    ps = p["storage.P_storage"]
    assert np.max(np.abs(ps)) == pytest.approx(2e6, rel=1e-12)     # the power limit binds
    # It empties: 0.0004 of 0.625 MWh above soc_min is 0.9 MJ, 0.4 s at 2 MW through eta = 0.9.
    assert small.metrics["storage_soc_min"] == pytest.approx(0.1, abs=1e-12)
    assert small.metrics["storage_e_unserved_mwh"] > 0.0
    assert abs(small.metrics["storage_balance_j"]) < 1e-3
    # The grid no longer gets P_mref throughout, and its frequency moves.
    assert np.ptp(small.rows["p_plant"]) * 100.0 > 0.5
    assert np.max(np.abs(small.rows["f_coi"] - 60.0)) > 100 * max(1e-7, np.max(np.abs(unl.rows["f_coi"] - 60.0)))


def test_an_unknown_storage_parameter_is_refused_with_the_fmus_parameters():
    from study.grid.plant import WindPlant

    with pytest.raises(PlantError, match=r"storage parameter 'capacity'.*E_max"):
        WindPlant(FMU_DIR, 1, stop=1.0, storage={"capacity": 1.0})
