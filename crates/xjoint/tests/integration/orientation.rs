//! The 4J4C orientation robot (`robots/4j4c-orientation.toml`, seed 000 §VII's extra tendon):
//! over a grid of its reduced angles, the equilibria exist, PZ has rank 3, its null vector is
//! positive and balanced (the internal preload alone stays within the motors), and x, y, gamma
//! are regular; the alternative that keeps the three cables of the 4J3C does not balance.

use nalgebra::DMatrix;
use xjoint::{presets, EquilibriumOptions, Outputs, Robot, Target};

/// Reduced angles of the grid: -40 to 40 deg in 10 deg steps on each of the three metamodules.
fn grid() -> Vec<[f64; 3]> {
    let axis: Vec<f64> = (-4..=4).map(|k| (10.0 * k as f64).to_radians()).collect();
    let mut points = Vec::new();
    for &a in &axis {
        for &b in &axis {
            for &c in &axis {
                points.push([a, b, c]);
            }
        }
    }
    points
}

/// What one equilibrium of the grid shows: the smallest over the largest singular value of PZ
/// (by nalgebra's SVD, not the projection's own), the null vector n_PZ (normalised) and the
/// smallest over the largest singular value of J_q on x, y, gamma.
struct Point {
    pz_ratio: f64,
    n_pz: Vec<f64>,
    jq_ratio: f64,
    tensions: Vec<f64>,
}

fn points(robot: &Robot) -> (usize, Vec<Point>) {
    let options = EquilibriumOptions { f_min: robot.f_min(), ..Default::default() };
    let xyg = Outputs::parse("xyg").unwrap();
    let grid = grid();
    let mut out = Vec::new();
    for reduced in &grid {
        let targets: Vec<Target> = reduced.iter().enumerate().map(|(g, &v)| Target::Reduced(g, v)).collect();
        let Ok(eq) = robot.equilibrium(&targets, &options) else { continue };
        let p = robot.projection(&eq.alpha).unwrap();
        let sv = p.pz.clone().svd(false, false).singular_values;
        assert!((&p.pz * &p.n_pz).amax() < 1e-12 * p.pz.amax(), "PZ n_PZ = 0");
        let j: DMatrix<f64> = robot.jacobian(&eq.alpha, xyg).unwrap();
        let sj = j.svd(false, false).singular_values;
        out.push(Point {
            pz_ratio: sv.min() / sv.max(),
            n_pz: p.n_pz.iter().map(|v| v / p.n_pz.norm()).collect(),
            jq_ratio: sj.min() / sj.max(),
            tensions: eq.tensions.clone(),
        });
    }
    (grid.len(), out)
}

/// f_min max(n) / min(n): the largest tension of the internal preload alone when the least
/// loaded cable is at f_min (the TDA adds lambda n_PZ to a particular solution, seed 001 §4.1).
fn preload_peak(n: &[f64], f_min: f64) -> f64 {
    let (lo, hi) = n.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
    f_min * hi / lo
}

#[test]
fn the_fourth_tendon_controls_x_y_gamma_with_positive_tensions_over_the_grid() {
    let robot = presets::load("4j4c-orientation").unwrap();
    assert_eq!(robot.metamodules().groups, vec![vec![0, 1], vec![2], vec![3]], "n_c - 1 = 3 metamodules");
    let (total, pts) = points(&robot);
    assert_eq!(pts.len(), total, "an equilibrium with tensions >= f_min at every grid point");
    let (f_min, f_max) = (robot.f_min(), robot.f_max().unwrap());
    let mut within = 0;
    for p in &pts {
        assert!(p.pz_ratio > 1e-2, "PZ of rank 3: singular value ratio {}", p.pz_ratio);
        assert!(p.n_pz.iter().all(|v| *v > 0.0), "n_PZ > 0: {:?}", p.n_pz);
        assert!(preload_peak(&p.n_pz, f_min) < f_max, "the preload alone within f_max: {:?}", p.n_pz);
        // J_q of rank 3, well above the maps' singular threshold (1e-9)
        assert!(p.jq_ratio > 1e-6, "x, y, gamma regular: ratio {}", p.jq_ratio);
        within += usize::from(p.tensions.iter().all(|t| *t <= f_max));
    }
    // the share of the grid the motors hold statically (the rest needs more than f_max)
    let share = within as f64 / total as f64;
    eprintln!("4j4c-orientation: {within} of {total} grid equilibria within f_max ({:.0} %)", 100.0 * share);
    assert!(within > 0 && within < total, "f_max bounds the grid: {within} of {total}");
}

#[test]
fn keeping_the_three_cables_of_the_4j3c_leaves_the_fourth_out_of_the_preload() {
    // the 4J3C unchanged plus a fourth cable splitting its upper metamodule: fewer equilibria
    // with tensions >= f_min, the null vector's component on the new cable small, so that
    // keeping it at f_min drives another cable past f_max somewhere
    let text = presets::text("4j3c-force").unwrap().replace("name = \"4j3c-force\"", "name = \"4j3c-plus-one\"").replace(
        "[actuation]",
        "[[cables]]\nname = \"orange\"\nroute = [\"diagonal\", \"diagonal\", \"diagonal\", \"right\"]\n\n[actuation]",
    );
    let robot = Robot::from_toml_str(&text, "4j3c plus a fourth cable").unwrap();
    assert_eq!(robot.metamodules().groups.len(), 3);
    let (total, pts) = points(&robot);
    assert!(!pts.is_empty() && pts.len() < total, "{} of {total} grid points with an equilibrium", pts.len());
    let (f_min, f_max) = (robot.f_min(), robot.f_max().unwrap());
    assert!(pts.iter().any(|p| preload_peak(&p.n_pz, f_min) > f_max), "the preload exceeds f_max somewhere");
    let chosen = presets::load("4j4c-orientation").unwrap();
    let (_, mine) = points(&chosen);
    let share = |ps: &[Point]| ps.iter().map(|p| p.n_pz[3]).fold(f64::INFINITY, f64::min);
    assert!(share(&pts) < 0.25 * share(&mine), "the fourth cable's smallest share of n_PZ: {} against {}", share(&pts), share(&mine));
}

/// The scenario `examples/seed000-sec7-4j4c-orientation.toml`, read here as the Python
/// scenarios read it: robot and controller through [`xjoint::scenario`], the start pose, the
/// trajectory (cycloidal moves and pauses), the wall, the plant's f_max and the sensors.
mod wall_run {
    use xjoint::control::trajectory::{Profile, Trajectory};
    use xjoint::scenario::RobotAndController;
    use xjoint::sim::plant::PlantOptions;
    use xjoint::sim::sensors::{JointSource, SensorOptions};
    use xjoint::sim::{simulate, SimLog, SimOptions, Wall};
    use xjoint::{EquilibriumOptions, Robot, Target};

    pub const TEXT: &str = include_str!("../../../../examples/seed000-sec7-4j4c-orientation.toml");

    pub fn top() -> toml::Table {
        TEXT.parse::<toml::Table>().expect("the scenario parses")
    }

    pub fn number(t: &toml::Table, key: &str) -> f64 {
        match &t[key] {
            toml::Value::Float(v) => *v,
            toml::Value::Integer(v) => *v as f64,
            other => panic!("{key}: not a number: {other}"),
        }
    }

    pub fn table<'a>(t: &'a toml::Table, key: &str) -> &'a toml::Table {
        t[key].as_table().unwrap_or_else(|| panic!("{key}: not a table"))
    }

    pub fn wall(top: &toml::Table) -> Wall {
        let w = table(table(top, "environment"), "wall");
        Wall {
            position: number(w, "position"),
            normal_sign: number(w, "normal_sign"),
            stiffness: number(w, "stiffness"),
            damping: number(w, "damping"),
            friction: number(w, "friction"),
        }
    }

    /// The start pose: the equilibrium with minimum tension (10 N) at `[robot] start`.
    pub fn start(robot: &Robot, top: &toml::Table) -> Vec<f64> {
        let s = table(table(top, "robot"), "start");
        let targets = [Target::X(number(s, "x")), Target::Y(number(s, "y")), Target::Gamma(number(s, "g"))];
        let eq = robot.equilibrium(&targets, &EquilibriumOptions { f_min: 10.0, ..Default::default() }).unwrap();
        assert!(eq.over_f_max.is_none(), "the start is within f_max");
        eq.alpha
    }

    pub fn run() -> (RobotAndController, SimLog) {
        let top = top();
        let sc = RobotAndController::from_tables(&top, std::path::Path::new(".")).unwrap();
        let alpha0 = start(&sc.robot, &top);
        let mut tr = Trajectory::new(&sc.robot.end_effector(&alpha0).unwrap()).unwrap();
        for m in table(&top, "trajectory")["moves"].as_array().unwrap() {
            let m = m.as_table().unwrap();
            if m.contains_key("pause") {
                tr.pause(number(m, "pause")).unwrap();
            } else {
                let to: Vec<f64> = m["to"].as_array().unwrap().iter().map(|v| v.as_float().unwrap()).collect();
                tr.move_to(&to, number(m, "duration"), Profile::Cycloidal).unwrap();
            }
        }
        let s = table(&top, "sensors");
        let sensors = SensorOptions {
            joints: JointSource::JointEncoders,
            joint_resolution: 2.0 * std::f64::consts::PI / 2f64.powf(number(s, "joint_resolution_bits")),
            velocity_filter_hz: Some(number(s, "velocity_filter_hz")),
            force_noise: number(s, "force_noise"),
            force_filter_hz: Some(number(s, "force_filter_hz")),
            seed: s["seed"].as_integer().unwrap() as u64,
            ..Default::default()
        };
        let options = SimOptions {
            duration: number(table(&top, "simulation"), "duration"),
            wall: Some(wall(&top)),
            plant: PlantOptions { f_max: Some(number(table(&top, "plant"), "f_max")), ..Default::default() },
            sensors,
            ..Default::default()
        };
        let mut ctrl = sc.config.build(&sc.robot).unwrap();
        // the desired force of every step: the controller's f_desired, as the Python scenarios give it
        let force = sc.config.f_desired.as_ref().and_then(|f| f.expand(1)).unwrap();
        let log = simulate(&sc.robot, ctrl.as_mut(), &tr, Some(&force), &alpha0, &options).unwrap();
        (sc, log)
    }
}

/// The wall run: after 1 s of contact and while the reference is beyond the wall (the push,
/// y and gamma moving), the true wall force stays within 5 % of the desired 3 N, y and gamma
/// track within 1 mm and 1 deg, every motor command stays within [f_min, f_max], and the
/// PHFMC loop linearised on the rigid wall is stable at each pose the push holds (the reference
/// at rest), which the run reaches.
#[test]
fn the_wall_run_holds_the_force_while_gamma_turns_and_the_held_pose_is_stable() {
    use xjoint::analysis::{linearize_state_space, max_real_part};
    use xjoint::{Contact, Reference};
    let (sc, log) = wall_run::run();
    assert!(log.stopped.is_none(), "{:?}", log.stopped);
    let top = wall_run::top();
    let wall = wall_run::wall(&top);
    let f_d = sc.config.f_desired.as_ref().and_then(|f| f.expand(1)).unwrap()[0];
    let (f_min, f_max) = (sc.config.f_min.unwrap(), sc.config.f_max.unwrap());
    let (rows, dim, nc) = (log.t.len(), log.q_dim, log.n_cables);
    assert_eq!(dim, 3);
    let first = (0..rows).find(|&r| log.in_contact[r]).expect("the run reaches the wall");
    let pushing = |r: usize| log.in_contact[r] && log.q_d[r * dim] < wall.position && log.t[r] >= log.t[first] + 1.0;
    let window: Vec<usize> = (0..rows).filter(|&r| pushing(r)).collect();
    let span = log.t[*window.last().unwrap()] - log.t[window[0]];
    assert!(span > 5.0, "the push lasts {span} s after settling");
    let mut force_error: f64 = 0.0;
    let (mut y_error, mut g_error): (f64, f64) = (0.0, 0.0);
    let (mut g_lo, mut g_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &r in &window {
        force_error = force_error.max((log.f_ext[2 * r] - f_d).abs() / f_d);
        y_error = y_error.max((log.q_d[r * dim + 1] - log.ee[r * 3 + 1]).abs());
        g_error = g_error.max((log.q_d[r * dim + 2] - log.ee[r * 3 + 2]).abs());
        g_lo = g_lo.min(log.ee[r * 3 + 2]);
        g_hi = g_hi.max(log.ee[r * 3 + 2]);
    }
    let (t_lo, t_hi) = log.tensions.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), t| (lo.min(*t), hi.max(*t)));
    eprintln!(
        "4j4c wall run: force error {:.2} % of {f_d} N, y error {:.3} mm, gamma error {:.3} deg, gamma {:.1} to {:.1} deg, \
         tensions {t_lo:.2} to {t_hi:.2} N",
        100.0 * force_error,
        1e3 * y_error,
        g_error.to_degrees(),
        g_lo.to_degrees(),
        g_hi.to_degrees()
    );
    assert!(force_error < 0.05, "wall force within 5 % of {f_d} N: {:.2} %", 100.0 * force_error);
    assert!(y_error < 1e-3, "y tracks within 1 mm: {y_error:.2e} m");
    assert!(g_error < 1f64.to_radians(), "gamma tracks within 1 deg: {:.3} deg", g_error.to_degrees());
    assert!(g_hi - g_lo > 15f64.to_radians(), "gamma turns during the push");
    assert!(t_lo >= f_min - 1e-9 && t_hi <= f_max + 1e-9, "tensions {t_lo} to {t_hi} N within [{f_min}, {f_max}]");
    assert!(!log.saturated.iter().any(|s| *s) && !log.clamped.iter().any(|c| *c), "no cable saturated or clamped");
    assert_eq!(log.tensions.len(), rows * nc);

    // the poses held while pushing (the reference at rest: the end of each pause in the window,
    // gamma at 49 and 67 deg): the equilibrium pushing the wall with f_d at that reference, which
    // the run has reached, and the scenario's PHFMC linearised on the rigid wall there
    let at_rest = |r: usize| (0..dim).all(|k| log.q_d[r * dim + k] == log.q_d[(r - 1) * dim + k]);
    let held: Vec<usize> = window.iter().copied().filter(|&r| at_rest(r) && !(r + 1 < rows && pushing(r + 1) && at_rest(r + 1))).collect();
    assert!(held.len() >= 2, "the push holds two poses at least: rows {held:?}");
    let mut config = sc.config.clone();
    config.kind = "phfmc".to_string();
    let n = sc.robot.n_joints();
    let mut gammas = Vec::new();
    for &row in &held {
        let (y, g) = (log.q_d[row * dim + 1], log.q_d[row * dim + 2]);
        let options = EquilibriumOptions { f_min, f_ext: Some(vec![f_d, 0.0]), ..Default::default() };
        let eq = sc.robot.equilibrium(&[Target::X(wall.position), Target::Y(y), Target::Gamma(g)], &options).unwrap();
        assert!(eq.over_f_max.is_none(), "the held pose is within f_max");
        let gap = eq.alpha.iter().zip(&log.alpha[row * n..(row + 1) * n]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        // within the tracking tolerance of gamma (1 deg): the first pause ends 1.4 s after the contact
        assert!(gap < 1f64.to_radians(), "the run holds the equilibrium at t = {} s: {gap:.2e} rad away", log.t[row]);
        let mut phfmc = config.build(&sc.robot).unwrap();
        let q = sc.robot.end_effector(&eq.alpha).unwrap();
        let zeros = [0.0; 3];
        let r = Reference { q: &q, q_dot: &zeros, q_ddot: &zeros, force: Some(&[f_d]) };
        let state0 = vec![0.0; phfmc.n_state()];
        let contact = Contact::Wall { axis: 0 };
        let ss = linearize_state_space(&sc.robot, phfmc.as_mut(), &eq.alpha, &state0, &r, Some(&[f_d, 0.0]), contact, 1e-6, None).unwrap();
        let worst = max_real_part(&ss.a);
        // the same from nalgebra's complex eigenvalues (max_real_part's own solver aside)
        let by_eig = ss.a.complex_eigenvalues().iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        eprintln!(
            "held at t = {:.2} s, y = {y:.3} m, gamma = {:.1} deg ({gap:.1e} rad from the equilibrium): largest real part {worst:.3} 1/s",
            log.t[row],
            g.to_degrees()
        );
        assert!((worst - by_eig).abs() < 1e-6 * worst.abs().max(1.0), "{worst} against {by_eig}");
        assert!(worst < 0.0, "PHFMC stable on the wall at the held pose: {worst}");
        gammas.push(g);
    }
    let spread = gammas.iter().fold(f64::NEG_INFINITY, |m, g| m.max(*g)) - gammas.iter().fold(f64::INFINITY, |m, g| m.min(*g));
    assert!(spread > 15f64.to_radians(), "held poses at both orientations");
}
