"""Design studies of spatial robots on a real Dask LocalCluster: the joint planes and tendons of
a spatial neck varied, the results equal to a serial run, every metric equal to the API's own
computation at that design, and designs the controller cannot hold reported by name."""

import math
import os

import numpy as np
import pytest

import xjoint
from xjoint import study

pytest.importorskip("distributed")
from distributed import LocalCluster  # noqa: E402

pytestmark = pytest.mark.xdist_group("dask-clusters")

STUDIES = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "studies")
NECK = os.path.join(STUDIES, "spatial-neck-6j3c.toml")


@pytest.fixture(scope="module")
def cluster():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as c:
        yield c


def _by_design(rows: list[dict]) -> dict[str, dict]:
    return {r["design"]: {k: v for k, v in r.items() if k != "seconds"} for r in rows}


def test_spatial_designs_are_the_description_changed():
    base = xjoint.SpatialRobot.from_toml(NECK)
    robot = study.spatial_design(base, {"joint_plane_step_deg": 30.0, "joint_plane_alternate_deg": 90.0,
                                        "tendon_angle_offset_deg": 15.0, "tendon_radius": 0.025})
    p = robot.parameters()
    np.testing.assert_allclose(np.degrees(p.joint_planes), [30.0 * i + (90.0 if i % 2 else 0.0) for i in range(6)])
    assert [round(math.degrees(t.angle), 9) for t in p.tendons] == [105.0, 225.0, 345.0]
    assert all(t.radius == 0.025 for t in p.tendons)
    assert study.spatial_design(base, {}) == base
    with pytest.raises(study.StudyError, match="k_left"):
        study.spatial_design(base, {"k_left": 1.0})
    with pytest.raises(xjoint.XjointError, match="radius"):
        study.spatial_design(base, {"tendon_radius": -0.01})


def test_the_neck_study_on_the_cluster(cluster, tmp_path):
    s = study.load(os.path.join(STUDIES, "spatial-neck-phi.toml"))
    s = study.Study(robot=s.robot, parameters=[study.Parameter("joint_plane_alternate_deg", values=[0.0, 90.0]),
                                               study.Parameter("joint_plane_step_deg", values=[0.0, 30.0])],
                    metrics=s.metrics, settings={**s.settings, "grid": 3}, name="neck")
    result = study.run(s, str(tmp_path / "out"), scheduler=cluster.scheduler_address)
    assert result.evaluated == 4
    serial = [study.evaluate_design(s.base(), d, s.metrics, s.settings) for d in s.designs()]
    assert _by_design(result.rows) == _by_design(serial)
    rows = {(r["parameters"]): r for r in result.rows}
    # every joint in one plane: the tip cannot leave it; the row names why, every metric None
    flat = rows['{"joint_plane_alternate_deg": 0.0, "joint_plane_step_deg": 0.0}']
    assert flat["error"] is not None and "no equilibrium" in flat["error"]
    assert all(flat[m] is None for m in s.metrics)
    # the 0/90 pattern: each metric is the API's own computation at that design
    alt = rows['{"joint_plane_alternate_deg": 90.0, "joint_plane_step_deg": 0.0}']
    assert alt["error"] is None, alt["error"]
    robot = study.build_design(s.base(), {"joint_plane_alternate_deg": 90.0, "joint_plane_step_deg": 0.0})
    ctrl = xjoint.SpatialController(robot, law="pctc", outputs=("psi", "xl", "zl"))
    eq = robot.equilibrium({"xl": 0.06, "zl": -0.04})
    targets = ctrl.task_values(eq.q, np.zeros(robot.n_dof))[0]
    targets[0] = 0.0
    lin = xjoint.linearize_spatial(robot, ctrl, targets, start=eq.q[1:])
    assert alt["spatial_tension_margin"] == pytest.approx(300.0 - lin.tensions.max(), abs=1e-9)
    assert alt["spatial_max_real_part"] == pytest.approx(lin.max_real_part, abs=1e-9)
    omegas = np.linspace(0.0, 20.0, 3)
    m = xjoint.omega_map(robot, ctrl, targets, omegas)
    ok = ~np.isnan(m.max_real_part)
    assert alt["spatial_omega_unstable_share"] == pytest.approx(float(np.mean(m.max_real_part[ok] > -1e-9)))
    span = 0.02 * np.linspace(-1.0, 1.0, 3)
    tm = xjoint.spatial_stability_map(robot, ctrl, {"xl": targets[1] + span, "zl": targets[2] + span}, targets=targets)
    assert alt["spatial_target_unstable_share"] == pytest.approx(tm.unstable_share)
    assert 0.0 <= alt["spatial_target_unstable_share"] <= 1.0


def test_the_four_tendon_neck_is_reported_infeasible_by_name():
    """The preset neck's tendons at 45 + k 90 degrees: PCTC's tension distribution has a null
    vector of mixed signs; the design's row says so and the study goes on."""
    s = study.Study(robot="neck-6j4c-spatial", parameters=[study.Parameter("tendon_radius", values=[0.02])],
                    metrics=["spatial_tension_margin", "spatial_omega_unstable_share"],
                    settings={"rest_targets": {"xl": 0.06, "zl": -0.04}, "grid": 3})
    (row,) = [study.evaluate_design(s.base(), d, s.metrics, s.settings) for d in s.designs()]
    assert row["spatial_tension_margin"] is None and row["spatial_omega_unstable_share"] is None
    assert row["error"].count("infeasible for pctc: design neck-6j4c-spatial") == 2, row["error"]


def test_spatial_study_files_are_checked_at_load(tmp_path):
    def load(text: str) -> study.Study:
        f = tmp_path / "s.toml"
        f.write_text(text)
        return study.load(str(f))

    head = f'robot = "{os.path.abspath(NECK)}"\n'
    with pytest.raises(study.StudyError, match=r"parameters\[0\].name: 'k_left' is not a parameter of spatial designs"):
        load(head + '[[parameters]]\nname = "k_left"\nvalues = [1.0]\n[metrics]\nnames = ["spatial_tension_margin"]\n')
    with pytest.raises(study.StudyError, match="metrics.names: 'workspace_share' is not a metric of a spatial robot"):
        load(head + '[metrics]\nnames = ["workspace_share"]\n')
    with pytest.raises(study.StudyError, match="metrics.names: 'spatial_tension_margin' is not a metric of a planar"):
        load('robot = "2j2c"\n[metrics]\nnames = ["spatial_tension_margin"]\n')
    with pytest.raises(study.StudyError, match="metrics.rest_targets.w"):
        load(head + '[metrics]\nnames = ["spatial_tension_margin"]\nrest_targets = { w = 1.0 }\n')
    with pytest.raises(study.StudyError, match="metrics.spatial_law"):
        load(head + '[metrics]\nnames = ["spatial_tension_margin"]\nspatial_law = "phfmc"\n')
