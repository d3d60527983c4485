//! The friction laws, each written once: the joints' viscous friction
//! (seed 001 §2.2), in the dynamics, and the motors' dry friction (seed 003
//! Eq. 37), in the elastic-cable plant, the sensors' joint-angle estimator and
//! the joint-space CTC's compensation (seed 003 Eq. 66). Seed 003 §5 finds Eq. 37
//! "not efficient" at low velocities; the plant may instead take a Stribeck law
//! (a breakaway level above f_s at low speed) or the LuGre model (Canudas de Wit
//! et al. 1995: bristles of deflection z, so that friction has a state).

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
    /// g(v) (2 / pi) atan(c_s v) + f_visc v with the Stribeck level g(v) = f_s + (f_b - f_s) exp(-(v / v_s)^2).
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

impl MotorFriction {
    /// The friction force of motor j at rate v [rad/s] and, for LuGre, bristle deflection z
    /// [rad], with z' (0 for the static laws); `f_s`, `c_s` those of Eq. 37.
    #[inline]
    pub fn force(&self, j: usize, f_s: f64, c_s: f64, v: f64, z: f64) -> (f64, f64) {
        match self.model {
            MotorFrictionModel::Atan => (dry_friction(f_s, c_s, v), 0.0),
            MotorFrictionModel::Stribeck => {
                let g = stribeck_level(f_s, self.f_breakaway[j], self.stribeck_velocity, v);
                (dry_friction(g, c_s, v) + self.viscous[j] * v, 0.0)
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
            viscous: vec![visc],
            sigma0: vec![2000.0],
            sigma1: vec![3.0],
        }
    }

    #[test]
    fn stribeck_without_a_breakaway_peak_is_seed_003_eq_37() {
        let s = law(MotorFrictionModel::Stribeck, 15.0, 0.0);
        for v in [-3.0, -0.2, 0.0, 1e-3, 0.7, 12.0] {
            assert_eq!(s.force(0, 15.0, 0.5, v, 0.0).0, dry_friction(15.0, 0.5, v));
        }
        // with a peak: f_b at low speed, f_s at high speed, the viscous term added
        let p = law(MotorFrictionModel::Stribeck, 20.0, 0.3);
        let sign = |v: f64| std::f64::consts::FRAC_2_PI * (0.5 * v).atan();
        assert!((p.force(0, 15.0, 0.5, 1e-4, 0.0).0 - (20.0 * sign(1e-4) + 0.3e-4)).abs() < 1e-9);
        assert!((p.force(0, 15.0, 0.5, 10.0, 0.0).0 - (15.0 * sign(10.0) + 3.0)).abs() < 1e-9);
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
