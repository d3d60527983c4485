//! The validated, immutable robot model compiled from a [`RobotSpec`].

use crate::error::{Error, Result};
use crate::model::cables::{Segment, Side};
use crate::model::friction::{MotorFriction, MotorFrictionModel, STRIBECK_REGULARISATION_FRACTION};
use crate::model::pulleys::{cable_path, CablePath, PulleyContact};
use crate::model::spec::{PerItem, RobotSpec};

/// One cable, compiled: how it crosses each joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Cable {
    /// Name of the cable, as in the description.
    pub name: String,
    /// Colour used in drawings (the name unless the description gives one).
    pub color: String,
    /// One segment per joint (seed 003 §3.1 cases a-d and mirrors).
    pub segments: Vec<Segment>,
    /// Index (0-based) of the joint whose top bar the cable is attached to.
    pub attach: usize,
    /// Side on which the cable is attached.
    pub side: Side,
}

/// Elastic cable parameters (seed 003 Eqs. 39 and 54), one value per cable.
#[derive(Clone, Debug, PartialEq)]
pub struct Elasticity {
    /// Cable stiffness k [N/m] (seed 003 Eq. 39).
    pub k: Vec<f64>,
    /// Tension dependence lambda of the stiffness [1/m] (seed 003 Eq. 54); 0 for linear cables.
    pub lambda: Vec<f64>,
    /// Cable damping c_a [N s/m] (seed 003 Eq. 39).
    pub c_a: Vec<f64>,
}

/// How the rotary inertia of the bars is modelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InertiaModel {
    /// Uniform slender rod: m l^2 / 12 about the centre.
    Rod,
    /// Point mass at the bar centre.
    Point,
}

/// A validated robot. Immutable: evaluation writes into a [`crate::Data`].
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    spec: RobotSpec,
    pub(crate) n_joints: usize,
    pub(crate) diagonal_length: f64,
    pub(crate) short_length: f64,
    pub(crate) pulley_radius: f64,
    pub(crate) pulley_contact: PulleyContact,
    /// The path of each cable over the pivots, or why its route is not a continuous path.
    pub(crate) cable_paths: Vec<std::result::Result<CablePath, String>>,
    pub(crate) base_angle: f64,
    /// (cos, sin) of the base angle, for the first frame of every evaluation.
    pub(crate) base_trig: (f64, f64),
    pub(crate) gravity: [f64; 2],
    pub(crate) alpha_limit: f64,
    pub(crate) short_bar_mass: f64,
    pub(crate) left_diagonal_mass: Vec<f64>,
    pub(crate) right_diagonal_mass: Vec<f64>,
    pub(crate) inertia_model: InertiaModel,
    pub(crate) ee_offset: f64,
    pub(crate) ee_mass: f64,
    pub(crate) ee_inertia: f64,
    pub(crate) k_left: Vec<f64>,
    pub(crate) k_right: Vec<f64>,
    pub(crate) free_length_left: Vec<f64>,
    pub(crate) free_length_right: Vec<f64>,
    pub(crate) cables: Vec<Cable>,
    pub(crate) drum_radius: f64,
    pub(crate) gear_ratio: f64,
    pub(crate) motor_inertia: f64,
    pub(crate) f_min: f64,
    pub(crate) f_max: Option<f64>,
    pub(crate) f_v: f64,
    pub(crate) f_s: Vec<f64>,
    pub(crate) c_s: f64,
    /// Cable-pulley friction coefficient of each cable (capstan), and the sliding speed of its regularised sign.
    pub(crate) capstan_mu: Vec<f64>,
    pub(crate) capstan_velocity: f64,
    /// The motors' friction law and its parameters beyond Eq. 37.
    pub(crate) motor_friction: MotorFriction,
    pub(crate) elasticity: Option<Elasticity>,
    /// Cable variable lengths at alpha = 0 (seed 003: theta = 0 there, Eq. 20).
    pub(crate) lengths_at_zero: Vec<f64>,
    /// A hash of the description: equal for equal robots (and their clones), so
    /// that a `Data` knows which model it holds an evaluation of.
    pub(crate) fingerprint: u64,
}

pub(crate) fn finite(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::invalid(field, format!("must be a finite number, got {v}")))
    }
}

pub(crate) fn positive(field: &str, v: f64) -> Result<f64> {
    finite(field, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(Error::invalid(field, format!("must be > 0, got {v}")))
    }
}

pub(crate) fn non_negative(field: &str, v: f64) -> Result<f64> {
    finite(field, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(Error::invalid(field, format!("must be >= 0, got {v}")))
    }
}

/// Expands a per-joint (or per-cable) value and checks each entry.
/// The motors' friction law of `[friction]`, its parameters checked (one value per cable).
fn motor_friction(fr: &crate::model::spec::FrictionSpec, f_s: &[f64], nc: usize) -> Result<MotorFriction> {
    let model = match fr.motor_model.as_deref().map(str::trim) {
        None | Some("atan") => MotorFrictionModel::Atan,
        Some("stribeck") => MotorFrictionModel::Stribeck,
        Some("lugre") => MotorFrictionModel::LuGre,
        Some(other) => {
            return Err(Error::invalid("friction.motor_model", format!("unknown law '{other}'; use \"atan\", \"stribeck\" or \"lugre\"")))
        }
    };
    let each = |field: &str, v: &Option<PerItem>, default: &[f64], check: fn(&str, f64) -> Result<f64>| -> Result<Vec<f64>> {
        match v {
            Some(v) => per_item(field, v, nc, "cable", check),
            None => Ok(default.to_vec()),
        }
    };
    let zeros = vec![0.0; nc];
    let f_breakaway = each("friction.f_breakaway", &fr.f_breakaway, f_s, non_negative)?;
    let viscous = each("friction.motor_viscous", &fr.motor_viscous, &zeros, non_negative)?;
    let sigma1 = each("friction.lugre_sigma1", &fr.lugre_sigma1, &zeros, non_negative)?;
    let sigma0 = match (&fr.lugre_sigma0, model) {
        (Some(v), _) => per_item("friction.lugre_sigma0", v, nc, "cable", positive)?,
        (None, MotorFrictionModel::LuGre) => {
            return Err(Error::invalid("friction.lugre_sigma0", "the LuGre law needs the bristles' stiffness sigma_0 [N/rad]"))
        }
        (None, _) => zeros.clone(),
    };
    let stribeck_velocity = positive("friction.stribeck_velocity", fr.stribeck_velocity.unwrap_or(1.0))?;
    let stribeck_regularisation = positive(
        "friction.stribeck_regularisation",
        fr.stribeck_regularisation.unwrap_or(STRIBECK_REGULARISATION_FRACTION * stribeck_velocity),
    )?;
    if model == MotorFrictionModel::LuGre {
        // the bristle law divides by the Stribeck level g(v), between f_s and f_b
        if let Some(j) = (0..nc).find(|&j| f_s[j].min(f_breakaway[j]) <= 0.0) {
            return Err(Error::invalid(
                format!("friction.f_s[{j}]"),
                "the LuGre law needs f_s > 0 and f_breakaway > 0 (it divides by them)",
            ));
        }
    }
    Ok(MotorFriction { model, f_breakaway, stribeck_velocity, stribeck_regularisation, viscous, sigma0, sigma1 })
}

pub(crate) fn per_item(field: &str, value: &PerItem, n: usize, what: &str, check: fn(&str, f64) -> Result<f64>) -> Result<Vec<f64>> {
    let values = value.expand(n).ok_or_else(|| {
        Error::invalid(field, format!("expected one value or {n} values (one per {what}), got {}", value.len_given().unwrap_or(1)))
    })?;
    for (i, v) in values.iter().enumerate() {
        let name = match value {
            PerItem::Same(_) => field.to_string(),
            PerItem::Each(_) => format!("{field}[{i}]"),
        };
        check(&name, *v)?;
    }
    Ok(values)
}

/// The largest number of X-joints a robot may have: an evaluation holds n x n
/// matrices, and a stability map's equilibria cost O(n^3) each.
pub const MAX_JOINTS: usize = 1000;
/// The largest number of cables a robot may have.
pub const MAX_CABLES: usize = 64;

/// The largest ratio of the motors' reflected inertia to the bars' mass a description may have.
const MAX_REFLECTED_INERTIA_RATIO: f64 = 1e8;

impl Robot {
    /// Reads and validates a robot from TOML text (`origin` names it in messages).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        Robot::from_spec(RobotSpec::from_toml_str(text, origin)?)
    }

    /// Reads and validates a robot from a TOML file.
    pub fn from_toml_file(path: &std::path::Path) -> Result<Self> {
        let text =
            std::fs::read_to_string(path).map_err(|e| Error::Parse { origin: path.display().to_string(), message: e.to_string() })?;
        Robot::from_toml_str(&text, &path.display().to_string())
    }

    /// Validates a description and compiles it into a model. A spatial description (a
    /// `[spatial]` table) is refused: it is a [`crate::SpatialRobot`].
    pub fn from_spec(spec: RobotSpec) -> Result<Self> {
        if spec.spatial.is_some() {
            return Err(Error::invalid(
                "spatial",
                "this robot is spatial (it has a [spatial] table): build it as a SpatialRobot \
                 (xjoint.SpatialRobot in Python); the planar algorithms do not take spatial robots",
            ));
        }
        let n = check_counts(&spec)?;
        crate::model::contact::compile_obstacles(&spec.obstacles)?;
        let robot = Self::compile(spec, &vec![0.0; n])?;
        robot.check_finite_model()?;
        Ok(robot)
    }

    /// Every quantity of the model finite at the straight pose and at +-60 degrees: each
    /// parameter is finite, but magnitudes such as `diagonal_length = 1e300` overflow the
    /// model's squares and products (an end effector at [nan, inf]); refused here, once, by
    /// the quantity that overflows, rather than later by whatever meets the NaN.
    fn check_finite_model(&self) -> Result<()> {
        if self.pulley_contact == PulleyContact::Taut {
            // magnitudes, not poses: checked on the wrapped model, whose lengths exist at every
            // pose (the taut one refuses curled poses, as 60 degrees at every joint of a long chain)
            let mut wrapped = self.clone();
            wrapped.pulley_contact = PulleyContact::Wrapped;
            return wrapped.check_finite_model();
        }
        let mut data = self.create_data();
        let overflow = "a parameter's magnitude overflows the model (lengths in m, masses in kg, stiffnesses in N m/rad: \
                        check the description's values)";
        for angle in [0.0, 60f64.to_radians(), -60f64.to_radians()] {
            if let Err(e) = self.evaluate(&mut data, &vec![angle; self.n_joints], &vec![1.0; self.n_joints]) {
                return Err(Error::invalid("robot", format!("{e}: {overflow}")));
            }
            let quantities: [(&str, &[f64]); 8] = [
                ("the mass matrix", data.mass.as_slice()),
                ("the Coriolis and gravity terms", data.bias.as_slice()),
                ("the potential's gradient (gravity, springs)", data.potential_gradient.as_slice()),
                ("the friction", data.friction.as_slice()),
                ("the cable lengths", data.lengths.as_slice()),
                ("the cable matrix Z", data.z.as_slice()),
                ("the end effector", data.ee.as_slice()),
                ("the Jacobian", data.jacobian.as_slice()),
            ];
            if let Some((name, _)) = quantities.iter().find(|(_, v)| !v.iter().all(|x| x.is_finite())) {
                return Err(Error::invalid(
                    "robot",
                    format!("{name} is not finite at alpha = {:.0} deg for every joint: {overflow}", angle.to_degrees()),
                ));
            }
        }
        Ok(())
    }

    /// The validation and compilation of [`Robot::from_spec`] for joints bending in planes at
    /// `planes` [rad] (docs/spatial.rst): the in-plane part of a spatial robot, whose tendons
    /// around the axis cross each joint at r cos(theta - phi_i); zeros for planar robots.
    pub(crate) fn compile(spec: RobotSpec, planes: &[f64]) -> Result<Self> {
        // the steps in the order they check the description: the first error found is returned
        let n = check_counts(&spec)?;
        let geometry = compile_geometry(&spec.geometry)?;
        let masses = compile_masses(&spec.mass, n)?;
        let end_effector = compile_end_effector(&spec.end_effector)?;
        let springs = compile_springs(&spec.springs, n)?;
        let cables = compile_cables(&spec.cables, n, planes, geometry.short_length)?;
        let nc = cables.len();
        let pulleys = compile_pulleys(&spec.geometry, &cables)?;
        check_every_joint_driven(&cables, n, geometry.pulley_radius)?;
        let actuation = compile_actuation(&spec.actuation, &masses, &end_effector, n)?;
        let friction = compile_friction(&spec.friction, nc)?;
        let elasticity = compile_elasticity(spec.elasticity.as_ref(), nc)?;
        assemble(spec, Parts { n, geometry, masses, end_effector, springs, cables, pulleys, actuation, friction, elasticity })
    }
}

// The steps of `Robot::from_spec`, each checking (with messages naming the field) and
// compiling one part of the description.

/// The checked `[geometry]`, its pulley contact model aside (see `compile_pulleys`).
struct Geometry {
    diagonal_length: f64,
    short_length: f64,
    pulley_radius: f64,
    base_angle: f64,
    gravity: [f64; 2],
    alpha_limit: f64,
}

/// The checked `[mass]`.
struct Masses {
    short_bar_mass: f64,
    left_diagonal_mass: Vec<f64>,
    right_diagonal_mass: Vec<f64>,
    inertia_model: InertiaModel,
}

/// The checked `[end_effector]`.
struct EndEffector {
    ee_offset: f64,
    ee_mass: f64,
    ee_inertia: f64,
}

/// The checked `[springs]`, the free lengths of both sides resolved.
struct Springs {
    k_left: Vec<f64>,
    k_right: Vec<f64>,
    free_length_left: Vec<f64>,
    free_length_right: Vec<f64>,
}

/// The pulley contact model and the path of each cable over the pivots.
struct Pulleys {
    pulley_contact: PulleyContact,
    cable_paths: Vec<std::result::Result<CablePath, String>>,
}

/// The checked `[actuation]`.
struct Actuation {
    drum_radius: f64,
    gear_ratio: f64,
    motor_inertia: f64,
    f_min: f64,
    f_max: Option<f64>,
}

/// The checked `[friction]`.
struct Friction {
    f_v: f64,
    f_s: Vec<f64>,
    c_s: f64,
    capstan_mu: Vec<f64>,
    capstan_velocity: f64,
    motor_friction: MotorFriction,
}

/// Every checked part of a description, for `assemble`.
struct Parts {
    n: usize,
    geometry: Geometry,
    masses: Masses,
    end_effector: EndEffector,
    springs: Springs,
    cables: Vec<Cable>,
    pulleys: Pulleys,
    actuation: Actuation,
    friction: Friction,
    elasticity: Option<Elasticity>,
}

/// The counts of joints and cables, and the name; the number of joints n.
pub(crate) fn check_counts(spec: &RobotSpec) -> Result<usize> {
    let n = spec.joints;
    if n == 0 {
        return Err(Error::invalid("joints", "a robot needs at least one X-joint"));
    }
    // checked before anything is sized from the counts (an evaluation holds n x n matrices)
    if n > MAX_JOINTS {
        return Err(Error::invalid("joints", format!("at most {MAX_JOINTS} X-joints (xjoint::MAX_JOINTS), got {n}")));
    }
    if spec.cables.len() > MAX_CABLES {
        return Err(Error::invalid("cables", format!("at most {MAX_CABLES} cables (xjoint::MAX_CABLES), got {}", spec.cables.len())));
    }
    if spec.name.trim().is_empty() {
        return Err(Error::invalid("name", "must not be empty"));
    }
    Ok(n)
}

/// The bars, pulley radius, base angle, gravity and joint range.
fn compile_geometry(g: &crate::model::spec::GeometrySpec) -> Result<Geometry> {
    let l = positive("geometry.diagonal_length", g.diagonal_length)?;
    let b = positive("geometry.short_length", g.short_length)?;
    if l <= b {
        return Err(Error::invalid("geometry.diagonal_length", format!("an X-joint needs L > b, got L = {l} and b = {b}")));
    }
    let r = non_negative("geometry.pulley_radius", g.pulley_radius)?;
    // The side lengths are shortest at |alpha| = 90 deg (the range the papers
    // consider); a pulley must stay smaller than the side (seed 003 Eqs. 3-4).
    let shortest_side = (l * l - b * b / 2.0).sqrt() - b / 2f64.sqrt();
    if r >= shortest_side {
        return Err(Error::invalid(
            "geometry.pulley_radius",
            format!("must be smaller than the shortest side length {shortest_side:.4} m, got {r}"),
        ));
    }
    let base_angle = match (g.base_angle, g.base_angle_deg) {
        (Some(_), Some(_)) => return Err(Error::invalid("geometry.base_angle_deg", "give base_angle or base_angle_deg, not both")),
        (Some(a), None) => finite("geometry.base_angle", a)?,
        (None, Some(a)) => finite("geometry.base_angle_deg", a)?.to_radians(),
        (None, None) => 0.0,
    };
    let gravity = [finite("geometry.gravity[0]", g.gravity[0])?, finite("geometry.gravity[1]", g.gravity[1])?];
    let limit = positive("geometry.joint_limit_deg", g.joint_limit_deg)?;
    if limit >= 180.0 {
        return Err(Error::invalid("geometry.joint_limit_deg", format!("must be < 180 deg, got {limit}")));
    }
    let alpha_limit = limit.to_radians();
    Ok(Geometry { diagonal_length: l, short_length: b, pulley_radius: r, base_angle, gravity, alpha_limit })
}

/// The bar masses (one value or one per joint) and the inertia model.
fn compile_masses(m: &crate::model::spec::MassSpec, n: usize) -> Result<Masses> {
    let short_bar_mass = non_negative("mass.short_bar", m.short_bar)?;
    let left_diagonal_mass = per_item("mass.left_diagonal_bar", &m.left_diagonal_bar, n, "joint", non_negative)?;
    let right_diagonal_mass = per_item("mass.right_diagonal_bar", &m.right_diagonal_bar, n, "joint", non_negative)?;
    let inertia_model = match m.inertia.as_str() {
        "rod" => InertiaModel::Rod,
        "point" => InertiaModel::Point,
        other => return Err(Error::invalid("mass.inertia", format!("unknown inertia model '{other}'; use \"rod\" or \"point\""))),
    };
    Ok(Masses { short_bar_mass, left_diagonal_mass, right_diagonal_mass, inertia_model })
}

/// The end-effector point's offset, mass and inertia.
fn compile_end_effector(ee: &crate::model::spec::EndEffectorSpec) -> Result<EndEffector> {
    let ee_offset = finite("end_effector.offset", ee.offset)?;
    let ee_mass = non_negative("end_effector.mass", ee.mass)?;
    let ee_inertia = non_negative("end_effector.inertia", ee.inertia)?;
    Ok(EndEffector { ee_offset, ee_mass, ee_inertia })
}

/// The springs' stiffnesses and free lengths, one value or one per joint.
fn compile_springs(s: &crate::model::spec::SpringSpec, n: usize) -> Result<Springs> {
    let k_left = per_item("springs.k_left", &s.k_left, n, "joint", non_negative)?;
    let k_right = per_item("springs.k_right", &s.k_right, n, "joint", non_negative)?;
    let free = per_item("springs.free_length", &s.free_length, n, "joint", non_negative)?;
    let free_length_left = match &s.free_length_left {
        Some(v) => per_item("springs.free_length_left", v, n, "joint", non_negative)?,
        None => free.clone(),
    };
    let free_length_right = match &s.free_length_right {
        Some(v) => per_item("springs.free_length_right", v, n, "joint", non_negative)?,
        None => free,
    };
    Ok(Springs { k_left, k_right, free_length_left, free_length_right })
}

/// The cables: at least one, named and uniquely, each route compiled into segments.
fn compile_cables(specs: &[crate::model::spec::CableSpec], n: usize, planes: &[f64], short_length: f64) -> Result<Vec<Cable>> {
    if specs.is_empty() {
        return Err(Error::invalid("cables", "a robot needs at least one cable"));
    }
    let mut cables = Vec::with_capacity(specs.len());
    for (j, c) in specs.iter().enumerate() {
        let field = format!("cables[{j}] ('{}')", c.name);
        if c.name.trim().is_empty() {
            return Err(Error::invalid(format!("cables[{j}].name"), "must not be empty"));
        }
        if specs[..j].iter().any(|o| o.name == c.name) {
            return Err(Error::invalid(format!("{field}.name"), "two cables have this name"));
        }
        cables.push(crate::model::cables::compile_route(&field, c, n, planes, short_length)?);
    }
    Ok(cables)
}

/// The pulley contact model and each cable's path over the pivots (a continuous
/// path for every cable when they are taut).
fn compile_pulleys(g: &crate::model::spec::GeometrySpec, cables: &[Cable]) -> Result<Pulleys> {
    let pulley_contact = PulleyContact::from_word("geometry.pulley_contact", g.pulley_contact.as_deref())?;
    let cable_paths: Vec<_> = cables.iter().map(cable_path).collect();
    if pulley_contact == PulleyContact::Taut {
        if let Some((j, why)) = cable_paths.iter().enumerate().find_map(|(j, p)| p.as_ref().err().map(|w| (j, w))) {
            return Err(Error::invalid(
                format!("cables[{j}] ('{}').route", cables[j].name),
                format!("{why} (needed by geometry.pulley_contact = \"taut\")"),
            ));
        }
    }
    Ok(Pulleys { pulley_contact, cable_paths })
}

/// Some cable acts on each of the n joints (pulley radius r).
fn check_every_joint_driven(cables: &[Cable], n: usize, r: f64) -> Result<()> {
    for i in 0..n {
        let acting = cables.iter().any(|c| match c.segments[i] {
            Segment::None => false,
            Segment::DiagonalLeft | Segment::DiagonalRight => r > 0.0,
            _ => true,
        });
        if !acting {
            return Err(Error::invalid(
                format!("cables (joint {})", i + 1),
                "no cable acts on this joint: route at least one cable along one of its sides \
                 (a diagonal routing gives no torque when pulley_radius = 0)",
            ));
        }
    }
    Ok(())
}

/// The drums, gears, motor inertia (against the mass of the bars of n joints and the
/// end effector) and tension limits.
fn compile_actuation(a: &crate::model::spec::ActuationSpec, masses: &Masses, end_effector: &EndEffector, n: usize) -> Result<Actuation> {
    let drum_radius = positive("actuation.drum_radius", a.drum_radius)?;
    let gear_ratio = positive("actuation.gear_ratio", a.gear_ratio)?;
    let motor_inertia = non_negative("actuation.motor_inertia", a.motor_inertia)?;
    // the motors' inertia enters the mass matrix reflected on the cables, J (G / r)^2 [kg]:
    // beyond 1e8 times the bars' mass the bars' terms are lost in its rounding and the mass
    // matrix no longer factors (seen as "not positive definite" before this check)
    let bars = masses.short_bar_mass * n as f64
        + masses.left_diagonal_mass.iter().sum::<f64>()
        + masses.right_diagonal_mass.iter().sum::<f64>()
        + end_effector.ee_mass;
    let reflected = motor_inertia * (gear_ratio / drum_radius).powi(2);
    if bars > 0.0 && !(reflected <= MAX_REFLECTED_INERTIA_RATIO * bars) {
        return Err(Error::invalid(
            "actuation.motor_inertia",
            format!(
                "{motor_inertia:e} kg m^2 reflects {reflected:.3e} kg on each cable (motor_inertia (gear_ratio / drum_radius)^2), \
                 more than {MAX_REFLECTED_INERTIA_RATIO:e} times the bars' {bars:.3} kg: the mass matrix would be too \
                 ill-conditioned to factor (a motor's inertia is of the order of 1e-6 to 1e-3 kg m^2)"
            ),
        ));
    }
    let f_min = non_negative("actuation.f_min", a.f_min)?;
    let f_max = match a.f_max {
        Some(v) => {
            positive("actuation.f_max", v)?;
            if v <= f_min {
                return Err(Error::invalid("actuation.f_max", format!("must be > f_min = {f_min}, got {v}")));
            }
            Some(v)
        }
        None => None,
    };
    Ok(Actuation { drum_radius, gear_ratio, motor_inertia, f_min, f_max })
}

/// The joints' viscous friction, the motors' friction and the capstan friction of nc cables.
fn compile_friction(fr: &crate::model::spec::FrictionSpec, nc: usize) -> Result<Friction> {
    let f_v = non_negative("friction.f_v", fr.f_v)?;
    let f_s = match &fr.f_s {
        Some(v) => per_item("friction.f_s", v, nc, "cable", non_negative)?,
        None => vec![0.0; nc],
    };
    let c_s = positive("friction.c_s", fr.c_s)?;
    let capstan_mu = match &fr.capstan_mu {
        Some(v) => per_item("friction.capstan_mu", v, nc, "cable", non_negative)?,
        None => vec![0.0; nc],
    };
    if let Some((j, mu)) = capstan_mu.iter().enumerate().find(|(_, &mu)| mu > 2.0) {
        return Err(Error::invalid(
            format!("friction.capstan_mu[{j}]"),
            format!("a cable-pulley friction coefficient is at most 2 (typically 0.05-0.3), got {mu}"),
        ));
    }
    let capstan_velocity = positive("friction.capstan_velocity", fr.capstan_velocity.unwrap_or(1e-3))?;
    let motor_friction = motor_friction(fr, &f_s, nc)?;
    Ok(Friction { f_v, f_s, c_s, capstan_mu, capstan_velocity, motor_friction })
}

/// The elastic cables' parameters (one value or one per cable), if any.
fn compile_elasticity(e: Option<&crate::model::spec::ElasticitySpec>, nc: usize) -> Result<Option<Elasticity>> {
    Ok(match e {
        Some(e) => Some(Elasticity {
            k: per_item("elasticity.k", &e.k, nc, "cable", positive)?,
            lambda: per_item("elasticity.lambda", &e.lambda, nc, "cable", non_negative)?,
            c_a: per_item("elasticity.c_a", &e.c_a, nc, "cable", non_negative)?,
        }),
        None => None,
    })
}

/// The robot of the checked parts of `spec`, its fingerprint and its cable lengths at alpha = 0.
fn assemble(spec: RobotSpec, parts: Parts) -> Result<Robot> {
    let Parts { n, geometry, masses, end_effector, springs, cables, pulleys, actuation, friction, elasticity } = parts;
    let Geometry { diagonal_length, short_length, pulley_radius, base_angle, gravity, alpha_limit } = geometry;
    let Masses { short_bar_mass, left_diagonal_mass, right_diagonal_mass, inertia_model } = masses;
    let EndEffector { ee_offset, ee_mass, ee_inertia } = end_effector;
    let Springs { k_left, k_right, free_length_left, free_length_right } = springs;
    let Pulleys { pulley_contact, cable_paths } = pulleys;
    let Actuation { drum_radius, gear_ratio, motor_inertia, f_min, f_max } = actuation;
    let Friction { f_v, f_s, c_s, capstan_mu, capstan_velocity, motor_friction } = friction;
    let mut robot = Robot {
        n_joints: n,
        diagonal_length,
        short_length,
        pulley_radius,
        pulley_contact,
        cable_paths,
        base_angle,
        base_trig: (base_angle.cos(), base_angle.sin()),
        gravity,
        alpha_limit,
        short_bar_mass,
        left_diagonal_mass,
        right_diagonal_mass,
        inertia_model,
        ee_offset,
        ee_mass,
        ee_inertia,
        k_left,
        k_right,
        free_length_left,
        free_length_right,
        cables,
        drum_radius,
        gear_ratio,
        motor_inertia,
        f_min,
        f_max,
        f_v,
        f_s,
        c_s,
        capstan_mu,
        capstan_velocity,
        motor_friction,
        elasticity,
        lengths_at_zero: Vec::new(),
        fingerprint: {
            use std::hash::{Hash, Hasher};
            // DefaultHasher::new() has fixed keys; Debug prints every f64 exactly
            let mut hasher = std::collections::hash_map::DefaultHasher::new();
            format!("{spec:?}").hash(&mut hasher);
            hasher.finish()
        },
        spec,
    };
    let zero = vec![0.0; n];
    robot.lengths_at_zero = robot.cable_lengths(&zero)?;
    Ok(robot)
}

impl Robot {
    /// The description this robot was built from (for `replace`-style edits).
    pub fn spec(&self) -> &RobotSpec {
        &self.spec
    }

    /// Short name of the robot, from the description.
    pub fn name(&self) -> &str {
        &self.spec.name
    }
    /// Number of X-joints n.
    pub fn n_joints(&self) -> usize {
        self.n_joints
    }
    /// Number of cables.
    pub fn n_cables(&self) -> usize {
        self.cables.len()
    }
    /// The compiled cables, in the order of the tension vector f.
    pub fn cables(&self) -> &[Cable] {
        &self.cables
    }
    /// Diagonal bar length L [m].
    pub fn diagonal_length(&self) -> f64 {
        self.diagonal_length
    }
    /// Short (base and top) bar length b [m].
    pub fn short_length(&self) -> f64 {
        self.short_length
    }
    /// Radius r of the pulleys at the bar tips [m]; 0 for point routing.
    pub fn pulley_radius(&self) -> f64 {
        self.pulley_radius
    }
    /// Which pulleys the cables are taken to touch (see [`crate::model::pulleys`]).
    pub fn pulley_contact_model(&self) -> PulleyContact {
        self.pulley_contact
    }
    /// Orientation of the base bar [rad], counter-clockwise from the x axis.
    pub fn base_angle(&self) -> f64 {
        self.base_angle
    }
    /// Gravity vector [g_x, g_y] in the base frame [m/s^2].
    pub fn gravity(&self) -> [f64; 2] {
        self.gravity
    }
    /// Joint range: |alpha_i| <= alpha_limit [rad].
    pub fn alpha_limit(&self) -> f64 {
        self.alpha_limit
    }
    /// Offset h_o of the end-effector point along the normal of the last top bar [m].
    pub fn ee_offset(&self) -> f64 {
        self.ee_offset
    }
    /// Point mass at the end-effector point [kg].
    pub fn ee_mass(&self) -> f64 {
        self.ee_mass
    }
    /// Rotational inertia of the end effector about its centre of mass [kg m^2].
    pub fn ee_inertia(&self) -> f64 {
        self.ee_inertia
    }
    /// A hash of the description, equal for equal robots (`==` compares it too): what a
    /// hash table of robots may key on. Stable within a process, not across Rust versions.
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }
    /// Stiffness of the left spring of each joint [N/m].
    pub fn k_left(&self) -> &[f64] {
        &self.k_left
    }
    /// Stiffness of the right spring of each joint [N/m].
    pub fn k_right(&self) -> &[f64] {
        &self.k_right
    }
    /// Free length of the left spring of each joint [m].
    pub fn free_length_left(&self) -> &[f64] {
        &self.free_length_left
    }
    /// Free length of the right spring of each joint [m].
    pub fn free_length_right(&self) -> &[f64] {
        &self.free_length_right
    }
    /// Mass of one short bar (the top bar of each joint) [kg].
    pub fn short_bar_mass(&self) -> f64 {
        self.short_bar_mass
    }
    /// Mass of the left diagonal bar (A-D) of each joint [kg].
    pub fn left_diagonal_mass(&self) -> &[f64] {
        &self.left_diagonal_mass
    }
    /// Mass of the right diagonal bar (B-C) of each joint [kg].
    pub fn right_diagonal_mass(&self) -> &[f64] {
        &self.right_diagonal_mass
    }
    /// How the rotary inertia of the bars is modelled.
    pub fn inertia_model(&self) -> InertiaModel {
        self.inertia_model
    }
    /// Drum (winch) radius r_d [m].
    pub fn drum_radius(&self) -> f64 {
        self.drum_radius
    }
    /// Gear ratio R between motor and drum.
    pub fn gear_ratio(&self) -> f64 {
        self.gear_ratio
    }
    /// Inertia I_a of one motor at the motor shaft [kg m^2] (seed 003 Eq. 24).
    pub fn motor_inertia(&self) -> f64 {
        self.motor_inertia
    }
    /// Lowest tension the controllers may ask for [N].
    pub fn f_min(&self) -> f64 {
        self.f_min
    }
    /// Highest tension a motor can give [N]; `None`: unbounded.
    pub fn f_max(&self) -> Option<f64> {
        self.f_max
    }
    /// Viscous friction constant of the X-joint pivots f_v [N m s/rad] (seed 001 §2.2).
    pub fn f_v(&self) -> f64 {
        self.f_v
    }
    /// Dry friction f_s of each cable's motor [N] at the cable (seed 003 Eq. 37).
    pub fn f_s(&self) -> &[f64] {
        &self.f_s
    }
    /// Slope c_s of the arctangent dry-friction model [s/rad] (seed 003 Eq. 37).
    pub fn c_s(&self) -> f64 {
        self.c_s
    }
    /// Cable-pulley friction coefficient mu of each cable (0: no capstan friction).
    pub fn capstan_mu(&self) -> &[f64] {
        &self.capstan_mu
    }
    /// The motors' friction law (seed 003 Eq. 37 by default) and its parameters.
    pub fn motor_friction(&self) -> &MotorFriction {
        &self.motor_friction
    }
    /// Whether some cable has capstan friction.
    pub fn has_capstan(&self) -> bool {
        self.capstan_mu.iter().any(|&mu| mu > 0.0)
    }
    /// Elastic cable parameters; `None` for rigid cables.
    pub fn elasticity(&self) -> Option<&Elasticity> {
        self.elasticity.as_ref()
    }

    /// Joint angles given to the model: n finite values in (-pi, pi), the range of an X-joint
    /// (at +-pi its bars fold onto each other; beyond, the formulas would repeat themselves).
    pub(crate) fn check_alpha(&self, alpha: &[f64]) -> Result<()> {
        crate::error::check_vector("alpha", alpha, self.n_joints)?;
        match alpha.iter().position(|a| a.abs() >= std::f64::consts::PI) {
            Some(i) => Err(Error::input(
                format!("alpha[{i}]"),
                format!("an X-joint's angle is in (-pi, pi) rad, got {} rad ({:.1} deg)", alpha[i], alpha[i].to_degrees()),
            )),
            None => Ok(()),
        }
    }
}
