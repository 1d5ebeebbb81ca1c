"""The wind plant coupled with ANDES (study/grid), short runs: the full studies are in
`cargo xtask grid`. ANDES itself is real (andes==2.0.0); its first import generates code
(about 15 s)."""

import math

import numpy as np
import pytest

from conftest import FMU_DIR

pytest.importorskip("andes")
pytest.importorskip("hsspfc_cosim", reason="cargo xtask test installs crates/cosim_py")

from study.grid.andes_grid import Grid, GridError, case  # noqa: E402
from study.grid.coupled import Scenario, run  # noqa: E402
from study.grid.storage import Storage, StorageError  # noqa: E402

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


def test_storage_follows_the_feedforward_within_its_limits():
    s = Storage(p_mref=10.0, e_max=100.0, p_max=4.0, soc0=0.5, soc_min=0.1, soc_max=0.9, eta=0.9)
    assert s.dispatch(7.0, 1.0) == 3.0                  # P_mref - P_wind
    assert s.energy == pytest.approx(50.0 - 3.0 / 0.9)
    assert s.dispatch(0.0, 1.0) == 4.0                  # the power limit
    assert s.dispatch(20.0, 1.0) == -4.0
    assert s.energy == pytest.approx(50.0 - 3.0 / 0.9 - 4.0 / 0.9 + 4.0 * 0.9)
    # Discharging to soc_min and no further.
    for _ in range(100):
        s.dispatch(6.0, 1.0)
    assert s.soc == pytest.approx(0.1)
    assert s.dispatch(6.0, 1.0) == 0.0
    unlimited = Storage(p_mref=1.0)
    assert unlimited.dispatch(-1e9, 1.0) == 1e9 + 1.0 and math.isnan(unlimited.soc)
    with pytest.raises(StorageError, match="e_max"):
        Storage(p_mref=1.0, e_max=-1.0)
    with pytest.raises(StorageError, match="SoC limits"):
        Storage(p_mref=1.0, soc0=0.95)
