//! The friction laws, each written once: the joints' viscous friction
//! (seed 001 §2.2), in the dynamics, and the motors' dry friction (seed 003
//! Eq. 37), in the elastic-cable plant, the sensors' joint-angle estimator and
//! the joint-space CTC's compensation (seed 003 Eq. 66). Seed 003 §5 finds Eq. 37
//! "not efficient" at low velocities; the plant may instead take a Stribeck law
//! (a breakaway level above f_s at low speed, its peak at low speed) or the LuGre
//! model (Canudas de Wit et al. 1995: bristles of deflection z, so that friction has
//! a state), whose steady state at constant speed is the Stribeck law's curve.

use super::joint::JointGeometry;
use super::robot::Robot;

/// Motor dry friction f_s (2 / pi) atan(c_s theta_dot) (seed 003 Eq. 37), a
/// smooth sign of the motor rate theta_dot scaled by the static friction f_s.
#[inline]
pub fn dry_friction(f_s: f64, c_s: f64, theta_dot: f64) -> f64 {
    std::f64::consts::FRAC_2_PI * (c_s * theta_dot).atan() * f_s
}

/// Which law the motors' friction follows in the plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MotorFrictionModel {
    /// Seed 003 Eq. 37: f_s (2 / pi) atan(c_s theta_dot).
    #[default]
    Atan,
    /// Stribeck: g(v) tanh(v / v_eps) + f_visc v with the Stribeck level
    /// g(v) = f_s + (f_b - f_s) exp(-(v / v_s)^2) and the sign regularised over v_eps
    /// (`stribeck_regularisation`, well below v_s): for |v| >= 10 v_eps it is LuGre's
    /// steady state g(v) sign(v) + f_visc v (to a relative 1e-8), the force peaking near f_b
    /// at a few v_eps. Eq. 37's c_s is not used.
    Stribeck,
    /// LuGre: z' = v - sigma_0 |v| z / g(v), force sigma_0 z + sigma_1 z' + f_visc v (one state per motor).
    LuGre,
}

/// The motors' friction parameters beyond seed 003 Eq. 37, one value per cable (its motor).
#[derive(Clone, Debug, PartialEq)]
pub struct MotorFriction {
    /// Which law the motors' friction follows.
    pub model: MotorFrictionModel,
    /// Breakaway friction f_b at zero speed [N] (f_s, the Coulomb level, is `Robot::f_s`).
    pub f_breakaway: Vec<f64>,
    /// Stribeck speed v_s [rad/s at the motor].
    pub stribeck_velocity: f64,
    /// The Stribeck law's regularisation speed v_eps [rad/s at the motor]: its sign is
    /// tanh(v / v_eps); the slope g(0) / v_eps at rest acts as a viscous term on the motor.
    pub stribeck_regularisation: f64,
    /// Viscous friction f_visc [N s/rad].
    pub viscous: Vec<f64>,
    /// LuGre bristle stiffness sigma_0 [N/rad] and damping sigma_1 [N s/rad].
    pub sigma0: Vec<f64>,
    /// LuGre bristle damping sigma_1 [N s/rad].
    pub sigma1: Vec<f64>,
}

/// The Stribeck level g(v) = f_c + (f_b - f_c) exp(-(v / v_s)^2): the breakaway friction
/// f_b at rest falling to the Coulomb level f_c with speed.
#[inline]
pub fn stribeck_level(f_c: f64, f_b: f64, v_s: f64, v: f64) -> f64 {
    let x = v / v_s;
    f_c + (f_b - f_c) * (-x * x).exp()
}

/// The fraction of the Stribeck speed v_s that the Stribeck law's regularisation speed
/// v_eps takes by default (`friction.stribeck_regularisation`): v_eps = v_s / 100, two
/// decades below the speed over which g falls from f_b to f_s, so that the curve is
/// g(v) sign(v) + f_visc v (LuGre's steady state) from v_s / 10 on and its peak is f_b
/// to 0.1 % of (f_b - f_s). Its cost is the slope g(0) / v_eps = 100 f_b / v_s at rest,
/// a viscous term on the motor: a rigid-cable plant needs short steps (a simulation
/// refuses a step too long for it, [`MotorFriction::max_slope`]).
pub const STRIBECK_REGULARISATION_FRACTION: f64 = 0.01;

impl MotorFriction {
    /// The friction force of motor j at rate v [rad/s] and, for LuGre, bristle deflection z
    /// [rad], with z' (0 for the static laws); `f_s`, `c_s` those of Eq. 37.
    #[inline]
    pub fn force(&self, j: usize, f_s: f64, c_s: f64, v: f64, z: f64) -> (f64, f64) {
        match self.model {
            MotorFrictionModel::Atan => (dry_friction(f_s, c_s, v), 0.0),
            MotorFrictionModel::Stribeck => {
                let g = stribeck_level(f_s, self.f_breakaway[j], self.stribeck_velocity, v);
                (g * (v / self.stribeck_regularisation).tanh() + self.viscous[j] * v, 0.0)
            }
            MotorFrictionModel::LuGre => {
                let g = stribeck_level(f_s, self.f_breakaway[j], self.stribeck_velocity, v);
                let (s0, s1) = (self.sigma0[j], self.sigma1[j]);
                // z' = v - sigma_0 |v| z / g(v); the steady state sigma_0 z = g(v) sign(v)
                let z_dot = v - s0 * v.abs() * z / g;
                (s0 * z + s1 * z_dot + self.viscous[j] * v, z_dot)
            }
        }
    }

    /// The friction force of motor j along a motion sampled at times `t` with rates `v`
    /// [rad/s], the bristles at rest at t[0] (LuGre; the static laws need no history).
    /// Between samples v is held, which the bristle law integrates exactly:
    /// z -> z_ss + (z - z_ss) exp(-a h), a = sigma_0 |v| / g(v), z_ss = g(v) sign(v) / sigma_0.
    pub fn along(&self, j: usize, f_s: f64, c_s: f64, t: &[f64], v: &[f64], out: &mut [f64]) {
        let mut z = 0.0;
        for k in 0..v.len() {
            if k > 0 && self.model == MotorFrictionModel::LuGre && v[k - 1] != 0.0 {
                let g = stribeck_level(f_s, self.f_breakaway[j], self.stribeck_velocity, v[k - 1]);
                let a = self.sigma0[j] * v[k - 1].abs() / g;
                let steady = g * v[k - 1].signum() / self.sigma0[j];
                z = steady + (z - steady) * (-a * (t[k] - t[k - 1])).exp();
            }
            out[k] = self.force(j, f_s, c_s, v[k], z).0;
        }
    }

    /// An upper bound of the slope d f / d v of motor j's static law over all rates
    /// [N s/rad]: the viscous term it can put on the motor at rest, which an explicit
    /// plant step must resolve. Stribeck: the slope of g(v) tanh(v / v_eps) is
    /// g' tanh(v / v_eps) plus g sech^2(v / v_eps) / v_eps, with g <= max(f_s, f_b) and
    /// |g'| <= |f_b - f_s| sqrt(2 / e) / v_s. None for LuGre (a state, not a static law).
    pub fn max_slope(&self, j: usize, f_s: f64, c_s: f64) -> Option<f64> {
        match self.model {
            MotorFrictionModel::Atan => Some(std::f64::consts::FRAC_2_PI * c_s * f_s.abs()),
            MotorFrictionModel::Stribeck => {
                let f_b = self.f_breakaway[j];
                let level = f_s.max(f_b) / self.stribeck_regularisation;
                let fall = (f_b - f_s).abs() * (2.0 / std::f64::consts::E).sqrt() / self.stribeck_velocity;
                Some(level + fall + self.viscous[j])
            }
            MotorFrictionModel::LuGre => None,
        }
    }

    /// Bristle states of the plant: one per motor with LuGre, none otherwise.
    pub fn states(&self, n_cables: usize) -> usize {
        if self.model == MotorFrictionModel::LuGre {
            n_cables
        } else {
            0
        }
    }
}

impl Robot {
    /// The viscous friction torque per unit joint rate, f_v (2 phi'^2 + 2 psi'^2):
    /// the four pivots of the joint (seed 001 §2.2).
    #[inline(always)]
    pub(crate) fn viscous_friction_coefficient(&self, geo: &JointGeometry) -> f64 {
        self.f_v * (2.0 * geo.phi.d1.powi(2) + 2.0 * geo.psi.d1.powi(2))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law(model: MotorFrictionModel, f_b: f64, visc: f64) -> MotorFriction {
        MotorFriction {
            model,
            f_breakaway: vec![f_b],
            stribeck_velocity: 0.5,
            stribeck_regularisation: 0.005,
            viscous: vec![visc],
            sigma0: vec![2000.0],
            sigma1: vec![3.0],
        }
    }

    #[test]
    fn stribeck_is_lugres_steady_state_away_from_its_regularisation() {
        // v_eps = 0.005 (v_s / 100, the default): at |v| >= 10 v_eps g(v) tanh(v / v_eps) + f_visc v is
        // g(v) sign(v) + f_visc v to 1 - tanh(10) = 4e-9 of g
        let p = law(MotorFrictionModel::Stribeck, 20.0, 0.3);
        for v in [-30.0, -2.0, -0.05, 0.05, 0.7, 3.0, 12.0] {
            let steady = stribeck_level(15.0, 20.0, 0.5, v) * v.signum() + 0.3 * v;
            assert!((p.force(0, 15.0, 0.5, v, 0.0).0 - steady).abs() < 1e-8 * 20.0, "v = {v}");
        }
        // odd, zero at rest, and Eq. 37's c_s plays no part
        assert_eq!(p.force(0, 15.0, 0.5, 0.0, 0.0).0, 0.0);
        assert_eq!(p.force(0, 15.0, 0.5, -0.01, 0.0).0, -p.force(0, 15.0, 7.0, 0.01, 0.0).0);
        // the breakaway peak: within 1 % of (f_b - f_s) of f_b, at a few v_eps, below v_s / 10
        let (mut peak, mut at) = (0.0, 0.0);
        for k in 0..20_000 {
            let v = 1e-5 * f64::from(k);
            let f = p.force(0, 15.0, 0.5, v, 0.0).0;
            if f > peak {
                (peak, at) = (f, v);
            }
        }
        assert!(peak > 20.0 - 0.01 * 5.0 && peak < 20.0 && at > 0.005 && at < 0.05, "peak {peak} N at {at} rad/s");
        // without a peak (f_b = f_s, no viscous term) it is a regularised Coulomb law f_s tanh(v / v_eps)
        let c = law(MotorFrictionModel::Stribeck, 15.0, 0.0);
        assert_eq!(c.force(0, 15.0, 0.5, 0.01, 0.0).0, 15.0 * (0.01f64 / 0.005).tanh());
    }

    #[test]
    fn the_steepest_slope_bounds_every_static_laws_slope() {
        for (model, f_b) in [(MotorFrictionModel::Atan, 15.0), (MotorFrictionModel::Stribeck, 20.0), (MotorFrictionModel::Stribeck, 9.0)] {
            let p = law(model, f_b, 0.3);
            let bound = p.max_slope(0, 15.0, 0.5).unwrap();
            let mut steepest = 0.0f64;
            for k in -40_000..40_000 {
                let v = 2e-5 * f64::from(k);
                let h = 1e-8;
                let slope = (p.force(0, 15.0, 0.5, v + h, 0.0).0 - p.force(0, 15.0, 0.5, v - h, 0.0).0) / (2.0 * h);
                steepest = steepest.max(slope.abs());
            }
            // tight unless f_b < f_s (the bound takes the larger level at rest)
            let tight = if f_b >= 15.0 { 0.9 } else { 0.5 };
            assert!(steepest <= bound && steepest > tight * bound, "{model:?}, f_b = {f_b}: {steepest} vs {bound}");
        }
        assert_eq!(law(MotorFrictionModel::LuGre, 20.0, 0.3).max_slope(0, 15.0, 0.5), None);
    }

    #[test]
    fn lugre_settles_on_the_stribeck_curve_at_constant_speed() {
        // at constant v the bristles settle at sigma_0 z = g(v) sign(v): the force is g(v) sign(v) + f_visc v
        let l = law(MotorFrictionModel::LuGre, 20.0, 0.3);
        for v in [-2.0, -0.3, 0.1, 0.8, 4.0] {
            let mut z = 0.0;
            for _ in 0..200_000 {
                let (_, z_dot) = l.force(0, 15.0, 0.5, v, z);
                z += 1e-5 * z_dot;
            }
            let (force, z_dot) = l.force(0, 15.0, 0.5, v, z);
            let expected = stribeck_level(15.0, 20.0, 0.5, v) * v.signum() + 0.3 * v;
            assert!(z_dot.abs() < 1e-9 && (force - expected).abs() < 1e-6, "v = {v}: {force} vs {expected}");
        }
        // at rest the bristles act as a spring of stiffness sigma_0: no sliding below the breakaway force
        let (force, z_dot) = l.force(0, 15.0, 0.5, 0.0, 0.004);
        assert_eq!((force, z_dot), (2000.0 * 0.004, 0.0));
    }
}
