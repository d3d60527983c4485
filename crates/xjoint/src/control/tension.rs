//! Projection onto the dominant left singular vectors of Z (seed 001 §4.1)
//! and tension distribution (TDA).
//!
//! One degree of redundancy (A f = Gamma with A of size (N_c - 1) x N_c, full
//! row rank): f = A^+ Gamma + lambda n_A in closed form (seed 000 Eq. 11,
//! seed 001 Eq. 5, seed 003 Eq. 63), lambda the smallest internal tension that
//! puts every cable at or above its lower bound: one cable ends exactly at its
//! bound (seed 003 §6.2). More redundancy: the quadratic programme
//! min ||f||^2 s.t. A f = Gamma, lower <= f <= upper, solved by Clarabel.

use nalgebra::{DMatrix, DVector};

use crate::error::{check_vector, Error, Result};
use crate::math::{ldlt_in_place, ldlt_solve};
use crate::model::robot::Robot;

/// P, PZ and the null vector of PZ at a configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Projection {
    /// (N_c - 1) x N_j: the N_c - 1 dominant left singular vectors of Z, as rows.
    pub p: DMatrix<f64>,
    /// P Z, (N_c - 1) x N_c.
    pub pz: DMatrix<f64>,
    /// Unit null vector of PZ with positive components.
    pub n_pz: DVector<f64>,
    /// Singular values of Z, largest first; the last one is zero for a
    /// degenerate robot (seed 001 §2.3).
    pub singular_values: DVector<f64>,
}

/// Computes the projection of a transmission matrix Z (N_j x N_c).
pub fn projection(z: &DMatrix<f64>) -> Result<Projection> {
    let (n, nc) = z.shape();
    if nc < 2 {
        return Err(Error::input("Z", "a projection needs at least two cables"));
    }
    if n < nc - 1 {
        return Err(Error::input("Z", format!("needs N_j >= N_c - 1, got {n} joints and {nc} cables")));
    }
    let svd = z.clone().svd(true, false);
    let u = svd.u.as_ref().expect("U was requested");
    // nalgebra does not sort singular values: order them, largest first
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|a, b| svd.singular_values[*b].total_cmp(&svd.singular_values[*a]));
    let p = DMatrix::from_fn(nc - 1, n, |r, c| u[(c, order[r])]);
    let singular_values = DVector::from_iterator(order.len(), order.iter().map(|&i| svd.singular_values[i]));
    let pz = &p * z;
    let mut buffer = DMatrix::zeros(nc - 1, nc - 1);
    let mut n_pz = DVector::zeros(nc);
    null_vector(&pz, &mut buffer, &mut n_pz)?;
    orient_positive(&mut n_pz)?;
    Ok(Projection { p, pz, n_pz, singular_values })
}

impl Robot {
    /// P, PZ, n_PZ and the singular values of Z at `alpha` (seed 001 §4.1).
    pub fn projection(&self, alpha: &[f64]) -> Result<Projection> {
        let mut data = self.create_data();
        self.evaluate(&mut data, alpha, &vec![0.0; self.n_joints()])?;
        projection(&data.z)
    }
}

/// Null vector of a k x (k + 1) matrix by cofactors: n_j = (-1)^j det(A without column j)
/// (accurate to eps kappa(A)); in closed form for k = 1 and k = 2 (then n = a_1 x a_2), by
/// elimination on each minor otherwise.
fn null_vector(a: &DMatrix<f64>, buffer: &mut DMatrix<f64>, out: &mut DVector<f64>) -> Result<()> {
    let (k, nc) = a.shape();
    match nc {
        2 => out.copy_from_slice(&[a[(0, 1)], -a[(0, 0)]]),
        3 => {
            let (u, v) = (a.row(0), a.row(1));
            out.copy_from_slice(&[u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]);
        }
        _ => cofactors(a, buffer, out, k, nc),
    }
    let norm = out.norm();
    if !(norm > 1e-300) || !norm.is_finite() {
        return Err(Error::numerical("null vector", "the matrix has more than one degree of redundancy (rank < N_c - 1)"));
    }
    *out /= norm;
    Ok(())
}

fn cofactors(a: &DMatrix<f64>, buffer: &mut DMatrix<f64>, out: &mut DVector<f64>, k: usize, nc: usize) {
    for j in 0..nc {
        for r in 0..k {
            let mut c2 = 0;
            for c in 0..nc {
                if c != j {
                    buffer[(r, c2)] = a[(r, c)];
                    c2 += 1;
                }
            }
        }
        let det = crate::math::determinant_in_place(buffer);
        out[j] = if j % 2 == 0 { det } else { -det };
    }
}

/// Whether the null vector of `a` ((N_c - 1) x N_c, full row rank) has every component of one
/// sign, so that the closed form of seed 000 Eq. 11 applies (every cable tightens together).
/// With mixed signs the cables cannot all be tightened by internal tension, yet tensions within
/// bounds may still exist for a given Gamma: the QP (`QpTda`) finds them.
pub fn null_vector_of_one_sign(a: &DMatrix<f64>) -> Result<bool> {
    let (k, nc) = a.shape();
    if k + 1 != nc {
        return Err(Error::input("A", format!("expected N_c - 1 rows for N_c = {nc} columns, got {k}")));
    }
    let mut n = DVector::zeros(nc);
    null_vector(a, &mut DMatrix::zeros(k, k), &mut n)?;
    Ok(orient_positive(&mut n).is_ok())
}

/// Whether the closed form of seed 000 Eq. 11 applies to `a`: one degree of redundancy (one row
/// fewer than columns), full rank and a null vector of one sign. The tension distributions'
/// "auto" choice (Python and C ABI) takes the closed form then, the QP otherwise.
pub fn closed_form_applies(a: &DMatrix<f64>) -> Result<bool> {
    let (k, nc) = a.shape();
    if k + 1 != nc || a.amax() == 0.0 || a.clone().svd(false, false).singular_values.min() <= 1e-12 * a.amax() {
        return Ok(false);
    }
    null_vector_of_one_sign(a)
}

/// Gives the null vector the sign that makes it positive; an error if its
/// components do not all have the same sign (the cables cannot all be
/// tightened together).
fn orient_positive(n: &mut DVector<f64>) -> Result<()> {
    if n.sum() < 0.0 {
        n.neg_mut();
    }
    let tol = 1e-12;
    if let Some((j, v)) = n.iter().enumerate().find(|(_, v)| **v <= tol) {
        return Err(Error::Infeasible {
            reason: format!(
                "the null vector of the tension map is not positive (component {j} = {v:.3e}, vector {:?}): \
                 internal tension cannot keep every cable taut",
                n.as_slice()
            ),
        });
    }
    Ok(())
}

/// What to do when a tension would exceed its upper bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpperBound {
    /// Return an `Infeasible` error naming the cable and the bounds.
    Fail,
    /// Clamp the tension at the bound and flag the cable (seed 003 §6.2).
    Saturate,
}

/// The bounds of a tension distribution: finite, one per cable, lower <= upper cable by cable
/// (a cable with lower > upper has no tension to take).
fn check_bounds(lower: &[f64], upper: Option<&[f64]>, nc: usize) -> Result<()> {
    check_vector("lower bounds", lower, nc)?;
    if let Some(u) = upper {
        check_vector("upper bounds", u, nc)?;
        if let Some(j) = (0..nc).find(|&j| !(lower[j] <= u[j])) {
            return Err(Error::input(format!("upper bounds[{j}]"), format!("must be >= the lower bound {} N, got {} N", lower[j], u[j])));
        }
    }
    Ok(())
}

/// A tension distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution {
    /// Cable tensions [N], one per cable.
    pub tensions: DVector<f64>,
    /// Internal tension lambda along the null vector (closed form only).
    pub lambda: f64,
    /// The cable at its lower bound, if one is.
    pub min_cable: Option<usize>,
    /// Cables clamped at their upper bound.
    pub saturated: Vec<bool>,
    /// Null vector used (closed form only).
    pub null_vector: DVector<f64>,
}

/// Closed-form tension distribution for one degree of redundancy, with
/// preallocated buffers: `solve` allocates nothing.
#[derive(Clone, Debug)]
pub struct Tda {
    gram: DMatrix<f64>,
    rhs: DVector<f64>,
    /// minors for the cofactors of the null vector (more than three cables)
    cofactor: DMatrix<f64>,
    result: Distribution,
}

impl Tda {
    /// For equations A f = Gamma with A of size (n_cables - 1) x n_cables.
    pub fn new(n_cables: usize) -> Self {
        let m = n_cables.saturating_sub(1);
        Tda {
            gram: DMatrix::zeros(m, m),
            rhs: DVector::zeros(m),
            cofactor: DMatrix::zeros(m, m),
            result: Distribution {
                tensions: DVector::zeros(n_cables),
                lambda: 0.0,
                min_cable: None,
                saturated: vec![false; n_cables],
                null_vector: DVector::zeros(n_cables),
            },
        }
    }

    /// Solves A f = Gamma with lower <= f (and f <= upper): f = A^+ Gamma + lambda n_A.
    pub fn solve(
        &mut self,
        a: &DMatrix<f64>,
        gamma: &[f64],
        lower: &[f64],
        upper: Option<&[f64]>,
        policy: UpperBound,
    ) -> Result<&Distribution> {
        let nc = self.result.tensions.len();
        let m = self.gram.nrows();
        if a.shape() != (m, nc) {
            return Err(Error::input("A", format!("expected a {m} x {nc} matrix, got {:?}", a.shape())));
        }
        check_vector("A", a.as_slice(), m * nc)?;
        check_vector("Gamma", gamma, m)?;
        check_bounds(lower, upper, nc)?;
        // f0 = A^T (A A^T)^-1 Gamma, the least-norm solution
        for i in 0..m {
            for k in 0..=i {
                let v = a.row(i).dot(&a.row(k));
                self.gram[(i, k)] = v;
                self.gram[(k, i)] = v;
            }
        }
        self.rhs.copy_from_slice(gamma);
        if !ldlt_in_place(&mut self.gram) {
            return Err(Error::numerical("tension distribution", "A has not full row rank (singular A A^T)"));
        }
        ldlt_solve(&self.gram, self.rhs.as_mut_slice());
        let r = &mut self.result;
        r.tensions.gemv_tr(1.0, a, &self.rhs, 0.0);
        null_vector(a, &mut self.cofactor, &mut r.null_vector)?;
        orient_positive(&mut r.null_vector)?;
        // smallest lambda with every cable at or above its bound
        let (mut lambda, mut min_cable) = (f64::NEG_INFINITY, 0);
        for j in 0..nc {
            let l = (lower[j] - r.tensions[j]) / r.null_vector[j];
            if l > lambda {
                lambda = l;
                min_cable = j;
            }
        }
        for j in 0..nc {
            r.tensions[j] += lambda * r.null_vector[j];
            r.saturated[j] = false;
        }
        r.tensions[min_cable] = lower[min_cable];
        r.lambda = lambda;
        r.min_cable = Some(min_cable);
        if let Some(u) = upper {
            for j in 0..nc {
                if r.tensions[j] > u[j] {
                    match policy {
                        UpperBound::Saturate => {
                            r.tensions[j] = u[j];
                            r.saturated[j] = true;
                        }
                        UpperBound::Fail => {
                            return Err(Error::Infeasible {
                                reason: format!(
                                    "cable {j} needs {:.4} N > its upper bound {} N while cable {min_cable} is at its lower bound {} N",
                                    r.tensions[j], u[j], lower[min_cable]
                                ),
                            })
                        }
                    }
                }
            }
        }
        if r.tensions.iter().any(|v| !v.is_finite()) {
            return Err(Error::numerical("tension distribution", "non-finite tensions"));
        }
        Ok(&self.result)
    }
}

/// Tension distribution by quadratic programming (any redundancy):
/// min 1/2 ||f||^2 s.t. A f = Gamma, lower <= f <= upper (Clarabel). The
/// solver is built once for a sparsity pattern and re-solved with new data.
pub struct QpTda {
    m: usize,
    nc: usize,
    has_upper: bool,
    solver: clarabel::solver::DefaultSolver<f64>,
    a_values: Vec<f64>,
    b: Vec<f64>,
    tensions: DVector<f64>,
}

impl std::fmt::Debug for QpTda {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "QpTda({} equations, {} cables, upper bounds: {})", self.m, self.nc, self.has_upper)
    }
}

impl QpTda {
    /// A solver for `m` equations on `n_cables` tensions, with or without upper bounds.
    pub fn new(m: usize, n_cables: usize, has_upper: bool) -> Result<Self> {
        use clarabel::algebra::CscMatrix;
        use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, NonnegativeConeT, ZeroConeT};
        let nc = n_cables;
        let rows = m + nc + if has_upper { nc } else { 0 };
        // column j: A[:, j] (dense), then -1 in the lower-bound row, +1 in the upper-bound row
        let mut colptr = vec![0usize];
        let mut rowval = Vec::new();
        for j in 0..nc {
            rowval.extend(0..m);
            rowval.push(m + j);
            if has_upper {
                rowval.push(m + nc + j);
            }
            colptr.push(rowval.len());
        }
        let a_values = (0..nc)
            .flat_map(|_| {
                let mut col = vec![0.0; m];
                col.push(-1.0);
                if has_upper {
                    col.push(1.0);
                }
                col
            })
            .collect::<Vec<f64>>();
        let a = CscMatrix::new(rows, nc, colptr, rowval, a_values.clone());
        let p = CscMatrix::identity(nc);
        let q = vec![0.0; nc];
        let b = vec![0.0; rows];
        let mut cones = vec![ZeroConeT(m), NonnegativeConeT(nc)];
        if has_upper {
            cones.push(NonnegativeConeT(nc));
        }
        if m == 0 {
            cones.remove(0);
        }
        let settings = DefaultSettingsBuilder::default()
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .verbose(false)
            .build()
            .map_err(|e| Error::numerical("QP settings", e.to_string()))?;
        let solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|e| Error::numerical("QP setup", format!("{e:?}")))?;
        Ok(QpTda { m, nc, has_upper, solver, a_values, b, tensions: DVector::zeros(nc) })
    }

    /// Solves for new A, Gamma and bounds; returns the tensions.
    pub fn solve(&mut self, a: &DMatrix<f64>, gamma: &[f64], lower: &[f64], upper: Option<&[f64]>) -> Result<&DVector<f64>> {
        use clarabel::solver::{IPSolver, SolverStatus};
        let (m, nc) = (self.m, self.nc);
        if a.shape() != (m, nc) {
            return Err(Error::input("A", format!("expected a {m} x {nc} matrix, got {:?}", a.shape())));
        }
        check_vector("A", a.as_slice(), m * nc)?;
        check_vector("Gamma", gamma, m)?;
        check_bounds(lower, upper, nc)?;
        if upper.is_some() != self.has_upper {
            return Err(Error::input("upper bounds", "given or absent unlike when the solver was built"));
        }
        let per_col = m + 1 + usize::from(self.has_upper);
        for j in 0..nc {
            for i in 0..m {
                self.a_values[j * per_col + i] = a[(i, j)];
            }
        }
        self.b[..m].copy_from_slice(gamma);
        for j in 0..nc {
            self.b[m + j] = -lower[j];
        }
        if let Some(u) = upper {
            check_vector("upper bounds", u, nc)?;
            self.b[m + nc..].copy_from_slice(u);
        }
        self.solver.update_A(&self.a_values).map_err(|e| Error::numerical("QP update", format!("{e:?}")))?;
        self.solver.update_b(&self.b).map_err(|e| Error::numerical("QP update", format!("{e:?}")))?;
        self.solver.solve();
        let status = self.solver.solution.status;
        let finished = matches!(
            status,
            SolverStatus::Solved | SolverStatus::AlmostSolved | SolverStatus::MaxIterations | SolverStatus::InsufficientProgress
        );
        if finished {
            // the interior point ends within its tolerance of the bounds (1e-8 N seen): project onto
            // them, so that every tension returned is within its bounds exactly
            for j in 0..nc {
                let x = self.solver.solution.x[j].max(lower[j]);
                self.tensions[j] = upper.map_or(x, |u| x.min(u[j]));
            }
            // accepted when the projected tensions meet A f = Gamma (a solver stopped at its
            // iteration limit on a feasible problem too)
            let residual = (0..m).map(|i| (a.row(i).transpose().dot(&self.tensions) - gamma[i]).abs()).fold(0.0, f64::max);
            let scale = 1.0 + gamma.iter().fold(0.0f64, |s, g| s.max(g.abs())) + a.amax() * self.tensions.amax();
            if residual <= 1e-7 * scale && self.tensions.iter().all(|v| v.is_finite()) {
                return Ok(&self.tensions);
            }
        }
        Err(Error::Infeasible {
            reason: format!("no tensions satisfy A f = Gamma with bounds lower = {lower:?}, upper = {upper:?} (QP status {status:?})"),
        })
    }
}
