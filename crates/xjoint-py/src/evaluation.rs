//! `Evaluation`: everything one evaluation of the model gives, as NumPy arrays: views into
//! one buffer made once, rewritten in place by `Robot.evaluate(..., out=evaluation)` (one
//! borrow of the buffer, one copy).

use numpy::ndarray::{ArrayView1, ArrayView2};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

use crate::convert::{bad, fill_rows, write_into, Vector};
use crate::errors::{guard, to_py};

/// Everything one evaluation of the model gives at (alpha, alpha_dot), as NumPy arrays.
/// `Robot.evaluate(alpha, alpha_dot, out=ev)` writes a new evaluation into the same arrays.
#[pyclass(frozen, name = "Evaluation", module = "xjoint._native")]
pub(crate) struct PyEvaluation {
    n_joints: usize,
    n_cables: usize,
    /// Every result in one C-ordered buffer (the base of the arrays below).
    buffer: Py<PyArray1<f64>>,
    /// The evaluation's potential energy (f64 bits).
    energy: std::sync::atomic::AtomicU64,
    /// The core's buffers for the evaluations written into this one (`out=`), made at the first.
    data: std::sync::Mutex<Option<xjoint::Data>>,
    /// Inertia matrix M (bars, end effector and reflected motor inertia).
    #[pyo3(get)]
    mass: Py<PyArray2<f64>>,
    /// d in M alpha_ddot + d = Z f + J^T f_q: Coriolis + potential gradient + friction.
    #[pyo3(get)]
    bias: Py<PyArray1<f64>>,
    #[pyo3(get)]
    coriolis: Py<PyArray1<f64>>,
    #[pyo3(get)]
    potential_gradient: Py<PyArray1<f64>>,
    #[pyo3(get)]
    friction: Py<PyArray1<f64>>,
    /// Variable cable lengths [m].
    #[pyo3(get)]
    lengths: Py<PyArray1<f64>>,
    /// Z[i, j] = -d l_j / d alpha_i.
    #[pyo3(get)]
    z: Py<PyArray2<f64>>,
    #[pyo3(get)]
    z_dot_t_alpha_dot: Py<PyArray1<f64>>,
    /// End-effector pose [x, y, gamma].
    #[pyo3(get)]
    ee: Py<PyArray1<f64>>,
    /// Rows x, y, gamma.
    #[pyo3(get)]
    jacobian: Py<PyArray2<f64>>,
    #[pyo3(get)]
    jacobian_dot_alpha_dot: Py<PyArray1<f64>>,
}

/// The shapes of the results, in the order of the buffer.
fn shapes(n: usize, nc: usize) -> [(usize, usize); 11] {
    // (rows, columns); vectors are (length, 0)
    [(n, n), (n, 0), (n, 0), (n, 0), (n, 0), (nc, 0), (n, nc), (nc, 0), (3, 0), (3, n), (3, 0)]
}

fn size((r, c): (usize, usize)) -> usize {
    if c == 0 {
        r
    } else {
        r * c
    }
}

/// Writes every result of `data` into `dst` in the buffer's order.
fn write_all(dst: &mut [f64], d: &xjoint::Data) {
    let (n, nc) = (d.mass.nrows(), d.lengths.len());
    let mut at = 0;
    let mut put = |len: usize, fill: &dyn Fn(&mut [f64])| {
        fill(&mut dst[at..at + len]);
        at += len;
    };
    put(n * n, &|s| fill_rows(s, &d.mass));
    put(n, &|s| s.copy_from_slice(d.bias.as_slice()));
    put(n, &|s| s.copy_from_slice(d.coriolis.as_slice()));
    put(n, &|s| s.copy_from_slice(d.potential_gradient.as_slice()));
    put(n, &|s| s.copy_from_slice(d.friction.as_slice()));
    put(nc, &|s| s.copy_from_slice(d.lengths.as_slice()));
    put(n * nc, &|s| fill_rows(s, &d.z));
    put(nc, &|s| s.copy_from_slice(d.z_dot_t_alpha_dot.as_slice()));
    put(3, &|s| s.copy_from_slice(d.ee.as_slice()));
    put(3 * n, &|s| fill_rows(s, &d.jacobian));
    put(3, &|s| s.copy_from_slice(d.jacobian_dot_alpha_dot.as_slice()));
}

impl PyEvaluation {
    /// The arrays of an evaluation the core has written into `data`.
    pub(crate) fn new(py: Python<'_>, data: &xjoint::Data) -> PyResult<Self> {
        let (n, nc) = (data.mass.nrows(), data.lengths.len());
        let total: usize = shapes(n, nc).iter().map(|&s| size(s)).sum();
        let buffer = PyArray1::<f64>::zeros(py, total, false);
        // SAFETY: the buffer was just made here: nothing else refers to it
        let all = unsafe { buffer.as_slice_mut() }.map_err(|_| bad("evaluation", "a new array is not contiguous".into()))?;
        write_all(all, data);
        let all: &[f64] = all;
        let mut views1 = Vec::with_capacity(8);
        let mut views2 = Vec::with_capacity(3);
        let mut at = 0;
        for (r, c) in shapes(n, nc) {
            let part = &all[at..at + size((r, c))];
            at += size((r, c));
            // SAFETY: the views point into `buffer`, their base, which keeps the memory alive
            // and is never reallocated (a NumPy array's data do not move)
            if c == 0 {
                views1.push(unsafe { PyArray1::borrow_from_array(&ArrayView1::from(part), buffer.clone().into_any()) }.unbind());
            } else {
                let view = ArrayView2::from_shape((r, c), part).map_err(|e| bad("evaluation", e.to_string()))?;
                views2.push(unsafe { PyArray2::borrow_from_array(&view, buffer.clone().into_any()) }.unbind());
            }
        }
        let mut v1 = views1.into_iter();
        let mut v2 = views2.into_iter();
        let mut one = || v1.next().ok_or_else(|| bad("evaluation", "missing vector".into()));
        let (bias, coriolis, potential_gradient, friction, lengths) = (one()?, one()?, one()?, one()?, one()?);
        let (z_dot_t_alpha_dot, ee, jacobian_dot_alpha_dot) = (one()?, one()?, one()?);
        let mut two = || v2.next().ok_or_else(|| bad("evaluation", "missing matrix".into()));
        let (mass, z, jacobian) = (two()?, two()?, two()?);
        Ok(PyEvaluation {
            n_joints: n,
            n_cables: nc,
            buffer: buffer.unbind(),
            energy: std::sync::atomic::AtomicU64::new(data.potential_energy.to_bits()),
            data: std::sync::Mutex::new(None),
            mass,
            bias,
            coriolis,
            potential_gradient,
            friction,
            lengths,
            z,
            z_dot_t_alpha_dot,
            ee,
            jacobian,
            jacobian_dot_alpha_dot,
        })
    }

    /// Evaluates `robot` into this evaluation's buffers and arrays (the inputs are released
    /// before the arrays are written: one of them may be an input).
    pub(crate) fn evaluate_into(
        &self,
        py: Python<'_>,
        robot: &xjoint::Robot,
        alpha: Vector<'_>,
        alpha_dot: Option<Vector<'_>>,
    ) -> PyResult<()> {
        let mut data = match self.data.try_lock() {
            Ok(d) => d,
            Err(std::sync::TryLockError::Poisoned(p)) => p.into_inner(), // after an internal error
            Err(std::sync::TryLockError::WouldBlock) => return Err(bad("out", "in use by another thread".into())),
        };
        let (n, nc) = (self.n_joints, self.n_cables);
        if (n, nc) != (robot.n_joints(), robot.n_cables()) {
            return Err(bad(
                "out",
                format!(
                    "expected an Evaluation of a robot with {} joints and {} cables, got one with {n} and {nc}",
                    robot.n_joints(),
                    robot.n_cables()
                ),
            ));
        }
        let zeros = vec![0.0; if alpha_dot.is_none() { alpha.as_slice().len() } else { 0 }];
        let v = alpha_dot.as_ref().map_or(zeros.as_slice(), Vector::as_slice);
        let data = data.get_or_insert_with(|| robot.create_data());
        robot.evaluate(data, alpha.as_slice(), v).map_err(to_py)?;
        drop((alpha, alpha_dot));
        write_into(self.buffer.bind(py), |dst| write_all(dst, data))?;
        self.energy.store(data.potential_energy.to_bits(), std::sync::atomic::Ordering::Relaxed);
        Ok(())
    }
}

#[pymethods]
impl PyEvaluation {
    /// Gravity and spring potential energy [J].
    #[getter]
    fn potential_energy(&self) -> PyResult<f64> {
        guard(|| Ok(f64::from_bits(self.energy.load(std::sync::atomic::Ordering::Relaxed))))
    }

    fn __repr__(&self) -> PyResult<String> {
        guard(|| Ok(format!("Evaluation(n_joints={}, n_cables={})", self.n_joints, self.n_cables)))
    }
}
