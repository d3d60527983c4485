//! Every resolved parameter of a robot ([`Parameters`], from [`Robot::parameters`]): the
//! values the model computes with, defaults applied, for an exporter (e.g. a MuJoCo model)
//! that must not read the description again nor repeat its defaults.

use crate::model::robot::{InertiaModel, Robot};

/// The resolved parameters of a robot, SI units and radians. Per-joint lists have one value
/// per joint (from the base), per-cable lists one per cable.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameters {
    /// Number of X-joints.
    pub n_joints: usize,
    /// Number of cables.
    pub n_cables: usize,
    /// Diagonal bar length L [m].
    pub diagonal_length: f64,
    /// Short (base and top) bar length b [m].
    pub short_length: f64,
    /// Pulley radius r [m] (0: point routing).
    pub pulley_radius: f64,
    /// Orientation of the base bar [rad] (from `base_angle` or `base_angle_deg`).
    pub base_angle: f64,
    /// Gravity in the base frame [m/s^2].
    pub gravity: [f64; 2],
    /// Joint range |alpha| <= alpha_limit [rad].
    pub alpha_limit: f64,
    /// Mass of the left (A-D) diagonal bar of each joint [kg].
    pub left_diagonal_mass: Vec<f64>,
    /// Mass of the right (B-C) diagonal bar of each joint [kg].
    pub right_diagonal_mass: Vec<f64>,
    /// Mass of one short (top) bar [kg].
    pub short_bar_mass: f64,
    /// How the bars' rotary inertia is modelled.
    pub inertia_model: InertiaModel,
    /// End-effector offset h_o [m] along the last top bar's outward normal.
    pub ee_offset: f64,
    /// End-effector point mass [kg].
    pub ee_mass: f64,
    /// End-effector rotary inertia [kg m^2].
    pub ee_inertia: f64,
    /// Left spring stiffness of each joint [N/m].
    pub k_left: Vec<f64>,
    /// Right spring stiffness of each joint [N/m].
    pub k_right: Vec<f64>,
    /// Left spring free length of each joint [m].
    pub free_length_left: Vec<f64>,
    /// Right spring free length of each joint [m].
    pub free_length_right: Vec<f64>,
    /// Viscous friction f_v of the pivots [N m s/rad].
    pub f_v: f64,
    /// Motor inertia I_a at the motor shaft [kg m^2].
    pub motor_inertia: f64,
    /// Gear ratio R of the motors.
    pub gear_ratio: f64,
    /// Drum radius r_d [m].
    pub drum_radius: f64,
    /// The motor inertia reflected on each cable, I_a (R / r_d)^2 [kg] (an armature).
    pub reflected_inertia: f64,
    /// Lowest tension of the motors [N].
    pub f_min: f64,
    /// Highest tension of the motors [N] (None when unbounded).
    pub f_max: Option<f64>,
    /// Dry friction of each motor f_s [N].
    pub f_s: Vec<f64>,
    /// The slope c_s of the dry-friction law [s/rad] (seed 003 Eq. 37).
    pub c_s: f64,
    /// Capstan friction coefficient of each cable.
    pub capstan_mu: Vec<f64>,
}

impl Robot {
    /// Every resolved parameter (see [`Parameters`]).
    pub fn parameters(&self) -> Parameters {
        Parameters {
            n_joints: self.n_joints,
            n_cables: self.n_cables(),
            diagonal_length: self.diagonal_length,
            short_length: self.short_length,
            pulley_radius: self.pulley_radius,
            base_angle: self.base_angle,
            gravity: self.gravity,
            alpha_limit: self.alpha_limit,
            left_diagonal_mass: self.left_diagonal_mass.clone(),
            right_diagonal_mass: self.right_diagonal_mass.clone(),
            short_bar_mass: self.short_bar_mass,
            inertia_model: self.inertia_model,
            ee_offset: self.ee_offset,
            ee_mass: self.ee_mass,
            ee_inertia: self.ee_inertia,
            k_left: self.k_left.clone(),
            k_right: self.k_right.clone(),
            free_length_left: self.free_length_left.clone(),
            free_length_right: self.free_length_right.clone(),
            f_v: self.f_v,
            motor_inertia: self.motor_inertia,
            gear_ratio: self.gear_ratio,
            drum_radius: self.drum_radius,
            reflected_inertia: self.motor_inertia * (self.gear_ratio / self.drum_radius).powi(2),
            f_min: self.f_min,
            f_max: self.f_max,
            f_s: self.f_s.clone(),
            c_s: self.c_s,
            capstan_mu: self.capstan_mu.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::model::presets;

    #[test]
    fn the_parameters_are_the_resolved_description() {
        let robot = presets::load("4j3c-force").unwrap();
        let p = robot.parameters();
        assert_eq!((p.n_joints, p.n_cables), (4, 3));
        assert_eq!(p.k_left, robot.k_left());
        assert_eq!(p.gravity, robot.gravity());
        let reflected = p.motor_inertia * (p.gear_ratio / p.drum_radius).powi(2);
        assert_eq!(p.reflected_inertia, reflected);
        // a default applied by the core: no base angle given is 0 rad
        let spec = robot.spec();
        if spec.geometry.base_angle.is_none() && spec.geometry.base_angle_deg.is_none() {
            assert_eq!(p.base_angle, 0.0);
        }
    }

    #[test]
    fn a_robot_rebuilt_from_its_spec_is_equal_and_a_preset_is_a_counted_parse() {
        let before = crate::model::spec::toml_parses();
        let robot = presets::load("6j4c").unwrap();
        // other tests parse in parallel: the count only grows
        assert!(crate::model::spec::toml_parses() > before);
        let again = crate::Robot::from_spec(robot.spec().clone()).unwrap();
        assert_eq!(again, robot);
        assert_eq!(again.fingerprint(), robot.fingerprint());
        assert_ne!(robot.replace(&[("f_v", crate::ParameterValue::Number(0.123))]).unwrap(), robot);
    }
}
