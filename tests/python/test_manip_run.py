"""dexplan.manip.run: the planar two-finger scenario with MIC, DOB or RMC, numpy time series."""

import numpy as np
import pytest

from dexplan import InvalidInputError
from dexplan.manip import run


def test_mic_run_returns_consistent_time_series_and_converges():
    r = run("mic", horizon=3.0)
    t = r["time"]
    n = t.shape[0]
    assert n > 1000 and np.all(np.diff(t) > 0)
    for key, width in [("pose", 3), ("error", 3), ("force", 3), ("contact_forces", 4), ("measured_normal", 2), ("torque", 4)]:
        assert r[key].shape == (n, width), key
    np.testing.assert_allclose(r["error"], r["pose"] - np.asarray(r["goal"]), atol=1e-15)
    np.testing.assert_allclose(r["error"][-1], r["final_error"], atol=1e-15)
    assert not r["grasp_lost"] and r["qp_failures"] == 0
    assert r["settling_time"] is not None and r["settling_time"] < 3.0
    # The optimiser's normal forces stay within the thesis bounds (2 N, 20 N).
    normals = r["contact_forces"][:, 1::2]
    assert normals.min() >= 2.0 - 1e-6 and normals.max() <= 20.0 + 1e-6


def test_rmc_settles_faster_than_mic_on_the_nominal_plant():
    rmc = run("rmc", horizon=3.0)
    mic = run("mic", horizon=3.0)
    assert rmc["controller"] == "rmc"
    assert rmc["settling_time"] is not None and rmc["settling_time"] < mic["settling_time"]


def test_mass_error_sets_the_true_mass():
    r = run("mic", mass_error=0.2, horizon=0.1)
    assert r["mass"] == pytest.approx(0.6) and r["nominal_mass"] == pytest.approx(0.5)


@pytest.mark.parametrize(
    "kwargs",
    [{"controller": "pid"}, {"horizon": -1.0}, {"mass_error": float("nan")}, {"controller": "rmc", "rmc_preset": "x"}],
)
def test_bad_arguments_raise(kwargs):
    with pytest.raises(InvalidInputError):
        run(**{"horizon": 0.1, **kwargs})


def test_cylinder_run_settles_with_six_axis_series():
    r = run("mic", horizon=4.0, scenario="cylinder")
    n = r["time"].shape[0]
    for key, width in [("position", 3), ("error", 6), ("force", 6), ("measured_normal", 4)]:
        assert r[key].shape == (n, width), key
    np.testing.assert_allclose(r["error"][0], r["step"], atol=1e-12)
    assert not r["grasp_lost"] and r["scenario"] == "cylinder"
    assert r["settling_time"] is not None and r["settling_time"] < 3.5
    assert np.abs(r["final_error"][:3]).max() < 3e-4
    # The lift of 11 mm happened: z rose by the step.
    assert r["position"][-1][2] - r["position"][0][2] == pytest.approx(0.011, abs=5e-4)


@pytest.mark.parametrize("kwargs", [{"scenario": "sphere"}, {"scenario": "cylinder", "controller": "rmc"}])
def test_bad_cylinder_arguments_raise(kwargs):
    with pytest.raises(InvalidInputError):
        run(**{"horizon": 0.1, **kwargs})
