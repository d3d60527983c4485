"""xjoint: model, simulate, control and identify tendon-driven manipulators
built from stacked X-joints (anti-parallelogram tensegrity joints).

The API is exported here: :class:`Robot` (model, statics, dynamics), :class:`SpatialRobot`
(spatial robots, :mod:`xjoint.spatial`), the controllers
(:mod:`xjoint.control`), :func:`linearize` and the maps (:mod:`xjoint.stability`),
:func:`simulate` (:mod:`xjoint.sim`), scenario files (:mod:`xjoint.scenario`),
:mod:`xjoint.trajectory`, :mod:`xjoint.ident` and :func:`time_optimal` (:mod:`xjoint.plan`). Above it, in this order of imports:
:mod:`xjoint.papers` (the papers' studies) and :mod:`xjoint.plots` (figures), then
:mod:`xjoint.report`, then :mod:`xjoint.cli`.

>>> import xjoint
>>> "4j3c-force" in xjoint.presets()
True
>>> robot = xjoint.Robot.preset("4j3c-force")
>>> robot.end_effector([0.0] * 4).round(4).tolist()
[0.0, 0.4384, 0.0]
"""

from . import contact, ident, study, trajectory
from ._native import __version__  # the workspace Cargo.toml's version, compiled into the extension
from .control import Admittance, ContactSupervisor, Diagnostics, JointCtc, Pctc, Phfmc, TaskCtc, controller_settings
from .errors import InternalError, XjointError
from .plan import JointPath, TimeOptimal, time_optimal
from .robot import Cable, Evaluation, PulleyContact, Robot, metamodule_splits, preset_toml, presets, routing_strategies
from .sim import Hand, JointStop, PlantOptions, SensorOptions, SimResult, Wall, simulate
from .spatial import (
    OmegaMap,
    RelativeEquilibrium,
    SpatialAdmittance,
    SpatialController,
    SpatialEquilibrium,
    SpatialEvaluation,
    SpatialJointController,
    SpatialLinearModel,
    SpatialParameters,
    SpatialPhfmc,
    SpatialRobot,
    SpatialRun,
    SpatialWall,
    TargetMap,
    linearize_spatial,
    linearize_spatial_contact,
    omega_map,
    simulate_spatial,
    spatial_preset_toml,
    spatial_presets,
    target_map,
)
from .stability import LinearModel, StabilityMap, StabilityPath, indicators, linearize, stability_map, stability_path
from .statics import Distribution, Equilibrium, OverLimit, Projection, RestPose, distribute_tensions
from .strike import Plan, Tracking, min_time
from .workspace import FeasibleWorkspace, box_forces, feasible_workspace

__all__ = [
    "Robot",
    "SpatialRobot",
    "SpatialEvaluation",
    "SpatialParameters",
    "RelativeEquilibrium",
    "spatial_presets",
    "spatial_preset_toml",
    "SpatialController",
    "SpatialJointController",
    "SpatialPhfmc",
    "SpatialAdmittance",
    "SpatialWall",
    "linearize_spatial_contact",
    "SpatialEquilibrium",
    "SpatialRun",
    "simulate_spatial",
    "SpatialLinearModel",
    "linearize_spatial",
    "OmegaMap",
    "omega_map",
    "TargetMap",
    "target_map",
    "Cable",
    "PulleyContact",
    "Evaluation",
    "Equilibrium",
    "OverLimit",
    "RestPose",
    "Projection",
    "Distribution",
    "XjointError",
    "InternalError",
    "distribute_tensions",
    "TaskCtc",
    "Pctc",
    "Phfmc",
    "Admittance",
    "ContactSupervisor",
    "JointCtc",
    "Diagnostics",
    "controller_settings",
    "trajectory",
    "contact",
    "ident",
    "study",
    "linearize",
    "indicators",
    "LinearModel",
    "StabilityMap",
    "simulate",
    "SimResult",
    "Wall",
    "Hand",
    "JointStop",
    "PlantOptions",
    "SensorOptions",
    "stability_map",
    "stability_path",
    "StabilityPath",
    "presets",
    "routing_strategies",
    "metamodule_splits",
    "preset_toml",
    "feasible_workspace",
    "FeasibleWorkspace",
    "box_forces",
    "JointPath",
    "TimeOptimal",
    "time_optimal",
    "Plan",
    "Tracking",
    "min_time",
    "__version__",
]

# spatial robots' stability maps over targets or joint angles (the maps section of spatial.py)
from .spatial import SPATIAL_MAP_STATUS, SpatialStabilityMap, spatial_stability_map  # noqa: E402

__all__ += ["SpatialStabilityMap", "spatial_stability_map", "SPATIAL_MAP_STATUS"]
