//! Structure of Z stated by the papers, and the r = 0 limit of the cable model.

use xjoint::{presets, Robot};

fn with_radius(name: &str, r: f64) -> Robot {
    let mut spec = presets::load(name).unwrap().spec().clone();
    spec.geometry.pulley_radius = r;
    Robot::from_spec(spec).unwrap()
}

#[test]
fn zero_pulley_radius_gives_side_length_derivatives() {
    // seed 003 §3.1: with r = 0 every case reduces to the side lengths
    // (left: Z = -dl_l/dalpha, right: Z = -dl_r/dalpha, diagonal: 0).
    for name in presets::names() {
        let robot = with_radius(name, 0.0);
        let alpha: Vec<f64> = (0..robot.n_joints()).map(|i| 0.3 * (i as f64 + 1.0).sin()).collect();
        let mut data = robot.create_data();
        robot.evaluate(&mut data, &alpha, &vec![0.0; alpha.len()]).unwrap();
        for (i, g) in robot.joint_geometries(&alpha).unwrap().iter().enumerate() {
            for (j, cable) in robot.cables().iter().enumerate() {
                let expected = match cable.segments[i].word() {
                    "left" => -g.l_left.d1,
                    "right" => -g.l_right.d1,
                    _ => 0.0,
                };
                assert_eq!(data.z[(i, j)], expected, "{name}: Z[{i},{j}]");
            }
        }
    }
}

#[test]
fn left_cables_have_positive_z_and_right_cables_negative() {
    // seed 001 §2.2: Z(i, j) > 0 if cable j runs along the left of joint i, < 0 on the right.
    for name in presets::names() {
        let robot = presets::load(name).unwrap();
        let mut data = robot.create_data();
        for k in -8..=8 {
            let alpha = vec![k as f64 * 0.18; robot.n_joints()];
            robot.evaluate(&mut data, &alpha, &vec![0.0; alpha.len()]).unwrap();
            for (j, cable) in robot.cables().iter().enumerate() {
                for i in 0..robot.n_joints() {
                    match cable.segments[i].word() {
                        "left" => assert!(data.z[(i, j)] > 0.0, "{name}: Z[{i},{j}] > 0"),
                        "right" => assert!(data.z[(i, j)] < 0.0, "{name}: Z[{i},{j}] < 0"),
                        _ => {}
                    }
                }
            }
        }
    }
}

#[test]
fn fully_actuated_3x_has_the_structure_of_seed003_eq23() {
    // Z = (Z1 Z2): Z1 (right cables) triangular and invertible, small
    // off-diagonal entries due to the pulleys, diagonal of constant sign
    // opposite to the sign of Z2 (the long left cable).
    let robot = presets::load("3x-fully-actuated").unwrap();
    let mut data = robot.create_data();
    let mut largest_ratio: f64 = 0.0;
    for a1 in -4..=4 {
        for a2 in -4..=4 {
            for a3 in -4..=4 {
                let alpha = [a1 as f64 * 0.35, a2 as f64 * 0.35, a3 as f64 * 0.35];
                robot.evaluate(&mut data, &alpha, &[0.0; 3]).unwrap();
                let z = &data.z;
                for i in 0..3 {
                    assert!(z[(i, i)] < 0.0 && z[(i, 3)] > 0.0, "sign structure at {alpha:?}");
                    for j in 0..i {
                        assert_eq!(z[(i, j)], 0.0, "Z1 is upper triangular");
                    }
                    for j in i + 1..3 {
                        largest_ratio = largest_ratio.max((z[(i, j)] / z[(i, i)]).abs());
                    }
                }
                let z1 = z.view((0, 0), (3, 3)).into_owned();
                assert!(z1.determinant().abs() > 1e-9, "Z1 invertible");
            }
        }
    }
    assert!(largest_ratio < 0.2, "off-diagonal entries small vs the diagonal: {largest_ratio}");
    assert!(largest_ratio > 0.0, "pulleys couple the joints");
}

#[test]
fn motor_angles_follow_seed003_eq20() {
    let robot = presets::load("3x-fully-actuated").unwrap();
    let zero = robot.motor_angles(&[0.0; 3]).unwrap();
    assert!(zero.iter().all(|t| *t == 0.0), "theta = 0 in the straight configuration");
    // bending joint 1 to the left shortens the left (green) cable: motor 4 winds up (theta > 0)
    let theta = robot.motor_angles(&[0.3, 0.0, 0.0]).unwrap();
    assert!(theta[3] > 0.0 && theta[0] < 0.0);
    let l = robot.cable_lengths(&[0.3, 0.0, 0.0]).unwrap();
    let l0 = robot.lengths_at_zero();
    assert!((theta[0] + 25.0 / 0.020 * (l[0] - l0[0])).abs() < 1e-12);
}

#[test]
fn encoder_angles_give_back_the_joint_angle() {
    let robot = presets::load("3j3c-prototype").unwrap();
    let alpha = [0.2, -0.5, 0.9];
    let g = robot.joint_geometries(&alpha).unwrap();
    let (l, b) = (robot.diagonal_length(), robot.short_length());
    assert!((xjoint::alpha_from_encoder(g[0].phi.v, true, l, b) - 0.2).abs() < 1e-12);
    assert!((xjoint::alpha_from_encoder(g[1].psi.v, false, l, b) + 0.5).abs() < 1e-12);
}
