//! The robots of the papers, as TOML files under `robots/` built into the library.

use crate::error::{Error, Result};
use crate::model::robot::Robot;

/// (name, TOML text) of every built-in preset.
pub const PRESETS: &[(&str, &str)] = &[
    ("2j2c", include_str!("../../../../robots/2j2c.toml")),
    ("3j3c-degenerate", include_str!("../../../../robots/3j3c-degenerate.toml")),
    ("3j3c-prototype", include_str!("../../../../robots/3j3c-prototype.toml")),
    ("3j3c-prototype-calibrated", include_str!("../../../../robots/3j3c-prototype-calibrated.toml")),
    ("6j4c", include_str!("../../../../robots/6j4c.toml")),
    ("6j4c-degenerate", include_str!("../../../../robots/6j4c-degenerate.toml")),
    ("4j3c-force", include_str!("../../../../robots/4j3c-force.toml")),
    ("3x-fully-actuated", include_str!("../../../../robots/3x-fully-actuated.toml")),
    ("4j4c-orientation", include_str!("../../../../robots/4j4c-orientation.toml")),
];

/// Names of the built-in presets.
pub fn names() -> Vec<&'static str> {
    PRESETS.iter().map(|(n, _)| *n).collect()
}

/// TOML text of a preset.
pub fn text(name: &str) -> Result<&'static str> {
    PRESETS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .ok_or_else(|| Error::UnknownPreset { name: name.to_string(), known: names().join(", ") })
}

/// Loads and validates a preset.
pub fn load(name: &str) -> Result<Robot> {
    Robot::from_toml_str(text(name)?, &format!("preset {name}"))
}

/// A generated chain of `n_joints` X-joints and `n_cables` cables, for scaling
/// studies (a swan neck has 26 vertebrae, seed 003 §1): one cable on the left of
/// every joint, and `n_cables - 1` right cables, each pulling one metamodule of
/// consecutive joints and strut-routed through the joints below it (the
/// `hybrid` routing of [`crate::model::routing`], metamodules as even as possible). Bars,
/// pulleys, springs and motors are those of the 3J3C prototype (seed 001 Table I)
/// with 600 N/m springs on both sides.
pub fn chain(n_joints: usize, n_cables: usize) -> Result<Robot> {
    if n_joints == 0 || n_joints > crate::model::robot::MAX_JOINTS {
        return Err(Error::input(
            "n_joints",
            format!("a chain needs 1 to {} joints (xjoint::MAX_JOINTS), got {n_joints}", crate::model::robot::MAX_JOINTS),
        ));
    }
    if n_cables < 2 || n_cables > n_joints + 1 {
        return Err(Error::input(
            "n_cables",
            format!("a chain needs 2 <= n_cables <= n_joints + 1, got {n_cables} cables for {n_joints} joints"),
        ));
    }
    let mut spec = crate::model::spec::RobotSpec::from_toml_str(text("3j3c-prototype")?, "chain")?;
    spec.name = format!("chain-{n_joints}j{n_cables}c");
    spec.description = format!("generated chain of {n_joints} X-joints and {n_cables} cables");
    spec.source = "generated (xjoint::presets::chain)".into();
    spec.joints = n_joints;
    spec.mass.left_diagonal_bar = crate::model::spec::PerItem::Same(0.026);
    spec.mass.right_diagonal_bar = crate::model::spec::PerItem::Same(0.026);
    spec.springs.k_left = crate::model::spec::PerItem::Same(600.0);
    spec.springs.k_right = crate::model::spec::PerItem::Same(600.0);
    let groups = n_cables - 1;
    let split: Vec<usize> = (0..groups).map(|g| (g + 1) * n_joints / groups - g * n_joints / groups).collect();
    spec.cables = crate::model::routing::routing_cables(crate::model::routing::RoutingStrategy::Hybrid, &split)?;
    Robot::from_spec(spec)
}
