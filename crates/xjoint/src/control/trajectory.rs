//! Point-to-point trajectories in joint or task space: cycloidal and quintic
//! profiles chained with pauses (seed 001 §5.2, seed 003 §5.2 and §7).

use crate::error::{check_vector, Error, Result};

/// Time law of one motion, s(tau) from 0 to 1 with zero velocity at both ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    /// s = tau - sin(2 pi tau) / (2 pi): zero velocity and acceleration at both ends.
    Cycloidal,
    /// s = 10 tau^3 - 15 tau^4 + 6 tau^5: zero velocity and acceleration at both ends.
    Quintic,
}

impl Profile {
    /// (s, ds/dtau, d2s/dtau2) at tau in [0, 1].
    pub fn eval(self, tau: f64) -> (f64, f64, f64) {
        use std::f64::consts::PI;
        match self {
            Profile::Cycloidal => {
                (tau - (2.0 * PI * tau).sin() / (2.0 * PI), 1.0 - (2.0 * PI * tau).cos(), 2.0 * PI * (2.0 * PI * tau).sin())
            }
            Profile::Quintic => {
                let (t2, t3) = (tau * tau, tau * tau * tau);
                (10.0 * t3 - 15.0 * t2 * t2 + 6.0 * t2 * t3, 30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2, 60.0 * tau - 180.0 * t2 + 120.0 * t3)
            }
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
struct Piece {
    t0: f64,
    duration: f64,
    start: Vec<f64>,
    end: Vec<f64>,
    profile: Option<Profile>,
}

/// A chain of point-to-point motions and pauses.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    start: Vec<f64>,
    pieces: Vec<Piece>,
}

impl Trajectory {
    /// A trajectory that starts (and, until a motion is added, stays) at `start`.
    pub fn new(start: &[f64]) -> Result<Self> {
        if start.is_empty() {
            return Err(Error::input("trajectory start", "needs at least one coordinate"));
        }
        check_vector("trajectory start", start, start.len())?;
        Ok(Trajectory { start: start.to_vec(), pieces: Vec::new() })
    }

    fn last(&self) -> &[f64] {
        self.pieces.last().map_or(&self.start, |p| &p.end)
    }

    /// Total duration [s].
    pub fn duration(&self) -> f64 {
        self.pieces.last().map_or(0.0, |p| p.t0 + p.duration)
    }

    /// Number of coordinates.
    pub fn dim(&self) -> usize {
        self.start.len()
    }

    fn push(&mut self, end: Vec<f64>, duration: f64, profile: Option<Profile>) -> Result<&mut Self> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(Error::input("duration", format!("must be > 0, got {duration}")));
        }
        let t0 = self.duration();
        if !(t0 + duration > t0 && (t0 + duration).is_finite()) {
            return Err(Error::input("duration", format!("{duration} s does not lengthen a trajectory of {t0} s")));
        }
        let start = self.last().to_vec();
        // the rates scale as delta / T and delta / T^2 (times 2 pi at most): they must stay finite
        let largest = start.iter().zip(&end).map(|(a, b)| (b - a).abs()).fold(0.0, f64::max);
        if !(1.0 / (duration * duration)).is_finite() || !(largest * 2.0 * std::f64::consts::PI / (duration * duration)).is_finite() {
            return Err(Error::input("duration", format!("{duration} s is too short for the motion: its accelerations overflow")));
        }
        self.pieces.push(Piece { t0, duration, start, end, profile });
        Ok(self)
    }

    /// Adds a motion to `target` in `duration` seconds.
    pub fn move_to(&mut self, target: &[f64], duration: f64, profile: Profile) -> Result<&mut Self> {
        check_vector("trajectory target", target, self.dim())?;
        self.push(target.to_vec(), duration, Some(profile))
    }

    /// Adds a pause of `duration` seconds at the current point.
    pub fn pause(&mut self, duration: f64) -> Result<&mut Self> {
        let here = self.last().to_vec();
        self.push(here, duration, None)
    }

    /// Position, velocity and acceleration at time t (held constant outside [0, duration]).
    pub fn eval_into(&self, t: f64, q: &mut [f64], q_dot: &mut [f64], q_ddot: &mut [f64]) {
        q_dot.fill(0.0);
        q_ddot.fill(0.0);
        // the piece containing t (binary search over start times)
        let idx = match self.pieces.binary_search_by(|p| p.t0.total_cmp(&t)) {
            Ok(i) => Some(i),
            Err(0) => None,
            Err(i) => Some(i - 1),
        };
        let Some(piece) = idx.map(|i| &self.pieces[i]) else {
            q.copy_from_slice(&self.start);
            return;
        };
        let tau = ((t - piece.t0) / piece.duration).clamp(0.0, 1.0);
        match piece.profile {
            None => q.copy_from_slice(&piece.end),
            Some(profile) if tau < 1.0 => {
                let (s, ds, dds) = profile.eval(tau);
                for k in 0..q.len() {
                    let delta = piece.end[k] - piece.start[k];
                    q[k] = piece.start[k] + delta * s;
                    q_dot[k] = delta * ds / piece.duration;
                    q_ddot[k] = delta * dds / (piece.duration * piece.duration);
                }
            }
            Some(_) => q.copy_from_slice(&piece.end),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles_start_and_stop_at_rest_and_derivatives_match() {
        for p in [Profile::Cycloidal, Profile::Quintic] {
            assert_eq!(p.eval(0.0), (0.0, 0.0, 0.0));
            let (s, ds, dds) = p.eval(1.0);
            assert!((s - 1.0).abs() < 1e-15 && ds.abs() < 1e-12 && dds.abs() < 1e-12);
            let h = 1e-6;
            for k in 1..10 {
                let t = k as f64 / 10.0;
                let d1 = (p.eval(t + h).0 - p.eval(t - h).0) / (2.0 * h);
                let d2 = (p.eval(t + h).1 - p.eval(t - h).1) / (2.0 * h);
                assert!((d1 - p.eval(t).1).abs() < 1e-8 && (d2 - p.eval(t).2).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn chained_motions_and_pauses() {
        let mut tr = Trajectory::new(&[0.0, 0.0]).unwrap();
        tr.move_to(&[1.0, -1.0], 2.0, Profile::Cycloidal).unwrap().pause(0.5).unwrap().move_to(&[0.0, 0.0], 1.0, Profile::Quintic).unwrap();
        assert_eq!(tr.duration(), 3.5);
        let (mut q, mut v, mut a) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        tr.eval_into(1.0, &mut q, &mut v, &mut a);
        assert!((q[0] - 0.5).abs() < 1e-12 && (q[1] + 0.5).abs() < 1e-12 && v[0] > 0.0);
        tr.eval_into(2.2, &mut q, &mut v, &mut a);
        assert_eq!((q, v, a), ([1.0, -1.0], [0.0; 2], [0.0; 2]));
        tr.eval_into(10.0, &mut q, &mut v, &mut a);
        assert_eq!(q, [0.0, 0.0]);
        tr.eval_into(-1.0, &mut q, &mut v, &mut a);
        assert_eq!(q, [0.0, 0.0]);
        assert!(tr.move_to(&[1.0], 1.0, Profile::Quintic).is_err());
        assert!(tr.pause(0.0).is_err());
    }

    #[test]
    fn durations_whose_rates_overflow_are_refused() {
        // found by the fuzz suite: 6.7e-293 s gave NaN accelerations (0 / T^2 with T^2 = 0)
        let mut tr = Trajectory::new(&[0.0, 0.0]).unwrap();
        let e = tr.move_to(&[0.0, 0.0], 6.7e-293, Profile::Cycloidal).unwrap_err().to_string();
        assert!(e.contains("duration") && e.contains("overflow"), "{e}");
        assert!(tr.move_to(&[1e300, 0.0], 1e-10, Profile::Quintic).is_err());
        tr.move_to(&[1.0, 0.0], 1e300, Profile::Quintic).unwrap();
        assert!(tr.pause(1.0).is_err(), "1 s does not lengthen a trajectory of 1e300 s");
        let (mut q, mut v, mut a) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        tr.eval_into(5e299, &mut q, &mut v, &mut a);
        assert!(q.iter().chain(&v).chain(&a).all(|x| x.is_finite()));
    }
}
