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
/// ([`SETTINGS`] lists each setting, the kinds that take it and its default).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ControllerConfig {
    /// One of [`ControllerKind`]'s names: task-ctc, pctc, phfmc, admittance, contact-supervisor, joint-ctc.
    pub kind: String,
    /// Controlled end-effector coordinates, letters among x, y, g (not for joint-ctc); by default
    /// one fewer than the robot has cables: "x", "xy" or "xyg" ([`default_outputs`]).
    pub outputs: Option<String>,
    /// PID from a triple pole at -omega (seed 001 §3.1): default 10 rad/s, 12 for PHFMC and the
    /// contact supervisor (seed 000 §V), 11 for the joint CTC (seed 003 §7).
    pub omega: Option<f64>,
    /// Explicit PID gains, one per controlled coordinate (a number: the same for all); they replace omega's.
    pub kp: Option<PerItem>,
    /// Derivative gains (see `kp`).
    pub kd: Option<PerItem>,
    /// Integral gains (see `kp`).
    pub ki: Option<PerItem>,
    /// Lowest cable tension [N]: default 10, 2 for the joint CTC (seed 003 §6.2).
    pub f_min: Option<f64>,
    /// Highest cable tension [N]; none by default (the tensions are not clamped).
    pub f_max: Option<f64>,
    /// PHFMC and supervisor: the force-controlled coordinates (E_f), default "x".
    pub force_outputs: Option<String>,
    /// PHFMC and supervisor: the proportional gain on the force error (seed 000 §V: 0.1).
    pub kp_force: Option<PerItem>,
    /// PHFMC and supervisor: the integral gain on the force error (seed 000 §V: 10).
    pub ki_force: Option<PerItem>,
    /// PHFMC and supervisor: compensate the measured force along the position coordinates (default false).
    pub tangential_force: Option<bool>,
    /// PHFMC and supervisor: the desired force on the robot along each force coordinate [N], the
    /// reference of the steps that give none (unset: every step gives it).
    pub f_desired: Option<PerItem>,
    /// Admittance: desired inertia per coordinate (default 1).
    pub m_d: Option<PerItem>,
    /// Admittance: desired damping per coordinate (default 40).
    pub d_d: Option<PerItem>,
    /// Admittance: desired stiffness per coordinate (default 100; 0 is the cobot mode).
    pub k_d: Option<PerItem>,
    /// Supervisor: contact when the measured normal force exceeds this [N] (default 0.5).
    pub contact_threshold: Option<f64>,
    /// Supervisor: +1 when the robot is on the + side of the wall (default +1).
    pub wall_normal_sign: Option<f64>,
    /// Joint CTC: motor dry-friction compensation (default true).
    pub friction_compensation: Option<bool>,
    /// Joint CTC: Coriolis terms in the computed torque (default false, seed 003 Eq. 66).
    pub coriolis: Option<bool>,
    /// Joint CTC: t_min of seed 003 Eq. 64 [N] (default 8.5).
    pub t_min: Option<f64>,
}

/// What a setting's value is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SettingType {
    /// A number.
    Number,
    /// A number, or a list of numbers, one per coordinate (a number: the same for all).
    Numbers,
    /// A word in quotes (letters such as "xy").
    Word,
    /// true or false.
    Flag,
}

/// A setting's default for one kind of controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SettingDefault {
    /// This value.
    Number(f64),
    /// This value, for every coordinate.
    NumberEach(f64),
    /// This word.
    Word(&'static str),
    /// This flag.
    Flag(bool),
    /// None: not used unless given (f_max: not clamped; kp, kd, ki: from omega).
    Unset,
    /// From the robot: one controlled coordinate fewer than its cables ([`default_outputs`]).
    FromRobot,
}

/// One key of a `[controller]` table: the schema the Python classes, the scenario files, the
/// command line and the C ABI share.
#[derive(Clone, Copy, Debug)]
pub struct Setting {
    /// The key, and the Python keyword.
    pub name: &'static str,
    /// What its value is.
    pub value: SettingType,
    /// The kinds of controller that take it.
    pub kinds: &'static [ControllerKind],
    /// What it sets, with its unit.
    pub doc: &'static str,
}

impl Setting {
    /// Its default for `kind` (`None` if that kind does not take it).
    pub fn default_for(&self, kind: ControllerKind) -> Option<SettingDefault> {
        self.kinds.contains(&kind).then(|| default_of(self.name, kind))
    }
}

use ControllerKind::{Admittance as Adm, ContactSupervisor as Sup, JointCtc as Joint, Pctc as P, Phfmc as Hf, TaskCtc as Ctc};
const ALL: &[ControllerKind] = &[Ctc, P, Hf, Adm, Sup, Joint];
const TASK: &[ControllerKind] = &[Ctc, P, Hf, Adm, Sup];
const FORCE: &[ControllerKind] = &[Hf, Sup];

/// Every setting of every kind (besides `kind` itself), in the order the Python signatures list them.
pub const SETTINGS: &[Setting] = &[
    Setting { name: "outputs", value: SettingType::Word, kinds: TASK, doc: "controlled end-effector coordinates, letters among x, y, g" },
    Setting { name: "omega", value: SettingType::Number, kinds: ALL, doc: "PID from a triple pole at -omega [rad/s]" },
    Setting {
        name: "kp",
        value: SettingType::Numbers,
        kinds: ALL,
        doc: "explicit proportional gains, one per controlled coordinate (replace omega's)",
    },
    Setting { name: "kd", value: SettingType::Numbers, kinds: ALL, doc: "explicit derivative gains, one per controlled coordinate" },
    Setting { name: "ki", value: SettingType::Numbers, kinds: ALL, doc: "explicit integral gains, one per controlled coordinate" },
    Setting { name: "f_min", value: SettingType::Number, kinds: ALL, doc: "lowest cable tension [N]" },
    Setting { name: "f_max", value: SettingType::Number, kinds: ALL, doc: "highest cable tension [N] (unset: not clamped)" },
    Setting { name: "force_outputs", value: SettingType::Word, kinds: FORCE, doc: "force-controlled coordinates (E_f), among the outputs" },
    Setting { name: "kp_force", value: SettingType::Numbers, kinds: FORCE, doc: "proportional gain on the force error" },
    Setting { name: "ki_force", value: SettingType::Numbers, kinds: FORCE, doc: "integral gain on the force error [1/s]" },
    Setting {
        name: "tangential_force",
        value: SettingType::Flag,
        kinds: FORCE,
        doc: "compensate the measured force along the position coordinates",
    },
    Setting {
        name: "f_desired",
        value: SettingType::Numbers,
        kinds: FORCE,
        doc: "desired force on the robot per force coordinate [N], for the steps that give none (unset: each step gives it)",
    },
    Setting { name: "m_d", value: SettingType::Numbers, kinds: &[Adm], doc: "desired inertia per coordinate [kg]" },
    Setting { name: "d_d", value: SettingType::Numbers, kinds: &[Adm], doc: "desired damping per coordinate [N s/m]" },
    Setting { name: "k_d", value: SettingType::Numbers, kinds: &[Adm], doc: "desired stiffness per coordinate [N/m] (0: cobot mode)" },
    Setting {
        name: "contact_threshold",
        value: SettingType::Number,
        kinds: &[Sup],
        doc: "contact when the measured normal force exceeds this [N]",
    },
    Setting { name: "wall_normal_sign", value: SettingType::Number, kinds: &[Sup], doc: "+1 when the robot is on the + side of the wall" },
    Setting { name: "friction_compensation", value: SettingType::Flag, kinds: &[Joint], doc: "compensate the motors' dry friction" },
    Setting { name: "coriolis", value: SettingType::Flag, kinds: &[Joint], doc: "Coriolis terms in the computed torque (seed 003 Eq. 66)" },
    Setting {
        name: "t_min",
        value: SettingType::Number,
        kinds: &[Joint],
        doc: "t_min of the friction-aware minimum tension (seed 003 Eq. 64) [N]",
    },
];

/// The default of setting `name` for `kind`: the values the papers use. The one place the
/// defaults are written; [`ControllerConfig::build`] reads them here.
fn default_of(name: &str, kind: ControllerKind) -> SettingDefault {
    use SettingDefault::*;
    match (name, kind) {
        ("outputs", _) => FromRobot,
        ("omega", Hf | Sup) => Number(12.0), // seed 000 §V
        ("omega", Joint) => Number(11.0),    // seed 003 §7
        ("omega", _) => Number(10.0),        // seed 001 §3.1
        ("f_min", Joint) => Number(2.0),     // seed 003 §6.2
        ("f_min", _) => Number(10.0),
        ("force_outputs", _) => Word("x"),
        ("kp_force", _) => NumberEach(0.1), // seed 000 §V
        ("ki_force", _) => NumberEach(10.0),
        ("tangential_force", _) => Flag(false),
        ("m_d", _) => NumberEach(1.0),
        ("d_d", _) => NumberEach(40.0),
        ("k_d", _) => NumberEach(100.0),
        ("contact_threshold", _) => Number(0.5),
        ("wall_normal_sign", _) => Number(1.0),
        ("friction_compensation", _) => Flag(true), // seed 003 tests 2-3
        ("coriolis", _) => Flag(false),
        ("t_min", _) => Number(8.5),
        _ => Unset, // kp, kd, ki (from omega), f_max (not clamped), f_desired (each step gives the force)
    }
}

fn number_default(name: &str, kind: ControllerKind) -> f64 {
    match default_of(name, kind) {
        SettingDefault::Number(v) | SettingDefault::NumberEach(v) => v,
        other => unreachable!("setting {name} has no numeric default ({other:?})"),
    }
}

fn flag_default(name: &str, kind: ControllerKind) -> bool {
    match default_of(name, kind) {
        SettingDefault::Flag(v) => v,
        other => unreachable!("setting {name} has no flag default ({other:?})"),
    }
}

fn word_default(name: &str, kind: ControllerKind) -> &'static str {
    match default_of(name, kind) {
        SettingDefault::Word(v) => v,
        other => unreachable!("setting {name} has no word default ({other:?})"),
    }
}

/// The controlled coordinates a task-space controller has by default on `robot`: one fewer than
/// its cables (one cable's worth of tension is the internal tension), "x", "xy" or "xyg".
pub fn default_outputs(robot: &Robot) -> Result<&'static str> {
    match robot.n_cables() {
        2 => Ok("x"),
        3 => Ok("xy"),
        4 => Ok("xyg"),
        n => Err(Error::input(
            "controller.outputs",
            format!("a task-space controller follows n_cables - 1 coordinates among x, y, g; this robot has {n} cables: give outputs"),
        )),
    }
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

/// A value of a `[controller]` table, read as its setting's [`SettingType`] says.
enum Value {
    Number(f64),
    Numbers(PerItem),
    Word(String),
    Flag(bool),
}

fn read_value(field: &str, value: &toml::Value, kind: SettingType) -> Result<Value> {
    let number = |v: &toml::Value| -> Result<f64> {
        match v {
            toml::Value::Float(x) => Ok(*x),
            toml::Value::Integer(i) => Ok(*i as f64),
            other => Err(Error::input(field, format!("expected a number, got {other}"))),
        }
    };
    Ok(match kind {
        SettingType::Number => Value::Number(number(value)?),
        SettingType::Numbers => Value::Numbers(match value {
            toml::Value::Array(items) => PerItem::Each(items.iter().map(number).collect::<Result<_>>()?),
            other => PerItem::Same(number(other)?),
        }),
        SettingType::Word => Value::Word(
            value.as_str().map(str::to_string).ok_or_else(|| Error::input(field, format!("expected a word in quotes, got {value}")))?,
        ),
        SettingType::Flag => {
            Value::Flag(value.as_bool().ok_or_else(|| Error::input(field, format!("expected true or false, got {value}")))?)
        }
    })
}

fn kind_names(kinds: &[ControllerKind]) -> String {
    kinds.iter().map(|k| k.name()).collect::<Vec<_>>().join(", ")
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

    /// From a parsed `[controller]` table; an error names the key (`controller.omega`) and the
    /// reason: an unknown key, a value of the wrong type, a setting the kind does not take.
    pub fn from_table(mut table: toml::Table) -> Result<Self> {
        let kind_value =
            table.remove("kind").ok_or_else(|| Error::input("controller.kind", "missing: give one of the controller names"))?;
        let kind_name =
            kind_value.as_str().ok_or_else(|| Error::input("controller.kind", format!("expected a word in quotes, got {kind_value}")))?;
        let kind = ControllerKind::parse(kind_name).map_err(|e| Error::input("controller.kind", e.reason()))?;
        let mut c = ControllerConfig::of_kind(kind);
        for (key, value) in &table {
            let field = format!("controller.{key}");
            let setting = SETTINGS.iter().find(|s| s.name == key).ok_or_else(|| Error::input(&field, "unknown key"))?;
            if !setting.kinds.contains(&kind) {
                return Err(Error::input(&field, format!("not a setting of {} (only of {})", kind.name(), kind_names(setting.kinds))));
            }
            c.set(key, read_value(&field, value, setting.value)?);
        }
        Ok(c)
    }

    fn set(&mut self, key: &str, value: Value) {
        match (key, value) {
            ("outputs", Value::Word(w)) => self.outputs = Some(w),
            ("force_outputs", Value::Word(w)) => self.force_outputs = Some(w),
            ("omega", Value::Number(x)) => self.omega = Some(x),
            ("f_min", Value::Number(x)) => self.f_min = Some(x),
            ("f_max", Value::Number(x)) => self.f_max = Some(x),
            ("contact_threshold", Value::Number(x)) => self.contact_threshold = Some(x),
            ("wall_normal_sign", Value::Number(x)) => self.wall_normal_sign = Some(x),
            ("t_min", Value::Number(x)) => self.t_min = Some(x),
            ("kp", Value::Numbers(v)) => self.kp = Some(v),
            ("kd", Value::Numbers(v)) => self.kd = Some(v),
            ("ki", Value::Numbers(v)) => self.ki = Some(v),
            ("kp_force", Value::Numbers(v)) => self.kp_force = Some(v),
            ("ki_force", Value::Numbers(v)) => self.ki_force = Some(v),
            ("f_desired", Value::Numbers(v)) => self.f_desired = Some(v),
            ("m_d", Value::Numbers(v)) => self.m_d = Some(v),
            ("d_d", Value::Numbers(v)) => self.d_d = Some(v),
            ("k_d", Value::Numbers(v)) => self.k_d = Some(v),
            ("tangential_force", Value::Flag(b)) => self.tangential_force = Some(b),
            ("friction_compensation", Value::Flag(b)) => self.friction_compensation = Some(b),
            ("coriolis", Value::Flag(b)) => self.coriolis = Some(b),
            (key, _) => unreachable!("setting {key} is in SETTINGS with another type, or has no field"),
        }
    }

    /// The kind of controller.
    pub fn kind(&self) -> Result<ControllerKind> {
        ControllerKind::parse(&self.kind).map_err(|e| Error::input("controller.kind", e.reason()))
    }

    /// The controlled coordinates as letters, defaults applied ("" for the joint CTC).
    pub fn outputs_text(&self, robot: &Robot) -> Result<String> {
        if self.kind()?.is_joint_space() {
            return Ok(String::new());
        }
        match &self.outputs {
            Some(o) => Ok(o.clone()),
            None => Ok(default_outputs(robot)?.to_string()),
        }
    }

    fn task_outputs(&self, robot: &Robot) -> Result<Outputs> {
        Outputs::parse(&self.outputs_text(robot)?).map_err(|e| Error::input("controller.outputs", e.reason()))
    }

    fn force_outputs(&self) -> Result<Outputs> {
        let kind = self.kind()?;
        Outputs::parse(self.force_outputs.as_deref().unwrap_or(word_default("force_outputs", kind)))
            .map_err(|e| Error::input("controller.force_outputs", e.reason()))
    }

    /// The dimension of the reference: the controlled coordinates, or the joints for the joint CTC.
    pub fn reference_dim(&self, robot: &Robot) -> Result<usize> {
        if self.kind()?.is_joint_space() {
            return Ok(robot.n_joints());
        }
        Ok(self.task_outputs(robot)?.len())
    }

    /// The number of force-controlled coordinates: those of `force_outputs` for PHFMC and the
    /// supervisor (default "x"), 0 for the other kinds.
    pub fn force_dim(&self) -> Result<usize> {
        if FORCE.contains(&self.kind()?) {
            Ok(self.force_outputs()?.len())
        } else {
            Ok(0)
        }
    }

    /// The force reference of the steps that give none (PHFMC, supervisor: `f_desired`, one per
    /// force coordinate; `None` when it is unset or the kind takes no force reference).
    pub fn desired_force(&self) -> Result<Option<Vec<f64>>> {
        if !FORCE.contains(&self.kind()?) || self.f_desired.is_none() {
            return Ok(None);
        }
        let nf = self.force_outputs()?.len();
        let f = per_item("f_desired", &self.f_desired, nf, 0.0)?;
        match f.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(Error::input(format!("controller.f_desired[{i}]"), format!("must be finite, got {}", f[i]))),
            None => Ok(Some(f)),
        }
    }

    /// The admittance's M_d, D_d, K_d for `dim` coordinates, defaults applied (1, 40, 100).
    pub fn admittance_parameters(&self, dim: usize) -> Result<[Vec<f64>; 3]> {
        let d = |name| number_default(name, ControllerKind::Admittance);
        Ok([
            per_item("m_d", &self.m_d, dim, d("m_d"))?,
            per_item("d_d", &self.d_d, dim, d("d_d"))?,
            per_item("k_d", &self.k_d, dim, d("k_d"))?,
        ])
    }

    fn gains(&self, dim: usize) -> Result<Gains> {
        let omega = self.omega.unwrap_or(number_default("omega", self.kind()?));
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
        let kind = self.kind()?;
        let force = self.force_outputs()?;
        let nf = force.len();
        let kp_force = non_negative_gains("kp_force", per_item("kp_force", &self.kp_force, nf, number_default("kp_force", kind))?)?;
        let ki_force = non_negative_gains("ki_force", per_item("ki_force", &self.ki_force, nf, number_default("ki_force", kind))?)?;
        let tangential = self.tangential_force.unwrap_or(flag_default("tangential_force", kind));
        Phfmc::new(robot, outputs, force, gains, kp_force, ki_force, tangential, limits)
    }

    fn joint_ctc(&self, robot: &Robot, limits: TensionLimits) -> Result<Box<dyn Controller + Send + Sync>> {
        if self.outputs.as_deref().is_some_and(|o| !o.is_empty()) {
            return Err(Error::input("controller.outputs", "the joint CTC controls the joint angles: give no outputs"));
        }
        let options = JointCtcOptions {
            friction_compensation: self.friction_compensation.unwrap_or(flag_default("friction_compensation", Joint)),
            coriolis: self.coriolis.unwrap_or(flag_default("coriolis", Joint)),
            t_min: self.t_min.unwrap_or(number_default("t_min", Joint)),
        };
        Ok(Box::new(JointCtc::new(robot, self.gains(robot.n_joints())?, limits, options)?))
    }

    /// The controller this configuration describes, for `robot`.
    pub fn build(&self, robot: &Robot) -> Result<Box<dyn Controller + Send + Sync>> {
        let kind = self.kind()?;
        let limits = TensionLimits { f_min: self.f_min.unwrap_or(number_default("f_min", kind)), f_max: self.f_max };
        if kind.is_joint_space() {
            return self.joint_ctc(robot, limits);
        }
        let out = self.task_outputs(robot)?;
        let m = out.len();
        self.desired_force()?;
        Ok(match kind {
            ControllerKind::TaskCtc | ControllerKind::Pctc => {
                let law = if kind == ControllerKind::Pctc { TaskLaw::Pctc } else { TaskLaw::Ctc };
                Box::new(TaskController::new(robot, law, out, self.gains(m)?, limits)?)
            }
            ControllerKind::Phfmc => {
                let nf = self.force_outputs().map(|f| f.len()).unwrap_or(0);
                let gains = self.gains(m.saturating_sub(nf))?;
                Box::new(self.phfmc(robot, out, gains, limits)?)
            }
            ControllerKind::Admittance => {
                let [m_d, d_d, k_d] = self.admittance_parameters(m)?;
                Box::new(Admittance::new(robot, out, self.gains(m)?, m_d, d_d, k_d, limits)?)
            }
            ControllerKind::ContactSupervisor => {
                // one gain per controlled coordinate: the PCTC takes them all, the PHFMC those of
                // its position-controlled coordinates
                let gains = self.gains(m)?;
                let force = self.force_outputs()?;
                let position: Vec<usize> = (0..m).filter(|&k| !force.rows().contains(&out.rows()[k])).collect();
                let pick = |v: &[f64]| -> Vec<f64> { position.iter().map(|&k| v[k]).collect() };
                let phfmc_gains = Gains { kp: pick(&gains.kp), kd: pick(&gains.kd), ki: pick(&gains.ki) };
                let phfmc = self.phfmc(robot, out, phfmc_gains, limits.clone())?;
                let pctc = TaskController::new(robot, TaskLaw::Pctc, out, gains, limits)?;
                let threshold = self.contact_threshold.unwrap_or(number_default("contact_threshold", kind));
                let sign = self.wall_normal_sign.unwrap_or(number_default("wall_normal_sign", kind));
                Box::new(ContactSupervisor::new(pctc, phfmc, threshold, sign)?)
            }
            ControllerKind::JointCtc => return self.joint_ctc(robot, limits),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_setting_has_a_field_and_a_default_of_its_type_for_each_kind_that_takes_it() {
        for s in SETTINGS {
            let value = match s.value {
                SettingType::Number => "1.0",
                SettingType::Numbers => "[1.0]",
                SettingType::Word => "\"x\"",
                SettingType::Flag => "true",
            };
            for &kind in s.kinds {
                let text = format!("kind = \"{}\"\n{} = {value}", kind.name(), s.name);
                let c = ControllerConfig::from_toml_str(&text).unwrap_or_else(|e| panic!("{text}: {e}"));
                assert_ne!(c, ControllerConfig::of_kind(kind), "{} was parsed but set no field", s.name);
                let d = s.default_for(kind).unwrap();
                let fits = matches!(
                    (s.value, d),
                    (SettingType::Number, SettingDefault::Number(_) | SettingDefault::Unset)
                        | (SettingType::Numbers, SettingDefault::NumberEach(_) | SettingDefault::Unset)
                        | (SettingType::Word, SettingDefault::Word(_) | SettingDefault::FromRobot)
                        | (SettingType::Flag, SettingDefault::Flag(_))
                );
                assert!(fits, "{} for {}: default {d:?} is not a {:?}", s.name, kind.name(), s.value);
            }
        }
    }

    #[test]
    fn a_setting_of_another_kind_is_refused_by_name() {
        let e = ControllerConfig::from_toml_str("kind = \"pctc\"\nm_d = 2.0").unwrap_err();
        assert_eq!(e.field(), "controller.m_d");
        assert!(e.reason().contains("not a setting of pctc (only of admittance)"), "{e}");
        let e = ControllerConfig::from_toml_str("kind = \"pctc\"\nomegaa = 2.0").unwrap_err();
        assert_eq!((e.field(), e.reason().as_str()), ("controller.omegaa", "unknown key"));
        let e = ControllerConfig::from_toml_str("kind = \"pctc\"\nomega = \"fast\"").unwrap_err();
        assert!(e.reason().contains("expected a number"), "{e}");
    }

    #[test]
    fn the_default_outputs_follow_the_cable_count() {
        for (joints, cables, outputs) in [(4, 2, "x"), (10, 3, "xy"), (10, 4, "xyg")] {
            let robot = crate::presets::chain(joints, cables).unwrap();
            let config = ControllerConfig::of_kind(ControllerKind::Pctc);
            assert_eq!(config.outputs_text(&robot).unwrap(), outputs);
            let ctrl = config.build(&robot).unwrap();
            assert_eq!(ctrl.reference_dim(), cables - 1);
        }
    }

    #[test]
    fn the_desired_force_has_one_value_per_force_coordinate() {
        let c = ControllerConfig::from_toml_str("kind = \"phfmc\"\nf_desired = [3.0]").unwrap();
        assert_eq!(c.desired_force().unwrap(), Some(vec![3.0]));
        assert_eq!(ControllerConfig::of_kind(ControllerKind::Phfmc).desired_force().unwrap(), None);
        let e = ControllerConfig::from_toml_str("kind = \"phfmc\"\nf_desired = [3.0, 1.0]").unwrap().desired_force().unwrap_err();
        assert_eq!(e.field(), "controller.f_desired");
    }
}
