//! The robots of the papers, as TOML files under `robots/` built into the library.

use crate::error::{Error, Result};
use crate::robot::Robot;

/// (name, TOML text) of every built-in preset.
pub const PRESETS: &[(&str, &str)] = &[
    ("2j2c", include_str!("../../../robots/2j2c.toml")),
    ("3j3c-degenerate", include_str!("../../../robots/3j3c-degenerate.toml")),
    ("3j3c-prototype", include_str!("../../../robots/3j3c-prototype.toml")),
    ("6j4c", include_str!("../../../robots/6j4c.toml")),
    ("6j4c-degenerate", include_str!("../../../robots/6j4c-degenerate.toml")),
    ("4j3c-force", include_str!("../../../robots/4j3c-force.toml")),
    ("3x-fully-actuated", include_str!("../../../robots/3x-fully-actuated.toml")),
];

/// Names of the built-in presets.
pub fn names() -> Vec<&'static str> {
    PRESETS.iter().map(|(n, _)| *n).collect()
}

/// TOML text of a preset.
pub fn text(name: &str) -> Result<&'static str> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t).ok_or_else(|| Error::UnknownPreset {
        name: name.to_string(),
        known: names().join(", "),
    })
}

/// Loads and validates a preset.
pub fn load(name: &str) -> Result<Robot> {
    Robot::from_toml_str(text(name)?, &format!("preset {name}"))
}
