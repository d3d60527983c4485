//! Sensors in the loop: joint encoders with a resolution (seed 000 §V-A,
//! seed 001 Eq. 38), velocity by numerical differentiation and a third-order
//! Butterworth low-pass (30 Hz in seed 000 §V-A), the same filter on a noisy
//! force sensor, motor encoders and the estimation of the joint angles from
//! them (seed 003 Eq. 35, elongation predicted by Eq. 58; `estimator.rs`). Noise comes from a
//! seeded generator, so runs repeat. Nothing here allocates after `new`.

use crate::error::{Error, Result};
use crate::model::robot::Robot;
use crate::model::Data;
use crate::sim::estimator::MotorEncoderEstimate;
use crate::sim::plant::ElasticCables;

/// Coefficients of one second-order section (a0 = 1), direct form II transposed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Biquad {
    /// Numerator coefficients b0, b1, b2.
    pub b: [f64; 3],
    /// Denominator coefficients a0 = 1, a1, a2.
    pub a: [f64; 3],
}

/// Third-order Butterworth low-pass as a cascade of a second-order and a
/// first-order section (bilinear transform with pre-warping, as
/// `scipy.signal.butter(3, cutoff, fs=...)`), over several channels.
#[derive(Clone, Debug, PartialEq)]
pub struct Butterworth3 {
    /// The second-order section, then the first-order one (b2 = a2 = 0).
    pub sections: [Biquad; 2],
    /// Per channel, per section, the two delay states.
    state: Vec<[[f64; 2]; 2]>,
}

impl Butterworth3 {
    /// The filter of cutoff `cutoff_hz` [Hz] at `sample_rate_hz` [Hz] over `channels` channels, states zero;
    /// errors unless the cutoff is in (0, sample_rate_hz / 2).
    pub fn new(cutoff_hz: f64, sample_rate_hz: f64, channels: usize) -> Result<Self> {
        if !(cutoff_hz > 0.0 && cutoff_hz.is_finite() && sample_rate_hz.is_finite() && cutoff_hz < sample_rate_hz / 2.0) {
            return Err(Error::input(
                "sensors.filter_hz",
                format!("cutoff must be in (0, {} Hz) (half the sampling rate), got {cutoff_hz}", sample_rate_hz / 2.0),
            ));
        }
        let k = (std::f64::consts::PI * cutoff_hz / sample_rate_hz).tan();
        // analog prototype 1 / ((s^2 + s + 1)(s + 1)), s -> (1/k)(z - 1)/(z + 1)
        let norm = 1.0 / (1.0 + k + k * k);
        let b0 = k * k * norm;
        let second = Biquad { b: [b0, 2.0 * b0, b0], a: [1.0, 2.0 * (k * k - 1.0) * norm, (1.0 - k + k * k) * norm] };
        let g = k / (1.0 + k);
        let first = Biquad { b: [g, g, 0.0], a: [1.0, (k - 1.0) / (k + 1.0), 0.0] };
        Ok(Butterworth3 { sections: [second, first], state: vec![[[0.0; 2]; 2]; channels] })
    }

    /// Sets every channel at steady state on `value` (unit DC gain).
    pub fn reset_to(&mut self, value: &[f64]) {
        for (st, &u) in self.state.iter_mut().zip(value) {
            for (s, sec) in st.iter_mut().zip(&self.sections) {
                // y = u at steady state: z2 = b2 u - a2 u, z1 = b1 u - a1 u + z2
                s[1] = (sec.b[2] - sec.a[2]) * u;
                s[0] = (sec.b[1] - sec.a[1]) * u + s[1];
            }
        }
    }

    /// Filters one sample of channel `c`.
    #[inline]
    pub fn filter(&mut self, c: usize, u: f64) -> f64 {
        let mut x = u;
        for (s, sec) in self.state[c].iter_mut().zip(&self.sections) {
            let y = sec.b[0] * x + s[0];
            s[0] = sec.b[1] * x - sec.a[1] * y + s[1];
            s[1] = sec.b[2] * x - sec.a[2] * y;
            x = y;
        }
        x
    }
}

/// A small seeded generator (splitmix64) with Gaussian samples (Box-Muller).
#[derive(Clone, Debug, PartialEq)]
pub struct Noise {
    state: u64,
    spare: Option<f64>,
}

impl Noise {
    /// A generator seeded with `seed` (equal seeds give equal sequences).
    pub fn new(seed: u64) -> Self {
        Noise { state: seed, spare: None }
    }
    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    /// Standard normal.
    pub fn gaussian(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// How the controller gets the joint angles.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum JointSource {
    /// The true angles (ideal sensors).
    #[default]
    Exact,
    /// Encoders on the diagonal bars (seed 000 §V-A, seed 001 Eq. 38:
    /// left bar on joints 1, 3, ..., right bar on 2, 4, ...), quantised.
    JointEncoders,
    /// Motor encoders and seed 003 Eq. 35; `elastic` predicts the cable
    /// elongation with Eq. 58 (test 3), else x_c = 0 (tests 1, 2).
    /// `stiffness_at_tension`: Eq. 58 with the stiffness k + lambda t_c at the
    /// cable tension t_c = f - friction, as in Eq. 54, where the paper prints
    /// k + lambda f (not in the paper; closer to the plant when the friction is
    /// not small against k / lambda).
    MotorEncoders {
        /// The cable parameters of Eq. 58; `None`: x_c = 0.
        elastic: Option<ElasticCables>,
        /// Eq. 58 with the stiffness at the cable tension t_c (see above).
        stiffness_at_tension: bool,
    },
}

/// Sensor settings. The default is ideal: exact angles, velocities and force.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SensorOptions {
    /// Where the controller's joint angles come from.
    pub joints: JointSource,
    /// Joint encoder resolution [rad] (Heidenhain ECI 1119: 2 pi / 2^19).
    pub joint_resolution: f64,
    /// Motor encoder resolution [rad at the motor shaft].
    pub motor_resolution: f64,
    /// Velocity by backward difference of the measured angle then this low-pass
    /// (None: the true velocity, or for motor encoders the raw difference).
    pub velocity_filter_hz: Option<f64>,
    /// Standard deviation of the force sensor noise [N].
    pub force_noise: f64,
    /// Low-pass on the measured force (None: unfiltered).
    pub force_filter_hz: Option<f64>,
    /// Seed of the force-noise generator.
    pub seed: u64,
}

/// v rounded to the nearest multiple of `step` (an encoder's resolution; 0: exact).
pub(crate) fn quantise(v: f64, step: f64) -> f64 {
    if step > 0.0 {
        (v / step).round() * step
    } else {
        v
    }
}

/// The state of the sensors during a run.
#[derive(Clone, Debug)]
pub struct Sensors {
    options: SensorOptions,
    n: usize,
    nc: usize,
    period: f64,
    noise: Noise,
    velocity_filter: Option<Butterworth3>,
    force_filter: Option<Butterworth3>,
    started: bool,
    /// Measured (estimated) joint angles and velocities.
    pub alpha: Vec<f64>,
    /// Measured (estimated) joint velocities [rad/s].
    pub alpha_dot: Vec<f64>,
    previous: Vec<f64>,
    /// Measured force [f_x, f_y].
    pub force: [f64; 2],
    /// The force filter has had its first sample.
    force_started: bool,
    /// Motor encoder readings [rad] (the estimator's elongations, Eq. 58, are its own).
    pub theta: Vec<f64>,
    theta_prev: Vec<f64>,
    d_theta: Vec<f64>,
    /// Motor-encoder estimation (seed 003 Eqs. 35 and 58), when the joints come from the motors.
    motor: Option<MotorEncoderEstimate>,
}

impl Sensors {
    /// Sensors sampling every `period` [s] (finite, > 0), estimating with `robot`'s model; errors on a negative or
    /// non-finite resolution or noise, a filter cutoff outside (0, half the sampling rate), or motor
    /// encoders on a robot with fewer cables than joints or with cable parameters Eq. 58 rejects.
    pub fn new(robot: &Robot, options: SensorOptions, period: f64) -> Result<Self> {
        Self::with_force_channels(robot, options, period, 2)
    }

    /// [`Sensors::new`] with a force sensor of `channels` components (2 in the plane, [f_x, f_y];
    /// 3 for the spatial robots' 3D sensor), which [`Sensors::measure_force`] reads.
    pub fn with_force_channels(robot: &Robot, options: SensorOptions, period: f64, channels: usize) -> Result<Self> {
        let (n, nc) = (robot.n_joints(), robot.n_cables());
        for (name, v) in [
            ("sensors.joint_resolution", options.joint_resolution),
            ("sensors.motor_resolution", options.motor_resolution),
            ("sensors.force_noise", options.force_noise),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(Error::input(name, format!("must be finite and >= 0, got {v}")));
            }
        }
        let motor = match &options.joints {
            JointSource::MotorEncoders { elastic, stiffness_at_tension } => {
                Some(MotorEncoderEstimate::new(robot, elastic.as_ref(), *stiffness_at_tension)?)
            }
            _ => None,
        };
        if !(period > 0.0 && period.is_finite()) {
            return Err(Error::input("period", format!("must be finite and > 0, got {period}")));
        }
        let rate = 1.0 / period;
        let make = |fc: Option<f64>, ch: usize, field: &str| -> Result<Option<Butterworth3>> {
            fc.map(|f| {
                Butterworth3::new(f, rate, ch)
                    .map_err(|_| Error::input(field, format!("cutoff must be in (0, {} Hz) at the control rate, got {f}", rate / 2.0)))
            })
            .transpose()
        };
        Ok(Sensors {
            velocity_filter: make(options.velocity_filter_hz, n, "sensors.velocity_filter_hz")?,
            force_filter: make(options.force_filter_hz, channels, "sensors.force_filter_hz")?,
            noise: Noise::new(options.seed),
            options,
            n,
            nc,
            period,
            started: false,
            alpha: vec![0.0; n],
            alpha_dot: vec![0.0; n],
            previous: vec![0.0; n],
            force: [0.0; 2],
            force_started: false,
            theta: vec![0.0; nc],
            theta_prev: vec![0.0; nc],
            d_theta: vec![0.0; nc],
            motor,
        })
    }

    /// True when the controller does not see the true angles.
    pub fn estimates_joints(&self) -> bool {
        !matches!(self.options.joints, JointSource::Exact)
    }

    /// One sample: `plant_data` is the plant's `Data` at the true state
    /// (alpha, alpha_dot), `theta` the true motor angles, `force` the true
    /// end-effector force, `commands` the motor forces of the previous period
    /// (Eq. 58) and `theta_dot_prev` the measured motor velocities.
    #[allow(clippy::too_many_arguments)]
    pub fn measure(
        &mut self,
        robot: &Robot,
        plant_data: &Data,
        alpha_dot_true: &[f64],
        theta_true: &[f64],
        force: [f64; 2],
        commands: &[f64],
    ) -> Result<()> {
        self.measure_joints(robot, plant_data, alpha_dot_true, theta_true, commands)?;
        let mut f = force;
        self.measure_force(&mut f);
        self.force = f;
        Ok(())
    }

    /// The joints' part of [`Sensors::measure`]: the angles and velocities into
    /// [`Sensors::alpha`], [`Sensors::alpha_dot`], the motor encoders into [`Sensors::theta`].
    pub fn measure_joints(
        &mut self,
        robot: &Robot,
        plant_data: &Data,
        alpha_dot_true: &[f64],
        theta_true: &[f64],
        commands: &[f64],
    ) -> Result<()> {
        let (n, nc, dt) = (self.n, self.nc, self.period);
        let first = !self.started;
        self.started = true;
        // motor encoders
        for j in 0..nc {
            self.theta_prev[j] = self.theta[j];
            self.theta[j] = quantise(theta_true[j], self.options.motor_resolution);
        }
        if first {
            self.theta_prev.copy_from_slice(&self.theta);
        }
        self.previous.copy_from_slice(&self.alpha);
        match &self.options.joints {
            JointSource::Exact => self.alpha.copy_from_slice(&plant_data.alpha),
            JointSource::JointEncoders => {
                let (l, b) = (robot.diagonal_length(), robot.short_length());
                for i in 0..n {
                    let g = &plant_data.joints[i];
                    let left = i % 2 == 0;
                    let angle = quantise(if left { g.phi.v } else { g.psi.v }, self.options.joint_resolution);
                    self.alpha[i] = crate::model::joint::alpha_from_encoder(angle, left, l, b);
                }
            }
            JointSource::MotorEncoders { .. } => {
                let motor = self.motor.as_mut().expect("made with the motor-encoder source");
                if first {
                    // the estimator starts from the true pose at rest (seed 003: straight)
                    motor.start(&plant_data.alpha)?;
                    self.alpha.copy_from_slice(&plant_data.alpha);
                    self.previous.copy_from_slice(&self.alpha);
                } else {
                    for j in 0..nc {
                        self.d_theta[j] = self.theta[j] - self.theta_prev[j];
                    }
                    self.alpha.copy_from_slice(motor.step(robot, &self.d_theta, commands, dt)?);
                }
            }
        }
        // velocities: backward difference of the measured angles (then the low-pass), or the true ones
        let differentiate = self.velocity_filter.is_some() || self.estimates_joints();
        for i in 0..n {
            self.alpha_dot[i] = if differentiate && !first { (self.alpha[i] - self.previous[i]) / dt } else { alpha_dot_true[i] };
        }
        if let Some(filter) = &mut self.velocity_filter {
            if first {
                filter.reset_to(alpha_dot_true);
            }
            for i in 0..n {
                self.alpha_dot[i] = filter.filter(i, self.alpha_dot[i]);
            }
        }
        Ok(())
    }

    /// The force sensor's part of [`Sensors::measure`]: the true force `f` (the channels of
    /// [`Sensors::with_force_channels`]) becomes the measured one in place: seeded Gaussian
    /// noise on each component, then the low-pass (started at the first sample's value).
    pub fn measure_force(&mut self, f: &mut [f64]) {
        let first = !self.force_started;
        self.force_started = true;
        if self.options.force_noise > 0.0 {
            for v in f.iter_mut() {
                *v += self.options.force_noise * self.noise.gaussian();
            }
        }
        if let Some(filter) = &mut self.force_filter {
            if first {
                filter.reset_to(f);
            }
            for (c, v) in f.iter_mut().enumerate() {
                *v = filter.filter(c, *v);
            }
        }
    }
}
