//! Conversions between Python values and the core's types: matrices, TOML values
//! (controller tables, cable tables), parameter changes, output letters.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{input, to_py};

pub(crate) fn matrix_rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect()).collect()
}

pub(crate) fn to_matrix(rows: &[Vec<f64>], name: &str) -> PyResult<nalgebra::DMatrix<f64>> {
    let r = rows.len();
    let c = rows.first().map_or(0, |x| x.len());
    if r == 0 || c == 0 || rows.iter().any(|x| x.len() != c) {
        return Err(to_py(input(name, "expected a non-empty rectangular matrix".into())));
    }
    for (i, row) in rows.iter().enumerate() {
        if let Some(j) = row.iter().position(|v| !v.is_finite()) {
            return Err(to_py(input(name, format!("entry ({i}, {j}) is not finite: {}", row[j]))));
        }
    }
    Ok(nalgebra::DMatrix::from_fn(r, c, |i, j| rows[i][j]))
}

pub(crate) fn outputs(text: &str) -> PyResult<xjoint::Outputs> {
    xjoint::Outputs::parse(text).map_err(to_py)
}

/// A Python value as TOML (what a scenario file would hold): bool, int, float, str, lists, dicts.
pub(crate) fn toml_value(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyString, PyTuple};
    if v.is_instance_of::<PyBool>() {
        Ok(toml::Value::Boolean(v.extract()?))
    } else if v.is_instance_of::<PyInt>() {
        Ok(toml::Value::Integer(v.extract()?))
    } else if v.is_instance_of::<PyFloat>() {
        Ok(toml::Value::Float(v.extract()?))
    } else if v.is_instance_of::<PyString>() {
        Ok(toml::Value::String(v.extract()?))
    } else if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
        Ok(toml::Value::Array(items.iter().map(|x| toml_value(key, x)).collect::<PyResult<_>>()?))
    } else if let Ok(d) = v.cast::<PyDict>() {
        Ok(toml::Value::Table(toml_table(d)?))
    } else if let Ok(x) = v.extract::<f64>() {
        Ok(toml::Value::Float(x)) // NumPy scalars
    } else {
        Err(to_py(input(key, format!("expected a number, a word, true/false, a list or a table, got {}", v.get_type().name()?))))
    }
}

/// A dict as a TOML table; keys whose value is None are left out (the default).
pub(crate) fn toml_table(d: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        if !v.is_none() {
            let value = toml_value(&key, &v)?;
            table.insert(key, value);
        }
    }
    Ok(table)
}

/// The parameter changes of `replace`: names to a number, a list of numbers, a word or None.
pub(crate) fn parameter_changes(changes: &Bound<'_, PyDict>) -> PyResult<Vec<(String, xjoint::ParameterValue)>> {
    let mut parsed = Vec::with_capacity(changes.len());
    for (key, value) in changes.iter() {
        let name: String = key.extract()?;
        let v = if value.is_none() {
            xjoint::ParameterValue::Default
        } else if let Ok(x) = value.extract::<f64>() {
            xjoint::ParameterValue::Number(x)
        } else if let Ok(w) = value.extract::<String>() {
            xjoint::ParameterValue::Word(w)
        } else if let Ok(list) = value.extract::<Vec<f64>>() {
            xjoint::ParameterValue::List(list)
        } else {
            return Err(to_py(input(&name, "expected a number, a list of numbers, a word or None".into())));
        };
        parsed.push((name, v));
    }
    Ok(parsed)
}

pub(crate) fn borrowed(parsed: &[(String, xjoint::ParameterValue)]) -> Vec<(&str, xjoint::ParameterValue)> {
    parsed.iter().map(|(n, v)| (n.as_str(), v.clone())).collect()
}
