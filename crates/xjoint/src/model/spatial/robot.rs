//! [`SpatialRobot`]: a robot description with a `[spatial]` table, validated and compiled.

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::model::robot::{check_counts, finite, non_negative, per_item, positive, Robot};
use crate::model::spec::{PerItem, RobotSpec, SpatialSpec};

/// The spatial presets (TOML files under `robots/`, compiled in).
pub const SPATIAL_PRESETS: &[(&str, &str)] = &[
    ("4j3c-spatial", include_str!("../../../../../robots/4j3c-spatial.toml")),
    ("neck-6j4c-spatial", include_str!("../../../../../robots/neck-6j4c-spatial.toml")),
];

/// The base revolute joint and its motor (`[spatial.base]`).
#[derive(Clone, Debug, PartialEq)]
pub struct BaseJoint {
    /// Unit axis in the base frame (through the base bar's centre).
    pub axis: Vector3<f64>,
    /// Inertia about the axis of what turns below joint 1 [kg m^2].
    pub inertia: f64,
    /// Viscous friction [N m s/rad].
    pub viscous: f64,
    /// Torque limit of the motor [N m], if any.
    pub torque_max: Option<f64>,
}

/// A tendon placed around the chain's axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tendon {
    /// Angular position theta about the local axis [rad] (0: +x, the right side).
    pub angle: f64,
    /// Distance of its guides from the axis [m].
    pub radius: f64,
}

/// A validated spatial robot. Immutable: evaluation writes into a [`super::SpatialData`].
#[derive(Clone, Debug, PartialEq)]
pub struct SpatialRobot {
    spec: RobotSpec,
    /// The in-plane part: joints, bars, springs and cables (tendons around the axis at their
    /// in-plane coordinates), with the description's masses.
    pub(crate) planar: Robot,
    /// The same without masses and gravity: its evaluation gives Z, the lengths, the motors'
    /// reflected inertia, the springs and the pivots' friction, the laws the bodies do not carry.
    pub(crate) drive: Robot,
    /// phi_i [rad] and R_y(phi_i).
    pub(crate) planes: Vec<f64>,
    pub(crate) plane_rotations: Vec<Matrix3<f64>>,
    pub(crate) base: Option<BaseJoint>,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) tendons: Vec<Option<Tendon>>,
    pub(crate) fingerprint: u64,
}

/// R_y(a): the rotation by a about y (x goes to (cos a, 0, -sin a)).
pub(crate) fn rotation_y(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

fn vector3(field: &str, v: &[f64]) -> Result<Vector3<f64>> {
    if v.len() != 3 {
        return Err(Error::invalid(field, format!("expected 3 values [x, y, z], got {}", v.len())));
    }
    for (i, x) in v.iter().enumerate() {
        finite(&format!("{field}[{i}]"), *x)?;
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

impl SpatialRobot {
    /// Validates a description and compiles it. A description without `[spatial]` is the
    /// planar special case (every plane 0, no base, gravity in the plane).
    pub fn from_spec(spec: RobotSpec) -> Result<Self> {
        let n = check_counts(&spec)?;
        let spatial = spec.spatial.clone().unwrap_or(SpatialSpec { joint_planes_deg: PerItem::Same(0.0), gravity: None, base: None });
        let planes: Vec<f64> =
            per_item("spatial.joint_planes_deg", &spatial.joint_planes_deg, n, "joint", finite)?.iter().map(|d| d.to_radians()).collect();
        let mut planar_spec = spec.clone();
        planar_spec.spatial = None;
        let planar = Robot::compile(planar_spec.clone(), &planes)?;
        let mut drive_spec = planar_spec;
        drive_spec.mass.short_bar = 0.0;
        drive_spec.mass.left_diagonal_bar = PerItem::Same(0.0);
        drive_spec.mass.right_diagonal_bar = PerItem::Same(0.0);
        drive_spec.end_effector.mass = 0.0;
        drive_spec.end_effector.inertia = 0.0;
        drive_spec.geometry.gravity = [0.0, 0.0];
        let drive = Robot::compile(drive_spec, &planes)?;
        let gravity = match &spatial.gravity {
            Some(g) => vector3("spatial.gravity", g)?,
            None => Vector3::new(planar.gravity[0], planar.gravity[1], 0.0),
        };
        let base = match &spatial.base {
            None => None,
            Some(b) => {
                let axis = vector3("spatial.base.axis", &b.axis)?;
                let norm = axis.norm();
                if !(norm > 1e-12) {
                    return Err(Error::invalid("spatial.base.axis", "must not be zero"));
                }
                let torque_max = match b.torque_max {
                    Some(t) => Some(positive("spatial.base.torque_max", t)?),
                    None => None,
                };
                Some(BaseJoint {
                    axis: axis / norm,
                    inertia: non_negative("spatial.base.inertia", b.inertia)?,
                    viscous: non_negative("spatial.base.viscous", b.viscous)?,
                    torque_max,
                })
            }
        };
        let tendons =
            spec.cables.iter().map(|c| c.around.as_ref().map(|a| Tendon { angle: a.angle_deg.to_radians(), radius: a.radius })).collect();
        let fingerprint = {
            use std::hash::{Hash, Hasher};
            let mut hasher = std::collections::hash_map::DefaultHasher::new();
            format!("spatial {spec:?}").hash(&mut hasher);
            hasher.finish()
        };
        Ok(SpatialRobot {
            plane_rotations: planes.iter().map(|&p| rotation_y(p)).collect(),
            spec,
            planar,
            drive,
            planes,
            base,
            gravity,
            tendons,
            fingerprint,
        })
    }

    /// The planar robot as the special case of a spatial one (planes 0, no base).
    pub fn from_planar(robot: &Robot) -> Result<Self> {
        Self::from_spec(robot.spec().clone())
    }

    /// Reads and validates a description from TOML text (`origin` names it in messages).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        Self::from_spec(RobotSpec::from_toml_str(text, origin)?)
    }

    /// Names of the spatial presets.
    pub fn preset_names() -> Vec<&'static str> {
        SPATIAL_PRESETS.iter().map(|(n, _)| *n).collect()
    }

    /// The TOML text of a spatial preset.
    pub fn preset_text(name: &str) -> Result<&'static str> {
        SPATIAL_PRESETS
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| *t)
            .ok_or_else(|| Error::UnknownPreset { name: name.to_string(), known: Self::preset_names().join(", ") })
    }

    /// Loads a spatial preset.
    pub fn preset(name: &str) -> Result<Self> {
        Self::from_toml_str(Self::preset_text(name)?, &format!("preset {name}"))
    }

    /// The description it was built from.
    pub fn spec(&self) -> &RobotSpec {
        &self.spec
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.spec.name
    }

    /// The in-plane part (joints, masses, springs, cables): its joint geometry and cable laws
    /// are the spatial robot's; its planar dynamics are not.
    pub fn planar(&self) -> &Robot {
        &self.planar
    }

    /// Number of X-joints.
    pub fn n_joints(&self) -> usize {
        self.planar.n_joints()
    }

    /// Number of cables.
    pub fn n_cables(&self) -> usize {
        self.planar.n_cables()
    }

    /// Length of the state q: the joints, plus the base angle psi first when there is a base.
    pub fn n_dof(&self) -> usize {
        self.n_joints() + self.base_dof()
    }

    /// 1 with a base joint, 0 without: the index of alpha_1 in q.
    pub fn base_dof(&self) -> usize {
        usize::from(self.base.is_some())
    }

    /// The base joint, if any.
    pub fn base(&self) -> Option<&BaseJoint> {
        self.base.as_ref()
    }

    /// The joints' plane angles phi_i [rad].
    pub fn planes(&self) -> &[f64] {
        &self.planes
    }

    /// Gravity in the base frame [m/s^2].
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Per cable, its place around the axis (None for side-routed cables).
    pub fn tendons(&self) -> &[Option<Tendon>] {
        &self.tendons
    }

    /// A hash of the description (equal robots have equal fingerprints).
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }
}
