"""The calibrated 3J3C prototype: the fit of two unstated parameters to seed 001's measured
rest pose (xjoint.ident.fit_rest_pose), the preset file that records its values, and the fit
itself checked on data of known parameters and against an independent covariance."""

import numpy as np
import pytest

import xjoint
from xjoint.ident import IdentificationError, fit_rest_pose
from xjoint.papers import seed001

STATED = "3j3c-prototype"
CALIBRATED = seed001.CALIBRATED_PRESET


@pytest.fixture(scope="module")
def fit():
    return seed001.calibrate_prototype()


def test_the_preset_file_holds_the_values_the_fit_gives(fit):
    p = xjoint.Robot.preset(CALIBRATED).parameters()
    # the file's values are printed to 1e-6 deg and 1e-8 m: far below the fit's standard deviations
    assert np.degrees(p.base_angle) == pytest.approx(np.degrees(fit["base_angle"]), abs=2e-6)
    np.testing.assert_allclose(p.free_length_left, fit["free_length"], atol=2e-8)
    np.testing.assert_allclose(p.free_length_right, fit["free_length"], atol=2e-8)
    assert np.all(np.abs([p.base_angle - fit["base_angle"], p.free_length_left[0] - fit["free_length"]])
                  < 0.01 * fit.sigma)
    # and the text the file's header names as the command prints those lines
    text = seed001.calibration_text(fit)
    with open(_robot_file(), encoding="utf-8") as fh:
        body = fh.read()
    for line in text.splitlines()[-2:]:
        key, value = (v.strip() for v in line.split("="))
        assert any(row.split("#")[0].replace(" ", "") == f"{key}={value}" for row in body.splitlines()), line


def _robot_file():
    import os

    here = os.path.dirname(__file__)
    return os.path.join(here, "..", "..", "robots", f"{CALIBRATED}.toml")


def test_every_other_parameter_is_the_stated_presets():
    stated, calibrated = (xjoint.Robot.preset(n).parameters() for n in (STATED, CALIBRATED))
    names = [a for a in dir(stated) if not a.startswith("_")]
    changed = {"base_angle", "free_length_left", "free_length_right", "gravity"}
    for name in names:
        if name in changed:
            continue
        a, b = getattr(stated, name), getattr(calibrated, name)
        if isinstance(a, (float, int, np.ndarray, list, tuple)):
            np.testing.assert_array_equal(np.asarray(a), np.asarray(b), err_msg=name)
        else:
            assert a == b, name
    np.testing.assert_array_equal(stated.gravity, calibrated.gravity)
    assert stated.base_angle == 0.0 and calibrated.base_angle != 0.0
    a, b = xjoint.Robot.preset(STATED), xjoint.Robot.preset(CALIBRATED)
    assert [c.name for c in a.cables] == [c.name for c in b.cables]
    np.testing.assert_array_equal(a.cable_matrix(np.zeros(3)), b.cable_matrix(np.zeros(3)))


def test_the_calibrated_rest_pose_is_the_papers(fit):
    paper = seed001.REST_3J3C_PAPER_DEG
    robot = xjoint.Robot.preset(CALIBRATED)
    # from the straight pose too, not only from the measurement
    rest = np.degrees(robot.rest_pose())
    assert np.abs(rest - paper).max() < 0.1
    np.testing.assert_allclose(rest, np.degrees(fit.fitted), atol=1e-4)
    np.testing.assert_allclose(fit.residual, fit.fitted - fit.measured)
    # the stated preset is far from it (12-19 deg), and the fit moved both parameters
    assert np.abs(np.degrees(xjoint.Robot.preset(STATED).rest_pose()) - paper).max() > 10.0
    assert 1.0 < np.degrees(fit["base_angle"]) < 3.0 and 0.050 < fit["free_length"] < 0.065
    assert fit.noise == pytest.approx(np.radians(0.1 / np.sqrt(12))) and fit.noise_source == "assumed"
    assert fit.residual_noise is not None and fit.residual_noise > 0.0


def test_the_fit_recovers_known_parameters():
    stated = xjoint.Robot.preset(STATED)
    truth = {"base_angle": np.radians(3.0), "free_length": 0.052}
    measured = stated.replace(**truth).rest_pose()
    got = fit_rest_pose(stated, measured, seed001.CALIBRATION_BOUNDS, noise=1e-4)
    assert got["base_angle"] == pytest.approx(truth["base_angle"], abs=1e-8)
    assert got["free_length"] == pytest.approx(truth["free_length"], abs=1e-9)
    assert np.abs(got.residual).max() < 1e-9
    np.testing.assert_array_equal(got.start, [0.0, 0.046])


def test_the_covariance_is_the_linearisation_of_the_rest_pose(fit):
    # an independent Jacobian: central differences of the rest pose in SI units
    stated = xjoint.Robot.preset(STATED)
    steps = {"base_angle": 1e-5, "free_length": 1e-6}
    columns = []
    for name, h in steps.items():
        hi = stated.replace(**{**dict(zip(fit.names, fit.values)), name: fit[name] + h}).rest_pose(fit.measured)
        lo = stated.replace(**{**dict(zip(fit.names, fit.values)), name: fit[name] - h}).rest_pose(fit.measured)
        columns.append((hi - lo) / (2 * h))
    jac = np.column_stack(columns)
    expected = fit.noise**2 * np.linalg.inv(jac.T @ jac)
    np.testing.assert_allclose(fit.covariance, expected, rtol=1e-3)
    np.testing.assert_allclose(fit.sigma, np.sqrt(np.diag(expected)), rtol=1e-3)
    assert abs(fit.correlation[0, 1]) < 1.0 and fit.correlation[0, 0] == pytest.approx(1.0)


def test_the_noise_from_the_residual():
    stated = xjoint.Robot.preset(STATED)
    measured = np.radians(seed001.REST_3J3C_PAPER_DEG)
    one = fit_rest_pose(stated, measured, {"free_length": (0.03, 0.08)})
    assert one.noise_source == "residual" and one.noise == pytest.approx(np.linalg.norm(one.residual) / np.sqrt(2))
    assert one.residual_noise == pytest.approx(one.noise)
    with pytest.raises(IdentificationError, match="noise"):
        fit_rest_pose(stated, measured, {"free_length": (0.03, 0.08), "base_angle": (-0.1, 0.1),
                                         "ee_mass": (0.0, 1.0)})


@pytest.mark.parametrize("kwargs, match", [
    ({"measured": [0.1, 0.2]}, "measured"),
    ({"measured": [0.1, float("nan"), 0.2]}, "measured"),
    ({"parameters": {"free_length": (0.08, 0.03)}}, "parameters.free_length"),
    ({"parameters": {}}, "parameters"),
    ({"start": {"free_length": 0.2}}, "start.free_length"),
    ({"start": {"k_left": 1.0}}, "start.k_left"),
    ({"noise": -1.0}, "noise"),
    ({"noise": float("inf")}, "noise"),
])
def test_bad_input_is_named(kwargs, match):
    stated = xjoint.Robot.preset(STATED)
    args = {"measured": np.radians(seed001.REST_3J3C_PAPER_DEG), "parameters": {"free_length": (0.03, 0.08)},
            "noise": 1e-3, **kwargs}
    measured, parameters = args.pop("measured"), args.pop("parameters")
    with pytest.raises(IdentificationError, match=match):
        fit_rest_pose(stated, measured, parameters, **args)
