//! Invalid robot descriptions are rejected with a message naming the field and the reason.

use xjoint::{presets, Error, Robot};

fn base() -> String {
    presets::text("3j3c-prototype").unwrap().to_string()
}

fn rejected(text: &str) -> String {
    match Robot::from_toml_str(text, "test.toml") {
        Ok(_) => panic!("accepted an invalid description:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn assert_rejected(edit: impl Fn(String) -> String, expected: &[&str]) {
    let message = rejected(&edit(base()));
    for part in expected {
        assert!(message.contains(part), "message {message:?} should contain {part:?}");
    }
}

#[test]
fn the_base_description_is_valid() {
    Robot::from_toml_str(&base(), "test.toml").unwrap();
}

#[test]
fn unknown_routing_word() {
    assert_rejected(
        |t| t.replacen("route = [\"left\", \"left\", \"left\"]", "route = [\"left\", \"lfet\", \"left\"]", 1),
        &["cables[0] ('blue').route[1]", "unknown routing word 'lfet'"],
    );
}

#[test]
fn cable_continuing_past_its_attachment() {
    assert_rejected(
        |t| t.replacen("route = [\"right\", \"right\", \"none\"]", "route = [\"right\", \"right\", \"right\"]\nattach_joint = 2", 1),
        &["cables[1] ('red')", "continues past its attachment joint 2"],
    );
}

#[test]
fn diagonal_bar_not_longer_than_short_bar() {
    assert_rejected(|t| t.replacen("diagonal_length = 0.100", "diagonal_length = 0.050", 1), &["geometry.diagonal_length", "L > b"]);
}

#[test]
fn negative_mass() {
    assert_rejected(|t| t.replacen("short_bar = 0.162", "short_bar = -0.162", 1), &["mass.short_bar", ">= 0"]);
}

#[test]
fn negative_stiffness() {
    assert_rejected(|t| t.replacen("k_left = [600.0, 600.0, 100.0]", "k_left = [600.0, -600.0, 100.0]", 1), &["springs.k_left[1]", ">= 0"]);
}

#[test]
fn joint_no_cable_acts_on() {
    assert_rejected(
        |t| {
            t.replacen("route = [\"left\", \"left\", \"left\"]", "route = [\"left\", \"left\", \"none\"]", 1).replacen(
                "route = [\"diagonal\", \"diagonal\", \"right\"]",
                "route = [\"right\", \"none\", \"none\"]",
                1,
            )
        },
        &["joint 3", "no cable acts on this joint"],
    );
}

#[test]
fn mismatched_lengths() {
    assert_rejected(
        |t| t.replacen("k_right = [600.0, 400.0, 400.0]", "k_right = [600.0, 400.0]", 1),
        &["springs.k_right", "3 values (one per joint), got 2"],
    );
    assert_rejected(
        |t| t.replacen("route = [\"right\", \"right\", \"none\"]", "route = [\"right\", \"right\"]", 1),
        &["route", "one word per joint (3), got 2"],
    );
}

#[test]
fn unknown_key() {
    let message = rejected(&base().replacen("pulley_radius = 0.007", "pulley_radius = 0.007\npuley_radius = 0.007", 1));
    assert!(message.contains("unknown field `puley_radius`"), "{message}");
    assert!(message.contains("test.toml"), "{message}");
}

#[test]
fn attachment_on_a_diagonal() {
    assert_rejected(
        |t| t.replacen("route = [\"right\", \"right\", \"none\"]", "route = [\"right\", \"diagonal\", \"none\"]", 1),
        &["route[1]", "must be \"left\" or \"right\""],
    );
}

#[test]
fn gap_in_a_route() {
    assert_rejected(
        |t| t.replacen("route = [\"diagonal\", \"diagonal\", \"right\"]", "route = [\"diagonal\", \"none\", \"right\"]", 1),
        &["route[1]", "must cross every joint below"],
    );
}

#[test]
fn wrong_type() {
    let message = rejected(&base().replacen("joints = 3", "joints = \"three\"", 1));
    assert!(message.contains("joints"), "{message}");
}

#[test]
fn missing_section() {
    let text = base();
    let start = text.find("[actuation]").unwrap();
    let end = text.find("[friction]").unwrap();
    let message = rejected(&format!("{}{}", &text[..start], &text[end..]));
    assert!(message.contains("missing field `actuation`"), "{message}");
}

#[test]
fn pulley_too_large_and_bad_tension_bounds() {
    assert_rejected(
        |t| t.replacen("pulley_radius = 0.007", "pulley_radius = 0.08", 1),
        &["geometry.pulley_radius", "smaller than the shortest side"],
    );
    assert_rejected(|t| t.replacen("f_max = 92.3", "f_max = 5.0", 1), &["actuation.f_max", "> f_min"]);
}

#[test]
fn unknown_inertia_model_and_duplicate_cable_names() {
    assert_rejected(|t| t.replacen("inertia = \"rod\"", "inertia = \"sphere\"", 1), &["mass.inertia", "unknown inertia model 'sphere'"]);
    assert_rejected(|t| t.replacen("name = \"red\"", "name = \"blue\"", 1), &["cables[1] ('blue').name", "two cables have this name"]);
}

#[test]
fn non_finite_values_and_bad_inputs_are_errors_not_nan() {
    assert_rejected(|t| t.replacen("gravity = [0.0, -9.81]", "gravity = [0.0, nan]", 1), &["geometry.gravity[1]", "finite"]);
    let robot = presets::load("3j3c-prototype").unwrap();
    assert!(matches!(robot.end_effector(&[0.0, f64::NAN, 0.0]), Err(Error::Input { .. })));
    assert!(matches!(robot.cable_lengths(&[0.0, 0.0]), Err(Error::Input { .. })));
    let err = robot.forward_dynamics(&[0.0; 3], &[0.0; 3], &[1.0, 2.0], None).unwrap_err();
    assert!(err.to_string().contains("tensions: expected 3 values, got 2"), "{err}");
    let err = robot.forward_dynamics(&[0.0; 3], &[0.0; 3], &[1.0; 3], Some(&[1.0])).unwrap_err();
    assert!(err.to_string().contains("f_ext"), "{err}");
}

#[test]
fn unknown_preset() {
    let err = presets::load("9j9c").unwrap_err();
    assert!(err.to_string().contains("unknown preset '9j9c'") && err.to_string().contains("3j3c-prototype"));
}

/// Physically impossible inputs are refused with the quantity named: a cable that pushes (a
/// negative tension, in the planar and the spatial dynamics), and tension bounds in the wrong
/// order (both tension distributions).
#[test]
fn pushing_cables_and_crossed_bounds_are_refused() {
    let robot = xjoint::presets::load("4j3c-force").unwrap();
    let err = robot.forward_dynamics(&[0.1; 4], &[0.0; 4], &[-20.0, 15.0, 12.0], None).unwrap_err().to_string();
    assert!(err.contains("tensions[0]") && err.contains("can only pull"), "{err}");
    let spatial = xjoint::SpatialRobot::preset("4j3c-spatial").unwrap();
    let mut data = spatial.create_data();
    let err = spatial.forward_dynamics(&mut data, &[0.0; 5], &[0.0; 5], &[10.0, -1e-3, 10.0], 0.0).unwrap_err().to_string();
    assert!(err.contains("tensions[1]"), "{err}");
    let a = nalgebra::DMatrix::from_row_slice(2, 3, &[1.0, -1.0, 0.5, 0.0, 1.0, -1.0]);
    let mut tda = xjoint::Tda::new(3);
    let err = tda.solve(&a, &[0.1, 0.2], &[10.0; 3], Some(&[5.0; 3]), xjoint::UpperBound::Saturate).unwrap_err().to_string();
    assert!(err.contains("upper bounds[0]") && err.contains(">= the lower bound"), "{err}");
    let mut qp = xjoint::QpTda::new(2, 3, true).unwrap();
    assert!(qp.solve(&a, &[0.1, 0.2], &[10.0; 3], Some(&[5.0; 3])).unwrap_err().to_string().contains("upper bounds[0]"));
}

/// An array where a table is expected is refused (serde would read it positionally as the
/// table's fields): a top-level table, an array of tables, a nested table.
#[test]
fn an_array_is_not_a_table() {
    let text = base();
    let start = text.find("[actuation]").unwrap();
    let end = text[start + 1..].find("\n[").map_or(text.len(), |i| start + 1 + i);
    let edited = format!("actuation = [0.013, 1.0, 52e-6, 10.0, 100.0]\n{}{}", &text[..start], &text[end..]);
    let message = rejected(&edited);
    assert!(message.contains("a table") && message.contains("actuation"), "{message}");
    let spatial = xjoint::SpatialRobot::preset_text("4j3c-spatial").unwrap();
    let edited = spatial
        .replace("[spatial.base]\naxis = [0.0, 1.0, 0.0]\ninertia = 5e-3\nviscous = 0.01\ntorque_max = 5.0", "")
        .replace("\n[spatial]\n", "\n[spatial]\nbase = [[0.0, 1.0, 0.0], 5e-3]\n");
    let message = xjoint::SpatialRobot::from_toml_str(&edited, "test.toml").unwrap_err().to_string();
    assert!(message.contains("a table"), "{message}");
}
