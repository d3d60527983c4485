//! The friction laws, each written once: the joints' viscous friction
//! (seed 001 §2.2), in the dynamics, and the motors' dry friction (seed 003
//! Eq. 37), in the elastic-cable plant, the sensors' joint-angle estimator and
//! the joint-space CTC's compensation (seed 003 Eq. 66).

use super::joint::JointGeometry;
use super::robot::Robot;

/// Motor dry friction f_s (2 / pi) atan(c_s theta_dot) (seed 003 Eq. 37), a
/// smooth sign of the motor rate theta_dot scaled by the static friction f_s.
#[inline]
pub fn dry_friction(f_s: f64, c_s: f64, theta_dot: f64) -> f64 {
    std::f64::consts::FRAC_2_PI * (c_s * theta_dot).atan() * f_s
}

impl Robot {
    /// The viscous friction torque per unit joint rate, f_v (2 phi'^2 + 2 psi'^2):
    /// the four pivots of the joint (seed 001 §2.2).
    #[inline(always)]
    pub(crate) fn viscous_friction_coefficient(&self, geo: &JointGeometry) -> f64 {
        self.f_v * (2.0 * geo.phi.d1.powi(2) + 2.0 * geo.psi.d1.powi(2))
    }
}
