//! The robot and the controller of a scenario file: its `[robot]` table (`preset` or `file`,
//! and `changes` of [`REPLACEABLE`](crate::REPLACEABLE) parameters) and its `[controller]`
//! table (a [`ControllerConfig`], with the controller's own model of the robot in
//! `[controller.model]`). Read here once for every front end that builds a controller from a
//! scenario: the C ABI's `xj_controller_from_file`, and the Python scenarios
//! (`xjoint.scenario`, through [`RobotAndController::from_tables`]), which read the other
//! tables (start pose, trajectory, environment, plant, sensors) themselves.
//!
//! ```
//! let text = "[robot]\npreset = \"4j3c-force\"\n[controller]\nkind = \"pctc\"\nomega = 12.0\n";
//! let s = xjoint::scenario::RobotAndController::from_toml_str(text, "<doc>", std::path::Path::new(".")).unwrap();
//! assert_eq!((s.robot.n_joints(), s.config.omega), (4, Some(12.0)));
//! ```

use std::path::Path;

use crate::error::{Error, Result};
use crate::model::{presets, ParameterValue, Robot};
use crate::ControllerConfig;

/// What a scenario's `[robot]` and `[controller]` tables describe.
#[derive(Clone, Debug)]
pub struct RobotAndController {
    /// The robot of `[robot]` with its `changes`: the plant's.
    pub robot: Robot,
    /// The controller's own model of the robot: `robot` with the changes of
    /// `[controller.model]` (seed 003 Table 3: the controller ignores the pulleys), else `robot`.
    pub model: Robot,
    /// The rest of `[controller]`.
    pub config: ControllerConfig,
}

/// Parameter changes of a `changes` or `model` table: numbers, lists of numbers, words.
fn parameter_changes(field: &str, table: &toml::Table) -> Result<Vec<(String, ParameterValue)>> {
    let number = |key: &str, v: &toml::Value| -> Result<f64> {
        match v {
            toml::Value::Float(x) => Ok(*x),
            toml::Value::Integer(i) => Ok(*i as f64),
            other => Err(Error::input(format!("{field}.{key}"), format!("expected a number, got {other}"))),
        }
    };
    table
        .iter()
        .map(|(key, value)| {
            let v = match value {
                toml::Value::String(w) => ParameterValue::Word(w.clone()),
                toml::Value::Array(items) => ParameterValue::List(items.iter().map(|x| number(key, x)).collect::<Result<_>>()?),
                other => ParameterValue::Number(number(key, other)?),
            };
            Ok((key.clone(), v))
        })
        .collect()
}

fn replaced(robot: &Robot, field: &str, table: &toml::Table) -> Result<Robot> {
    let changes = parameter_changes(field, table)?;
    let borrowed: Vec<(&str, ParameterValue)> = changes.iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
    // the core names the parameter; the field says which table it came from
    robot.replace(&borrowed).map_err(|e| Error::input(format!("{field}.{}", e.field()), e.reason()))
}

fn table<'a>(top: &'a toml::Table, key: &str, field: &str) -> Result<&'a toml::Table> {
    match top.get(key) {
        Some(toml::Value::Table(t)) => Ok(t),
        Some(other) => Err(Error::input(field, format!("expected a table, got {other}"))),
        None => Err(Error::input(field, "missing")),
    }
}

impl RobotAndController {
    /// Reads a scenario file; a robot `file` is relative to the scenario's folder.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text =
            std::fs::read_to_string(path).map_err(|e| Error::Parse { origin: path.display().to_string(), message: e.to_string() })?;
        Self::from_toml_str(&text, &path.display().to_string(), path.parent().unwrap_or(Path::new(".")))
    }

    /// Reads the text of a scenario (`origin` names it in messages; `base_dir` is the folder a
    /// robot `file` is relative to). Only `[robot]` and `[controller]` are read.
    pub fn from_toml_str(text: &str, origin: &str, base_dir: &Path) -> Result<Self> {
        let top: toml::Table =
            toml::from_str(text).map_err(|e: toml::de::Error| Error::Parse { origin: origin.into(), message: e.message().into() })?;
        Self::from_tables(&top, base_dir)
    }

    /// Reads the `[robot]` and `[controller]` tables of a scenario already parsed (the Python
    /// scenarios pass their tables after merging a variant's changes); other tables and the
    /// keys of `[robot]` other than `preset`, `file` and `changes` are left to the caller.
    pub fn from_tables(top: &toml::Table, base_dir: &Path) -> Result<Self> {
        let robot_table = table(top, "robot", "robot")?;
        let robot = match (robot_table.get("preset"), robot_table.get("file")) {
            // the field is the scenario's key; the reason, the core's whole message
            (Some(toml::Value::String(name)), None) => presets::load(name).map_err(|e| Error::input("robot.preset", e.reason()))?,
            (None, Some(toml::Value::String(file))) => {
                Robot::from_toml_file(&base_dir.join(file)).map_err(|e| Error::input("robot.file", e.to_string()))?
            }
            (Some(_), Some(_)) | (None, None) => return Err(Error::input("robot.preset", "give exactly one of preset or file")),
            (Some(v), None) | (None, Some(v)) => {
                return Err(Error::input("robot", format!("preset or file: expected a word in quotes, got {v}")))
            }
        };
        let robot = match robot_table.get("changes") {
            Some(_) => replaced(&robot, "robot.changes", table(robot_table, "changes", "robot.changes")?)?,
            None => robot,
        };
        let mut controller = table(top, "controller", "controller")?.clone();
        let model = match controller.remove("model") {
            Some(toml::Value::Table(t)) => replaced(&robot, "controller.model", &t)?,
            Some(other) => return Err(Error::input("controller.model", format!("expected a table of parameter changes, got {other}"))),
            None => robot.clone(),
        };
        let config = ControllerConfig::from_table(controller)?;
        Ok(RobotAndController { robot, model, config })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<RobotAndController> {
        RobotAndController::from_toml_str(text, "<test>", Path::new("."))
    }

    #[test]
    fn the_model_is_the_robot_with_the_model_changes_and_the_plant_keeps_its_own() {
        let s = read(
            "[robot]\npreset = \"3j3c-prototype\"\nchanges = { f_v = 0.2 }\n[controller]\nkind = \"joint-ctc\"\nmodel = { pulley_radius = 0.0 }\n",
        )
        .unwrap();
        let base = presets::load("3j3c-prototype").unwrap();
        assert_eq!(s.robot, base.replace(&[("f_v", ParameterValue::Number(0.2))]).unwrap());
        assert_eq!(s.model, s.robot.replace(&[("pulley_radius", ParameterValue::Number(0.0))]).unwrap());
        assert_eq!(s.config.kind().unwrap(), crate::ControllerKind::JointCtc);
    }

    #[test]
    fn errors_name_the_table_and_the_key() {
        let e = read("[robot]\npreset = \"4j3c-force\"\nfile = \"x.toml\"\n[controller]\nkind = \"pctc\"\n").unwrap_err();
        assert_eq!(e.field(), "robot.preset");
        let e = read("[robot]\npreset = \"4j3c-force\"\n").unwrap_err();
        assert_eq!(e.field(), "controller");
        let e = read("[robot]\npreset = \"nope\"\n[controller]\nkind = \"pctc\"\n").unwrap_err();
        assert_eq!(e.field(), "robot.preset");
        assert!(e.reason().contains("unknown preset 'nope'"), "{e}");
        let e = read("[robot]\nfile = \"no-such-robot.toml\"\n[controller]\nkind = \"pctc\"\n").unwrap_err();
        assert_eq!(e.field(), "robot.file");
        let e = read("[robot]\npreset = \"4j3c-force\"\n[controller]\nkind = \"pctc\"\nmodel = { no_such = 1.0 }\n").unwrap_err();
        assert!(e.field().starts_with("controller.model"), "{e}");
        let e = read("[robot]\npreset = \"4j3c-force\"\n[controller]\nkind = \"pctc\"\nomega = \"fast\"\n").unwrap_err();
        assert_eq!(e.field(), "controller.omega");
    }
}
