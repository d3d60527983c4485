//! The 4J3C contact-supervisor wall run of the simulation benchmark (seed 000 Fig. 11, the
//! scenario `examples/seed000-fig11-phfmc-wall.toml` over 30 s), shared by `benches/sim.rs`
//! and `examples/sim_timing.rs`.
use xjoint::control::trajectory::{Profile, Trajectory};
use xjoint::control::{ContactSupervisor, Phfmc, TaskController, TaskLaw};
use xjoint::sim::plant::{Integrator, PlantOptions};
use xjoint::sim::sensors::{JointSource, SensorOptions};
use xjoint::sim::{SimOptions, Wall};
use xjoint::{presets, Gains, Outputs, Robot, TensionLimits};

/// Simulated time [s].
pub const DURATION: f64 = 30.0;

/// The robot, the scenario's path three times over, and the start pose (the equilibrium at x = -0.19, y = 0.34).
pub fn setup() -> (Robot, Trajectory, Vec<f64>) {
    let robot = presets::load("4j3c-force").unwrap();
    let eq = robot
        .equilibrium(
            &[xjoint::Target::X(-0.19), xjoint::Target::Y(0.34)],
            &xjoint::EquilibriumOptions { f_min: 10.0, ..Default::default() },
        )
        .unwrap();
    let mut tr = Trajectory::new(&[-0.19, 0.34]).unwrap();
    for _ in 0..3 {
        for (to, d) in [([-0.23, 0.34], 1.0), ([-0.23, 0.29], 3.0), ([-0.23, 0.34], 3.0), ([-0.19, 0.34], 1.0)] {
            tr.move_to(&to, d, Profile::Cycloidal).unwrap().pause(1.0).unwrap();
        }
    }
    (robot, tr, eq.alpha.clone())
}

/// PCTC to the wall, PHFMC at 3 N on it (omega = 12, K_p2 = 0.1, K_i2 = 10, f_min 10 N, f_max 92.3 N).
pub fn controller(robot: &Robot) -> ContactSupervisor {
    let limits = TensionLimits { f_min: 10.0, f_max: Some(92.3) };
    let xy = || Outputs::parse("xy").unwrap();
    let pctc = TaskController::new(robot, TaskLaw::Pctc, xy(), Gains::from_omega(12.0, 2), limits.clone()).unwrap();
    let phfmc =
        Phfmc::new(robot, xy(), Outputs::parse("x").unwrap(), Gains::from_omega(12.0, 1), vec![0.1], vec![10.0], false, limits).unwrap();
    ContactSupervisor::new(pctc, phfmc, 0.5, 1.0).unwrap()
}

/// The scenario's sensors: 19-bit joint encoders, 30 Hz Butterworth on the velocities and the force, force noise 0.05 N.
pub fn scenario_sensors() -> SensorOptions {
    SensorOptions {
        joints: JointSource::JointEncoders,
        joint_resolution: 2.0 * std::f64::consts::PI / 2f64.powi(19),
        velocity_filter_hz: Some(30.0),
        force_noise: 0.05,
        force_filter_hz: Some(30.0),
        seed: 11,
        ..Default::default()
    }
}

/// 1 kHz control, 10 kHz plant, the wall at x = -0.22 m (1e5 N/m, 200 N s/m, friction 0.1).
pub fn options(integrator: Integrator, sensors: SensorOptions) -> SimOptions {
    SimOptions {
        duration: DURATION,
        wall: Some(Wall { position: -0.22, normal_sign: 1.0, stiffness: 1e5, damping: 200.0, friction: 0.1 }),
        plant: PlantOptions { integrator, f_max: Some(92.3), ..Default::default() },
        sensors,
        ..Default::default()
    }
}
