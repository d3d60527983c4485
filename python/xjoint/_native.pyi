"""Type stub of the private native module (checked with mypy.stubtest)."""

from collections.abc import Callable, Sequence
from typing import Any, final

import numpy as np
from numpy.typing import ArrayLike, NDArray

__version__: str

_Array = NDArray[np.float64]

_Progress = Callable[[int, int], object] | None

class XjointError(ValueError):
    field: str
    reason: str

class InternalError(XjointError): ...

def _debug_panic(in_worker: bool = False) -> None: ...

@final
class Evaluation:
    @property
    def mass(self) -> _Array: ...
    @property
    def bias(self) -> _Array: ...
    @property
    def coriolis(self) -> _Array: ...
    @property
    def potential_gradient(self) -> _Array: ...
    @property
    def friction(self) -> _Array: ...
    @property
    def potential_energy(self) -> float: ...
    @property
    def lengths(self) -> _Array: ...
    @property
    def z(self) -> _Array: ...
    @property
    def z_dot_t_alpha_dot(self) -> _Array: ...
    @property
    def ee(self) -> _Array: ...
    @property
    def jacobian(self) -> _Array: ...
    @property
    def jacobian_dot_alpha_dot(self) -> _Array: ...

@final
class Robot:
    @staticmethod
    def from_toml(text: str, origin: str = "<string>") -> Robot: ...
    @staticmethod
    def preset(name: str) -> Robot: ...
    @staticmethod
    def chain(n_joints: int, n_cables: int) -> Robot: ...
    def __reduce__(self) -> tuple[Callable[[bytes], Robot], tuple[bytes]]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __copy__(self) -> Robot: ...
    def __deepcopy__(self, memo: Any, /) -> Robot: ...
    @property
    def name(self) -> str: ...
    @property
    def n_joints(self) -> int: ...
    @property
    def n_cables(self) -> int: ...
    def to_toml(self) -> str: ...
    def parameters(self) -> dict[str, Any]: ...
    def cables(self) -> list[tuple[str, str, str, int, list[str], list[str]]]: ...
    def end_effector(self, alpha: ArrayLike, *, out: _Array | None = None) -> _Array: ...
    def jacobian(self, alpha: ArrayLike, outputs: str, *, out: _Array | None = None) -> _Array: ...
    def replace(self, changes: dict[str, float | list[float] | str | None]) -> Robot: ...
    def with_routing(self, strategy: str, split: list[int], changes: dict[str, float | list[float] | str | None]) -> Robot: ...
    def with_cables(self, cables: list[dict[str, Any]], changes: dict[str, float | list[float] | str | None]) -> Robot: ...
    def jacobian_dot_times(self, alpha: ArrayLike, alpha_dot: ArrayLike, outputs: str) -> _Array: ...
    def cable_lengths(self, alpha: ArrayLike, *, out: _Array | None = None) -> _Array: ...
    def pulley_contact(self, alpha: ArrayLike) -> list[tuple[list[tuple[int, str]], NDArray[np.bool_], _Array]]: ...
    def capstan_transmission(self, alpha: ArrayLike, alpha_dot: ArrayLike, sliding: str) -> _Array: ...
    def static_residual_with_friction(
        self, alpha: ArrayLike, tensions: ArrayLike, sliding: str, f_ext: ArrayLike | None = None
    ) -> _Array: ...
    def pose_under_tensions(
        self,
        tensions: ArrayLike,
        sliding: str,
        f_ext: ArrayLike | None = None,
        start: ArrayLike | None = None,
        tolerance: float = 1e-10,
        max_iterations: int = 100,
    ) -> tuple[_Array, float, int]: ...
    @property
    def capstan_mu(self) -> _Array: ...
    def motor_friction_along(self, t: ArrayLike, theta_dot: ArrayLike) -> _Array: ...
    @property
    def pulley_contact_model(self) -> str: ...
    def motor_angles(self, alpha: ArrayLike) -> _Array: ...
    def evaluate(self, alpha: ArrayLike, alpha_dot: ArrayLike | None = None, *, out: Evaluation | None = None) -> Evaluation: ...
    def forward_dynamics(
        self, alpha: ArrayLike, alpha_dot: ArrayLike, tensions: ArrayLike, f_ext: ArrayLike | None = None, *,
        out: _Array | None = None,
    ) -> _Array: ...
    def inverse_dynamics(
        self, alpha: ArrayLike, alpha_dot: ArrayLike, alpha_ddot: ArrayLike, *, out: _Array | None = None
    ) -> _Array: ...
    def kinetic_energy(self, alpha: ArrayLike, alpha_dot: ArrayLike) -> float: ...
    def potential_energy(self, alpha: ArrayLike) -> float: ...
    def joint_geometry(self, alpha: ArrayLike) -> list[dict[str, tuple[float, float, float]]]: ...
    def joint_points(self, alpha: ArrayLike) -> _Array: ...
    def rest_pose(
        self, start: ArrayLike | None = None, *, progress: _Progress = None
    ) -> tuple[_Array, float, int, float]: ...
    def equilibrium(
        self,
        targets: list[tuple[str, int, float]],
        *,
        f_min: float,
        f_ext: ArrayLike | None = None,
        start_alpha: ArrayLike | None = None,
        start_tensions: ArrayLike | None = None,
        start_min_cable: int | None = None,
        max_iterations: int = 100,
        tolerance: float = 1e-10,
        progress: _Progress = None,
    ) -> dict[str, Any]: ...
    def projection(self, alpha: ArrayLike) -> dict[str, _Array]: ...
    def stiffness(self, alpha: ArrayLike, tensions: ArrayLike, f_ext: ArrayLike | None = None) -> _Array: ...
    def static_residual(self, alpha: ArrayLike, tensions: ArrayLike, f_ext: ArrayLike | None = None) -> _Array: ...
    def metamodules(self) -> tuple[list[list[int]], _Array]: ...

def _toml_parses() -> int: ...
def _robot_from_state(state: bytes) -> Robot: ...
@final
class SpatialRobot:
    @staticmethod
    def from_toml(text: str, origin: str = "<string>") -> SpatialRobot: ...
    @staticmethod
    def preset(name: str) -> SpatialRobot: ...
    @staticmethod
    def from_planar(robot: Robot) -> SpatialRobot: ...
    def __reduce__(self) -> tuple[Callable[[bytes], SpatialRobot], tuple[bytes]]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def n_joints(self) -> int: ...
    @property
    def n_cables(self) -> int: ...
    @property
    def n_dof(self) -> int: ...
    @property
    def has_base(self) -> bool: ...
    def to_toml(self) -> str: ...
    def parameters(self) -> dict[str, Any]: ...
    def cables(self) -> list[tuple[str, str, str, int, list[str], list[str]]]: ...
    def joint_geometry(self, alpha: ArrayLike) -> list[dict[str, tuple[float, float, float]]]: ...
    def cable_lengths(self, alpha: ArrayLike) -> NDArray[np.float64]: ...
    def evaluate(self, q: ArrayLike, q_dot: ArrayLike | None = None) -> dict[str, Any]: ...
    def forward_dynamics(self, q: ArrayLike, q_dot: ArrayLike, tensions: ArrayLike, base_torque: float = 0.0) -> NDArray[np.float64]: ...
    def link_frames(self, q: ArrayLike) -> NDArray[np.float64]: ...
    def relative_equilibrium(
        self, omega: float = 0.0, psi: float = 0.0, start: ArrayLike | None = None
    ) -> tuple[NDArray[np.float64], float, int]: ...
    def equilibrium(
        self,
        targets: list[tuple[str, float]],
        f_min: float,
        f_max: float | None = None,
        omega: float = 0.0,
        start: ArrayLike | None = None,
    ) -> dict[str, Any]: ...

@final
class SpatialController:
    def __new__(
        cls,
        robot: SpatialRobot,
        law: str,
        outputs: list[str],
        kp: list[float],
        kd: list[float],
        ki: list[float],
        f_min: float,
        f_max: float | None = None,
    ) -> SpatialController: ...
    @property
    def outputs(self) -> list[str]: ...
    @property
    def state(self) -> NDArray[np.float64]: ...
    @state.setter
    def state(self, value: list[float]) -> None: ...
    def task_values(self, q: ArrayLike, q_dot: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
    def step(
        self, q: ArrayLike, q_dot: ArrayLike, r_q: ArrayLike, r_q_dot: ArrayLike, r_q_ddot: ArrayLike, dt: float
    ) -> tuple[NDArray[np.float64], float]: ...
    def output(
        self, q: ArrayLike, q_dot: ArrayLike, r_q: ArrayLike, r_q_dot: ArrayLike, r_q_ddot: ArrayLike
    ) -> tuple[NDArray[np.float64], float]: ...

@final
class SpatialWall:
    def __new__(cls, point: ArrayLike, normal: ArrayLike, tangent: ArrayLike, stiffness: float, damping: float) -> SpatialWall: ...
    @property
    def point(self) -> NDArray[np.float64]: ...
    @property
    def rotation(self) -> NDArray[np.float64]: ...
    @property
    def stiffness(self) -> float: ...
    @property
    def damping(self) -> float: ...
    def penetration(self, p: ArrayLike) -> float: ...
    def force(self, p: ArrayLike, p_dot: ArrayLike) -> NDArray[np.float64]: ...

@final
class SpatialJointController:
    def __new__(
        cls,
        robot: SpatialRobot,
        kp: list[float],
        kd: list[float],
        ki: list[float],
        f_min: float,
        f_max: float | None = None,
        *,
        friction_compensation: bool = False,
        coriolis: bool = False,
        t_min: float = 0.0,
    ) -> SpatialJointController: ...
    @property
    def state(self) -> NDArray[np.float64]: ...
    @state.setter
    def state(self, value: list[float]) -> None: ...
    def designed_state_matrix(self) -> NDArray[np.float64]: ...
    def step(
        self, q: ArrayLike, q_dot: ArrayLike, r_q: ArrayLike, r_q_dot: ArrayLike, r_q_ddot: ArrayLike, dt: float
    ) -> tuple[NDArray[np.float64], float]: ...

@final
class SpatialForceController:
    def __new__(
        cls,
        robot: SpatialRobot,
        kind: str,
        wall: SpatialWall,
        extra: list[str],
        kp: list[float],
        kd: list[float],
        ki: list[float],
        f_min: float,
        f_max: float | None = None,
        *,
        kp_force: float = 0.0,
        ki_force: float = 0.0,
        tangential_force: bool = False,
        m_d: list[float] | None = None,
        d_d: list[float] | None = None,
        k_d: list[float] | None = None,
    ) -> SpatialForceController: ...
    @property
    def kind(self) -> str: ...
    @property
    def state(self) -> NDArray[np.float64]: ...
    @state.setter
    def state(self, value: list[float]) -> None: ...
    def coordinates(self, q: ArrayLike, q_dot: ArrayLike) -> NDArray[np.float64]: ...
    def step(
        self,
        q: ArrayLike,
        q_dot: ArrayLike,
        r_q: ArrayLike,
        r_q_dot: ArrayLike,
        r_q_ddot: ArrayLike,
        dt: float,
        *,
        force: ArrayLike | None = None,
        desired_force: list[float] | None = None,
    ) -> tuple[NDArray[np.float64], float]: ...

def simulate_spatial(
    robot: SpatialRobot,
    controller: SpatialController | SpatialJointController | SpatialForceController,
    trajectory: Trajectory,
    q0: ArrayLike,
    q_dot0: ArrayLike,
    *,
    duration: float,
    control_period: float,
    plant_step: float,
    spin: float = 0.0,
    wall: SpatialWall | None = None,
    desired_force: list[float] | None = None,
    plant: PlantOptions | None = None,
    sensors: SensorOptions | None = None,
) -> dict[str, Any]: ...
def linearize_spatial(
    robot: SpatialRobot,
    controller: SpatialController | SpatialJointController | SpatialForceController,
    targets: ArrayLike,
    omega: float = 0.0,
    start: ArrayLike | None = None,
) -> dict[str, Any]: ...
def linearize_spatial_contact(
    robot: SpatialRobot,
    controller: SpatialController | SpatialJointController | SpatialForceController,
    wall: SpatialWall,
    targets: ArrayLike,
    desired_force: list[float],
    start: ArrayLike,
) -> dict[str, Any]: ...
def omega_map(robot: SpatialRobot, controller: SpatialController, targets: ArrayLike, omegas: list[float]) -> list[Any]: ...
def target_map(
    robot: SpatialRobot,
    controller: SpatialController,
    targets: ArrayLike,
    first: int,
    first_values: list[float],
    second: int,
    second_values: list[float],
    omega: float = 0.0,
) -> list[list[Any]]: ...
def spatial_stability_map(
    robot: SpatialRobot,
    controller: SpatialController,
    kind: str,
    base: ArrayLike,
    first: int,
    first_values: ArrayLike,
    second: int,
    second_values: ArrayLike,
    *,
    omega: float = 0.0,
    threads: int = 0,
    progress: Any | None = None,
) -> dict[str, Any]: ...
def spatial_map_status_names() -> list[str]: ...
def spatial_presets() -> list[str]: ...
def spatial_preset_toml(name: str) -> str: ...
def _spatial_robot_from_state(state: bytes) -> SpatialRobot: ...

def presets() -> list[str]: ...
def scenario_robots(tables: dict[str, Any], base_dir: str) -> tuple[Robot, Robot]: ...
def controller_settings() -> list[dict[str, Any]]: ...
def map_status_names() -> list[str]: ...
def preset_toml(name: str) -> str: ...
def stability_map(
    robot: Robot,
    controller: Controller,
    outputs: str,
    axes: Sequence[ArrayLike],
    *,
    f_min: float = 10.0,
    threads: int = 0,
    progress: _Progress = None,
    structural_zeros: int = 0,
    closed_form: bool = True,
    refine: int | None = None,
) -> dict[str, Any]: ...
def distribute_tensions(
    a: ArrayLike,
    gamma: ArrayLike,
    lower: ArrayLike,
    upper: ArrayLike | None = None,
    *,
    saturate: bool = False,
    method: str = "auto",
) -> dict[str, Any]: ...
@final
class Wall:
    def __new__(
        cls, position: float, normal_sign: float = 1.0, stiffness: float = 1e5, damping: float = 100.0, friction: float = 0.0
    ) -> Wall: ...
    @property
    def position(self) -> float: ...
    @property
    def normal_sign(self) -> float: ...
    @property
    def stiffness(self) -> float: ...
    @property
    def damping(self) -> float: ...
    @property
    def friction(self) -> float: ...
    def __deepcopy__(self, memo: Any) -> Wall: ...

@final
class JointStop:
    def __new__(
        cls, joint: int, lower: float = ..., upper: float = ..., stiffness: float = 100.0, damping: float = 1.0
    ) -> JointStop: ...
    @property
    def joint(self) -> int: ...
    @property
    def lower(self) -> float: ...
    @property
    def upper(self) -> float: ...
    @property
    def stiffness(self) -> float: ...
    @property
    def damping(self) -> float: ...
    def __deepcopy__(self, memo: Any) -> JointStop: ...

@final
class PlantOptions:
    def __new__(
        cls,
        cables: str = "rigid",
        k: Sequence[float] | None = None,
        lambda_: Sequence[float] | None = None,
        c_a: Sequence[float] | None = None,
        motor_friction: bool = False,
        f_max: float | None = None,
        joint_stops: Sequence[JointStop] = ...,
    ) -> PlantOptions: ...
    @property
    def cables(self) -> str: ...
    @property
    def k(self) -> list[float] | None: ...
    @property
    def lambda_(self) -> list[float] | None: ...
    @property
    def c_a(self) -> list[float] | None: ...
    @property
    def motor_friction(self) -> bool: ...
    @property
    def f_max(self) -> float | None: ...
    @property
    def joint_stops(self) -> list[JointStop]: ...
    def __deepcopy__(self, memo: Any) -> PlantOptions: ...

@final
class SensorOptions:
    def __new__(
        cls,
        joints: str = "exact",
        joint_resolution: float = 0.0,
        motor_resolution: float = 0.0,
        velocity_filter_hz: float | None = None,
        force_noise: float = 0.0,
        force_filter_hz: float | None = None,
        estimator_elastic: bool = False,
        estimator_stiffness_at_tension: bool = False,
        seed: int = 0,
    ) -> SensorOptions: ...
    @property
    def joints(self) -> str: ...
    @property
    def joint_resolution(self) -> float: ...
    @property
    def motor_resolution(self) -> float: ...
    @property
    def velocity_filter_hz(self) -> float | None: ...
    @property
    def force_noise(self) -> float: ...
    @property
    def force_filter_hz(self) -> float | None: ...
    @property
    def estimator_elastic(self) -> bool: ...
    @property
    def estimator_stiffness_at_tension(self) -> bool: ...
    @property
    def seed(self) -> int: ...
    def __deepcopy__(self, memo: Any) -> SensorOptions: ...

def simulate(
    robot: Robot,
    controller: Controller,
    trajectory: Trajectory,
    alpha0: ArrayLike,
    *,
    duration: float,
    control_period: float = 1e-3,
    substeps: int = 10,
    integrator: str = "rk4",
    force_reference: ArrayLike | None = None,
    wall: Wall | None = None,
    user_force: tuple[float, float] | None = None,
    hand_path: Trajectory | None = None,
    hand_stiffness: float = 0.0,
    hand_damping: float = 0.0,
    plant: PlantOptions | None = None,
    sensors: SensorOptions | None = None,
    max_saturated_time: float | None = None,
    sensor_model: Robot | None = None,
    progress: _Progress = None,
    obstacles: list[dict[str, Any]] | None = None,
    contact: dict[str, Any] | None = None,
    force_sensor: list[int] | None = None,
    obstacle_sensor: int | None = None,
) -> dict[str, Any]: ...
def butterworth3(cutoff_hz: float, sample_rate_hz: float, signal: ArrayLike) -> tuple[_Array, _Array]: ...
def replaceable() -> list[str]: ...
def metamodule_splits(n_joints: int, groups: int, min_size: int = 1) -> list[list[int]]: ...
def routing_strategies() -> list[str]: ...
def workspace_kind(robot: Robot) -> str: ...
def box_vertices(f_x: float, f_y: float) -> _Array: ...
def feasible_workspace(
    robot: Robot,
    axes: Sequence[ArrayLike],
    *,
    f_min: float = 10.0,
    f_max: float = 100.0,
    forces: Sequence[ArrayLike] | None = None,
    threads: int = 0,
    progress: _Progress = None,
    refine: int | None = None,
) -> dict[str, Any]: ...
def dry_friction_sign(c_s: float, theta_dot: ArrayLike) -> _Array: ...
def spline_path(waypoints: ArrayLike, grid: ArrayLike, knots: ArrayLike | None = None) -> list[_Array]: ...
def time_optimal(
    robot: Robot,
    s: ArrayLike,
    q: ArrayLike,
    q_s: ArrayLike,
    q_ss: ArrayLike,
    *,
    t_min: ArrayLike,
    t_max: ArrayLike,
    velocity_limit: ArrayLike | None = None,
    motor_speed_limit: ArrayLike | None = None,
) -> dict[str, Any]: ...
def alpha_from_encoder(angle: float, *, on_left_bar: bool, diagonal_length: float, short_length: float) -> float: ...
def predict_elongations(
    robot: Robot,
    t: ArrayLike,
    theta: ArrayLike,
    forces: ArrayLike,
    *,
    k: ArrayLike,
    lambda_: ArrayLike,
    c_a: ArrayLike,
    f_s: ArrayLike,
    stiffness_at_tension: bool = False,
) -> _Array: ...
def estimate_joint_angles(robot: Robot, alpha0: ArrayLike, theta: ArrayLike, x_c: ArrayLike | None = None) -> _Array: ...

@final
class Controller:
    def __new__(cls, robot: Robot, config: dict[str, object]) -> Controller: ...
    @property
    def dim(self) -> int: ...
    @property
    def outputs(self) -> str: ...
    @property
    def admittance(self) -> tuple[_Array, _Array, _Array] | None: ...
    @property
    def n_state(self) -> int: ...
    def state(self) -> _Array: ...
    def set_state(self, state: ArrayLike) -> None: ...
    def reset(self) -> None: ...
    def step(
        self,
        alpha: ArrayLike,
        alpha_dot: ArrayLike,
        q: ArrayLike,
        q_dot: ArrayLike,
        q_ddot: ArrayLike,
        *,
        force: ArrayLike | None = None,
        f_ext: ArrayLike | None = None,
        dt: float = 1e-3,
        out: _Array | None = None,
    ) -> _Array: ...
    def output(
        self,
        alpha: ArrayLike,
        alpha_dot: ArrayLike,
        q: ArrayLike,
        q_dot: ArrayLike,
        q_ddot: ArrayLike,
        *,
        force: ArrayLike | None = None,
        f_ext: ArrayLike | None = None,
        out: _Array | None = None,
    ) -> _Array: ...
    def state_derivative(
        self,
        alpha: ArrayLike,
        alpha_dot: ArrayLike,
        q: ArrayLike,
        q_dot: ArrayLike,
        q_ddot: ArrayLike,
        *,
        force: ArrayLike | None = None,
        f_ext: ArrayLike | None = None,
    ) -> _Array: ...
    def state_space(
        self,
        robot: Robot,
        alpha0: ArrayLike,
        state0: ArrayLike,
        q: ArrayLike,
        q_dot: ArrayLike,
        q_ddot: ArrayLike,
        *,
        force: ArrayLike | None = None,
        f_ext: ArrayLike | None = None,
        wall_axis: int | None = None,
        eps: float = 1e-6,
        progress: _Progress = None,
    ) -> dict[str, Any]: ...
    def linearize_closed_form(self, robot: Robot, alpha0: ArrayLike, tensions0: ArrayLike) -> _Array: ...
    def linearize_discrete(
        self,
        robot: Robot,
        alpha0: ArrayLike,
        state0: ArrayLike,
        q: ArrayLike,
        q_dot: ArrayLike,
        q_ddot: ArrayLike,
        *,
        period: float,
        substeps: int = 4,
        force: ArrayLike | None = None,
        f_ext: ArrayLike | None = None,
        eps: float = 1e-7,
        progress: _Progress = None,
    ) -> dict[str, Any]: ...
    def diagnostics(self) -> dict[str, Any]: ...

@final
class Trajectory:
    def __new__(cls, start: ArrayLike) -> Trajectory: ...
    def move_to(self, target: ArrayLike, duration: float, profile: str) -> None: ...
    def pause(self, duration: float) -> None: ...
    def follow_samples(self, t: ArrayLike, q: ArrayLike, q_dot: ArrayLike, q_ddot: ArrayLike) -> None: ...
    @property
    def duration(self) -> float: ...
    @property
    def dim(self) -> int: ...
    def copy(self) -> Trajectory: ...
    def evaluate(self, t: ArrayLike) -> tuple[_Array, _Array, _Array]: ...
def contact_bodies(robot: Robot, *, contact: dict[str, Any] | None = None) -> list[dict[str, Any]]: ...
def contact_points(
    robot: Robot,
    alpha: ArrayLike,
    alpha_dot: ArrayLike | None = None,
    *,
    obstacles: list[dict[str, Any]] | None = None,
    contact: dict[str, Any] | None = None,
    margin: float = 0.0,
) -> list[dict[str, Any]]: ...
def supported_pose(
    robot: Robot,
    tensions: ArrayLike | None = None,
    start: ArrayLike | None = None,
    *,
    obstacles: list[dict[str, Any]] | None = None,
    contact: dict[str, Any] | None = None,
    margin: float | None = None,
) -> dict[str, Any]: ...
def supported_tensions(
    robot: Robot,
    alpha: ArrayLike,
    pushes: list[tuple[int, int, float]] = ...,
    *,
    obstacles: list[dict[str, Any]] | None = None,
    contact: dict[str, Any] | None = None,
    f_min: float | None = None,
    f_max: float | None = None,
    touch_tolerance: float | None = None,
) -> dict[str, Any]: ...
def simulate_contact(
    robot: Robot,
    alpha0: ArrayLike,
    alpha_dot0: ArrayLike | None = None,
    tensions: ArrayLike | None = None,
    *,
    duration: float,
    step: float = 0.001,
    obstacles: list[dict[str, Any]] | None = None,
    contact: dict[str, Any] | None = None,
) -> dict[str, Any]: ...
def linearize_supported(
    robot: Robot,
    controller: Controller,
    alpha0: ArrayLike,
    state0: ArrayLike,
    q: ArrayLike,
    q_dot: ArrayLike,
    q_ddot: ArrayLike,
    *,
    force: ArrayLike | None = None,
    model: str = "compliant",
    obstacles: list[dict[str, Any]] | None = None,
    contact: dict[str, Any] | None = None,
    force_sensor: list[int] | None = None,
    obstacle_sensor: int | None = None,
    touch: float = 0.0001,
    eps: float = 1e-06,
) -> dict[str, Any]: ...
def link_admittance(
    robot: Robot,
    body: int,
    normal: tuple[float, float],
    *,
    s: float = 1.0,
    m_d: float = 5.0,
    d_d: float = 400.0,
    k_d: float = 0.0,
    omega: float = 30.0,
    f_min: float = 2.0,
    f_max: float | None = None,
    t_min: float = 0.0,
    friction_compensation: bool = False,
    coriolis: bool = True,
    contact: dict[str, Any] | None = None,
) -> Controller: ...
