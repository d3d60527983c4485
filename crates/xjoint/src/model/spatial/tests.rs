//! The spatial model against independent references: the planar evaluation (the special
//! case), finite differences (Jacobians, Lagrange's equations, the potential), the guides'
//! 3D distances (cable lengths and Z), and the energy of a frictionless free spin.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use super::SpatialRobot;
use crate::model::presets;

/// A small deterministic generator (xorshift), values in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
}

fn spatial_presets() -> Vec<SpatialRobot> {
    SpatialRobot::preset_names().into_iter().map(|n| SpatialRobot::preset(n).unwrap()).collect()
}

/// A spatial robot of a preset with its planes turned (so that every preset's routing is
/// also checked out of the plane) and a base on a tilted axis.
fn turned(name: &str) -> SpatialRobot {
    let mut spec = presets::load(name).unwrap().spec().clone();
    let n = spec.joints;
    let text = format!(
        "[spatial]\njoint_planes_deg = {:?}\n[spatial.base]\naxis = [0.2, 1.0, -0.3]\ninertia = 2e-3\nviscous = 0.01\n",
        (0..n).map(|k| 37.0 * k as f64 - 20.0).collect::<Vec<_>>()
    );
    let table: crate::model::spec::RobotSpec = {
        let mut full = spec.to_toml_string();
        full.push_str(&text);
        crate::model::spec::RobotSpec::from_toml_str(&full, "test").unwrap()
    };
    spec.spatial = table.spatial;
    SpatialRobot::from_spec(spec).unwrap()
}

fn relative_error(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).abs().max() / b.abs().max().max(1e-300)
}

#[test]
fn the_planar_robots_are_the_special_case() {
    let mut rng = Rng(0x5eed);
    for name in presets::names() {
        let planar = presets::load(name).unwrap();
        let spatial = SpatialRobot::from_planar(&planar).unwrap();
        let n = planar.n_joints();
        assert_eq!(spatial.n_dof(), n);
        let (mut pd, mut sd) = (planar.create_data(), spatial.create_data());
        for _ in 0..20 {
            let (a, v) = (rng.vec(n, 0.8), rng.vec(n, 2.0));
            planar.evaluate(&mut pd, &a, &v).unwrap();
            spatial.evaluate(&mut sd, &a, &v).unwrap();
            assert!(relative_error(&sd.mass, &pd.mass) < 1e-12, "{name}: M");
            let bias = (&sd.bias - &pd.bias).abs().max() / pd.bias.abs().max();
            assert!(bias < 1e-11, "{name}: d {bias:e}");
            assert!(relative_error(&sd.z, &pd.z) < 1e-14, "{name}: Z");
            assert!((sd.ee_position.x - pd.ee[0]).abs() < 1e-15 && (sd.ee_position.y - pd.ee[1]).abs() < 1e-15, "{name}: ee");
            assert!(sd.ee_position.z.abs() < 1e-15);
            let gamma = pd.ee[2];
            assert!(
                (sd.ee_rotation - Matrix3::new(gamma.cos(), -gamma.sin(), 0.0, gamma.sin(), gamma.cos(), 0.0, 0.0, 0.0, 1.0)).abs().max()
                    < 1e-14
            );
            // rows x, y, and the angular z of the spatial Jacobian are the planar x, y, gamma
            for (row, planar_row) in [(0, 0), (1, 1), (5, 2)] {
                let e = (sd.jacobian.row(row) - pd.jacobian.row(planar_row)).abs().max();
                assert!(e < 1e-14, "{name}: J row {row}: {e:e}");
            }
            assert!((sd.potential_energy - pd.potential_energy).abs() < 1e-12 * pd.potential_energy.abs().max(1.0), "{name}: V");
        }
    }
}

/// The end effector's linear and angular Jacobians are the derivatives of its position and
/// rotation (central differences), and J_dot q_dot the derivative of J q_dot along q_dot.
#[test]
fn jacobians_are_the_derivatives_of_the_pose() {
    let mut rng = Rng(7);
    let mut robots = spatial_presets();
    robots.push(turned("6j4c"));
    robots.push(turned("3j3c-prototype"));
    for robot in robots {
        let nd = robot.n_dof();
        let mut data = robot.create_data();
        for _ in 0..10 {
            let (q, v) = (rng.vec(nd, 0.7), rng.vec(nd, 1.5));
            robot.evaluate(&mut data, &q, &v).unwrap();
            let (jac, jdot) = (data.jacobian.clone(), data.jacobian_dot_q_dot);
            let h = 1e-6;
            let at = |s: f64, data: &mut super::SpatialData| {
                let qs: Vec<f64> = q.iter().zip(&v).map(|(a, b)| a + s * b).collect();
                robot.evaluate(data, &qs, &v).unwrap();
                (data.ee_position, data.ee_rotation, data.jacobian.clone())
            };
            let (pp, rp, jp) = at(h, &mut data);
            let (pm, rm, jm) = at(-h, &mut data);
            let velocity = (pp - pm) / (2.0 * h);
            let r_dot = (rp - rm) / (2.0 * h);
            robot.evaluate(&mut data, &q, &v).unwrap();
            let w = r_dot * data.ee_rotation.transpose(); // skew(omega)
            let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            let vq = DVector::from_column_slice(&v);
            let twist = &jac * &vq;
            let e_v = (twist.fixed_rows::<3>(0) - velocity).norm();
            let e_w = (twist.fixed_rows::<3>(3) - omega).norm();
            assert!(e_v < 1e-8 && e_w < 1e-8, "{}: J {e_v:e} {e_w:e}", robot.name());
            let jdot_fd = (jp - jm) / (2.0 * h) * &vq;
            let e = (jdot_fd - DVector::from_column_slice(jdot.as_slice())).norm();
            assert!(e < 1e-6 * (1.0 + jdot.norm()), "{}: J_dot q_dot {e:e}", robot.name());
        }
    }
}

/// Lagrange's equations by finite differences of M and of the potential energy:
/// d(q, q_dot) = M_dot q_dot - 1/2 grad(q_dot^T M q_dot) + grad V + friction, with the
/// friction zero here (a copy without it).
#[test]
fn the_bias_is_lagranges() {
    let mut rng = Rng(11);
    let mut robots = spatial_presets();
    robots.push(turned("4j3c-force"));
    robots.push(turned("2j2c"));
    for robot in robots {
        let robot = frictionless(&robot);
        let nd = robot.n_dof();
        let mut data = robot.create_data();
        for _ in 0..5 {
            let (q, v) = (rng.vec(nd, 0.7), rng.vec(nd, 2.0));
            let h = 1e-6;
            let zero = vec![0.0; nd];
            let mut m_at = |qs: &[f64]| {
                robot.evaluate(&mut data, qs, &zero).unwrap();
                (data.mass.clone(), data.potential_energy)
            };
            let mut m_dot = DMatrix::zeros(nd, nd);
            let mut grad_kinetic = DVector::zeros(nd);
            let mut grad_v = DVector::zeros(nd);
            let vq = DVector::from_column_slice(&v);
            for i in 0..nd {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[i] += h;
                qm[i] -= h;
                let ((mp, vp), (mm, vm)) = (m_at(&qp), m_at(&qm));
                let dm = (mp - mm) / (2.0 * h);
                m_dot += &dm * v[i];
                grad_kinetic[i] = 0.5 * vq.dot(&(&dm * &vq));
                grad_v[i] = (vp - vm) / (2.0 * h);
            }
            let expected = &m_dot * &vq - grad_kinetic + &grad_v;
            robot.evaluate(&mut data, &q, &v).unwrap();
            let e = (&data.bias - &expected).abs().max() / expected.abs().max();
            assert!(e < 1e-7, "{}: d {e:e}", robot.name());
        }
    }
}

fn frictionless(robot: &SpatialRobot) -> SpatialRobot {
    let mut spec = robot.spec().clone();
    spec.friction = Default::default();
    if let Some(s) = spec.spatial.as_mut() {
        if let Some(b) = s.base.as_mut() {
            b.viscous = 0.0;
        }
    }
    SpatialRobot::from_spec(spec).unwrap()
}

/// Every tendon's length is the sum of the 3D distances between its guides on consecutive
/// links (from the link frames, not from the planar law), and Z is minus its derivative
/// (central differences), at 200 poses per spatial robot.
#[test]
fn tendon_lengths_and_z_are_the_guides_3d_distances() {
    let mut rng = Rng(3);
    let robots = [SpatialRobot::preset("neck-6j4c-spatial").unwrap(), turned_neck()];
    for robot in robots {
        let (nd, nb) = (robot.n_dof(), robot.base_dof());
        let mut data = robot.create_data();
        let length_3d = |q: &[f64]| -> Vec<f64> {
            let frames = robot.link_frames(q).unwrap();
            robot
                .tendons()
                .iter()
                .zip(&robot.planar.cables)
                .map(|(t, cable)| {
                    let t = t.expect("every cable of these robots is around the axis");
                    let guide = |k: usize| {
                        let f = &frames[k];
                        let local = nalgebra::Vector4::new(t.radius * t.angle.cos(), 0.0, -t.radius * t.angle.sin(), 1.0);
                        (f * local).xyz()
                    };
                    (0..=cable.attach).map(|k| (guide(k + 1) - guide(k)).norm()).sum()
                })
                .collect()
        };
        let mut worst = (0.0f64, 0.0f64);
        for _ in 0..200 {
            let q = rng.vec(nd, 0.9);
            robot.evaluate(&mut data, &q, &vec![0.0; nd]).unwrap();
            let l3 = length_3d(&q);
            for (j, l) in l3.iter().enumerate() {
                worst.0 = worst.0.max((data.lengths[j] - l).abs());
            }
            let h = 1e-6;
            for i in 0..nd {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[i] += h;
                qm[i] -= h;
                let (lp, lm) = (length_3d(&qp), length_3d(&qm));
                for j in 0..robot.n_cables() {
                    let z = -(lp[j] - lm[j]) / (2.0 * h);
                    worst.1 = worst.1.max((data.z[(i, j)] - z).abs());
                }
            }
            assert!(data.z.row(0).abs().max() == 0.0 || nb == 0);
        }
        assert!(worst.0 < 1e-14 && worst.1 < 1e-9, "{}: length {:e}, Z {:e}", robot.name(), worst.0, worst.1);
    }
}

fn turned_neck() -> SpatialRobot {
    let mut spec = SpatialRobot::preset("neck-6j4c-spatial").unwrap().spec().clone();
    spec.spatial.as_mut().unwrap().joint_planes_deg = crate::model::spec::PerItem::Each(vec![10.0, 75.0, -30.0, 120.0, 5.0, 60.0]);
    SpatialRobot::from_spec(spec).unwrap()
}

/// A frictionless free spin (base turning at 2 rad/s, the neck swinging, no tension):
/// the energy stays constant to 1e-9 relative over 10 s (RK4 at 0.1 ms).
#[test]
fn energy_is_conserved_in_a_frictionless_free_spin() {
    for name in SpatialRobot::preset_names() {
        let robot = frictionless(&SpatialRobot::preset(name).unwrap());
        let (nd, nc) = (robot.n_dof(), robot.n_cables());
        let mut data = robot.create_data();
        let mut q = vec![0.0; nd];
        let mut v = vec![0.0; nd];
        v[0] = 2.0;
        for (k, x) in q[1..].iter_mut().enumerate() {
            *x = 0.15 * (k as f64 + 1.0).sin();
        }
        v[1] = 0.5;
        let tensions = vec![0.0; nc];
        let energy = |data: &mut super::SpatialData, q: &[f64], v: &[f64]| {
            robot.evaluate(data, q, v).unwrap();
            data.kinetic_energy + data.potential_energy
        };
        let e0 = energy(&mut data, &q, &v);
        let dt = 1e-4;
        let mut deriv = |q: &[f64], v: &[f64]| robot.forward_dynamics(&mut data, q, v, &tensions, 0.0).unwrap();
        let axpy = |x: &[f64], a: f64, y: &[f64]| -> Vec<f64> { x.iter().zip(y).map(|(x, y)| x + a * y).collect() };
        for _ in 0..100_000 {
            let a1 = deriv(&q, &v);
            let (q2, v2) = (axpy(&q, dt / 2.0, &v), axpy(&v, dt / 2.0, &a1));
            let a2 = deriv(&q2, &v2);
            let (q3, v3) = (axpy(&q, dt / 2.0, &v2), axpy(&v, dt / 2.0, &a2));
            let a3 = deriv(&q3, &v3);
            let (q4, v4) = (axpy(&q, dt, &v3), axpy(&v, dt, &a3));
            let a4 = deriv(&q4, &v4);
            for i in 0..nd {
                q[i] += dt / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                v[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
            }
        }
        let mut data = robot.create_data();
        let e1 = energy(&mut data, &q, &v);
        let drift = (e1 - e0).abs() / e0.abs();
        assert!(drift < 1e-9, "{name}: energy {e0} -> {e1} ({drift:e})");
        assert!(q[0].abs() > 1.0, "{name}: the base turned ({})", q[0]);
    }
}

/// The relative equilibrium in steady rotation: the alpha rows of d vanish there, and at a
/// higher rate the neck leans further out (the centrifugal load grows with Omega^2).
#[test]
fn relative_equilibrium_balances_the_centrifugal_load() {
    for name in SpatialRobot::preset_names() {
        let robot = SpatialRobot::preset(name).unwrap();
        let rest = robot.relative_equilibrium(0.0, 0.0, None).unwrap();
        let spin = robot.relative_equilibrium(2.0, 0.3, Some(&rest.alpha)).unwrap();
        assert!(rest.residual < 1e-9 && spin.residual < 1e-9, "{name}: {} {}", rest.residual, spin.residual);
        let mut data = robot.create_data();
        let mut q = vec![0.3];
        q.extend(&spin.alpha);
        let mut v = vec![0.0; robot.n_dof()];
        v[0] = 2.0;
        robot.evaluate(&mut data, &q, &v).unwrap();
        assert!(data.bias.as_slice()[1..].iter().all(|x| x.abs() < 1e-9));
        assert!(SpatialRobot::from_planar(&presets::load("2j2c").unwrap()).unwrap().relative_equilibrium(1.0, 0.0, None).is_err());
    }
    // the 4J3C robot on its base, at rest: the planar robot's rest pose (a minimum of the same V)
    let spatial = SpatialRobot::preset("4j3c-spatial").unwrap().relative_equilibrium(0.0, 0.0, None).unwrap();
    let planar = presets::load("4j3c-force").unwrap().rest_pose(None).unwrap();
    let gap = spatial.alpha.iter().zip(&planar.alpha).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(gap < 1e-8, "{:?} vs {:?}", spatial.alpha, planar.alpha);
}

#[test]
fn bad_spatial_descriptions_name_the_field() {
    let text = SpatialRobot::preset_text("neck-6j4c-spatial").unwrap();
    let cases = [
        ("axis = [0.0, 1.0, 0.0]", "axis = [0.0, 0.0, 0.0]", "spatial.base.axis"),
        ("axis = [0.0, 1.0, 0.0]", "axis = [0.0, 1.0]", "spatial.base.axis"),
        ("inertia = 5e-3", "inertia = -1.0", "spatial.base.inertia"),
        ("radius = 0.020 }", "radius = 0.030 }", "around.radius"),
        ("joint_planes_deg = [0.0, 90.0, 0.0, 90.0, 0.0, 90.0]", "joint_planes_deg = [0.0, 90.0]", "spatial.joint_planes_deg"),
        (
            "route = [\"around\", \"around\", \"around\", \"around\", \"around\", \"around\"]",
            "route = [\"around\", \"left\", \"around\", \"around\", \"around\", \"around\"]",
            "route[1]",
        ),
    ];
    for (from, to, field) in cases {
        assert!(text.contains(from), "{from}");
        let bad = text.replacen(from, to, 1);
        let err = SpatialRobot::from_toml_str(&bad, "test").unwrap_err().to_string();
        assert!(err.contains(field), "{to}: {err}");
    }
    let err = crate::Robot::from_toml_str(text, "test").unwrap_err().to_string();
    assert!(err.contains("SpatialRobot"), "{err}");
}

/// A neck a little too soft for its weight (twice seed 001's 6J4C springs, upright): the
/// straight pose is a saddle of the potential with a zero gradient; the rest pose leaves it
/// along its negative curvature and ends at a minimum (lower energy). With 6J4C's springs the
/// neck folds onto its joint limits, and the error says so.
#[test]
fn a_buckling_neck_rests_leaning_not_on_the_saddle() {
    let text = SpatialRobot::preset_text("neck-6j4c-spatial")
        .unwrap()
        .replace("3000.0, 3000.0, 2400.0, 2400.0, 1200.0, 1200.0", "2000.0, 2000.0, 1600.0, 1600.0, 800.0, 800.0");
    let robot = SpatialRobot::from_toml_str(&text, "soft neck").unwrap();
    let softer = text.replace("2000.0, 2000.0, 1600.0, 1600.0, 800.0, 800.0", "1000.0, 1000.0, 800.0, 800.0, 400.0, 400.0");
    let err = SpatialRobot::from_toml_str(&softer, "softer").unwrap().relative_equilibrium(0.0, 0.0, None).unwrap_err().to_string();
    assert!(err.contains("folds onto its stops"), "{err}");
    let rest = robot.relative_equilibrium(0.0, 0.0, None).unwrap();
    assert!(rest.alpha.iter().any(|a| a.abs() > 0.05), "{:?}", rest.alpha);
    let mut data = robot.create_data();
    let energy = |data: &mut super::SpatialData, alpha: &[f64]| {
        let mut q = vec![0.0];
        q.extend(alpha);
        robot.evaluate(data, &q, &[0.0; 7]).unwrap();
        data.potential_energy
    };
    assert!(energy(&mut data, &rest.alpha) < energy(&mut data, &[0.0; 6]));
    // and the preset's own springs keep it upright: its rest pose is straight
    let upright = SpatialRobot::preset("neck-6j4c-spatial").unwrap().relative_equilibrium(0.0, 0.0, None).unwrap();
    assert!(upright.alpha.iter().all(|a| a.abs() < 1e-9));
}
