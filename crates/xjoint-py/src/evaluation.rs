//! `Evaluation`: everything one evaluation of the model gives, as NumPy arrays: views into
//! one buffer (made when first read), rewritten in place by `Robot.evaluate(..., out=evaluation)`
//! (one borrow of the buffer, one copy).

use numpy::ndarray::{ArrayView1, ArrayView2};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;

use crate::convert::{bad, fill_rows, write_into, Vector};
use crate::errors::{guard, to_py};

/// Everything one evaluation of the model gives at (alpha, alpha_dot), as NumPy arrays.
/// `Robot.evaluate(alpha, alpha_dot, out=ev)` writes a new evaluation into the same arrays.
#[pyclass(frozen, name = "Evaluation", module = "xjoint._native")]
pub(crate) struct PyEvaluation {
    n_joints: usize,
    n_cables: usize,
    /// Every result in one C-ordered buffer (the base of the arrays).
    buffer: Py<PyArray1<f64>>,
    /// The evaluation's potential energy (f64 bits).
    energy: std::sync::atomic::AtomicU64,
    /// The core's buffers for the evaluations written into this one (`out=`), made at the first.
    data: std::sync::Mutex<Option<xjoint::Data>>,
    /// The arrays, views into `buffer` made when first read (in the order of [`shapes`]).
    views: [PyOnceLock<Py<PyAny>>; 11],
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
        Ok(PyEvaluation {
            n_joints: n,
            n_cables: nc,
            buffer: buffer.unbind(),
            energy: std::sync::atomic::AtomicU64::new(data.potential_energy.to_bits()),
            data: std::sync::Mutex::new(None),
            views: std::array::from_fn(|_| PyOnceLock::new()),
        })
    }

    /// Result `k` (in the order of [`shapes`]): a view into the buffer, made at the first read.
    fn view(&self, py: Python<'_>, k: usize) -> PyResult<Py<PyAny>> {
        let view = self.views[k].get_or_try_init(py, || -> PyResult<Py<PyAny>> {
            let all_shapes = shapes(self.n_joints, self.n_cables);
            let (r, c) = all_shapes[k];
            let at: usize = all_shapes[..k].iter().map(|&s| size(s)).sum();
            let buffer = self.buffer.bind(py);
            // SAFETY: only the address and length of the data are taken here (nothing is read);
            // the view keeps `buffer`, its base, alive, and a NumPy array's data never move
            let all = unsafe { buffer.as_slice() }.map_err(|_| bad("evaluation", "the buffer is not contiguous".into()))?;
            let part = &all[at..at + size((r, c))];
            let base = buffer.clone().into_any();
            Ok(if c == 0 {
                unsafe { PyArray1::borrow_from_array(&ArrayView1::from(part), base) }.into_any().unbind()
            } else {
                let view = ArrayView2::from_shape((r, c), part).map_err(|e| bad("evaluation", e.to_string()))?;
                unsafe { PyArray2::borrow_from_array(&view, base) }.into_any().unbind()
            })
        })?;
        Ok(view.clone_ref(py))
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
    /// Inertia matrix M (bars, end effector and reflected motor inertia).
    #[getter]
    fn mass(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        guard(|| self.view(py, 0))
    }

    /// d in M alpha_ddot + d = Z f + J^T f_q: Coriolis + potential gradient + friction.
    #[getter]
    fn bias(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        guard(|| self.view(py, 1))
    }

    #[getter]
    fn coriolis(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        guard(|| self.view(py, 2))
    }

    #[getter]
    fn potential_gradient(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        guard(|| self.view(py, 3))
    }

    #[getter]
    fn friction(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        guard(|| self.view(py, 4))
    }

    /// Variable cable lengths [m].
    #[getter]
    fn lengths(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        guard(|| self.view(py, 5))
    }

    /// Z[i, j] = -d l_j / d alpha_i.
    #[getter]
    fn z(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        guard(|| self.view(py, 6))
    }

    #[getter]
    fn z_dot_t_alpha_dot(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        guard(|| self.view(py, 7))
    }

    /// End-effector pose [x, y, gamma].
    #[getter]
    fn ee(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        guard(|| self.view(py, 8))
    }

    /// Rows x, y, gamma.
    #[getter]
    fn jacobian(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        guard(|| self.view(py, 9))
    }

    #[getter]
    fn jacobian_dot_alpha_dot(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        guard(|| self.view(py, 10))
    }

    /// Gravity and spring potential energy [J].
    #[getter]
    fn potential_energy(&self) -> PyResult<f64> {
        guard(|| Ok(f64::from_bits(self.energy.load(std::sync::atomic::Ordering::Relaxed))))
    }

    fn __repr__(&self) -> PyResult<String> {
        guard(|| Ok(format!("Evaluation(n_joints={}, n_cables={})", self.n_joints, self.n_cables)))
    }
}
