"""Vehicle5Dof.fmu as fmpy sees it: validation, simulation of the three roads, and the
aggregates compared with a direct Rust evaluation of the model on the same grid.

Needs the FMU packaged by `cargo xtask fmu` (path from MFDE_VEHICLE_FMU, default
target/fmu/Vehicle5Dof.fmu). A missing fmpy or FMU fails the tests; nothing is skipped.
"""

import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

ROOT = Path(__file__).resolve().parents[2]
AGGREGATES = [
    "peak_acc_seat", "peak_v_1", "peak_v_2", "peak_d_1", "peak_d_2",
    "rms_acc_seat", "rms_v_1", "rms_v_2", "rms_d_1", "rms_d_2",
    "min_acc_seat", "max_acc_seat",
]
REQUIRED_NAMES = (
    "k_ss c_ss k_s1 c_s1 k_s2 c_s2 r m_1 m_2 m_c m_s I_s k_p1 k_p2 l_1 l_2 road_type road_seed "
    "n_c n_0 G_q v_0 a road_dx bump_height bump_length bump_start bump_spacing h_internal "
    "z_p1_in z_p2_in acc_seat z_c z_s theta z_1 z_2 v_c v_s omega v_1 v_2 d_1 d_2 z_p1 z_p2 x speed"
).split() + AGGREGATES


@pytest.fixture(scope="module")
def fmu():
    path = Path(os.environ.get("MFDE_VEHICLE_FMU", ROOT / "target" / "fmu" / "Vehicle5Dof.fmu"))
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `cargo xtask fmu` first")
    return str(path)


def rust_reference(road_type, v_0, a, stop_time, interval):
    """The aggregates of the model called directly from Rust, on fmpy's step grid."""
    command = [
        "cargo", "run", "--quiet", "--release", "-p", "vehicle5dof", "--example", "aggregates", "--",
        "--json", "--road-type", str(road_type), "--v0", repr(v_0), "--a", repr(a),
        "--stop-time", repr(stop_time), "--interval", repr(interval),
    ]
    completed = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, check=True)
    return json.loads(completed.stdout)


def test_fmpy_finds_no_problem(fmu):
    assert validate_fmu(fmu) == []


def test_model_description_declares_the_documented_interface(fmu):
    description = read_model_description(fmu)
    assert description.coSimulation.modelIdentifier == "Vehicle5Dof"
    assert description.modelExchange is None
    assert description.guid.startswith("{") and "@" not in description.guid
    names = {variable.name for variable in description.modelVariables}
    assert set(REQUIRED_NAMES) <= names
    k_ss = next(v for v in description.modelVariables if v.name == "k_ss")
    assert (float(k_ss.min), float(k_ss.max), k_ss.unit) == (50000.0, 150000.0, "N/m")


@pytest.mark.parametrize("interval", [1e-3, 1e-2])
@pytest.mark.parametrize(
    "road_type, v_0, a",
    [(0, 0.0, 3.6), (1, 10.0, 0.0)],
    ids=["random_road", "double_bump"],
)
def test_aggregates_equal_the_rust_reference(fmu, road_type, v_0, a, interval):
    stop_time = 1.2345  # not a multiple of either interval: the last step is shorter
    result = simulate_fmu(
        fmu,
        stop_time=stop_time,
        output_interval=interval,
        start_values={"road_type": road_type, "v_0": v_0, "a": a},
        output=AGGREGATES + ["x"],
    )
    assert math.isclose(result["time"][-1], stop_time, rel_tol=1e-12)
    assert math.isclose(result["x"][-1], v_0 * stop_time + a * stop_time**2 / 2, rel_tol=1e-9)
    reference = rust_reference(road_type, v_0, a, stop_time, interval)
    for name in AGGREGATES:
        assert math.isclose(result[name][-1], reference[name], rel_tol=1e-12, abs_tol=0.0), name
    assert result["peak_acc_seat"][-1] > 0.0


def external_signal(z_p1, z_p2):
    t = np.linspace(0.0, 2.0, 201)
    return np.array(list(zip(t, z_p1(t), z_p2(t))),
                    dtype=[("time", np.float64), ("z_p1_in", np.float64), ("z_p2_in", np.float64)])


def test_external_road_holds_each_input_over_its_step(fmu):
    signal = external_signal(lambda t: 0.01 * np.sin(2 * np.pi * t), lambda t: 0.01 * np.sin(2 * np.pi * (t - 0.3)))
    result = simulate_fmu(fmu, stop_time=1.2345, output_interval=1e-3, start_values={"road_type": 2},
                          input=signal, output=["z_p1", "z_p2", "peak_acc_seat"])
    time = result["time"]
    # Without input derivatives the height over [t_k-1, t_k] is the input at t_k-1.
    for name, column in [("z_p1", "z_p1_in"), ("z_p2", "z_p2_in")]:
        expected = np.interp(time[:-1], signal["time"], signal[column])
        np.testing.assert_allclose(result[name][1:], expected, rtol=0, atol=1e-12)
    assert result["peak_acc_seat"][-1] > 0.0


def test_external_road_follows_input_derivatives(fmu):
    # fmpy 0.3.32's simulate_fmu(set_input_derivatives=True) fails inside fmpy with
    # "Can only assign sequence of same size", so this drives FMU2Slave directly.
    description = read_model_description(fmu)
    refs = {v.name: v.valueReference for v in description.modelVariables}
    slave = FMU2Slave(guid=description.guid, unzipDirectory=extract(fmu),
                      modelIdentifier="Vehicle5Dof", instanceName="ramp")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.setInteger([refs["road_type"]], [2])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    inputs, slopes = [refs["z_p1_in"], refs["z_p2_in"]], [0.02, -0.01]
    time, step = 0.0, 0.0123
    for _ in range(100):
        slave.setReal(inputs, [slope * time for slope in slopes])
        slave.setRealInputDerivatives(inputs, [1, 1], slopes)
        slave.doStep(currentCommunicationPoint=time, communicationStepSize=step)
        time += step
        heights = slave.getReal([refs["z_p1"], refs["z_p2"]])
        np.testing.assert_allclose(heights, [slope * time for slope in slopes], rtol=0, atol=1e-12)
    slave.terminate()
    slave.freeInstance()
