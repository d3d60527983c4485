//! A controller described as data: the `[controller]` table of a scenario file,
//! the keywords of the Python classes, the TOML a C program passes. One parser
//! and one set of defaults for every front end; [`ControllerConfig::build`]
//! makes the law.
//!
//! ```
//! let robot = xjoint::presets::load("4j3c-force").unwrap();
//! let config = xjoint::ControllerConfig::from_toml_str("kind = \"pctc\"\nomega = 12.0").unwrap();
//! let ctrl = config.build(&robot).unwrap();
//! assert_eq!(ctrl.n_state(), 2);
//! ```

use super::{
    Admittance, ContactSupervisor, Controller, ControllerKind, Gains, JointCtc, JointCtcOptions, Phfmc, TaskController, TaskLaw,
    TensionLimits,
};
use crate::error::{Error, Result};
use crate::model::spec::PerItem;
use crate::model::{Outputs, Robot};

/// The settings of a controller; what is left out takes the default of its kind
/// (the values the papers use, listed with each field).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ControllerConfig {
    /// One of [`ControllerKind`]'s names: task-ctc, pctc, phfmc, admittance, contact-supervisor, joint-ctc.
    pub kind: String,
    /// Controlled end-effector coordinates, letters among x, y, g (default "xy"; not for joint-ctc).
    pub outputs: Option<String>,
    /// PID from a triple pole at -omega (seed 001 §3.1): default 10 rad/s, 12 for PHFMC and the
    /// contact supervisor (seed 000 §V), 11 for the joint CTC (seed 003 §7).
    pub omega: Option<f64>,
    /// Explicit PID gains, one per controlled coordinate (a number: the same for all); they replace omega's.
    pub kp: Option<PerItem>,
    pub kd: Option<PerItem>,
    pub ki: Option<PerItem>,
    /// Lowest cable tension [N]: default 10, 2 for the joint CTC (seed 003 §6.2).
    pub f_min: Option<f64>,
    /// Highest cable tension [N]; none by default (the tensions are not clamped).
    pub f_max: Option<f64>,
    /// PHFMC and supervisor: the force-controlled coordinates (E_f), default "x".
    pub force_outputs: Option<String>,
    /// PHFMC and supervisor: the PI gains on the force error (seed 000 §V: 0.1 and 10).
    pub kp_force: Option<PerItem>,
    pub ki_force: Option<PerItem>,
    /// PHFMC and supervisor: compensate the measured force along the position coordinates (default false).
    pub tangential_force: Option<bool>,
    /// Admittance: desired inertia, damping and stiffness per coordinate (default 1, 40, 100).
    pub m_d: Option<PerItem>,
    pub d_d: Option<PerItem>,
    pub k_d: Option<PerItem>,
    /// Supervisor: contact when the measured normal force exceeds this [N] (default 0.5).
    pub contact_threshold: Option<f64>,
    /// Supervisor: +1 when the robot is on the + side of the wall (default +1).
    pub wall_normal_sign: Option<f64>,
    /// Joint CTC: motor dry-friction compensation (default true), Coriolis terms (default false),
    /// t_min of seed 003 Eq. 64 (default 8.5 N).
    pub friction_compensation: Option<bool>,
    pub coriolis: Option<bool>,
    pub t_min: Option<f64>,
}

/// `v` expanded to `n` values (a number: the same for all), or `default` for each.
fn per_item(key: &str, v: &Option<PerItem>, n: usize, default: f64) -> Result<Vec<f64>> {
    match v {
        None => Ok(vec![default; n]),
        Some(p) => p.expand(n).ok_or_else(|| {
            Error::input(
                format!("controller.{key}"),
                format!("expected {n} values (one per controlled coordinate) or one for all, got {}", p.len_given().unwrap_or(0)),
            )
        }),
    }
}

/// Explicit gains, each finite and >= 0 (a negative gain turns the loop's feedback around).
fn non_negative_gains(key: &str, gains: Vec<f64>) -> Result<Vec<f64>> {
    match gains.iter().position(|g| !(*g >= 0.0 && g.is_finite())) {
        Some(i) => Err(Error::input(format!("controller.{key}[{i}]"), format!("must be finite and >= 0, got {}", gains[i]))),
        None => Ok(gains),
    }
}

impl ControllerConfig {
    /// A configuration of the given kind with every default.
    pub fn of_kind(kind: ControllerKind) -> Self {
        ControllerConfig { kind: kind.name().to_string(), ..Default::default() }
    }

    /// From the text of a `[controller]` table (its keys, without the header).
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let table: toml::Table = toml::from_str(text).map_err(|e: toml::de::Error| Error::input("controller", e.message()))?;
        Self::from_table(table)
    }

    /// From a parsed `[controller]` table; an error names the key (`controller.omega`) and the reason.
    pub fn from_table(table: toml::Table) -> Result<Self> {
        let mut c = ControllerConfig::default();
        let mut kind = None;
        for (key, value) in table {
            let field = format!("controller.{key}");
            let number = |v: &toml::Value| -> Result<f64> {
                match v {
                    toml::Value::Float(x) => Ok(*x),
                    toml::Value::Integer(i) => Ok(*i as f64),
                    other => Err(Error::input(&field, format!("expected a number, got {other}"))),
                }
            };
            let per_item = |v: &toml::Value| -> Result<PerItem> {
                match v {
                    toml::Value::Array(items) => Ok(PerItem::Each(items.iter().map(&number).collect::<Result<_>>()?)),
                    other => Ok(PerItem::Same(number(other)?)),
                }
            };
            let word = |v: &toml::Value| -> Result<String> {
                v.as_str().map(str::to_string).ok_or_else(|| Error::input(&field, format!("expected a word in quotes, got {v}")))
            };
            let flag = |v: &toml::Value| -> Result<bool> {
                v.as_bool().ok_or_else(|| Error::input(&field, format!("expected true or false, got {v}")))
            };
            match key.as_str() {
                "kind" => kind = Some(word(&value)?),
                "outputs" => c.outputs = Some(word(&value)?),
                "force_outputs" => c.force_outputs = Some(word(&value)?),
                "omega" => c.omega = Some(number(&value)?),
                "f_min" => c.f_min = Some(number(&value)?),
                "f_max" => c.f_max = Some(number(&value)?),
                "contact_threshold" => c.contact_threshold = Some(number(&value)?),
                "wall_normal_sign" => c.wall_normal_sign = Some(number(&value)?),
                "t_min" => c.t_min = Some(number(&value)?),
                "kp" => c.kp = Some(per_item(&value)?),
                "kd" => c.kd = Some(per_item(&value)?),
                "ki" => c.ki = Some(per_item(&value)?),
                "kp_force" => c.kp_force = Some(per_item(&value)?),
                "ki_force" => c.ki_force = Some(per_item(&value)?),
                "m_d" => c.m_d = Some(per_item(&value)?),
                "d_d" => c.d_d = Some(per_item(&value)?),
                "k_d" => c.k_d = Some(per_item(&value)?),
                "tangential_force" => c.tangential_force = Some(flag(&value)?),
                "friction_compensation" => c.friction_compensation = Some(flag(&value)?),
                "coriolis" => c.coriolis = Some(flag(&value)?),
                _ => return Err(Error::input(&field, "unknown key")),
            }
        }
        c.kind = kind.ok_or_else(|| Error::input("controller.kind", "missing: give one of the controller names"))?;
        c.kind()?;
        Ok(c)
    }

    pub fn kind(&self) -> Result<ControllerKind> {
        ControllerKind::parse(&self.kind).map_err(|e| Error::input("controller.kind", e.reason()))
    }

    /// The controlled coordinates as letters, defaults applied ("" for the joint CTC).
    pub fn outputs_text(&self) -> Result<String> {
        if self.kind()?.is_joint_space() {
            return Ok(String::new());
        }
        Ok(self.outputs.clone().unwrap_or_else(|| "xy".to_string()))
    }

    /// The dimension of the reference: the controlled coordinates, or the joints for the joint CTC.
    pub fn reference_dim(&self, robot: &Robot) -> Result<usize> {
        if self.kind()?.is_joint_space() {
            return Ok(robot.n_joints());
        }
        Ok(Outputs::parse(self.outputs.as_deref().unwrap_or("xy"))?.len())
    }

    /// The admittance's M_d, D_d, K_d for `dim` coordinates, defaults applied (1, 40, 100).
    pub fn admittance_parameters(&self, dim: usize) -> Result<[Vec<f64>; 3]> {
        Ok([per_item("m_d", &self.m_d, dim, 1.0)?, per_item("d_d", &self.d_d, dim, 40.0)?, per_item("k_d", &self.k_d, dim, 100.0)?])
    }

    fn gains(&self, omega_default: f64, dim: usize) -> Result<Gains> {
        let omega = self.omega.unwrap_or(omega_default);
        if !(omega > 0.0 && omega.is_finite()) {
            return Err(Error::input("controller.omega", format!("must be finite and > 0, got {omega}")));
        }
        let base = Gains::from_omega(omega, dim);
        let pick = |field: &str, v: &Option<PerItem>, base: Vec<f64>| -> Result<Vec<f64>> {
            match v {
                None => Ok(base),
                Some(_) => non_negative_gains(field, per_item(field, v, dim, 0.0)?),
            }
        };
        Ok(Gains { kp: pick("kp", &self.kp, base.kp)?, kd: pick("kd", &self.kd, base.kd)?, ki: pick("ki", &self.ki, base.ki)? })
    }

    fn phfmc(&self, robot: &Robot, outputs: Outputs, gains: Gains, limits: TensionLimits) -> Result<Phfmc> {
        let force = Outputs::parse(self.force_outputs.as_deref().unwrap_or("x"))
            .map_err(|e| Error::input("controller.force_outputs", e.reason()))?;
        let nf = force.len();
        let kp_force = non_negative_gains("kp_force", per_item("kp_force", &self.kp_force, nf, 0.1)?)?;
        let ki_force = non_negative_gains("ki_force", per_item("ki_force", &self.ki_force, nf, 10.0)?)?;
        Phfmc::new(robot, outputs, force, gains, kp_force, ki_force, self.tangential_force.unwrap_or(false), limits)
    }

    fn joint_ctc(&self, robot: &Robot, limits: TensionLimits) -> Result<Box<dyn Controller + Send + Sync>> {
        if self.outputs.as_deref().is_some_and(|o| !o.is_empty()) {
            return Err(Error::input("controller.outputs", "the joint CTC controls the joint angles: give no outputs"));
        }
        let options = JointCtcOptions {
            friction_compensation: self.friction_compensation.unwrap_or(true),
            coriolis: self.coriolis.unwrap_or(false),
            t_min: self.t_min.unwrap_or(8.5),
        };
        Ok(Box::new(JointCtc::new(robot, self.gains(11.0, robot.n_joints())?, limits, options)?))
    }

    /// The controller this configuration describes, for `robot`.
    pub fn build(&self, robot: &Robot) -> Result<Box<dyn Controller + Send + Sync>> {
        let kind = self.kind()?;
        let f_min = self.f_min.unwrap_or(if kind.is_joint_space() { 2.0 } else { 10.0 });
        let limits = TensionLimits { f_min, f_max: self.f_max };
        if kind.is_joint_space() {
            return self.joint_ctc(robot, limits);
        }
        let out = Outputs::parse(self.outputs.as_deref().unwrap_or("xy"))?;
        let m = out.len();
        Ok(match kind {
            ControllerKind::TaskCtc | ControllerKind::Pctc => {
                let law = if kind == ControllerKind::Pctc { TaskLaw::Pctc } else { TaskLaw::Ctc };
                Box::new(TaskController::new(robot, law, out, self.gains(10.0, m)?, limits)?)
            }
            ControllerKind::Phfmc => {
                let nf = Outputs::parse(self.force_outputs.as_deref().unwrap_or("x")).map(|f| f.len()).unwrap_or(0);
                let gains = self.gains(12.0, m.saturating_sub(nf))?;
                Box::new(self.phfmc(robot, out, gains, limits)?)
            }
            ControllerKind::Admittance => {
                let [m_d, d_d, k_d] = self.admittance_parameters(m)?;
                Box::new(Admittance::new(robot, out, self.gains(10.0, m)?, m_d, d_d, k_d, limits)?)
            }
            ControllerKind::ContactSupervisor => {
                // one gain per controlled coordinate: the PCTC takes them all, the PHFMC those of
                // its position-controlled coordinates
                let gains = self.gains(12.0, m)?;
                let force = Outputs::parse(self.force_outputs.as_deref().unwrap_or("x"))
                    .map_err(|e| Error::input("controller.force_outputs", e.reason()))?;
                let position: Vec<usize> = (0..m).filter(|&k| !force.rows().contains(&out.rows()[k])).collect();
                let pick = |v: &[f64]| -> Vec<f64> { position.iter().map(|&k| v[k]).collect() };
                let phfmc_gains = Gains { kp: pick(&gains.kp), kd: pick(&gains.kd), ki: pick(&gains.ki) };
                let phfmc = self.phfmc(robot, out, phfmc_gains, limits.clone())?;
                let pctc = TaskController::new(robot, TaskLaw::Pctc, out, gains, limits)?;
                Box::new(ContactSupervisor::new(pctc, phfmc, self.contact_threshold.unwrap_or(0.5), self.wall_normal_sign.unwrap_or(1.0))?)
            }
            ControllerKind::JointCtc => return self.joint_ctc(robot, limits),
        })
    }
}
