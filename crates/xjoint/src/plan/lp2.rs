//! Linear programmes in two variables: max c . p over {p = (u, x) : a_k u + b_k x <= r_k} inside
//! a box, by Seidel's incremental algorithm (Seidel 1991; de Berg et al., *Computational
//! Geometry*, ch. 4), taken in the given order.
//!
//! Why by hand: each stage of TOPP-RA's backward pass solves two of these (Pham & Pham 2018),
//! with about twenty rows (the 12 facets of the 3-X robot's zonotope, the velocity bound and the
//! next stage's controllable set). An interior-point solver such as Clarabel sets up, factors
//! and iterates on a sparse system and allocates on each solve; the incremental algorithm does a
//! few hundred flops and allocates nothing. When the optimum so far violates row i, the new
//! optimum lies on row i's line (the segment from the old optimum to any better point crosses
//! it), where it is a 1D programme over the rows before i: an interval clipped row by row. The
//! worst case is O(k^2) in the given order (O(k) expected in a random one). The unit tests
//! compare it with Clarabel; `benchmarks/bench_topp.py` times the whole parameterisation.

/// A row a u + b x <= r.
pub(crate) type Row = [f64; 3];

/// Tolerance on a row normalised to |(a, b)| = 1, relative to 1 + |r|: a distance in the
/// (u, x) plane. Rows closer than this to being violated count as satisfied.
const TOL: f64 = 1e-10;

/// Scales a row to |(a, b)| = 1 (a row with a = b = 0 is left as it is: 0 <= r).
pub(crate) fn normalise(row: Row) -> Row {
    let n = row[0].hypot(row[1]);
    if n > 0.0 && n.is_finite() {
        [row[0] / n, row[1] / n, row[2] / n]
    } else {
        row
    }
}

/// max c . (u, x) subject to the rows (each normalised, see [`normalise`]) and
/// lower <= (u, x) <= upper (finite). None when infeasible (within [`TOL`]). Among several
/// optima it returns one of them.
pub(crate) fn maximise(c: [f64; 2], rows: &[Row], lower: [f64; 2], upper: [f64; 2]) -> Option<[f64; 2]> {
    if !(lower[0] <= upper[0] && lower[1] <= upper[1]) {
        return None;
    }
    // the optimum over the box alone: a corner (either one when c_k = 0)
    let mut p = [if c[0] >= 0.0 { upper[0] } else { lower[0] }, if c[1] >= 0.0 { upper[1] } else { lower[1] }];
    for (i, row) in rows.iter().enumerate() {
        let [a, b, r] = *row;
        if a * p[0] + b * p[1] <= r + TOL * (1.0 + r.abs()) {
            continue;
        }
        if a == 0.0 && b == 0.0 {
            return None; // 0 <= r < 0
        }
        // the line a u + b x = r: p(t) = p0 + t d, d = (-b, a) (unit, rows normalised)
        let p0 = [a * r, b * r];
        let d = [-b, a];
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut clip = |alpha: f64, beta: f64| -> bool {
            // alpha t <= beta
            if alpha.abs() <= 1e-14 {
                return beta >= -TOL * (1.0 + beta.abs());
            }
            let t = beta / alpha;
            if alpha > 0.0 {
                hi = hi.min(t);
            } else {
                lo = lo.max(t);
            }
            true
        };
        // the box's four sides
        for k in 0..2 {
            if !clip(d[k], upper[k] - p0[k]) || !clip(-d[k], p0[k] - lower[k]) {
                return None;
            }
        }
        for prev in &rows[..i] {
            let alpha = prev[0] * d[0] + prev[1] * d[1];
            let beta = prev[2] - (prev[0] * p0[0] + prev[1] * p0[1]);
            if !clip(alpha, beta) {
                return None;
            }
        }
        if lo > hi {
            if lo - hi > TOL * (1.0 + lo.abs().max(hi.abs())) {
                return None;
            }
            let mid = 0.5 * (lo + hi);
            (lo, hi) = (mid, mid);
        }
        let slope = c[0] * d[0] + c[1] * d[1];
        let t = if slope >= 0.0 { hi } else { lo };
        p = [p0[0] + t * d[0], p0[1] + t * d[1]];
    }
    Some(p)
}

/// The interval of u with a u <= r_k - b_k x for every row at a fixed x (the forward pass of
/// TOPP-RA: x is then known). None when empty beyond [`TOL`]; an interval reversed by rounding
/// is returned as its midpoint.
pub(crate) fn interval_at(rows: &[Row], x: f64, lower: f64, upper: f64) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (lower, upper);
    for &[a, b, r] in rows {
        let beta = r - b * x;
        if a.abs() <= 1e-14 {
            if beta < -TOL * (1.0 + r.abs() + (b * x).abs()) {
                return None;
            }
            continue;
        }
        let t = beta / a;
        if a > 0.0 {
            hi = hi.min(t);
        } else {
            lo = lo.max(t);
        }
    }
    if lo > hi {
        if lo - hi > TOL * (1.0 + lo.abs().max(hi.abs())) {
            return None;
        }
        let mid = 0.5 * (lo + hi);
        return Some((mid, mid));
    }
    Some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    /// The same programme by Clarabel: Some(optimal value) or None when it reports infeasibility.
    fn clarabel_lp(c: [f64; 2], rows: &[Row], lower: [f64; 2], upper: [f64; 2]) -> Option<f64> {
        use clarabel::algebra::CscMatrix;
        use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};
        let m = rows.len() + 4;
        let mut a_rows: Vec<[f64; 2]> = rows.iter().map(|r| [r[0], r[1]]).collect();
        let mut b: Vec<f64> = rows.iter().map(|r| r[2]).collect();
        a_rows.extend([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]]);
        b.extend([upper[0], -lower[0], upper[1], -lower[1]]);
        let (mut colptr, mut rowval, mut values) = (vec![0usize], Vec::new(), Vec::new());
        for j in 0..2 {
            for (i, r) in a_rows.iter().enumerate() {
                rowval.push(i);
                values.push(r[j]);
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, 2, colptr, rowval, values);
        let p = CscMatrix::new(2, 2, vec![0; 3], vec![], vec![]);
        let settings = DefaultSettingsBuilder::default().verbose(false).build().unwrap();
        let mut solver = DefaultSolver::new(&p, &[-c[0], -c[1]], &a, &b, &[NonnegativeConeT(m)], settings).unwrap();
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved => Some(-solver.solution.obj_val),
            SolverStatus::PrimalInfeasible => None,
            other => panic!("Clarabel: {other:?}"),
        }
    }

    fn violation(p: [f64; 2], rows: &[Row], lower: [f64; 2], upper: [f64; 2]) -> f64 {
        let mut v: f64 = 0.0;
        for r in rows {
            v = v.max(r[0] * p[0] + r[1] * p[1] - r[2]);
        }
        for k in 0..2 {
            v = v.max(p[k] - upper[k]).max(lower[k] - p[k]);
        }
        v
    }

    #[test]
    fn seidel_matches_clarabel_on_random_programmes() {
        let mut rng = StdRng::seed_from_u64(30);
        let (mut feasible, mut infeasible) = (0, 0);
        for case in 0..2000 {
            let k = rng.random_range(1..24);
            let centre = [rng.random_range(-50.0..50.0), rng.random_range(0.0..100.0)];
            let mut rows = Vec::new();
            for _ in 0..k {
                let theta: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                let (a, b) = (theta.cos() * rng.random_range(0.1..10.0), theta.sin() * rng.random_range(0.1..10.0));
                // most rows keep the centre inside; some cut it off (then often infeasible)
                let margin = rng.random_range(-5.0..40.0);
                rows.push(normalise([a, b, a * centre[0] + b * centre[1] + margin * a.hypot(b)]));
                if case % 5 == 0 {
                    // an equality as two opposite rows, and a duplicate: the degenerate cases of TOPP-RA
                    rows.push(normalise([-a, -b, -(a * centre[0] + b * centre[1] + margin * a.hypot(b))]));
                    rows.push(*rows.last().unwrap());
                }
            }
            let c = match case % 4 {
                0 => [0.0, 1.0],
                1 => [0.0, -1.0],
                _ => [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)],
            };
            let (lower, upper) = ([-1e4, 0.0], [1e4, 1e3]);
            let ours = maximise(c, &rows, lower, upper);
            let reference = clarabel_lp(c, &rows, lower, upper);
            match (ours, reference) {
                (Some(p), Some(v)) => {
                    feasible += 1;
                    let value = c[0] * p[0] + c[1] * p[1];
                    assert!((value - v).abs() <= 1e-6 * (1.0 + v.abs()), "case {case}: {value} vs Clarabel {v}");
                    assert!(violation(p, &rows, lower, upper) <= 1e-7, "case {case}: the optimum violates a row");
                }
                (None, None) => infeasible += 1,
                (ours, reference) => panic!("case {case}: ours {ours:?}, Clarabel {reference:?}"),
            }
        }
        // both kinds were exercised
        assert!(feasible > 500 && infeasible > 100, "{feasible} feasible, {infeasible} infeasible");
    }

    #[test]
    fn interval_at_a_fixed_x_clips_every_row() {
        // u <= 3 - x, -u <= 1 + x (u >= -1 - x), 0 u <= 2 - x (x <= 2)
        let rows = [[1.0, 1.0, 3.0], [-1.0, -1.0, 1.0], [0.0, 1.0, 2.0]];
        assert_eq!(interval_at(&rows, 1.0, -10.0, 10.0), Some((-2.0, 2.0)));
        assert_eq!(interval_at(&rows, 2.5, -10.0, 10.0), None);
        assert_eq!(interval_at(&rows, 0.0, 0.0, 1.0), Some((0.0, 1.0)));
    }
}
