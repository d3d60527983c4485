"""Type stub of the private native module (checked with mypy.stubtest)."""

from typing import Any, final

class XjointError(ValueError): ...

@final
class Robot:
    @staticmethod
    def from_toml(text: str, origin: str = "<string>") -> Robot: ...
    @staticmethod
    def preset(name: str) -> Robot: ...
    @staticmethod
    def chain(n_joints: int, n_cables: int) -> Robot: ...
    @property
    def name(self) -> str: ...
    @property
    def n_joints(self) -> int: ...
    @property
    def n_cables(self) -> int: ...
    def to_toml(self) -> str: ...
    def cables(self) -> list[tuple[str, str, str, int, list[str], list[str]]]: ...
    def end_effector(self, alpha: list[float]) -> list[float]: ...
    def cable_lengths(self, alpha: list[float]) -> list[float]: ...
    def motor_angles(self, alpha: list[float]) -> list[float]: ...
    def evaluate(self, alpha: list[float], alpha_dot: list[float]) -> dict[str, Any]: ...
    def forward_dynamics(
        self, alpha: list[float], alpha_dot: list[float], tensions: list[float], f_ext: list[float] | None = None
    ) -> list[float]: ...
    def inverse_dynamics(self, alpha: list[float], alpha_dot: list[float], alpha_ddot: list[float]) -> list[float]: ...
    def kinetic_energy(self, alpha: list[float], alpha_dot: list[float]) -> float: ...
    def potential_energy(self, alpha: list[float]) -> float: ...
    def joint_geometry(self, alpha: list[float]) -> list[dict[str, tuple[float, float, float]]]: ...
    def joint_points(self, alpha: list[float]) -> list[list[list[float]]]: ...
    def rest_pose(self, start: list[float] | None = None) -> tuple[list[float], float, int, float]: ...
    def equilibrium(
        self,
        targets: list[tuple[str, int, float]],
        *,
        f_min: float,
        f_ext: list[float] | None = None,
        start_alpha: list[float] | None = None,
        start_tensions: list[float] | None = None,
        start_min_cable: int | None = None,
        max_iterations: int = 100,
        tolerance: float = 1e-10,
    ) -> dict[str, Any]: ...
    def projection(self, alpha: list[float]) -> dict[str, Any]: ...
    def stiffness(self, alpha: list[float], tensions: list[float], f_ext: list[float] | None = None) -> list[list[float]]: ...
    def static_residual(self, alpha: list[float], tensions: list[float], f_ext: list[float] | None = None) -> list[float]: ...
    def metamodules(self) -> tuple[list[list[int]], list[list[float]]]: ...

def presets() -> list[str]: ...
def map_status_names() -> list[str]: ...
def preset_toml(name: str) -> str: ...
def stability_map(
    robot: Robot,
    controller: Controller,
    outputs: str,
    axes: list[list[float]],
    *,
    f_min: float = 10.0,
    threads: int = 0,
    progress: bool = False,
    structural_zeros: int = 0,
    closed_form: bool = True,
) -> dict[str, Any]: ...
def distribute_tensions(
    a: list[list[float]],
    gamma: list[float],
    lower: list[float],
    upper: list[float] | None = None,
    *,
    saturate: bool = False,
    method: str = "auto",
) -> dict[str, Any]: ...
def simulate(
    robot: Robot,
    controller: Controller,
    trajectory: Trajectory,
    alpha0: list[float],
    *,
    duration: float,
    control_period: float = 1e-3,
    substeps: int = 10,
    integrator: str = "rk4",
    force_reference: list[float] | None = None,
    wall: tuple[float, float, float, float, float] | None = None,
    user_force: tuple[float, float] | None = None,
    hand_path: Trajectory | None = None,
    hand_stiffness: float = 0.0,
    hand_damping: float = 0.0,
    cables: str = "rigid",
    k: list[float] | None = None,
    lambda_: list[float] | None = None,
    c_a: list[float] | None = None,
    motor_friction: bool = False,
    f_max: float | None = None,
    joint_stops: list[tuple[int, float, float, float, float]] = ...,
    joints: str = "exact",
    joint_resolution: float = 0.0,
    motor_resolution: float = 0.0,
    velocity_filter_hz: float | None = None,
    force_noise: float = 0.0,
    force_filter_hz: float | None = None,
    estimator_elastic: bool = False,
    estimator_stiffness_at_tension: bool = False,
    seed: int = 0,
    max_saturated_time: float | None = None,
    sensor_model: Robot | None = None,
) -> dict[str, Any]: ...
def butterworth3(cutoff_hz: float, sample_rate_hz: float, signal: list[float]) -> tuple[list[list[float]], list[float]]: ...
def alpha_from_encoder(angle: float, *, on_left_bar: bool, diagonal_length: float, short_length: float) -> float: ...

@final
class Controller:
    def __new__(
        cls,
        robot: Robot,
        kind: str,
        *,
        outputs: str = "xy",
        omega: float | None = None,
        kp: list[float] | None = None,
        kd: list[float] | None = None,
        ki: list[float] | None = None,
        f_min: float = 10.0,
        f_max: float | None = None,
        force_outputs: str = "x",
        kp_force: list[float] | None = None,
        ki_force: list[float] | None = None,
        tangential_force: bool = False,
        m_d: list[float] | None = None,
        d_d: list[float] | None = None,
        k_d: list[float] | None = None,
        friction_compensation: bool = True,
        coriolis: bool = False,
        t_min: float = 8.5,
        contact_threshold: float = 0.5,
        wall_normal_sign: float = 1.0,
    ) -> Controller: ...
    @property
    def dim(self) -> int: ...
    @property
    def n_state(self) -> int: ...
    def state(self) -> list[float]: ...
    def set_state(self, state: list[float]) -> None: ...
    def reset(self) -> None: ...
    def step(
        self,
        alpha: list[float],
        alpha_dot: list[float],
        q: list[float],
        q_dot: list[float],
        q_ddot: list[float],
        *,
        force: list[float] | None = None,
        f_ext: list[float] | None = None,
        dt: float = 1e-3,
    ) -> list[float]: ...
    def output(
        self,
        alpha: list[float],
        alpha_dot: list[float],
        q: list[float],
        q_dot: list[float],
        q_ddot: list[float],
        *,
        force: list[float] | None = None,
        f_ext: list[float] | None = None,
    ) -> list[float]: ...
    def state_derivative(
        self,
        alpha: list[float],
        alpha_dot: list[float],
        q: list[float],
        q_dot: list[float],
        q_ddot: list[float],
        *,
        force: list[float] | None = None,
        f_ext: list[float] | None = None,
    ) -> list[float]: ...
    def state_space(
        self,
        robot: Robot,
        alpha0: list[float],
        state0: list[float],
        q: list[float],
        q_dot: list[float],
        q_ddot: list[float],
        *,
        force: list[float] | None = None,
        f_ext: list[float] | None = None,
        wall_axis: int | None = None,
        eps: float = 1e-6,
    ) -> dict[str, Any]: ...
    def linearize_closed_form(self, robot: Robot, alpha0: list[float], tensions0: list[float]) -> list[list[float]]: ...
    def linearize_discrete(
        self,
        robot: Robot,
        alpha0: list[float],
        state0: list[float],
        q: list[float],
        q_dot: list[float],
        q_ddot: list[float],
        *,
        period: float,
        substeps: int = 4,
        force: list[float] | None = None,
        f_ext: list[float] | None = None,
        eps: float = 1e-7,
    ) -> dict[str, Any]: ...
    def diagnostics(self) -> dict[str, Any]: ...

@final
class Trajectory:
    def __new__(cls, start: list[float]) -> Trajectory: ...
    def move_to(self, target: list[float], duration: float, profile: str) -> None: ...
    def pause(self, duration: float) -> None: ...
    @property
    def duration(self) -> float: ...
    @property
    def dim(self) -> int: ...
    def copy(self) -> Trajectory: ...
    def evaluate(self, t: list[float]) -> tuple[list[list[float]], list[list[float]], list[list[float]]]: ...
