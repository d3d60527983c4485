//! [`Robot::replace`]: a modified copy of a robot, validated again. Each
//! parameter is a key of the description (`robots/*.toml`), changed in the
//! description (through its serde form, so that a list, a scalar or a word go
//! where the file format takes them) and the whole description validated as a
//! file would be: the error names the field as in a file.

use crate::error::{Error, Result};
use crate::model::robot::Robot;
use crate::model::spec::RobotSpec;

/// The parameters of [`Robot::replace`]: name, then (section, key) in the description.
pub const REPLACEABLE: &[(&str, (&str, &str))] = &[
    ("base_angle", ("geometry", "base_angle")),
    ("c_s", ("friction", "c_s")),
    ("capstan_mu", ("friction", "capstan_mu")),
    ("capstan_velocity", ("friction", "capstan_velocity")),
    ("diagonal_length", ("geometry", "diagonal_length")),
    ("drum_radius", ("actuation", "drum_radius")),
    ("ee_inertia", ("end_effector", "inertia")),
    ("ee_mass", ("end_effector", "mass")),
    ("ee_offset", ("end_effector", "offset")),
    ("f_breakaway", ("friction", "f_breakaway")),
    ("f_max", ("actuation", "f_max")),
    ("f_min", ("actuation", "f_min")),
    ("f_s", ("friction", "f_s")),
    ("f_v", ("friction", "f_v")),
    ("free_length", ("springs", "free_length")),
    ("free_length_left", ("springs", "free_length_left")),
    ("free_length_right", ("springs", "free_length_right")),
    ("gear_ratio", ("actuation", "gear_ratio")),
    ("gravity", ("geometry", "gravity")),
    ("inertia", ("mass", "inertia")),
    ("k_left", ("springs", "k_left")),
    ("k_right", ("springs", "k_right")),
    ("left_diagonal_mass", ("mass", "left_diagonal_bar")),
    ("lugre_sigma0", ("friction", "lugre_sigma0")),
    ("lugre_sigma1", ("friction", "lugre_sigma1")),
    ("motor_friction_model", ("friction", "motor_model")),
    ("motor_inertia", ("actuation", "motor_inertia")),
    ("motor_viscous", ("friction", "motor_viscous")),
    ("pulley_contact", ("geometry", "pulley_contact")),
    ("pulley_radius", ("geometry", "pulley_radius")),
    ("right_diagonal_mass", ("mass", "right_diagonal_bar")),
    ("short_bar_mass", ("mass", "short_bar")),
    ("short_length", ("geometry", "short_length")),
    ("stribeck_regularisation", ("friction", "stribeck_regularisation")),
    ("stribeck_velocity", ("friction", "stribeck_velocity")),
];

/// A new value of a parameter.
#[derive(Clone, Debug, PartialEq)]
pub enum ParameterValue {
    /// One number (a scalar parameter, or the same value for every joint or cable).
    Number(f64),
    /// One value per joint or cable, or a vector (gravity).
    List(Vec<f64>),
    /// A word (the inertia model).
    Word(String),
    /// Back to the file format's default (the key removed).
    Default,
}

impl ParameterValue {
    fn to_toml(&self) -> Option<toml::Value> {
        match self {
            ParameterValue::Number(v) => Some(toml::Value::Float(*v)),
            ParameterValue::List(v) => Some(toml::Value::Array(v.iter().map(|x| toml::Value::Float(*x)).collect())),
            ParameterValue::Word(w) => Some(toml::Value::String(w.clone())),
            ParameterValue::Default => None,
        }
    }
}

impl Robot {
    /// A copy with the parameters `changes` (names of [`REPLACEABLE`]) set,
    /// validated again; the original is unchanged.
    pub fn replace(&self, changes: &[(&str, ParameterValue)]) -> Result<Robot> {
        Robot::from_spec(replaced_spec(self.spec(), changes, self.name())?)
    }
}

/// The description with the parameters `changes` set (not validated: the caller builds
/// the robot from it, once, with every other change it makes).
pub(crate) fn replaced_spec(spec: &RobotSpec, changes: &[(&str, ParameterValue)], name: &str) -> Result<RobotSpec> {
    if changes.is_empty() {
        return Ok(spec.clone());
    }
    let mut doc = toml::Value::try_from(spec).map_err(|e| Error::input("replace", e.to_string()))?;
    for (name, value) in changes {
        let Some((_, (section, key))) = REPLACEABLE.iter().find(|(n, _)| n == name) else {
            let known: Vec<&str> = REPLACEABLE.iter().map(|(n, _)| *n).collect();
            return Err(Error::input("replace", format!("unknown parameter '{name}'; known: {}", known.join(", "))));
        };
        let root = doc.as_table_mut().expect("a description is a table");
        let table = root.entry(*section).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        let table = table.as_table_mut().ok_or_else(|| Error::input("replace", format!("[{section}] is not a table")))?;
        if *name == "base_angle" {
            table.remove("base_angle_deg"); // the angle is given one way only
        }
        match value.to_toml() {
            Some(v) => table.insert((*key).to_string(), v),
            None => table.remove(*key),
        };
    }
    let origin = format!("{name} (replaced)");
    doc.try_into().map_err(|e: toml::de::Error| Error::Parse { origin, message: e.to_string().trim_end().to_string() })
}
