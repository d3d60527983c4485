//! The natural cubic spline through a path's waypoints: q(s) with q'' = 0 at both ends
//! (de Boor, *A Practical Guide to Splines*, ch. IV; scipy's `CubicSpline(bc_type="natural")`,
//! which the tests compare with). Per joint, the second derivatives m_k at the knots solve the
//! tridiagonal system h_{k-1} m_{k-1} + 2 (h_{k-1} + h_k) m_k + h_k m_{k+1}
//! = 6 ((y_{k+1} - y_k) / h_k - (y_k - y_{k-1}) / h_{k-1}), m_0 = m_{K-1} = 0 (Thomas algorithm:
//! the system is diagonally dominant). Two waypoints give the straight line.

use crate::error::{check_vector, Error, Result};

/// q, dq/ds and d2q/ds2 at `grid` (each row-major, grid.len() x n) of the natural cubic spline
/// through `waypoints` (row-major, K x n) at the strictly increasing `knots` (K values).
pub(crate) fn natural_cubic(knots: &[f64], waypoints: &[f64], n: usize, grid: &[f64]) -> Result<[Vec<f64>; 3]> {
    let k = knots.len();
    if k < 2 {
        return Err(Error::input("waypoints", format!("a path needs at least two waypoints, got {k}")));
    }
    check_vector("waypoints", waypoints, k * n)?;
    check_vector("s (waypoints)", knots, k)?;
    if let Some(i) = (1..k).find(|&i| !(knots[i] > knots[i - 1])) {
        return Err(Error::input(
            format!("s (waypoints)[{i}]"),
            format!("must increase strictly, got {} after {}", knots[i], knots[i - 1]),
        ));
    }
    let h: Vec<f64> = knots.windows(2).map(|w| w[1] - w[0]).collect();
    // second derivatives at the knots, joint by joint (column j of `second`)
    let mut second = vec![0.0; k * n];
    if k > 2 {
        let inner = k - 2;
        let (mut diag, mut rhs) = (vec![0.0; inner], vec![0.0; inner]);
        for j in 0..n {
            let y = |i: usize| waypoints[i * n + j];
            for r in 0..inner {
                let i = r + 1;
                diag[r] = 2.0 * (h[i - 1] + h[i]);
                rhs[r] = 6.0 * ((y(i + 1) - y(i)) / h[i] - (y(i) - y(i - 1)) / h[i - 1]);
            }
            // forward elimination: the sub-diagonal of row r is h[r], the super-diagonal h[r + 1]
            for r in 1..inner {
                let w = h[r] / diag[r - 1];
                diag[r] -= w * h[r];
                rhs[r] -= w * rhs[r - 1];
            }
            for r in (0..inner).rev() {
                let next = if r + 1 < inner { second[(r + 2) * n + j] } else { 0.0 };
                second[(r + 1) * n + j] = (rhs[r] - h[r + 1] * next) / diag[r];
            }
        }
    }
    let (s0, s1) = (knots[0], knots[k - 1]);
    let mut out = [vec![0.0; grid.len() * n], vec![0.0; grid.len() * n], vec![0.0; grid.len() * n]];
    let mut seg = 0;
    for (g, &s) in grid.iter().enumerate() {
        if !(s >= s0 - 1e-12 * (s1 - s0) && s <= s1 + 1e-12 * (s1 - s0)) {
            return Err(Error::input(format!("grid[{g}]"), format!("{s} is outside the waypoints' range [{s0}, {s1}]")));
        }
        // the segment of s (grids are usually sorted: search on from the last one)
        if knots[seg] > s {
            seg = 0;
        }
        while seg + 2 < k && knots[seg + 1] < s {
            seg += 1;
        }
        let hs = h[seg];
        let a = (knots[seg + 1] - s) / hs;
        let b = (s - knots[seg]) / hs;
        for j in 0..n {
            let (y0, y1) = (waypoints[seg * n + j], waypoints[(seg + 1) * n + j]);
            let (m0, m1) = (second[seg * n + j], second[(seg + 1) * n + j]);
            out[0][g * n + j] = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * hs * hs / 6.0;
            out[1][g * n + j] = (y1 - y0) / hs - (3.0 * a * a - 1.0) / 6.0 * hs * m0 + (3.0 * b * b - 1.0) / 6.0 * hs * m1;
            out[2][g * n + j] = a * m0 + b * m1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spline_interpolates_and_is_natural_and_c2() {
        let knots = [0.0, 0.3, 0.5, 1.0];
        let waypoints = [0.0, 1.0, 0.4, -1.0, 0.1, 0.5, -0.2, 0.0]; // 4 x 2
        let grid: Vec<f64> = (0..=1000).map(|i| i as f64 / 1000.0).collect();
        let [q, qs, qss] = natural_cubic(&knots, &waypoints, 2, &grid).unwrap();
        for (kk, s) in knots.iter().enumerate() {
            let g = (s * 1000.0).round() as usize;
            for j in 0..2 {
                assert!((q[g * 2 + j] - waypoints[kk * 2 + j]).abs() < 1e-12);
            }
        }
        assert!(qss[0].abs() < 1e-12 && qss[2000].abs() < 1e-12, "natural ends");
        // scipy.interpolate.CubicSpline(knots, waypoints, bc_type="natural") and its derivatives
        let scipy = [
            (
                137,
                [0.28184768683006545, -0.4283730361111112],
                [1.675768725490196, -8.444908333333332],
                [-8.3543137254902, 43.38333333333334],
            ),
            (301, [0.3994947951470588, -0.9971192875], [-0.514310637254902, 2.9279708333333336], [-18.170294117647057, 94.275]),
            (
                770,
                [-0.15977705882352947, 0.9855499999999999],
                [-0.4030784313725489, -2.5216666666666656],
                [2.976470588235295, -22.999999999999993],
            ),
        ];
        for (g, v, d, dd) in scipy {
            for j in 0..2 {
                let i = g * 2 + j;
                assert!((q[i] - v[j]).abs() < 1e-12 && (qs[i] - d[j]).abs() < 1e-11 && (qss[i] - dd[j]).abs() < 1e-10, "s = {}", grid[g]);
            }
        }
        // q' and q'' continuous across the inner knots
        for s in [0.3, 0.5] {
            let [_, qs, qss] = natural_cubic(&knots, &waypoints, 2, &[s - 1e-9, s + 1e-9]).unwrap();
            for j in 0..2 {
                assert!((qs[j] - qs[2 + j]).abs() < 1e-6 && (qss[j] - qss[2 + j]).abs() < 1e-6, "knot {s}");
            }
        }
        // two waypoints: the straight line
        let [q, qs, qss] = natural_cubic(&[0.0, 2.0], &[1.0, 3.0], 1, &[0.0, 0.5, 2.0]).unwrap();
        assert_eq!((q[1], qs[1], qss[1]), (1.5, 1.0, 0.0));
        assert!(natural_cubic(&[0.0, 0.0], &[1.0, 3.0], 1, &[0.0]).unwrap_err().field().starts_with("s (waypoints)"));
        assert_eq!(natural_cubic(&[0.0, 1.0], &[1.0, 3.0], 1, &[1.5]).unwrap_err().field(), "grid[0]");
    }
}
