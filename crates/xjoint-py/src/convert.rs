//! Conversions between Python values and the core's types: vectors and matrices in (a float64
//! NumPy array is read in place; lists, tuples and arrays of other number types are copied),
//! NumPy arrays out (or written into a caller's `out=` array), TOML values (controller and
//! cable tables), parameter changes, output letters.

use numpy::ndarray::{Dimension, IxDyn};
use numpy::{Element, PyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{input, to_py};

/// A bad-input `XjointError` naming the quantity.
pub(crate) fn bad(quantity: &str, reason: String) -> PyErr {
    to_py(input(quantity, reason))
}

/// A shape as NumPy writes it: (3,), (2, 4).
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// The Python type name of a value, for messages.
fn type_name(ob: &Bound<'_, PyAny>) -> String {
    ob.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
}

/// A vector from Python: a contiguous float64 NumPy array borrowed in place (no copy), or
/// the values of anything else one-dimensional (a list, a tuple, a strided or int array), copied.
pub(crate) enum Vector<'py> {
    Borrowed(PyReadonlyArray1<'py, f64>),
    Owned(Vec<f64>),
}

impl Vector<'_> {
    pub(crate) fn as_slice(&self) -> &[f64] {
        match self {
            // contiguity is checked when the vector is made
            Vector::Borrowed(a) => a.as_slice().expect("a borrowed vector is contiguous"),
            Vector::Owned(v) => v,
        }
    }

    pub(crate) fn to_vec(&self) -> Vec<f64> {
        self.as_slice().to_vec()
    }
}

/// `ob` as a vector named `name` in messages: "alpha: expected a 1-D array, got shape (2, 2)".
/// Its length and finiteness are the core's to check (with the messages they have there).
pub(crate) fn vector<'py>(ob: &Bound<'py, PyAny>, name: &str) -> PyResult<Vector<'py>> {
    if let Ok(a) = ob.cast::<PyArray1<f64>>() {
        let ro = a.try_readonly().map_err(|e| bad(name, format!("cannot be read: {e}")))?;
        return Ok(if ro.as_slice().is_ok() { Vector::Borrowed(ro) } else { Vector::Owned(ro.as_array().to_vec()) });
    }
    if let Ok(a) = ob.cast::<PyUntypedArray>() {
        if a.ndim() != 1 {
            return Err(bad(name, format!("expected a 1-D array, got shape {}", shape_text(a.shape()))));
        }
    }
    ob.extract::<Vec<f64>>().map(Vector::Owned).map_err(|_| bad(name, format!("expected a 1-D array of numbers, got {}", type_name(ob))))
}

/// [`vector`] of an optional argument.
pub(crate) fn optional_vector<'py>(ob: Option<&Bound<'py, PyAny>>, name: &str) -> PyResult<Option<Vector<'py>>> {
    match ob {
        Some(ob) if !ob.is_none() => vector(ob, name).map(Some),
        _ => Ok(None),
    }
}

/// The slice of an optional vector.
pub(crate) fn slice<'a>(v: &'a Option<Vector<'_>>) -> Option<&'a [f64]> {
    v.as_ref().map(Vector::as_slice)
}

/// A sequence of vectors (the axes of a map, a set of forces), each named `name[k]`.
pub(crate) fn vectors(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<Vec<f64>>> {
    let items = ob.try_iter().map_err(|_| bad(name, format!("expected a sequence of 1-D arrays, got {}", type_name(ob))))?;
    items.enumerate().map(|(k, item)| Ok(vector(&item?, &format!("{name}[{k}]"))?.to_vec())).collect()
}

/// A matrix given as rows: a 2-D array (any number type) or a list of equal-length rows.
pub(crate) fn rows(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<Vec<f64>>> {
    if let Ok(a) = ob.cast::<PyArray2<f64>>() {
        let ro = a.try_readonly().map_err(|e| bad(name, format!("cannot be read: {e}")))?;
        return Ok(ro.as_array().rows().into_iter().map(|r| r.to_vec()).collect());
    }
    if let Ok(a) = ob.cast::<PyUntypedArray>() {
        if a.ndim() != 2 {
            return Err(bad(name, format!("expected a 2-D array, got shape {}", shape_text(a.shape()))));
        }
    }
    ob.extract::<Vec<Vec<f64>>>().map_err(|_| bad(name, format!("expected a 2-D array (a list of rows of numbers), got {}", type_name(ob))))
}

/// A non-empty rectangular matrix of finite numbers.
pub(crate) fn matrix(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<nalgebra::DMatrix<f64>> {
    let rows = rows(ob, name)?;
    let r = rows.len();
    let c = rows.first().map_or(0, |x| x.len());
    if r == 0 || c == 0 || rows.iter().any(|x| x.len() != c) {
        return Err(bad(name, "expected a non-empty rectangular matrix".into()));
    }
    for (i, row) in rows.iter().enumerate() {
        if let Some(j) = row.iter().position(|v| !v.is_finite()) {
            return Err(bad(name, format!("entry ({i}, {j}) is not finite: {}", row[j])));
        }
    }
    Ok(nalgebra::DMatrix::from_fn(r, c, |i, j| rows[i][j]))
}

/// A new 1-D array of `values`.
pub(crate) fn array1<'py, T: Element + Copy>(py: Python<'py>, values: &[T]) -> Bound<'py, PyArray1<T>> {
    PyArray1::from_slice(py, values)
}

/// A new C-ordered 2-D array of a (column-major) matrix.
pub(crate) fn array2<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let out = PyArray2::zeros(py, [m.nrows(), m.ncols()], false);
    // SAFETY: the array was just made here: nothing else refers to it
    let dst = unsafe { out.as_slice_mut() }.expect("a new array is contiguous");
    fill_rows(dst, m);
    out
}

/// A new C-ordered 2-D array of rows of `width` values (the core's row lists).
pub(crate) fn array_of_rows<'py>(py: Python<'py>, rows: &[Vec<f64>], width: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    if flat.len() != rows.len() * width {
        return Err(to_py(xjoint::Error::Numerical {
            quantity: "rows".into(),
            reason: "the core returned rows of different lengths".into(),
        }));
    }
    PyArray1::from_vec(py, flat).reshape([rows.len(), width])
}

/// The values of a grid (a map's points in C order, `trailing` values each) as an array of
/// shape `grid + trailing`, without a copy.
pub(crate) fn grid_array<'py, T: Element>(
    py: Python<'py>,
    values: Vec<T>,
    grid: &[usize],
    trailing: &[usize],
) -> PyResult<Bound<'py, PyArray<T, IxDyn>>> {
    let shape: Vec<usize> = grid.iter().chain(trailing).copied().collect();
    PyArray1::from_vec(py, values).reshape(IxDyn(&shape))
}

/// Row-major copy of a column-major matrix into `dst` (its length checked by the caller).
pub(crate) fn fill_rows(dst: &mut [f64], m: &nalgebra::DMatrix<f64>) {
    let c = m.ncols();
    for (i, row) in dst.chunks_exact_mut(c.max(1)).enumerate().take(m.nrows()) {
        for (j, v) in row.iter_mut().enumerate() {
            *v = m[(i, j)];
        }
    }
}

/// The caller's `out` array, checked: a C-contiguous, writeable float64 array of `shape`.
fn out_array<'py, D: Dimension>(out: &Bound<'py, PyAny>, shape: &[usize]) -> PyResult<Bound<'py, PyArray<f64, D>>> {
    let expected = || format!("expected a C-contiguous float64 array of shape {}", shape_text(shape));
    let a = out.cast::<PyArray<f64, D>>().map_err(|_| {
        let got = match out.cast::<PyUntypedArray>() {
            Ok(u) => format!("an array of {} and shape {}", u.dtype(), shape_text(u.shape())),
            Err(_) => type_name(out),
        };
        bad("out", format!("{}, got {got}", expected()))
    })?;
    if a.shape() != shape {
        return Err(bad("out", format!("{}, got shape {}", expected(), shape_text(a.shape()))));
    }
    if !a.is_c_contiguous() {
        return Err(bad("out", format!("{}, got a non-contiguous one", expected())));
    }
    Ok(a.clone())
}

/// Copies `src` into `dst`, refused when `dst` is read-only or shares memory with an input.
pub(crate) fn write_into<D: Dimension>(dst: &Bound<'_, PyArray<f64, D>>, fill: impl FnOnce(&mut [f64])) -> PyResult<()> {
    let mut w = dst.try_readwrite().map_err(|e| match e {
        numpy::BorrowError::NotWriteable => bad("out", "is read-only".into()),
        _ => bad("out", "shares its memory with an input".into()),
    })?;
    fill(w.as_slice_mut().map_err(|_| bad("out", "is not contiguous".into()))?);
    Ok(())
}

/// `values` as a new array, or written into the caller's `out` (returned).
pub(crate) fn vector_out<'py>(py: Python<'py>, out: Option<&Bound<'py, PyAny>>, values: &[f64]) -> PyResult<Bound<'py, PyArray1<f64>>> {
    match out {
        None => Ok(array1(py, values)),
        Some(out) => {
            let a = out_array(out, &[values.len()])?;
            write_into(&a, |dst| dst.copy_from_slice(values))?;
            Ok(a)
        }
    }
}

/// A matrix as a new C-ordered array, or written into the caller's `out` (returned).
pub(crate) fn matrix_out<'py>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    m: &nalgebra::DMatrix<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    match out {
        None => Ok(array2(py, m)),
        Some(out) => {
            let a = out_array(out, &[m.nrows(), m.ncols()])?;
            write_into(&a, |dst| fill_rows(dst, m))?;
            Ok(a)
        }
    }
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
    } else if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() || v.cast::<PyUntypedArray>().is_ok() {
        let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
        Ok(toml::Value::Array(items.iter().map(|x| toml_value(key, x)).collect::<PyResult<_>>()?))
    } else if let Ok(d) = v.cast::<PyDict>() {
        Ok(toml::Value::Table(toml_table(d)?))
    } else if let Ok(x) = v.extract::<f64>() {
        Ok(toml::Value::Float(x)) // NumPy scalars
    } else {
        Err(bad(key, format!("expected a number, a word, true/false, a list or a table, got {}", v.get_type().name()?)))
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

/// The parameter changes of `replace`: names to a number, a list of numbers (or a 1-D
/// array), a word or None.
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
        } else if let Ok(list) = vector(&value, &name) {
            xjoint::ParameterValue::List(list.to_vec())
        } else {
            return Err(bad(&name, "expected a number, a list of numbers, a word or None".into()));
        };
        parsed.push((name, v));
    }
    Ok(parsed)
}

pub(crate) fn borrowed(parsed: &[(String, xjoint::ParameterValue)]) -> Vec<(&str, xjoint::ParameterValue)> {
    parsed.iter().map(|(n, v)| (n.as_str(), v.clone())).collect()
}
