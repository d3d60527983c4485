//! The generalised forces the cables can exert, Z [t_min, t_max]^m, as linear inequalities
//! {tau : N tau <= h}.
//!
//! Z t with each t_j in [t_min_j, t_max_j] is a zonotope: centre c = Z (t_min + t_max) / 2 and
//! generators g_j = Z_j (t_max_j - t_min_j) / 2 (Z_j the j-th column). For n joints each facet
//! is parallel to n - 1 linearly independent generators, so its normal nu is orthogonal to them:
//! the generalised cross product nu_k = (-1)^k det(G without row k) of those n - 1 columns
//! (Ziegler, *Lectures on Polytopes*, on zonotopes; Bouchard, Gosselin & Moore 2010, the
//! zonotope of cable robots). Its two facets are nu . tau <= nu . c + sum_j |nu . g_j| and the
//! same for -nu (the support function of the zonotope). With 4 cables on 3 joints that is
//! C(4, 2) = 6 normals, 12 facets; with m = n a parallelepiped, 2 n facets.
//!
//! Degenerate cases: a subset of dependent generators (parallel cables, a zero column, a cable
//! with t_min = t_max) gives nu = 0 and no facet; two subsets spanning the same hyperplane (a
//! generator parallel to another) give the same normal, kept once. Generators that do not span
//! R^n (Z of rank < n) leave no full-dimensional zonotope: an error.

use nalgebra::DMatrix;

use crate::error::{Error, Result};

/// The most (n - 1)-subsets of the cables a zonotope is built from (C(m, n - 1)).
const MAX_SUBSETS: usize = 20_000;

/// The facets of Z [t_min, t_max]^m, rebuilt in place for each Z (no allocation after `new`).
#[derive(Clone, Debug)]
pub struct Zonotope {
    n: usize,
    m: usize,
    /// The (n - 1)-subsets of the cables, flattened.
    subsets: Vec<usize>,
    /// Unit facet normals, n values each.
    normals: Vec<f64>,
    /// Facet offsets h: nu . tau <= h.
    offsets: Vec<f64>,
    /// Per facet and cable: +1 when the cable is at t_max on the facet, -1 at t_min, 0 free
    /// (its generator lies in the facet).
    pattern: Vec<i8>,
    minor: DMatrix<f64>,
    nu: Vec<f64>,
}

impl Zonotope {
    /// Buffers for n joints and m cables; an error when C(m, n - 1) is too large to enumerate.
    pub fn new(n: usize, m: usize) -> Result<Self> {
        if n == 0 || m < n {
            return Err(Error::input(
                "cables",
                format!("a zonotope of cable forces needs at least as many cables as joints, got {m} cables for {n} joints"),
            ));
        }
        let k = n - 1;
        let count = binomial(m, k);
        if count > MAX_SUBSETS {
            return Err(Error::input("cables", format!("{m} cables on {n} joints give {count} facet normals, more than {MAX_SUBSETS}")));
        }
        let mut subsets = Vec::with_capacity(count * k);
        let mut pick: Vec<usize> = (0..k).collect();
        loop {
            subsets.extend_from_slice(&pick);
            // next combination in lexicographic order
            let Some(i) = (0..k).rev().find(|&i| pick[i] < m - k + i) else { break };
            pick[i] += 1;
            for j in i + 1..k {
                pick[j] = pick[j - 1] + 1;
            }
        }
        let cap = 2 * count.max(1);
        Ok(Zonotope {
            n,
            m,
            subsets,
            normals: Vec::with_capacity(cap * n),
            offsets: Vec::with_capacity(cap),
            pattern: Vec::with_capacity(cap * m),
            minor: DMatrix::zeros(k, k),
            nu: vec![0.0; n],
        })
    }

    /// The facets of Z [lower, upper]^m; an error when the generators do not span R^n.
    pub fn update(&mut self, z: &DMatrix<f64>, lower: &[f64], upper: &[f64]) -> Result<()> {
        let (n, m) = (self.n, self.m);
        if z.shape() != (n, m) {
            return Err(Error::input("Z", format!("expected a {n} x {m} matrix, got {:?}", z.shape())));
        }
        self.normals.clear();
        self.offsets.clear();
        self.pattern.clear();
        let k = n - 1;
        let scale = z.amax();
        if !(scale > 0.0) || !scale.is_finite() {
            return Err(Error::numerical("Z", "zero or non-finite transmission matrix"));
        }
        let width = |j: usize| upper[j] - lower[j];
        let count = self.subsets.len().checked_div(k).unwrap_or(1); // one empty subset when n = 1
        let mut spans = false;
        for s in 0..count {
            let subset = &self.subsets[s * k..(s + 1) * k];
            if subset.iter().any(|&j| !(width(j) > 0.0)) {
                continue; // a cable without range is no generator
            }
            // nu_r = (-1)^r det(Z[subset] without row r): orthogonal to every column of the subset
            let mut bound = 1.0;
            for &j in subset {
                bound *= z.column(j).norm();
            }
            if !(bound > 0.0) {
                continue;
            }
            match n {
                1 => self.nu[0] = 1.0,
                // the 2D and 3D cross products, in closed form (the 3-X robot's case, per grid point)
                2 => self.nu.copy_from_slice(&[z[(1, subset[0])], -z[(0, subset[0])]]),
                3 => {
                    let (p, q) = (z.column(subset[0]), z.column(subset[1]));
                    self.nu.copy_from_slice(&[p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]]);
                }
                _ => {
                    for r in 0..n {
                        for (c, &j) in subset.iter().enumerate() {
                            for (rr, row) in (0..n).filter(|&row| row != r).enumerate() {
                                self.minor[(rr, c)] = z[(row, j)];
                            }
                        }
                        let det = crate::math::determinant_in_place(&mut self.minor);
                        self.nu[r] = if r % 2 == 0 { det } else { -det };
                    }
                }
            }
            let norm = self.nu.iter().map(|v| v * v).sum::<f64>().sqrt();
            // dependent columns: |nu| far below Hadamard's bound prod |Z_j|
            if !(norm > 1e-10 * bound) {
                continue;
            }
            self.nu.iter_mut().for_each(|v| *v /= norm);
            // one sign per hyperplane: the first clear component positive
            if let Some(lead) = self.nu.iter().find(|v| v.abs() > 1e-9) {
                if *lead < 0.0 {
                    self.nu.iter_mut().for_each(|v| *v = -*v);
                }
            }
            let duplicate = (0..self.offsets.len() / 2).any(|f| {
                let other = &self.normals[2 * f * n..(2 * f + 1) * n];
                other.iter().zip(&self.nu).map(|(a, b)| a * b).sum::<f64>() > 1.0 - 1e-12
            });
            if duplicate {
                continue;
            }
            // the support function in +nu and -nu
            let (mut centre, mut spread) = (0.0, 0.0);
            let mut outside = false;
            let first = self.pattern.len();
            for j in 0..m {
                let p: f64 = (0..n).map(|i| self.nu[i] * z[(i, j)]).sum();
                centre += p * 0.5 * (upper[j] + lower[j]);
                spread += (p * 0.5 * width(j)).abs();
                let clear = p.abs() > 1e-9 * scale && width(j) > 0.0;
                outside |= clear;
                self.pattern.push(if !clear {
                    0
                } else if p > 0.0 {
                    1
                } else {
                    -1
                });
            }
            spans |= outside;
            self.normals.extend_from_slice(&self.nu);
            self.offsets.push(centre + spread);
            self.normals.extend(self.nu.iter().map(|v| -v));
            self.offsets.push(-centre + spread);
            for j in first..first + m {
                let p = self.pattern[j];
                self.pattern.push(-p);
            }
        }
        if !spans {
            return Err(Error::numerical(
                "Z",
                format!("the cables' generalised forces do not span R^{n} (rank of Z below {n}, or too many cables with t_min = t_max): the robot is not fully actuated here"),
            ));
        }
        Ok(())
    }

    /// Number of facets.
    pub fn len(&self) -> usize {
        self.offsets.len()
    }

    /// True when there is no facet (before the first `update`).
    pub fn is_empty(&self) -> bool {
        self.offsets.is_empty()
    }

    /// The unit normal of facet f.
    pub fn normal(&self, f: usize) -> &[f64] {
        &self.normals[f * self.n..(f + 1) * self.n]
    }

    /// The offset h of facet f: normal . tau <= h.
    pub fn offset(&self, f: usize) -> f64 {
        self.offsets[f]
    }

    /// max_f (N_f . tau - h_f): <= 0 inside the zonotope [N m, a distance along the normal].
    pub fn violation(&self, tau: &[f64]) -> f64 {
        (0..self.len())
            .map(|f| self.normal(f).iter().zip(tau).map(|(a, b)| a * b).sum::<f64>() - self.offsets[f])
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Which cables sit at which bound on facet f: "blue at t_max, green at t_min".
    pub fn describe(&self, f: usize, names: &[String]) -> String {
        let parts: Vec<String> = self.pattern[f * self.m..(f + 1) * self.m]
            .iter()
            .enumerate()
            .filter(|(_, p)| **p != 0)
            .map(|(j, p)| {
                format!("{} at {}", names.get(j).cloned().unwrap_or_else(|| format!("cable {j}")), if *p > 0 { "t_max" } else { "t_min" })
            })
            .collect();
        format!("tension facet {f} ({})", parts.join(", "))
    }
}

fn binomial(m: usize, k: usize) -> usize {
    let mut c: usize = 1;
    for i in 0..k {
        c = c.saturating_mul(m - i) / (i + 1);
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    /// Is tau in Z [lower, upper]^m? A feasibility LP by Clarabel: Z t = tau, lower <= t <= upper.
    fn member(z: &DMatrix<f64>, lower: &[f64], upper: &[f64], tau: &[f64]) -> bool {
        use clarabel::algebra::CscMatrix;
        use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT};
        let (n, m) = z.shape();
        let (mut colptr, mut rowval, mut values) = (vec![0usize], Vec::new(), Vec::new());
        for j in 0..m {
            for i in 0..n {
                rowval.push(i);
                values.push(z[(i, j)]);
            }
            rowval.extend([n + j, n + m + j]);
            values.extend([-1.0, 1.0]);
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(n + 2 * m, m, colptr, rowval, values);
        let p = CscMatrix::new(m, m, vec![0; m + 1], vec![], vec![]);
        let mut b = tau.to_vec();
        b.extend(lower.iter().map(|v| -v));
        b.extend_from_slice(upper);
        let settings = DefaultSettingsBuilder::default().verbose(false).build().unwrap();
        let mut solver = DefaultSolver::new(&p, &vec![0.0; m], &a, &b, &[ZeroConeT(n), NonnegativeConeT(2 * m)], settings).unwrap();
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => true,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => false,
            other => panic!("Clarabel: {other:?}"),
        }
    }

    fn random_z(rng: &mut StdRng, n: usize, m: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, m, |_, _| rng.random_range(-0.03..0.03))
    }

    fn check(z: &DMatrix<f64>, lower: &[f64], upper: &[f64], expected_facets: Option<usize>, rng: &mut StdRng) {
        let (n, m) = z.shape();
        let mut zon = Zonotope::new(n, m).unwrap();
        zon.update(z, lower, upper).unwrap();
        if let Some(k) = expected_facets {
            assert_eq!(zon.len(), k, "facets of a {n} x {m} zonotope");
        }
        // random points around the zonotope: Z t for t in a box 40 % wider than the bounds
        let (mut inside, mut outside) = (0, 0);
        for _ in 0..300 {
            let t: Vec<f64> = (0..m).map(|j| lower[j] + (upper[j] - lower[j]) * rng.random_range(-0.4..1.4)).collect();
            let tau: Vec<f64> = (0..n).map(|i| (0..m).map(|j| z[(i, j)] * t[j]).sum()).collect();
            let v = zon.violation(&tau);
            if v.abs() < 1e-6 {
                continue; // on the boundary: either answer is right
            }
            let ours = v < 0.0;
            assert_eq!(ours, member(z, lower, upper, &tau), "tau = {tau:?}, violation {v}");
            if ours {
                inside += 1;
            } else {
                outside += 1;
            }
        }
        assert!(inside > 20 && outside > 20, "{inside} inside, {outside} outside");
    }

    #[test]
    fn facets_agree_with_a_feasibility_lp() {
        let mut rng = StdRng::seed_from_u64(12);
        for _ in 0..5 {
            let lower = [2.0, 3.0, 2.0, 5.0];
            let upper = [60.0, 80.0, 50.0, 100.0];
            check(&random_z(&mut rng, 3, 4), &lower, &upper, Some(12), &mut rng);
            // m = n: a parallelepiped
            check(&random_z(&mut rng, 3, 3), &lower[..3], &upper[..3], Some(6), &mut rng);
            // more redundancy and other sizes
            check(&random_z(&mut rng, 2, 5), &[1.0; 5], &[40.0; 5], Some(10), &mut rng);
            check(&random_z(&mut rng, 4, 6), &[1.0; 6], &[40.0; 6], Some(2 * 20), &mut rng);
            check(&random_z(&mut rng, 1, 2), &[1.0; 2], &[40.0; 2], Some(2), &mut rng);
        }
    }

    #[test]
    fn parallel_and_dead_generators_are_handled() {
        let mut rng = StdRng::seed_from_u64(7);
        // cable 3 parallel to cable 0 (twice as strong, opposite): its pairs repeat others' normals
        let mut z = random_z(&mut rng, 3, 4);
        for i in 0..3 {
            z[(i, 3)] = -2.0 * z[(i, 0)];
        }
        // normals: {0,1}, {0,2}, {1,2}, {1,3} = {0,1}, {2,3} = {0,2}; {0,3} is dependent: 3 normals
        check(&z, &[2.0; 4], &[50.0; 4], Some(6), &mut rng);
        // a cable with t_min = t_max is a translation, not a generator
        let z = random_z(&mut rng, 3, 4);
        check(&z, &[2.0, 2.0, 10.0, 2.0], &[50.0, 50.0, 10.0, 50.0], Some(6), &mut rng);
        // Z of rank 2 on 3 joints: no full-dimensional zonotope
        let mut flat = random_z(&mut rng, 3, 4);
        for j in 0..4 {
            flat[(2, j)] = flat[(0, j)] + flat[(1, j)];
        }
        let mut zon = Zonotope::new(3, 4).unwrap();
        let err = zon.update(&flat, &[2.0; 4], &[50.0; 4]).unwrap_err();
        assert_eq!(err.field(), "Z");
        assert!(err.reason().contains("not fully actuated"), "{err}");
    }

    #[test]
    fn facets_name_the_cables_at_their_bounds() {
        // two joints, two cables, Z = I: the box [1, 5]^2
        let z = DMatrix::identity(2, 2);
        let mut zon = Zonotope::new(2, 2).unwrap();
        zon.update(&z, &[1.0, 1.0], &[5.0, 5.0]).unwrap();
        assert_eq!(zon.len(), 4);
        let names = ["a".to_string(), "b".to_string()];
        let texts: Vec<String> = (0..4).map(|f| zon.describe(f, &names)).collect();
        for expected in ["a at t_max", "a at t_min", "b at t_max", "b at t_min"] {
            assert!(texts.iter().any(|t| t.contains(expected)), "{texts:?}");
        }
        assert!(zon.violation(&[3.0, 3.0]) < 0.0 && zon.violation(&[5.5, 3.0]) > 0.0);
    }
}
