//! The controller settings schema (`xjoint::control::config::SETTINGS`) as Python data.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use xjoint::control::config::{SettingDefault, SettingType, SETTINGS};
use xjoint::ControllerKind;

use crate::errors::guard;

/// A default as Python data: a number, a word, a flag, None (unset), or "robot" (from the robot).
fn default_value<'py>(py: Python<'py>, d: SettingDefault) -> PyResult<Bound<'py, PyAny>> {
    Ok(match d {
        SettingDefault::Number(v) | SettingDefault::NumberEach(v) => v.into_pyobject(py)?.into_any(),
        SettingDefault::Word(w) => w.into_pyobject(py)?.into_any(),
        SettingDefault::Flag(b) => b.into_pyobject(py)?.to_owned().into_any(),
        SettingDefault::Unset => py.None().into_bound(py),
        SettingDefault::FromRobot => "robot".into_pyobject(py)?.into_any(),
    })
}

/// Every setting of a `[controller]` table: dicts with `name`, `type` ("number", "numbers",
/// "word", "flag"), `doc` and `defaults` (kind name -> default, for the kinds that take it).
#[pyfunction]
pub(crate) fn controller_settings(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    guard(|| {
        SETTINGS
            .iter()
            .map(|s| {
                let d = PyDict::new(py);
                d.set_item("name", s.name)?;
                let value = match s.value {
                    SettingType::Number => "number",
                    SettingType::Numbers => "numbers",
                    SettingType::Word => "word",
                    SettingType::Flag => "flag",
                };
                d.set_item("type", value)?;
                d.set_item("doc", s.doc)?;
                let defaults = PyDict::new(py);
                for kind in ControllerKind::ALL {
                    if let Some(default) = s.default_for(kind) {
                        defaults.set_item(kind.name(), default_value(py, default)?)?;
                    }
                }
                d.set_item("defaults", defaults)?;
                Ok(d)
            })
            .collect()
    })
}
