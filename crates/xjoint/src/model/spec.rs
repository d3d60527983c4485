//! The robot description as written in a TOML file (see `robots/*.toml`).
//!
//! `RobotSpec` is plain data: it is what a file says, field by field, and it
//! serialises back to TOML. `Robot::from_spec` validates it and compiles it
//! into the immutable model. Unknown keys are rejected by serde
//! (`deny_unknown_fields`), so a misspelt key never goes unnoticed.

use serde::{Deserialize, Serialize};

/// A value given once for every joint (or cable), or one value each.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum PerItem {
    /// One value for every item.
    Same(f64),
    /// One value per item, in order.
    Each(Vec<f64>),
}

impl PerItem {
    /// Expands to `n` values; `None` if a list of the wrong length was given.
    pub fn expand(&self, n: usize) -> Option<Vec<f64>> {
        match self {
            PerItem::Same(v) => Some(vec![*v; n]),
            PerItem::Each(v) if v.len() == n => Some(v.clone()),
            PerItem::Each(_) => None,
        }
    }

    /// Number of values given as a list; `None` for a single value.
    pub fn len_given(&self) -> Option<usize> {
        match self {
            PerItem::Same(_) => None,
            PerItem::Each(v) => Some(v.len()),
        }
    }
}

impl<'de> Deserialize<'de> for PerItem {
    fn deserialize<Dz: serde::Deserializer<'de>>(d: Dz) -> Result<Self, Dz::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = PerItem;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number, or an array of numbers with one value per item")
            }
            fn visit_f64<E>(self, v: f64) -> Result<PerItem, E> {
                Ok(PerItem::Same(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<PerItem, E> {
                Ok(PerItem::Same(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<PerItem, E> {
                Ok(PerItem::Same(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<PerItem, A::Error> {
                let mut out = Vec::new();
                while let Some(x) = seq.next_element::<Number>()? {
                    out.push(x.0);
                }
                Ok(PerItem::Each(out))
            }
        }
        d.deserialize_any(Visitor)
    }
}

/// A number written either as an integer or as a float in TOML.
struct Number(f64);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<Dz: serde::Deserializer<'de>>(d: Dz) -> Result<Self, Dz::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = Number;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E>(self, v: f64) -> Result<Number, E> {
                Ok(Number(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
        }
        d.deserialize_any(Visitor)
    }
}

/// A table of the description, and only a table: serde would otherwise read an array
/// positionally as the table's fields (`actuation = [0.013, 1.0]`).
fn table<'de, D: serde::Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<T, D::Error> {
    struct TableVisitor<T>(std::marker::PhantomData<T>);
    impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for TableVisitor<T> {
        type Value = T;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a table")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
            T::deserialize(serde::de::value::MapAccessDeserializer::new(map))
        }
    }
    d.deserialize_map(TableVisitor(std::marker::PhantomData))
}

/// [`table`] of an optional table.
fn optional_table<'de, D: serde::Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Option<T>, D::Error> {
    table(d).map(Some)
}

/// An array of tables (`[[cables]]`), each only a table.
fn tables<'de, D: serde::Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Vec<T>, D::Error> {
    struct Table<T>(T);
    impl<'de, T: Deserialize<'de>> Deserialize<'de> for Table<T> {
        fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            table(d).map(Table)
        }
    }
    Vec::<Table<T>>::deserialize(d).map(|v| v.into_iter().map(|t| t.0).collect())
}

/// The whole description of a robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Short name, e.g. "3j3c-prototype".
    pub name: String,
    /// One-line description of the robot.
    #[serde(default)]
    pub description: String,
    /// Where the numbers come from (paper, table, section).
    #[serde(default)]
    pub source: String,
    /// Number of X-joints, from the base (joint 1) to the end effector.
    pub joints: usize,
    /// Bar lengths, pulleys, base orientation, joint range and gravity.
    #[serde(deserialize_with = "table")]
    pub geometry: GeometrySpec,
    /// Masses of the bars and their inertia model.
    #[serde(deserialize_with = "table")]
    pub mass: MassSpec,
    /// End-effector point and body; absent means none (all zero).
    #[serde(default, deserialize_with = "table")]
    pub end_effector: EndEffectorSpec,
    /// The springs on the sides of each joint.
    #[serde(deserialize_with = "table")]
    pub springs: SpringSpec,
    /// The cables, in the order of the tension vector f.
    #[serde(deserialize_with = "tables")]
    pub cables: Vec<CableSpec>,
    /// Drums, gears, motor inertia and tension limits.
    #[serde(deserialize_with = "table")]
    pub actuation: ActuationSpec,
    /// Joint and motor friction; absent means none.
    #[serde(default, deserialize_with = "table")]
    pub friction: FrictionSpec,
    /// Elastic cables (seed 003 Eqs. 39, 54); absent means rigid cables.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "optional_table")]
    pub elasticity: Option<ElasticitySpec>,
    /// A spatial robot (docs/spatial.rst): the joints' planes, a base revolute joint, gravity in
    /// 3D; absent means a planar robot. Built by [`crate::SpatialRobot`], refused by
    /// [`crate::Robot::from_spec`].
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "optional_table")]
    pub spatial: Option<SpatialSpec>,
    /// Fixed obstacles in the robot's plane (`[[obstacles]]`, docs/contact.rst): half-planes,
    /// circles, capsules, segments, boxes; absent means none.
    #[serde(default, skip_serializing_if = "Vec::is_empty", deserialize_with = "tables")]
    pub obstacles: Vec<crate::model::contact::ObstacleSpec>,
}

/// `[spatial]`: what makes a robot spatial (docs/spatial.rst).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpatialSpec {
    /// The bending plane of each joint, turned by phi_i about the chain's local axis [deg]
    /// (one value or one per joint; 0: the planar robots' plane).
    #[serde(default = "zero_per_item")]
    pub joint_planes_deg: PerItem,
    /// Gravity in the base frame [m/s^2], [g_x, g_y, g_z]; default: `[geometry] gravity` with g_z = 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<Vec<f64>>,
    /// The base revolute joint (angle psi, first in the state); absent means a fixed base.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "optional_table")]
    pub base: Option<BaseSpec>,
}

/// `[spatial.base]`: the base revolute joint and its motor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseSpec {
    /// Axis of the base joint in the base frame (normalised); default [0, 1, 0], vertical.
    #[serde(default = "default_base_axis")]
    pub axis: Vec<f64>,
    /// Inertia about the axis of what turns below joint 1 (turntable, base bar, the motor's
    /// rotor reflected through its gear) [kg m^2].
    pub inertia: f64,
    /// Viscous friction of the base joint and its motor [N m s/rad]; default 0.
    #[serde(default)]
    pub viscous: f64,
    /// Torque limit of the base motor [N m]; absent means unlimited.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_max: Option<f64>,
}

fn default_base_axis() -> Vec<f64> {
    vec![0.0, 1.0, 0.0]
}

/// `around = { angle_deg, radius }` of a cable: a tendon placed around the chain's axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AroundSpec {
    /// Angular position theta about the local axis [deg]: 0 on the right side (+x), 180 on the left.
    pub angle_deg: f64,
    /// Distance of the guides from the axis [m] (at most b / 2).
    pub radius: f64,
}

/// `[geometry]`: the bars, pulleys, base orientation, joint range and gravity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometrySpec {
    /// Diagonal bar length L [m].
    pub diagonal_length: f64,
    /// Short (base and top) bar length b [m].
    pub short_length: f64,
    /// Radius r of the cable pulleys at the bar tips [m]; 0 for point routing.
    #[serde(default)]
    pub pulley_radius: f64,
    /// Which pulleys a cable touches: "wrapped" (default: every pulley on its route, seed 003
    /// Eqs. 3-6) or "taut" (only those a taut cable touches; see `model::pulleys`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pulley_contact: Option<String>,
    /// Orientation of the base bar [rad], counter-clockwise from the x axis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_angle: Option<f64>,
    /// Same as `base_angle`, in degrees (give one or the other).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_angle_deg: Option<f64>,
    /// Joint range |alpha| <= joint_limit_deg [deg]; default 90 (seed 001 §2.1).
    #[serde(default = "default_joint_limit")]
    pub joint_limit_deg: f64,
    /// Gravity vector in the base frame [m/s^2]; default (0, -9.81).
    #[serde(default = "default_gravity", deserialize_with = "gravity_vector")]
    pub gravity: [f64; 2],
}

fn default_joint_limit() -> f64 {
    90.0
}

/// Exactly [g_x, g_y]: serde's fixed-size arrays would take the first two of a longer list.
fn gravity_vector<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<[f64; 2], D::Error> {
    let v: Vec<Number> = Vec::deserialize(d)?;
    // a length check and indices, not a slice pattern (`match v[..] { [Number(x), Number(y)] ..`):
    // with rustc 1.95's thin LTO the pattern's read went out of bounds in the doctests' binaries
    // (SIGSEGV here, in every doctest loading a preset), an LLVM miscompile of the kind of
    // rust-lang/rust#159035 (out-of-bounds reads since 1.87, fixed upstream)
    if v.len() != 2 {
        return Err(serde::de::Error::custom(format!("expected [g_x, g_y] (m/s^2), got {} values", v.len())));
    }
    Ok([v[0].0, v[1].0])
}

fn default_gravity() -> [f64; 2] {
    [0.0, -9.81]
}

/// `[mass]`: masses of the bars and their inertia model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassSpec {
    /// Mass of one short bar (the top bar of each joint) [kg].
    pub short_bar: f64,
    /// Mass of the left diagonal bar (A-D, angle phi) of each joint [kg].
    pub left_diagonal_bar: PerItem,
    /// Mass of the right diagonal bar (B-C, angle psi) of each joint [kg].
    pub right_diagonal_bar: PerItem,
    /// How bar inertia is modelled: "rod" (uniform slender bar, m l^2 / 12
    /// about its centre) or "point" (mass at the bar centre, no rotary inertia).
    #[serde(default = "default_inertia")]
    pub inertia: String,
}

fn default_inertia() -> String {
    "rod".into()
}

/// `[end_effector]`: the end-effector point and the body carried there.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndEffectorSpec {
    /// Offset h_o of the end-effector point along the normal of the last top bar [m].
    #[serde(default)]
    pub offset: f64,
    /// Point mass at the end-effector point [kg] (e.g. a force sensor).
    #[serde(default)]
    pub mass: f64,
    /// Rotary inertia of the end-effector body about its point [kg m^2].
    #[serde(default)]
    pub inertia: f64,
}

/// `[springs]`: the two springs of each joint, along its left and right sides.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringSpec {
    /// Stiffness of the left spring of each joint [N/m].
    pub k_left: PerItem,
    /// Stiffness of the right spring of each joint [N/m].
    pub k_right: PerItem,
    /// Free length of the springs [m] (both sides unless overridden below).
    pub free_length: PerItem,
    /// Free length of the left springs [m]; absent means `free_length`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_length_left: Option<PerItem>,
    /// Free length of the right springs [m]; absent means `free_length`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_length_right: Option<PerItem>,
}

/// `[[cables]]`: one cable and its route.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CableSpec {
    /// Name of the cable (its colour in the papers' figures, usually).
    pub name: String,
    /// Colour used in drawings (any matplotlib colour); defaults to the name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<String>,
    /// How the cable crosses each joint, from joint 1 to joint n: "none",
    /// "left", "right", "diagonal" (strut-routed along the diagonal bar of its
    /// own side), "diagonal-left" or "diagonal-right" (seed 003 §3.1), or "around" for a
    /// tendon placed around the axis (`around`).
    pub route: Vec<String>,
    /// Joint (1-based, as in the papers) whose top bar the cable is attached
    /// to; by default the last joint the cable crosses.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attach_joint: Option<usize>,
    /// A tendon around the chain's axis (docs/spatial.rst): its guides' angular position and
    /// radius; its route words are "around", then "none" above its attachment joint.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "optional_table")]
    pub around: Option<AroundSpec>,
}

/// `[actuation]`: the motors, their drums and the tension limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuationSpec {
    /// Drum (winch) radius r_d [m].
    pub drum_radius: f64,
    /// Gear ratio R between motor and drum (1 for a direct drive).
    #[serde(default = "one")]
    pub gear_ratio: f64,
    /// Inertia I_a of one motor at the motor shaft [kg m^2] (seed 003 Eq. 24).
    #[serde(default)]
    pub motor_inertia: f64,
    /// Lowest tension the controllers may ask for [N].
    #[serde(default)]
    pub f_min: f64,
    /// Highest tension a motor can give [N]; absent means unbounded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f_max: Option<f64>,
}

fn one() -> f64 {
    1.0
}

/// `[friction]`: the joints' viscous friction, the motors' friction and the capstan friction on the pulleys.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// Viscous friction constant of the X-joint pivots f_v [N m s/rad] (seed 001 §2.2).
    #[serde(default)]
    pub f_v: f64,
    /// Dry friction of each geared motor f_s [N] at the cable (seed 003 Eq. 37).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f_s: Option<PerItem>,
    /// Slope c_s of the arctangent dry-friction model [s/rad] (seed 003 Eq. 37).
    #[serde(default = "default_c_s")]
    pub c_s: f64,
    /// Friction coefficient mu between each cable and its pulleys (capstan: t_out = t_in
    /// exp(-mu theta) in the direction of sliding); one value or one per cable; default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub capstan_mu: Option<PerItem>,
    /// Sliding speed v_0 [m/s] of the regularised sign tanh(v / v_0) of the capstan friction
    /// in the dynamics; default 1e-3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub capstan_velocity: Option<f64>,
    /// Law of the motors' friction: "atan" (default, seed 003 Eq. 37), "stribeck"
    /// (g(v) tanh(v / v_eps) + f_visc v, the Stribeck level g(v) = f_s + (f_b - f_s)
    /// exp(-(v / v_s)^2): a breakaway level f_b at low speed falling to f_s) or "lugre"
    /// (with bristle dynamics; its steady state at constant speed g(v) sign(v) + f_visc v
    /// is the Stribeck law's curve for |v| >= 10 v_eps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_model: Option<String>,
    /// Stribeck and LuGre: the breakaway friction f_b [N] at zero speed (default f_s), per cable or one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f_breakaway: Option<PerItem>,
    /// Stribeck and LuGre: the Stribeck speed v_s of the motors [rad/s] (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stribeck_velocity: Option<f64>,
    /// Stribeck: the speed v_eps [rad/s at the motor] over which the law's sign is
    /// regularised, tanh(v / v_eps) (default stribeck_velocity / 100). The slope f_b / v_eps
    /// at rest acts as viscous friction on the motor: a simulation refuses a plant step
    /// too long for it and names the substeps it needs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stribeck_regularisation: Option<f64>,
    /// Stribeck and LuGre: the motors' viscous friction [N s/rad] at the cable (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_viscous: Option<PerItem>,
    /// LuGre: the bristles' stiffness sigma_0 [N/rad] and damping sigma_1 [N s/rad].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lugre_sigma0: Option<PerItem>,
    /// LuGre: the bristles' damping sigma_1 [N s/rad] (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lugre_sigma1: Option<PerItem>,
}

impl Default for FrictionSpec {
    fn default() -> Self {
        FrictionSpec {
            f_v: 0.0,
            f_s: None,
            c_s: default_c_s(),
            capstan_mu: None,
            capstan_velocity: None,
            motor_model: None,
            f_breakaway: None,
            stribeck_velocity: None,
            stribeck_regularisation: None,
            motor_viscous: None,
            lugre_sigma0: None,
            lugre_sigma1: None,
        }
    }
}

fn default_c_s() -> f64 {
    0.5
}

/// `[elasticity]`: elastic cables (seed 003 Eqs. 39, 54).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElasticitySpec {
    /// Cable stiffness k [N/m] (seed 003 Eq. 39).
    pub k: PerItem,
    /// Tension dependence lambda of the stiffness [1/m] (seed 003 Eq. 54); 0 for linear cables.
    #[serde(default = "zero_per_item")]
    pub lambda: PerItem,
    /// Cable damping c_a [N s/m] (seed 003 Eq. 39).
    #[serde(default = "zero_per_item")]
    pub c_a: PerItem,
}

fn zero_per_item() -> PerItem {
    PerItem::Same(0.0)
}

/// How many robot descriptions [`RobotSpec::from_toml_str`] has parsed in this process.
static TOML_PARSES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// How many robot descriptions have been parsed from TOML text in this process (every robot
/// read from a file, a string or a preset): a test hook showing which calls parse and which
/// reuse a validated robot (copies, pickles, `replace`).
pub fn toml_parses() -> usize {
    TOML_PARSES.load(std::sync::atomic::Ordering::Relaxed)
}

impl RobotSpec {
    /// Reads a description from TOML text; `origin` names the file in messages. The one
    /// parser of robot descriptions (counted by [`toml_parses`]).
    pub fn from_toml_str(text: &str, origin: &str) -> crate::Result<Self> {
        TOML_PARSES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        toml::from_str(text).map_err(|e| crate::Error::Parse { origin: origin.to_string(), message: e.to_string().trim_end().to_string() })
    }

    /// Writes the description as TOML.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a RobotSpec always serialises")
    }
}
