"""The W_k measures of Vehicle5Dof.fmu against an independent scipy build of the weighting.

W_k is assembled here from the formulas of ISO 2631-1 (Annex A) with the ISO 8041
parameters, as poles, zeros and gain with scipy.signal, and applied with scipy's
`lsim` (first-order hold between samples) to the FMU's own `acc_seat` recorded through
fmpy every 1 ms. The weighted RMS and the vibration dose value must agree with the FMU's
`awk_seat` and `vdv_seat` within 1e-3 relative. The FMU filters the exact seat
acceleration between grid points; the difference is the linear interpolation of the
1 ms samples here.

Needs the FMU packaged by `cargo xtask fmu` (path from MFDE_VEHICLE_FMU) and the packages
of tests/requirements.txt. A missing package or FMU fails the tests; nothing is skipped.
"""

import math
import os
from pathlib import Path

import numpy as np
import pytest
import scipy.signal
from fmpy import simulate_fmu

ROOT = Path(__file__).resolve().parents[2]
F1, F2, F3, F4, Q4, F5, Q5, F6, Q6 = 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91


@pytest.fixture(scope="module")
def fmu():
    path = Path(os.environ.get("MFDE_VEHICLE_FMU", ROOT / "target" / "fmu" / "Vehicle5Dof.fmu"))
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `cargo xtask fmu` first")
    return str(path)


def w(f):
    return 2.0 * math.pi * f


def wk_system():
    """W_k = H_h H_l H_t H_s as one scipy ZerosPolesGain system."""
    w1, w2, w3, w4, w5, w6 = map(w, (F1, F2, F3, F4, F5, F6))
    q1 = 1.0 / math.sqrt(2.0)
    factors = [
        # (numerator, denominator) in descending powers of s
        ([1.0, 0.0, 0.0], [1.0, w1 / q1, w1 * w1]),  # high pass
        ([w2 * w2], [1.0, w2 / q1, w2 * w2]),  # low pass
        ([1.0 / w3, 1.0], [1.0 / w4**2, 1.0 / (Q4 * w4), 1.0]),  # transition
        (
            [(w5 / w6) ** 2 / w5**2, (w5 / w6) ** 2 / (Q5 * w5), (w5 / w6) ** 2],
            [1.0 / w6**2, 1.0 / (Q6 * w6), 1.0],
        ),  # upward step
    ]
    zeros, poles, gain = [], [], 1.0
    for numerator, denominator in factors:
        z, p, k = scipy.signal.tf2zpk(numerator, denominator)
        zeros.extend(z)
        poles.extend(p)
        gain *= k
    return scipy.signal.ZerosPolesGain(np.array(zeros), np.array(poles), gain)


def test_the_scipy_weighting_has_the_standards_spot_values():
    system = wk_system()
    frequencies = np.array([1.0, 4.0, 6.3, 16.0, 63.0])
    _, response = scipy.signal.freqresp(system, w=2 * np.pi * frequencies)
    decibels = 20 * np.log10(np.abs(response))
    np.testing.assert_allclose(decibels, [-6.33, -0.29, 0.46, -2.28, -14.61], atol=0.01)


def weighted_series(time, acc_seat):
    """a_w at the sample times, the filter at rest at t = 0."""
    _, y, _ = scipy.signal.lsim(wk_system(), U=acc_seat, T=time, interp=True)
    return y


@pytest.mark.parametrize(
    "start_values",
    [{}, {"road_type": 1, "v_0": 10.0, "a": 0.0}, {"k_ss": 60000.0, "c_ss": 1200.0, "r": 0.45}],
    ids=["random_road", "double_bump", "soft_seat"],
)
def test_awk_and_vdv_agree_with_scipy_on_the_fmus_own_acc_seat(fmu, start_values):
    stop_time, interval = 5.0, 1e-3
    result = simulate_fmu(
        fmu,
        stop_time=stop_time,
        output_interval=interval,
        start_values=start_values,
        output=["acc_seat", "acc_seat_wk", "awk_seat", "vdv_seat", "crest_seat"],
    )
    time, acc_seat = result["time"], result["acc_seat"]
    assert len(time) == 5001 and math.isclose(time[-1], stop_time)
    a_w = weighted_series(time, acc_seat)
    awk = math.sqrt(np.mean(a_w**2))
    vdv = (np.sum(a_w**4) * interval) ** 0.25
    crest = np.max(np.abs(a_w)) / awk
    assert awk > 0.05, "the road excites the seat"
    assert math.isclose(result["awk_seat"][-1], awk, rel_tol=1e-3), (result["awk_seat"][-1], awk)
    assert math.isclose(result["vdv_seat"][-1], vdv, rel_tol=1e-3), (result["vdv_seat"][-1], vdv)
    assert math.isclose(result["crest_seat"][-1], crest, rel_tol=1e-2)
    # The instantaneous output follows the same weighted signal.
    difference = np.abs(result["acc_seat_wk"] - a_w)
    assert np.max(difference) <= 1e-2 * np.max(np.abs(a_w)), np.max(difference)


def test_the_measures_have_units_and_stay_within_their_ranges(fmu):
    from fmpy import read_model_description

    description = read_model_description(fmu)
    units = {v.name: v.unit for v in description.modelVariables}
    expected = {
        "awk_seat": "m/s2", "vdv_seat": "m/s1.75", "crest_seat": "1", "dtl_rms_1": "1",
        "dtl_rms_2": "1", "dtl_peak_1": "1", "dtl_peak_2": "1", "lift_off_1": "1",
        "lift_off_2": "1", "acc_seat_wk": "m/s2",
    }
    assert {name: units[name] for name in expected} == expected
    result = simulate_fmu(fmu, stop_time=5.0, output_interval=0.01, output=list(expected))
    last = {name: result[name][-1] for name in expected}
    assert 0.0 < last["dtl_rms_1"] < last["dtl_peak_1"] and 0.0 < last["dtl_rms_2"] < last["dtl_peak_2"]
    assert 0.0 <= last["lift_off_1"] <= 1.0 and 0.0 <= last["lift_off_2"] <= 1.0
    assert last["crest_seat"] > 1.0


def test_switching_the_weighting_off_leaves_nan_and_every_other_output_unchanged(fmu):
    from fmpy import read_model_description

    description = read_model_description(fmu)
    switch = next(v for v in description.modelVariables if v.name == "iso_weighting")
    assert (switch.type, switch.causality, switch.variability, switch.start) == (
        "Boolean", "parameter", "fixed", "true"
    )
    outputs = [v.name for v in description.modelVariables if v.causality == "output"]
    weighted = {"awk_seat", "vdv_seat", "crest_seat", "acc_seat_wk"}
    runs = {
        on: simulate_fmu(
            fmu,
            stop_time=2.0,
            output_interval=0.0123,  # communication points between the grid points too
            start_values={"iso_weighting": on},
            output=outputs,
        )
        for on in (True, False)
    }
    assert len(runs[False]["time"]) == len(runs[True]["time"]) > 100
    for name in outputs:
        on, off = runs[True][name], runs[False][name]
        if name in weighted:
            assert np.all(np.isnan(off)), name
            assert np.all(np.isfinite(on)), name
        else:
            # Bit for bit: the filter never feeds back into the vehicle.
            np.testing.assert_array_equal(on, off, err_msg=name)
    assert runs[True]["awk_seat"][-1] > 0.05
