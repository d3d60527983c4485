//! Geometry of one X-joint (anti-parallelogram joint) as a function of its angle.
//!
//! Frame of a joint: origin at the centre of its base bar, x along the base bar
//! (from the left tip A to the right tip B), y towards the top bar. The top bar
//! C-D (C above A on the left side, D above B on the right side) is rotated by
//! alpha; the diagonal bars are A-D (the "left" diagonal bar, angle phi from the
//! base bar) and B-C (the "right" diagonal bar, angle psi). Positive alpha bends
//! the joint towards -x, i.e. to the left (seed 000 Eq. 4).
//!
//! The four tips form an isosceles trapezoid whose parallel sides are the left
//! side A-C and the right side B-D (Ptolemy: L^2 = b^2 + l_l l_r). Both sides
//! are parallel to u = (-sin(alpha/2), cos(alpha/2)); the top-bar centre lies at
//! h u with h = sqrt(L^2 - b^2 cos^2(alpha/2)) (seed 000 Eq. 4), and the centres
//! of the diagonal bars at (l_r / 2) u and (l_l / 2) u.
//!
//! Every quantity is returned with its first and second derivative with respect
//! to alpha: in closed form on the hot path ([`JointGeometry::new`]: one sincos,
//! one sqrt and one acos per joint), and once more with second-order dual numbers
//! (num-dual, [`JointGeometry::with_dual_numbers`]), the reference the tests
//! compare the closed form with. Also the joint angle from an encoder on a
//! diagonal bar (seed 001 Eq. 38) and seed 003 Eq. 7 as a cross-check.

use num_dual::{Dual2_64, DualNum};

/// A scalar function of one joint angle: value, first and second derivative.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct D2 {
    /// Value.
    pub v: f64,
    /// First derivative with respect to alpha.
    pub d1: f64,
    /// Second derivative with respect to alpha.
    pub d2: f64,
}

impl From<Dual2_64> for D2 {
    fn from(x: Dual2_64) -> Self {
        D2 { v: x.re, d1: x.v1, d2: x.v2 }
    }
}

/// A planar point depending on one joint angle, with its derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct P2 {
    /// x coordinate [m].
    pub x: D2,
    /// y coordinate [m].
    pub y: D2,
}

/// Geometry of one X-joint at a given angle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointGeometry {
    /// Distance from the base-bar centre to the top-bar centre (seed 000 Eq. 4).
    pub h: D2,
    /// Left side length l_l (seed 003 Eq. 1), the left spring length.
    pub l_left: D2,
    /// Right side length l_r (seed 003 Eq. 2), the right spring length.
    pub l_right: D2,
    /// Angle of the left diagonal bar A-D from the base bar (seed 001 Fig. 1).
    pub phi: D2,
    /// Angle of the right diagonal bar B-C from the base bar (seed 003 Eq. 7).
    pub psi: D2,
    /// Top-bar centre in the joint frame.
    pub top: P2,
    /// sin(alpha/2) and cos(alpha/2): u = (-sin(alpha/2), cos(alpha/2)) is the
    /// direction of the sides; the bar centres lie on it (see [`JointGeometry::along`]).
    pub sin_half: f64,
    /// cos(alpha/2) (see `sin_half`).
    pub cos_half: f64,
    /// cos(alpha) and sin(alpha), from the half-angle values (to chain frames without trigonometry).
    pub cos_alpha: f64,
    /// sin(alpha) (see `cos_alpha`).
    pub sin_alpha: f64,
}

/// Side lengths and diagonal angles, generic over the scalar so that dual
/// numbers give exact derivatives.
pub(crate) struct Shape<D> {
    pub(crate) h: D,
    pub(crate) l_left: D,
    pub(crate) l_right: D,
    /// D - A = (x, y), the left diagonal bar: phi = atan2(y, x).
    pub(crate) left_bar: (D, D),
    /// C - B = (x, y), the right diagonal bar: psi = atan2(y, x).
    pub(crate) right_bar: (D, D),
    pub(crate) sin_half: D,
    pub(crate) cos_half: D,
}

impl<D: DualNum<Primitive = f64> + Copy> Shape<D> {
    /// (phi, psi), the angles of the left and right diagonal bars.
    pub(crate) fn bar_angles(&self) -> (D, D) {
        (self.left_bar.1.atan2(self.left_bar.0), self.right_bar.1.atan2(self.right_bar.0))
    }
}

#[inline] // into the hyper-dual Hessian of statics/stiffness.rs: out of line the statics took 1.2-1.35x as long
pub(crate) fn shape<D: DualNum<Primitive = f64> + Copy>(alpha: D, l: f64, b: f64) -> Shape<D> {
    let (s, c) = (alpha * 0.5).sin_cos();
    // seed 003 Eqs. 1-2: l_{l,r} = sqrt(L^2 - b^2 cos^2(alpha/2)) -/+ b sin(alpha/2)
    let h = (-(c * c) * (b * b) + l * l).sqrt();
    let l_left = h - s * b;
    let l_right = h + s * b;
    // A = (-b/2, 0), D = B + l_r u: D - A = (b - l_r s, l_r c) has length L.
    let left_bar = (-(l_right * s) + b, l_right * c);
    // B = (b/2, 0), C = A + l_l u: C - B = (-b - l_l s, l_l c).
    let right_bar = (-(l_left * s) - b, l_left * c);
    Shape { h, l_left, l_right, left_bar, right_bar, sin_half: s, cos_half: c }
}

/// Angle of a bar of constant length L from its components (x, y) and their
/// derivatives: theta = atan2(y, x), and since x^2 + y^2 = L^2,
/// theta' = (x y' - y x') / L^2 and theta'' = (x y'' - y x'') / L^2.
fn bar_angle((x, y): (Dual2_64, Dual2_64), l: f64) -> D2 {
    let l2 = l * l;
    D2 { v: y.re.atan2(x.re), d1: (x.re * y.v1 - y.re * x.v1) / l2, d2: (x.re * y.v2 - y.re * x.v2) / l2 }
}

/// The point rho u = (-rho s, rho c) with s, c = sin, cos(alpha/2), and its derivatives.
#[inline(always)]
fn along(s: f64, c: f64, rho: &D2) -> P2 {
    P2 {
        x: D2 { v: -rho.v * s, d1: -(rho.d1 * s + 0.5 * rho.v * c), d2: -(rho.d2 * s + rho.d1 * c - 0.25 * rho.v * s) },
        y: D2 { v: rho.v * c, d1: rho.d1 * c - 0.5 * rho.v * s, d2: rho.d2 * c - rho.d1 * s - 0.25 * rho.v * c },
    }
}

fn along_u(rho: Dual2_64, s: Dual2_64, c: Dual2_64) -> P2 {
    P2 { x: (-(rho * s)).into(), y: (rho * c).into() }
}

impl JointGeometry {
    /// Evaluates the joint geometry at `alpha` for diagonal length `l` and
    /// short-bar length `b` (requires l > b > 0, checked at validation).
    ///
    /// Closed-form first and second derivatives (one sin/cos, one sqrt, one
    /// division and one acos per joint: this runs in every controller step); the generic
    /// `shape` below gives the same values through dual numbers, and the
    /// tests check both against finite differences.
    #[inline]
    pub fn new(alpha: f64, l: f64, b: f64) -> Self {
        Self::evaluate(alpha, l, b, true)
    }

    /// As [`JointGeometry::new`]; without `bar_angle_values` the values phi.v
    /// and psi.v (an acos) are left NaN: their derivatives, which the dynamics
    /// needs, are still exact (for the controllers' private `Data`).
    #[inline(always)]
    pub(crate) fn evaluate(alpha: f64, l: f64, b: f64, bar_angle_values: bool) -> Self {
        let (s, c) = half_angle_sincos(alpha);
        Self::from_half_angle(alpha, s, c, l, b, bar_angle_values)
    }

    /// As [`JointGeometry::evaluate`] from s, c = sin, cos(alpha / 2)
    /// ([`half_angle_sincos`]): no call on the way but the acos of phi.v, so the
    /// work of the joints in a loop over them overlaps.
    #[inline(always)]
    pub(crate) fn from_half_angle(alpha: f64, s: f64, c: f64, l: f64, b: f64, bar_angle_values: bool) -> Self {
        // h^2 = L^2 - b^2 c^2 = u: u' = b^2 c s, u'' = b^2 (c^2 - s^2) / 2
        let h = (l * l - b * b * c * c).sqrt();
        let u1 = b * b * c * s;
        let u2 = 0.5 * b * b * (c * c - s * s);
        let inv_2h = 0.5 / h;
        let h1 = u1 * inv_2h;
        let h2 = (u2 - 2.0 * h1 * h1) * inv_2h;
        let hd = D2 { v: h, d1: h1, d2: h2 };
        // seed 003 Eqs. 1-2: l = h -/+ b s, with s' = c / 2, s'' = -s / 4
        let l_left = D2 { v: h - b * s, d1: h1 - 0.5 * b * c, d2: h2 + 0.25 * b * s };
        let l_right = D2 { v: h + b * s, d1: h1 + 0.5 * b * c, d2: h2 - 0.25 * b * s };
        // D - A = (b - l_r s, l_r c) rotated by -alpha/2 is (b c, l_r - b s) = (b c, h), of
        // length L, so phi = alpha/2 + acos(b c / L) (|b c / L| <= b / L < 1: well
        // conditioned); likewise C - B gives psi = alpha/2 + acos(-b c / L) = alpha + pi - phi.
        // d acos(b c / L) / d alpha = (b s / 2) / (L sqrt(1 - b^2 c^2 / L^2)) = b s / (2 h).
        let phi = if bar_angle_values { 0.5 * alpha + (b * c / l).acos() } else { f64::NAN };
        let psi = alpha + std::f64::consts::PI - phi;
        let slope = b * s * inv_2h; // b s / (2 h)
        let curvature = (0.5 * b * c - 2.0 * slope * h1) * inv_2h; // (b s / (2h))' = (b c / 2 - b s h' / h) / (2 h)
        let phi = D2 { v: phi, d1: 0.5 + slope, d2: curvature };
        let psi = D2 { v: psi, d1: 0.5 - slope, d2: -curvature };
        JointGeometry {
            h: hd,
            l_left,
            l_right,
            phi,
            psi,
            top: along(s, c, &hd),
            sin_half: s,
            cos_half: c,
            cos_alpha: c * c - s * s,
            sin_alpha: 2.0 * s * c,
        }
    }

    /// The point rho u of the joint frame with its first and second derivative
    /// in alpha, for a distance rho(alpha) given with its derivatives (u' = -w/2
    /// with w = (cos(alpha/2), sin(alpha/2))). The centre of the left diagonal
    /// bar is `along(l_right / 2)`, of the right one `along(l_left / 2)`, of the
    /// top bar `along(h)`.
    #[inline(always)]
    pub fn along(&self, rho: &D2) -> P2 {
        along(self.sin_half, self.cos_half, rho)
    }

    /// The same geometry through second-order dual numbers (reference for the tests).
    pub fn with_dual_numbers(alpha: f64, l: f64, b: f64) -> Self {
        let a = Dual2_64::from_re(alpha).derivative();
        let sh = shape(a, l, b);
        JointGeometry {
            h: sh.h.into(),
            l_left: sh.l_left.into(),
            l_right: sh.l_right.into(),
            phi: bar_angle(sh.left_bar, l),
            psi: bar_angle(sh.right_bar, l),
            top: along_u(sh.h, sh.sin_half, sh.cos_half),
            sin_half: sh.sin_half.re,
            cos_half: sh.cos_half.re,
            cos_alpha: sh.cos_half.re * sh.cos_half.re - sh.sin_half.re * sh.sin_half.re,
            sin_alpha: 2.0 * sh.sin_half.re * sh.cos_half.re,
        }
    }

    /// The four bar tips [A, B, C, D] in the joint frame (for drawing).
    pub fn tips(alpha: f64, l: f64, b: f64) -> [[f64; 2]; 4] {
        let sh = shape(alpha, l, b);
        let u = [-sh.sin_half, sh.cos_half];
        [[-b / 2.0, 0.0], [b / 2.0, 0.0], [-b / 2.0 + sh.l_left * u[0], sh.l_left * u[1]], [b / 2.0 + sh.l_right * u[0], sh.l_right * u[1]]]
    }
}

/// sin and cos of alpha / 2 by the libm crate's sincos (musl's, < 1 ulp): for
/// these small arguments it takes half the instructions of the system library's.
#[inline(always)]
pub(crate) fn half_angle_sincos(alpha: f64) -> (f64, f64) {
    libm::sincos(0.5 * alpha)
}

/// Joint angle from the angle measured by an encoder on a diagonal bar
/// (seed 001 Eq. 38): on the left diagonal bar (angle phi) or the right one (psi).
pub fn alpha_from_encoder(angle: f64, on_left_bar: bool, l: f64, b: f64) -> f64 {
    let (sin, cos) = libm::sincos(angle);
    if on_left_bar {
        2.0 * libm::atan2(b - l * cos, l * sin)
    } else {
        2.0 * libm::atan2(-b - l * cos, l * sin)
    }
}

/// Seed 003 Eq. 7 as printed (with the slip `l` read as L): the angle psi
/// between the right diagonal bar and the base bar. Used to cross-check the
/// trapezoid construction above.
pub fn psi_seed003_eq7(alpha: f64, l: f64, b: f64) -> f64 {
    let (sa, ca) = alpha.sin_cos();
    let num = -2.0 * l * sa - ((2.0 * l * sa).powi(2) + (2.0 * l * (ca + 1.0)).powi(2) - (2.0 * b * (ca + 1.0)).powi(2)).sqrt();
    2.0 * (num / ((2.0 * b - 2.0 * l) * (ca + 1.0))).atan()
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: f64 = 0.1;
    const B: f64 = 0.05;

    #[test]
    fn straight_joint() {
        let g = JointGeometry::new(0.0, L, B);
        let h0 = (L * L - B * B).sqrt();
        assert!((g.h.v - h0).abs() < 1e-15);
        assert!((g.l_left.v - h0).abs() < 1e-15 && (g.l_right.v - h0).abs() < 1e-15);
        assert!((g.phi.v - 60f64.to_radians()).abs() < 1e-12);
        assert!((g.psi.v - 120f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn ptolemy_and_bar_lengths() {
        for k in -9..=9 {
            let a = k as f64 * 0.17;
            let g = JointGeometry::new(a, L, B);
            assert!((g.l_left.v * g.l_right.v + B * B - L * L).abs() < 1e-14);
            let [pa, pb, pc, pd] = JointGeometry::tips(a, L, B);
            let dist = |p: [f64; 2], q: [f64; 2]| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
            assert!((dist(pa, pd) - L).abs() < 1e-14, "A-D is a diagonal bar");
            assert!((dist(pb, pc) - L).abs() < 1e-14, "B-C is a diagonal bar");
            assert!((dist(pc, pd) - B).abs() < 1e-14, "C-D is the top bar");
            let top_angle = (pd[1] - pc[1]).atan2(pd[0] - pc[0]);
            assert!((top_angle - a).abs() < 1e-12, "top bar is rotated by alpha");
        }
    }

    #[test]
    fn psi_matches_seed003_eq7_and_encoder_inverts() {
        for k in -8..=8 {
            let a = k as f64 * 0.19;
            let g = JointGeometry::new(a, L, B);
            assert!((g.psi.v - psi_seed003_eq7(a, L, B)).abs() < 1e-12);
            assert!((alpha_from_encoder(g.phi.v, true, L, B) - a).abs() < 1e-12);
            assert!((alpha_from_encoder(g.psi.v, false, L, B) - a).abs() < 1e-12);
        }
    }

    #[test]
    fn closed_form_matches_dual_numbers() {
        for k in -9..=9 {
            let a = k as f64 * 0.17 + 0.01;
            let (g, d) = (JointGeometry::new(a, L, B), JointGeometry::with_dual_numbers(a, L, B));
            // the centre of the left diagonal bar, (l_r / 2) u
            let half_right = D2 { v: 0.5 * g.l_right.v, d1: 0.5 * g.l_right.d1, d2: 0.5 * g.l_right.d2 };
            let left_centre = g.along(&half_right);
            let sh = shape(Dual2_64::from_re(a).derivative(), L, B);
            let left_centre_dual = along_u(sh.l_right * 0.5, sh.sin_half, sh.cos_half);
            let pairs = [
                (g.h, d.h),
                (g.l_left, d.l_left),
                (g.l_right, d.l_right),
                (g.phi, d.phi),
                (g.psi, d.psi),
                (g.top.x, d.top.x),
                (g.top.y, d.top.y),
                (left_centre.x, left_centre_dual.x),
                (left_centre.y, left_centre_dual.y),
            ];
            for (x, y) in pairs {
                assert!((x.v - y.v).abs() < 1e-14 && (x.d1 - y.d1).abs() < 1e-13 && (x.d2 - y.d2).abs() < 1e-13, "{x:?} vs {y:?}");
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let eps = 1e-5;
        for k in -7..=7 {
            let a = k as f64 * 0.21 + 0.013;
            let g = JointGeometry::new(a, L, B);
            let gp = JointGeometry::new(a + eps, L, B);
            let gm = JointGeometry::new(a - eps, L, B);
            let pairs = [
                (g.h, gp.h, gm.h),
                (g.l_left, gp.l_left, gm.l_left),
                (g.l_right, gp.l_right, gm.l_right),
                (g.phi, gp.phi, gm.phi),
                (g.psi, gp.psi, gm.psi),
                (g.top.x, gp.top.x, gm.top.x),
                (g.top.y, gp.top.y, gm.top.y),
            ];
            for (f, fp, fm) in pairs {
                let d1 = (fp.v - fm.v) / (2.0 * eps);
                let d2 = (fp.d1 - fm.d1) / (2.0 * eps);
                assert!((d1 - f.d1).abs() <= 1e-7 * (1.0 + f.d1.abs()));
                assert!((d2 - f.d2).abs() <= 1e-7 * (1.0 + f.d2.abs()));
            }
        }
    }
}
