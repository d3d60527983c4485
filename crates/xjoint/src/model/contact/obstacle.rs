//! Obstacles: the `[[obstacles]]` tables of a robot file (serde) and their
//! validated form.
//!
//! ```toml
//! [[obstacles]]
//! shape = "half-plane"     # the solid side is behind the normal
//! point = [0.0, -0.01]
//! normal = [0.0, 1.0]
//!
//! [[obstacles]]
//! shape = "circle"
//! center = [-0.08, 0.09]
//! radius = 0.01
//!
//! [[obstacles]]
//! shape = "capsule"        # "segment": the same with radius 0
//! a = [-0.1, 0.2]
//! b = [0.1, 0.2]
//! radius = 0.002
//!
//! [[obstacles]]
//! shape = "box"
//! center = [0.1, 0.1]
//! half_extents = [0.02, 0.05]
//! angle_deg = 10.0
//! ```

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::model::contact::geometry::{norm, scale, CoreBox, V2};

/// One `[[obstacles]]` table: a fixed obstacle in the robot's plane, base frame coordinates [m].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// The half-plane behind the line through `point` with the outward `normal`.
    HalfPlane {
        /// A point of the boundary line [m].
        point: V2,
        /// The outward normal (towards the free side; normalised on reading).
        normal: V2,
    },
    /// A disc.
    Circle {
        /// Centre [m].
        center: V2,
        /// Radius [m], > 0.
        radius: f64,
    },
    /// A segment a-b swept by a radius (a rod, a thin wall).
    Capsule {
        /// First end of the core segment [m].
        a: V2,
        /// Second end of the core segment [m].
        b: V2,
        /// Radius [m], >= 0.
        radius: f64,
    },
    /// A segment (a capsule of radius 0).
    Segment {
        /// First end [m].
        a: V2,
        /// Second end [m].
        b: V2,
    },
    /// A rectangle.
    Box {
        /// Centre [m].
        center: V2,
        /// Half extents along the box's own axes [m], > 0.
        half_extents: V2,
        /// Rotation of the box's axes from the base frame's [deg]; default 0.
        #[serde(default)]
        angle_deg: f64,
    },
}

/// The shape of a validated obstacle: a half-plane, or a core box swept by a radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Core {
    /// Boundary point and unit outward normal.
    HalfPlane {
        /// A point of the boundary [m].
        point: V2,
        /// Unit outward normal.
        normal: V2,
    },
    /// A box (a point, a segment or a rectangle) swept by `radius`.
    Rounded {
        /// The core box.
        core: CoreBox,
        /// Sweeping radius [m].
        radius: f64,
    },
}

/// A validated obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Its shape.
    pub core: Core,
}

impl Obstacle {
    /// Thickness a body can cross in one step without the contact seeing it:
    /// the obstacle's smallest width (infinite for a half-plane) [m].
    pub fn thickness(&self) -> f64 {
        match self.core {
            Core::HalfPlane { .. } => f64::INFINITY,
            Core::Rounded { core, radius } => 2.0 * (radius + core.half[0].min(core.half[1])),
        }
    }
}

fn finite_point(field: &str, p: V2) -> Result<V2> {
    if p.iter().all(|v| v.is_finite()) {
        Ok(p)
    } else {
        Err(Error::invalid(field, format!("must be finite, got {p:?}")))
    }
}

fn length(field: &str, v: f64, positive: bool) -> Result<f64> {
    if v.is_finite() && (v > 0.0 || (!positive && v == 0.0)) {
        Ok(v)
    } else {
        Err(Error::invalid(field, format!("must be finite and {} 0 [m], got {v}", if positive { ">" } else { ">=" })))
    }
}

impl ObstacleSpec {
    /// The validated obstacle; `field` names it in errors (e.g. "obstacles[2]").
    pub fn compile(&self, field: &str) -> Result<Obstacle> {
        let f = |name: &str| format!("{field}.{name}");
        let segment = |a: V2, b: V2, radius: f64| -> Result<Core> {
            let (a, b) = (finite_point(&f("a"), a)?, finite_point(&f("b"), b)?);
            let d = [b[0] - a[0], b[1] - a[1]];
            let l = norm(d);
            let rotation = if l > 0.0 { (d[0] / l, d[1] / l) } else { (1.0, 0.0) };
            if l == 0.0 && radius == 0.0 {
                return Err(Error::invalid(f("b"), "a segment of zero length and radius 0 is no obstacle"));
            }
            let center = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
            Ok(Core::Rounded { core: CoreBox { center, rotation, half: [0.5 * l, 0.0] }, radius })
        };
        let core = match *self {
            ObstacleSpec::HalfPlane { point, normal } => {
                let point = finite_point(&f("point"), point)?;
                let normal = finite_point(&f("normal"), normal)?;
                let l = norm(normal);
                if l < 1e-12 {
                    return Err(Error::invalid(f("normal"), "must be a non-zero vector"));
                }
                Core::HalfPlane { point, normal: scale(1.0 / l, normal) }
            }
            ObstacleSpec::Circle { center, radius } => Core::Rounded {
                core: CoreBox { center: finite_point(&f("center"), center)?, rotation: (1.0, 0.0), half: [0.0, 0.0] },
                radius: length(&f("radius"), radius, true)?,
            },
            ObstacleSpec::Capsule { a, b, radius } => segment(a, b, length(&f("radius"), radius, false)?)?,
            ObstacleSpec::Segment { a, b } => segment(a, b, 0.0)?,
            ObstacleSpec::Box { center, half_extents, angle_deg } => {
                let hx = length(&f("half_extents"), half_extents[0], true)?;
                let hy = length(&f("half_extents"), half_extents[1], true)?;
                if !angle_deg.is_finite() {
                    return Err(Error::invalid(f("angle_deg"), format!("must be finite, got {angle_deg}")));
                }
                let th = angle_deg.to_radians();
                Core::Rounded {
                    core: CoreBox { center: finite_point(&f("center"), center)?, rotation: (th.cos(), th.sin()), half: [hx, hy] },
                    radius: 0.0,
                }
            }
        };
        Ok(Obstacle { core })
    }
}

/// Every obstacle of a description, validated (`obstacles[i]` in errors).
pub fn compile_obstacles(specs: &[ObstacleSpec]) -> Result<Vec<Obstacle>> {
    specs.iter().enumerate().map(|(i, s)| s.compile(&format!("obstacles[{i}]"))).collect()
}
