//! Simulation: the plant (`plant`: rigid or elastic cables with motors, dry
//! friction, joint stops, actuator limit; RK4 or semi-implicit Euler), the
//! sensors (`sensors`: encoders, filtered differentiation, force noise), the
//! seed 003 joint-angle estimator (`estimator`: Eqs. 35 and 58, online and offline) and the closed-loop run (`run`: plant at a
//! fine step, sensors and controller at the control period, wall, user force
//! or hand, divergence report, log).

pub mod estimator;
pub mod plant;
mod run;
pub mod sensors;
pub mod spatial;
pub mod spatial_plant;
pub mod spatial_sensors;

pub use estimator::{estimate_joint_angles, predict_elongations, ElongationPredictor, JointAngleEstimator, MotorEncoderEstimate};
pub use plant::{CableModel, ElasticCables, Integrator, JointStop, Plant, PlantOptions};
pub use run::{environment_force, simulate, ForceSensor, Hand, SimLog, SimOptions, Wall, MAX_LOG_ROWS, MAX_SUBSTEPS};
pub use sensors::{JointSource, SensorOptions, Sensors};
pub use spatial::{
    simulate_spatial, simulate_spatial_on, simulate_spatial_with, SpatialLog, SpatialPlantOptions, SpatialSimOptions, SpatialWall,
};
pub use spatial_plant::SpatialPlant;
pub use spatial_sensors::SpatialSensors;
