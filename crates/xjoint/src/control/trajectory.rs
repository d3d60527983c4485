//! Point-to-point trajectories in joint or task space: cycloidal and quintic
//! profiles chained with pauses (seed 001 §5.2, seed 003 §5.2 and §7), and sampled
//! motions (a planner's output: the strike, a time-optimal path) followed through their
//! samples of position, velocity and acceleration by quintic Hermite interpolation.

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

/// What a piece does between its start and its end.
#[derive(Clone, Debug, PartialEq)]
enum Motion {
    /// Holds the end point.
    Pause,
    /// From start to end along a time law.
    Profile(Profile),
    /// Through samples (times from the piece's start), interpolated.
    Samples(Samples),
}

/// A sampled motion: times from 0 (strictly increasing) and, per time, q, q_dot and q_ddot
/// (row-major, `dim` per row).
#[derive(Clone, Debug, PartialEq)]
struct Samples {
    t: Vec<f64>,
    q: Vec<f64>,
    q_dot: Vec<f64>,
    q_ddot: Vec<f64>,
}

impl Samples {
    /// The quintic Hermite interpolant between the two samples around `t` (the unique
    /// quintic with the samples' q, q_dot and q_ddot at both ends: exact for motions that are
    /// quintic polynomials between samples, continuous to the acceleration everywhere).
    fn eval_into(&self, t: f64, q: &mut [f64], q_dot: &mut [f64], q_ddot: &mut [f64]) {
        let n = q.len();
        let last = self.t.len() - 1;
        let i = match self.t.binary_search_by(|s| s.total_cmp(&t)) {
            Ok(i) => i.min(last - 1),
            Err(0) => 0,
            Err(i) => (i - 1).min(last - 1),
        };
        let h = self.t[i + 1] - self.t[i];
        let s = ((t - self.t[i]) / h).clamp(0.0, 1.0);
        let (s2, s3) = (s * s, s * s * s);
        let (s4, s5) = (s3 * s, s3 * s2);
        // basis of p0, h v0, h^2 a0, h^2 a1, h v1, p1 and their first two derivatives in s
        let basis = [
            [1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5, -30.0 * s2 + 60.0 * s3 - 30.0 * s4, -60.0 * s + 180.0 * s2 - 120.0 * s3],
            [s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5, 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4, -36.0 * s + 96.0 * s2 - 60.0 * s3],
            [0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5, s - 4.5 * s2 + 6.0 * s3 - 2.5 * s4, 1.0 - 9.0 * s + 18.0 * s2 - 10.0 * s3],
            [0.5 * s3 - s4 + 0.5 * s5, 1.5 * s2 - 4.0 * s3 + 2.5 * s4, 3.0 * s - 12.0 * s2 + 10.0 * s3],
            [-4.0 * s3 + 7.0 * s4 - 3.0 * s5, -12.0 * s2 + 28.0 * s3 - 15.0 * s4, -24.0 * s + 84.0 * s2 - 60.0 * s3],
            [10.0 * s3 - 15.0 * s4 + 6.0 * s5, 30.0 * s2 - 60.0 * s3 + 30.0 * s4, 60.0 * s - 180.0 * s2 + 120.0 * s3],
        ];
        let (a, b) = (i * n, (i + 1) * n);
        for k in 0..n {
            let values = [
                self.q[a + k],
                h * self.q_dot[a + k],
                h * h * self.q_ddot[a + k],
                h * h * self.q_ddot[b + k],
                h * self.q_dot[b + k],
                self.q[b + k],
            ];
            let mut d = [0.0; 3];
            for (w, v) in basis.iter().zip(values) {
                for (dj, wj) in d.iter_mut().zip(w) {
                    *dj += wj * v;
                }
            }
            q[k] = d[0];
            q_dot[k] = d[1] / h;
            q_ddot[k] = d[2] / (h * h);
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
struct Piece {
    t0: f64,
    duration: f64,
    start: Vec<f64>,
    end: Vec<f64>,
    motion: Motion,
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

    fn push(&mut self, end: Vec<f64>, duration: f64, motion: Motion) -> Result<&mut Self> {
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
        self.pieces.push(Piece { t0, duration, start, end, motion });
        Ok(self)
    }

    /// Adds a motion to `target` in `duration` seconds.
    pub fn move_to(&mut self, target: &[f64], duration: f64, profile: Profile) -> Result<&mut Self> {
        check_vector("trajectory target", target, self.dim())?;
        self.push(target.to_vec(), duration, Motion::Profile(profile))
    }

    /// Adds a pause of `duration` seconds at the current point.
    pub fn pause(&mut self, duration: f64) -> Result<&mut Self> {
        let here = self.last().to_vec();
        self.push(here, duration, Motion::Pause)
    }

    /// Adds a sampled motion: at the times `t` [s] from the end of the trajectory so far
    /// (`t[0]` = 0, strictly increasing, at least two), the positions `q`, velocities `q_dot`
    /// and accelerations `q_ddot` (row-major, one row of `dim` per time), followed between
    /// the samples by quintic Hermite interpolation (q, q_dot and q_ddot continuous); the
    /// first row of `q` must be where the trajectory is (the motion starts there), and after
    /// the last time the trajectory holds the last row's position at rest.
    pub fn follow_samples(&mut self, t: &[f64], q: &[f64], q_dot: &[f64], q_ddot: &[f64]) -> Result<&mut Self> {
        let n = self.dim();
        if t.len() < 2 {
            return Err(Error::input("samples.t", format!("needs at least two times, got {}", t.len())));
        }
        check_vector("samples.t", t, t.len())?;
        if t[0] != 0.0 {
            return Err(Error::input("samples.t", format!("must start at 0 (times from the end of the trajectory so far), got {}", t[0])));
        }
        if let Some(k) = (1..t.len()).find(|&k| !(t[k] > t[k - 1])) {
            return Err(Error::input("samples.t", format!("must increase strictly: t[{k}] = {} after t[{}] = {}", t[k], k - 1, t[k - 1])));
        }
        for (name, v) in [("samples.q", q), ("samples.q_dot", q_dot), ("samples.q_ddot", q_ddot)] {
            check_vector(name, v, t.len() * n)?;
        }
        let here = self.last();
        let scale = here.iter().map(|x| x.abs()).fold(1.0, f64::max);
        if let Some(k) = (0..n).find(|&k| (q[k] - here[k]).abs() > 1e-9 * scale) {
            return Err(Error::input(
                "samples.q",
                format!("the first row must be where the trajectory is: coordinate {k} is {} where the trajectory is at {}", q[k], here[k]),
            ));
        }
        let samples = Samples { t: t.to_vec(), q: q.to_vec(), q_dot: q_dot.to_vec(), q_ddot: q_ddot.to_vec() };
        let end = q[(t.len() - 1) * n..].to_vec();
        self.push(end, t[t.len() - 1], Motion::Samples(samples))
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
        match &piece.motion {
            Motion::Pause => q.copy_from_slice(&piece.end),
            // a sampled motion reaches its last sample with that sample's rates (then rests)
            Motion::Samples(samples) if t - piece.t0 <= piece.duration => samples.eval_into(t - piece.t0, q, q_dot, q_ddot),
            Motion::Profile(profile) if tau < 1.0 => {
                let (s, ds, dds) = profile.eval(tau);
                for k in 0..q.len() {
                    let delta = piece.end[k] - piece.start[k];
                    q[k] = piece.start[k] + delta * s;
                    q_dot[k] = delta * ds / piece.duration;
                    q_ddot[k] = delta * dds / (piece.duration * piece.duration);
                }
            }
            Motion::Profile(_) | Motion::Samples(_) => q.copy_from_slice(&piece.end),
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

    #[test]
    fn samples_of_a_quintic_are_followed_exactly_and_between_them_continuously() {
        // an independent motion: a quintic polynomial per coordinate; its quintic Hermite
        // interpolant through any samples is the polynomial itself
        let c = [[0.3, -0.2, 0.5, 0.7, -0.4, 0.25], [-0.1, 0.4, -0.3, 0.2, 0.6, -0.5]];
        let poly = |k: usize, t: f64| {
            let p: f64 = (0..6).map(|j| c[k][j] * t.powi(j as i32)).sum();
            let v: f64 = (1..6).map(|j| j as f64 * c[k][j] * t.powi(j as i32 - 1)).sum();
            let a: f64 = (2..6).map(|j| (j * (j - 1)) as f64 * c[k][j] * t.powi(j as i32 - 2)).sum();
            (p, v, a)
        };
        let times = [0.0, 0.13, 0.2, 0.55, 0.61, 1.0];
        let (mut q, mut v, mut a) = (vec![], vec![], vec![]);
        for &t in &times {
            for k in 0..2 {
                let (p, dp, ddp) = poly(k, t);
                q.push(p);
                v.push(dp);
                a.push(ddp);
            }
        }
        let mut tr = Trajectory::new(&[0.3, -0.1]).unwrap();
        tr.pause(0.5).unwrap().follow_samples(&times, &q, &v, &a).unwrap();
        assert_eq!(tr.duration(), 1.5);
        let (mut qq, mut vv, mut aa) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        for i in 0..=200 {
            let t = i as f64 / 200.0;
            tr.eval_into(0.5 + t, &mut qq, &mut vv, &mut aa);
            for k in 0..2 {
                let (p, dp, ddp) = poly(k, t);
                assert!((qq[k] - p).abs() < 1e-12 && (vv[k] - dp).abs() < 1e-11 && (aa[k] - ddp).abs() < 1e-9, "t {t} k {k}");
            }
        }
        // held at the last sample, at rest, after the motion
        tr.eval_into(1.5 + 1e-9, &mut qq, &mut vv, &mut aa);
        assert_eq!((qq.to_vec(), vv, aa), (q[10..].to_vec(), [0.0; 2], [0.0; 2]));
    }

    #[test]
    fn bad_samples_are_refused_by_name() {
        let mut tr = Trajectory::new(&[0.0]).unwrap();
        let err = |tr: &mut Trajectory, t: &[f64], q: &[f64]| {
            let z = vec![0.0; q.len()];
            tr.follow_samples(t, q, &z, &z).unwrap_err().to_string()
        };
        assert!(err(&mut tr, &[0.0], &[0.0]).contains("at least two"));
        assert!(err(&mut tr, &[0.1, 0.2], &[0.0, 1.0]).contains("must start at 0"));
        assert!(err(&mut tr, &[0.0, 0.2, 0.2], &[0.0, 1.0, 1.0]).contains("increase strictly"));
        assert!(err(&mut tr, &[0.0, f64::NAN], &[0.0, 1.0]).contains("samples.t"));
        assert!(err(&mut tr, &[0.0, 0.2], &[0.0]).contains("samples.q"));
        assert!(err(&mut tr, &[0.0, 0.2], &[0.5, 1.0]).contains("first row"));
        assert!(err(&mut tr, &[0.0, 0.2], &[0.0, f64::INFINITY]).contains("samples.q"));
    }
}
