//! Analytic 2D distances between a body's core segment and an obstacle's core.
//!
//! Every body of the robot is a capsule: a core segment P0-P1 (a point when
//! P0 = P1: pulleys, the end effector) swept by a radius. Every obstacle but
//! the half-plane is a rounded box: a core box of half extents (h_x, h_y) in
//! its own frame (a point for a circle, a segment for a capsule) swept by a
//! radius. The distance between two capsule-like shapes is the distance
//! between their cores less both radii (the gap, negative in contact).
//!
//! For two disjoint convex polygons the smallest distance is reached at a
//! vertex of one of them, so the separated case takes the smallest of the
//! segment's endpoints to the box and the box's corners to the segment. When
//! the cores overlap the separating-axis rule gives the depth: over the box's
//! two axes and the segment's normal, the smallest overlap and its direction.

/// A 2D vector.
pub type V2 = [f64; 2];

#[inline]
pub(crate) fn sub(a: V2, b: V2) -> V2 {
    [a[0] - b[0], a[1] - b[1]]
}
#[inline]
pub(crate) fn add(a: V2, b: V2) -> V2 {
    [a[0] + b[0], a[1] + b[1]]
}
#[inline]
pub(crate) fn scale(s: f64, a: V2) -> V2 {
    [s * a[0], s * a[1]]
}
#[inline]
pub(crate) fn dot(a: V2, b: V2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
#[inline]
pub(crate) fn norm(a: V2) -> f64 {
    a[0].hypot(a[1])
}
/// The z component of a x b.
#[inline]
pub(crate) fn cross(a: V2, b: V2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
/// The vector turned by +90 degrees (S a).
#[inline]
pub(crate) fn perp(a: V2) -> V2 {
    [-a[1], a[0]]
}

/// The closest approach of a body core to an obstacle core.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proximity {
    /// Distance between the cores [m], negative when they overlap (minus the depth).
    pub distance: f64,
    /// Unit normal from the obstacle towards the body (the direction that separates them).
    pub normal: V2,
    /// Where the point lies on the body's core segment: P0 + s (P1 - P0), s in [0, 1].
    pub s: f64,
}

/// Parameter of the point of segment P0-P1 closest to q, in [0, 1].
#[inline]
pub(crate) fn closest_parameter(p0: V2, p1: V2, q: V2) -> f64 {
    let d = sub(p1, p0);
    let len2 = dot(d, d);
    if len2 <= 0.0 {
        return 0.0;
    }
    (dot(sub(q, p0), d) / len2).clamp(0.0, 1.0)
}

/// A unit vector along `v`, or `fallback` when v is zero (touching cores).
#[inline]
fn unit_or(v: V2, fallback: V2) -> (f64, V2) {
    let l = norm(v);
    if l > 0.0 {
        (l, scale(1.0 / l, v))
    } else {
        (0.0, fallback)
    }
}

/// A core box: centre, rotation (cos, sin) and half extents (either may be 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoreBox {
    /// Centre in the base frame [m].
    pub center: V2,
    /// cos and sin of the box's angle.
    pub rotation: (f64, f64),
    /// Half extents along the box's own x and y axes [m].
    pub half: V2,
}

impl CoreBox {
    fn local_point(&self, p: V2) -> V2 {
        let (c, s) = self.rotation;
        let d = sub(p, self.center);
        [c * d[0] + s * d[1], -s * d[0] + c * d[1]]
    }
    fn world_direction(&self, v: V2) -> V2 {
        let (c, s) = self.rotation;
        [c * v[0] - s * v[1], s * v[0] + c * v[1]]
    }

    /// The four corners in local coordinates (repeated when degenerate).
    fn corners(&self) -> [V2; 4] {
        let [hx, hy] = self.half;
        [[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]]
    }

    /// The closest approach of segment P0-P1 (world coordinates) to this box.
    pub fn proximity(&self, p0: V2, p1: V2) -> Proximity {
        let (a, b) = (self.local_point(p0), self.local_point(p1));
        let [hx, hy] = self.half;
        let clamp = |p: V2| [p[0].clamp(-hx, hx), p[1].clamp(-hy, hy)];
        if !segment_meets_box(a, b, self.half) {
            // separated: the closest pair has a vertex of one of the two (module doc)
            let mut best = (f64::INFINITY, [0.0, 1.0], 0.0);
            for (s, p) in [(0.0, a), (1.0, b)] {
                let (d, n) = unit_or(sub(p, clamp(p)), [0.0, 1.0]);
                if d < best.0 {
                    best = (d, n, s);
                }
            }
            for q in self.corners() {
                let s = closest_parameter(a, b, q);
                let p = add(a, scale(s, sub(b, a)));
                let (d, n) = unit_or(sub(p, q), [0.0, 1.0]);
                if d < best.0 {
                    best = (d, n, s);
                }
            }
            return Proximity { distance: best.0, normal: self.world_direction(best.1), s: best.2 };
        }
        // overlapping cores: the separating axis of least overlap
        let seg = sub(b, a);
        let mut axes: [Option<V2>; 3] = [Some([1.0, 0.0]), Some([0.0, 1.0]), None];
        let len = norm(seg);
        if len > 0.0 {
            axes[2] = Some(scale(1.0 / len, perp(seg)));
        }
        let mut best = (f64::INFINITY, [0.0, 1.0], 2usize);
        for (k, axis) in axes.iter().enumerate() {
            let Some(u) = *axis else { continue };
            let reach = hx * u[0].abs() + hy * u[1].abs();
            let (pa, pb) = (dot(a, u), dot(b, u));
            let (lo, hi) = (pa.min(pb), pa.max(pb));
            // moving the body by +u separates it after reach - lo, by -u after hi + reach
            for (depth, dir) in [(reach - lo, u), (hi + reach, scale(-1.0, u))] {
                if depth < best.0 {
                    best = (depth, dir, k);
                }
            }
        }
        let (depth, n, axis) = best;
        let s = if axis == 2 {
            // the box pierces the segment: at the projection of its deepest corner
            let deepest = self.corners().into_iter().fold((f64::INFINITY, [0.0; 2]), |m, q| {
                let v = -dot(q, n);
                if v < m.0 {
                    (v, q)
                } else {
                    m
                }
            });
            closest_parameter(a, b, deepest.1)
        } else {
            // the segment's deepest endpoint along -n (the middle when both are as deep)
            let (da, db) = (dot(a, n), dot(b, n));
            if (da - db).abs() <= 1e-12 * (1.0 + len) {
                0.5
            } else if da < db {
                0.0
            } else {
                1.0
            }
        };
        Proximity { distance: -depth, normal: self.world_direction(n), s }
    }
}

/// True when segment a-b meets the closed box [-h_x, h_x] x [-h_y, h_y]
/// (Liang-Barsky clipping: the segment's parameter interval inside the slabs is not empty).
fn segment_meets_box(a: V2, b: V2, half: V2) -> bool {
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for k in 0..2 {
        let d = b[k] - a[k];
        if d == 0.0 {
            if a[k].abs() > half[k] {
                return false;
            }
            continue;
        }
        let (mut ta, mut tb) = ((-half[k] - a[k]) / d, (half[k] - a[k]) / d);
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
        }
        t0 = t0.max(ta);
        t1 = t1.min(tb);
        if t0 > t1 {
            return false;
        }
    }
    true
}

/// Signed distance of point p to the half-plane boundary through `point` with outward `normal` (unit).
#[inline]
pub fn half_plane_distance(point: V2, normal: V2, p: V2) -> f64 {
    dot(sub(p, point), normal)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force: the smallest distance between points sampled on the segment and
    /// on the box (its boundary and inside), negative as minus the depth when the
    /// cores overlap (the smallest translation along sampled directions that separates them).
    fn sampled_distance(b: &CoreBox, p0: V2, p1: V2) -> f64 {
        let samples = 400;
        let seg: Vec<V2> = (0..=samples).map(|i| add(p0, scale(i as f64 / samples as f64, sub(p1, p0)))).collect();
        let inside = |p: V2| {
            let l = b.local_point(p);
            l[0].abs() <= b.half[0] && l[1].abs() <= b.half[1]
        };
        let dist_to_box = |p: V2| {
            let l = b.local_point(p);
            let q = [l[0].clamp(-b.half[0], b.half[0]), l[1].clamp(-b.half[1], b.half[1])];
            norm(sub(l, q))
        };
        // the translated segment overlaps the core: a sample inside a box with area, or
        // (a capsule's core) the two segments cross (orientation test)
        let (q0, q1) = (b.local_point(p0), b.local_point(p1));
        let overlaps = |t: f64, u: V2| {
            let ul = [b.rotation.0 * u[0] + b.rotation.1 * u[1], -b.rotation.1 * u[0] + b.rotation.0 * u[1]];
            let o = |p: V2, q: V2, r: V2| cross(sub(q, p), sub(r, p));
            let crosses = |a0: V2, a1: V2, c0: V2, c1: V2| o(a0, a1, c0) * o(a0, a1, c1) <= 0.0 && o(c0, c1, a0) * o(c0, c1, a1) <= 0.0;
            if b.half[1] > 0.0 {
                // a sample inside, or an edge of the box crossing the segment (a corner poking between samples)
                let (a0, a1) = (add(q0, scale(t, ul)), add(q1, scale(t, ul)));
                let c = [[-b.half[0], -b.half[1]], [b.half[0], -b.half[1]], [b.half[0], b.half[1]], [-b.half[0], b.half[1]]];
                return seg.iter().any(|p| inside(add(*p, scale(t, u)))) || (0..4).any(|k| crosses(a0, a1, c[k], c[(k + 1) % 4]));
            }
            if b.half[0] == 0.0 {
                return false; // a point core: overlap has no depth
            }
            let (a0, a1) = (add(q0, scale(t, ul)), add(q1, scale(t, ul)));
            let (c0, c1) = ([-b.half[0], 0.0], [b.half[0], 0.0]);
            crosses(a0, a1, c0, c1)
        };
        if !overlaps(0.0, [1.0, 0.0]) {
            return seg.iter().map(|p| dist_to_box(*p)).fold(f64::INFINITY, f64::min);
        }
        // overlapping: the smallest translation t that separates them, over 720 directions
        let mut best = f64::INFINITY;
        for k in 0..720 {
            let th = k as f64 * std::f64::consts::PI / 360.0;
            let u = [th.cos(), th.sin()];
            let (mut lo, mut hi) = (0.0, 2.0);
            for _ in 0..50 {
                let t = 0.5 * (lo + hi);
                if overlaps(t, u) {
                    lo = t;
                } else {
                    hi = t;
                }
            }
            best = best.min(hi);
        }
        -best
    }

    #[test]
    fn segment_box_distance_matches_brute_force() {
        let mut worst: f64 = 0.0;
        let mut overlapping = 0;
        for i in 0..300 {
            let f = |k: f64| ((i as f64) * k).sin();
            let angle = 3.0 * f(0.71);
            let half = match i % 3 {
                0 => [0.0, 0.0],                                               // circle core
                1 => [0.05 + 0.04 * f(1.3).abs(), 0.0],                        // capsule core
                _ => [0.02 + 0.05 * f(1.7).abs(), 0.01 + 0.03 * f(2.9).abs()], // box
            };
            let b = CoreBox { center: [0.1 * f(0.37), 0.1 * f(0.53)], rotation: (angle.cos(), angle.sin()), half };
            // every other segment starts near the box: overlaps are frequent
            let near = if i % 2 == 0 { 0.05 } else { 0.15 };
            let p0 = add(if i % 2 == 0 { b.center } else { [0.0, 0.0] }, [near * f(1.11), near * f(1.93)]);
            let p1 = if i % 7 == 0 { p0 } else { add(p0, [0.1 * f(2.3), 0.1 * f(3.7)]) };
            let got = b.proximity(p0, p1);
            let expected = sampled_distance(&b, p0, p1);
            if expected < 0.0 {
                overlapping += 1;
            }
            // the sampled minimum is an upper bound within the sampling step (0.25 mm here)
            let err = got.distance - expected;
            let fine = if expected >= 0.0 { err <= 1e-9 && err > -5e-4 } else { err.abs() < 1e-6 };
            assert!(fine, "case {i}: analytic {} sampled {expected}", got.distance);
            worst = worst.max(err.abs());
            // the normal separates: moving the body along it by the depth (plus a hair) leaves a gap
            let shift = scale(1e-7 - got.distance.min(0.0), got.normal);
            if got.distance < 0.0 {
                let moved = b.proximity(add(p0, shift), add(p1, shift));
                assert!(moved.distance >= -1e-9, "case {i}: still overlapping by {} after the shift", moved.distance);
            } else if got.distance > 1e-9 {
                // the distance's directional derivative along the normal is 1 (unit normal from the obstacle)
                let e = 1e-7;
                let moved = b.proximity(add(p0, scale(e, got.normal)), add(p1, scale(e, got.normal)));
                assert!(((moved.distance - got.distance) / e - 1.0).abs() < 1e-5, "case {i}");
            }
        }
        assert!(overlapping > 20, "only {overlapping} overlapping cases");
        eprintln!("segment-box distances: worst gap to the sampled distance {worst:.2e} m");
    }
}
