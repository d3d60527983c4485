"""The API's conventions: controllers with explicit keyword signatures that follow the core's
settings schema, defaults that fit the robot, radians, python-control's names on
LinearModel, and the deprecated former names (a DeprecationWarning naming the new one, the
same result)."""

import inspect
import pydoc
import re
import warnings

import numpy as np
import pytest

import xjoint
from xjoint.control import CONTROLLERS


def _schema_defaults(kind: str) -> dict:
    return {s["name"]: s["defaults"][kind] for s in xjoint.controller_settings() if kind in s["defaults"]}


@pytest.mark.parametrize("kind", sorted(CONTROLLERS))
def test_every_controller_signature_lists_its_kinds_settings_with_the_core_defaults(kind):
    cls = CONTROLLERS[kind]
    params = inspect.signature(cls).parameters
    assert list(params)[0] == "robot"
    keywords = {name: p for name, p in params.items() if name != "robot"}
    assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in keywords.values()), kind
    schema = _schema_defaults(kind)
    assert list(keywords) == list(schema), f"{cls.__name__}: the signature's settings differ from the core's schema"
    for name, default in schema.items():
        # "robot": from the robot (None in Python); None: unset
        expected = None if default == "robot" else default
        assert keywords[name].default == expected, (kind, name, keywords[name].default, default)
    # the docstring documents every setting
    for name in keywords:
        assert name in (cls.__doc__ or ""), f"{cls.__name__}'s docstring does not document {name}"


def test_help_shows_the_settings_and_their_defaults():
    text = pydoc.render_doc(xjoint.Pctc, renderer=pydoc.plaintext)
    # the annotations are strings (from __future__ import annotations): quoted by help()
    for name, annotation, default in (("omega", "float", "10.0"), ("f_min", "float", "10.0"),
                                      ("f_max", "float | None", "None"), ("outputs", "str | None", "None")):
        assert re.search(rf"{name}: '?{re.escape(annotation)}'? = {re.escape(default)}", text), name
    assert "omega: the PID from a triple pole" in text


def test_a_setting_of_another_kind_is_refused_by_the_core_by_name():
    robot = xjoint.Robot.preset("4j3c-force")
    with pytest.raises(TypeError, match="m_d"):
        xjoint.Pctc(robot, m_d=2.0)  # not in the signature
    with pytest.raises(xjoint.XjointError, match="controller.omega"):
        xjoint.Pctc(robot, omega=-1.0)


@pytest.mark.parametrize("cables, outputs", [(2, "x"), (3, "xy"), (4, "xyg")])
def test_the_default_outputs_follow_the_cable_count(cables, outputs):
    robot = xjoint.Robot.chain(10, cables)
    for cls in (xjoint.Pctc, xjoint.TaskCtc, xjoint.Admittance):
        assert cls(robot).outputs == outputs


def test_a_force_controller_keeps_its_desired_force_per_coordinate():
    robot = xjoint.Robot.preset("4j3c-force")
    assert xjoint.Phfmc(robot, f_desired=3.0).f_desired.tolist() == [3.0]
    assert xjoint.ContactSupervisor(robot).f_desired is None
    with pytest.raises(xjoint.XjointError, match="f_desired"):
        xjoint.Phfmc(robot, f_desired=[3.0, 1.0])


def _equilibrium():
    robot = xjoint.Robot.preset("3j3c-prototype")
    return robot, robot.equilibrium({"reduced0": 0.6, "reduced1": -0.5}, f_min=10.0)


def test_linear_model_names_are_python_controls():
    pytest.importorskip("control")
    robot, eq = _equilibrium()
    m = xjoint.linearize(robot, xjoint.Pctc(robot, omega=12.0), eq, dt=1e-3)
    sys = m.to_control()
    assert m.dt == sys.dt == 1e-3
    assert m.state_labels == sys.state_labels and m.input_labels == sys.input_labels
    assert m.output_labels == sys.output_labels
    np.testing.assert_allclose(np.sort_complex(m.poles()), np.sort_complex(sys.poles()), atol=1e-9)
    assert xjoint.linearize(robot, xjoint.Pctc(robot, omega=12.0), eq).dt is None


def test_the_former_linear_model_names_warn_and_give_the_same_values():
    robot, eq = _equilibrium()
    with pytest.warns(DeprecationWarning, match="dt"):
        old = xjoint.linearize(robot, xjoint.Pctc(robot, omega=12.0), eq, period=1e-3)
    new = xjoint.linearize(robot, xjoint.Pctc(robot, omega=12.0), eq, dt=1e-3)
    np.testing.assert_array_equal(old.A, new.A)
    for old_name, new_name in (("period", "dt"), ("state_names", "state_labels"), ("input_names", "input_labels"),
                               ("output_names", "output_labels")):
        with pytest.warns(DeprecationWarning, match=new_name):
            assert getattr(new, old_name) == getattr(new, new_name)
    with pytest.warns(DeprecationWarning, match=r"poles\(\)"):
        as_attribute = np.asarray(new.poles)
    np.testing.assert_array_equal(as_attribute, new.poles())
    with pytest.warns(DeprecationWarning):
        assert new.poles.real.max() == new.poles().real.max()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        new.poles()  # the new form does not warn


def test_stability_maps_take_and_give_radians_and_the_degrees_form_is_deprecated():
    robot = xjoint.Robot.preset("3j3c-degenerate")
    ctrl = xjoint.Pctc(robot, outputs="xy")
    deg = np.linspace(-60.0, 60.0, 5)
    new = xjoint.stability_map(robot, ctrl, axes=[np.radians(deg)] * 2)
    np.testing.assert_allclose(new.axes[0], np.radians(deg))
    with pytest.warns(DeprecationWarning, match="radians"):
        old = xjoint.stability_map(robot, ctrl, [deg, deg])
    with pytest.warns(DeprecationWarning, match="radians"):
        keyword = xjoint.stability_map(robot, ctrl, axes_deg=[deg, deg])
    for m in (old, keyword):
        np.testing.assert_array_equal(m.max_real, new.max_real)
    with pytest.warns(DeprecationWarning, match="StabilityMap.axes"):
        np.testing.assert_allclose(new.axes_deg[1], deg)
    with pytest.raises(ValueError, match="axes"):
        xjoint.stability_map(robot, ctrl)


def test_workspace_maps_take_and_give_radians_and_the_degrees_form_is_deprecated():
    robot = xjoint.Robot.preset("3j3c-prototype")
    deg = np.linspace(-40.0, 40.0, 3)
    new = xjoint.feasible_workspace(robot, axes=[np.radians(deg)] * 2, f_max=60.0)
    np.testing.assert_allclose(new.axes[1], np.radians(deg))
    with pytest.warns(DeprecationWarning, match="radians"):
        old = xjoint.feasible_workspace(robot, [deg, deg], f_max=60.0)
    np.testing.assert_array_equal(old.feasible, new.feasible)
    np.testing.assert_array_equal(old.margin, new.margin)
    with pytest.warns(DeprecationWarning, match="FeasibleWorkspace.axes"):
        np.testing.assert_allclose(new.axes_deg[0], deg)
