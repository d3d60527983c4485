//! The ABI's controller step returns the core's tensions bit for bit: every
//! controller, configured from the same [controller] table through the C entry
//! point and through `ControllerConfig` directly, stepped on the same 1000
//! random measurements and references, gives the same tensions, diagnostics and state.

use std::ffi::CString;
use std::ptr::null;

use rand::{Rng, SeedableRng};
use xjoint::{ControllerConfig, Measurement, Reference};
use xjoint_c::*;

const OK: i32 = XjStatus::XJ_OK as i32;

fn compare(preset: &str, table: &str, force: Option<f64>) {
    let name = CString::new(preset).unwrap();
    let mut r = std::ptr::null_mut();
    assert_eq!(unsafe { xj_robot_from_preset(name.as_ptr(), &mut r) }, OK);
    let robot = xjoint::presets::load(preset).unwrap();
    let (n, nc) = (robot.n_joints(), robot.n_cables());
    let text = CString::new(table).unwrap();
    let mut c = std::ptr::null_mut();
    assert_eq!(unsafe { xj_controller_from_toml(r, text.as_ptr(), &mut c) }, OK, "{table}");
    // the same table through the core's parser (f_desired included: the ABI keeps it as the default force reference)
    let mut core = ControllerConfig::from_toml_str(table).unwrap().build(&robot).unwrap();
    let m = core.reference_dim();
    let mut rng = rand::rngs::StdRng::seed_from_u64(19);
    let base: Vec<f64> = (0..n).map(|i| 0.15 * (i as f64 + 1.0).sin()).collect();
    let ee = robot.end_effector(&base).unwrap();
    let (mut compared, mut failed_both) = (0, 0);
    for k in 0..1000 {
        let alpha: Vec<f64> = base.iter().map(|a| a + rng.random_range(-0.05..0.05)).collect();
        let alpha_dot: Vec<f64> = (0..n).map(|_| rng.random_range(-0.5..0.5)).collect();
        let f_ext = [rng.random_range(-1.0..4.0), rng.random_range(-1.0..1.0)];
        let q: Vec<f64> = if m == n {
            base.iter().map(|a| a + rng.random_range(-0.02..0.02)).collect()
        } else {
            (0..m).map(|i| ee[i] + rng.random_range(-0.01..0.01)).collect()
        };
        let q_dot: Vec<f64> = (0..m).map(|_| rng.random_range(-0.1..0.1)).collect();
        let q_ddot: Vec<f64> = (0..m).map(|_| rng.random_range(-0.5..0.5)).collect();
        let mut fd = force.map(|f| [f + rng.random_range(-1.0..1.0)]);
        // every other step with a table's f_desired: no force reference through the ABI
        let table_default = table.contains("f_desired") && k % 2 == 1;
        if table_default {
            fd = Some([3.0]);
        }
        let (fd_ptr, nfd) = match &fd {
            Some(f) if !table_default => (f.as_ptr(), 1),
            _ => (null(), 0),
        };
        let mut out = vec![0.0; nc];
        let s = unsafe {
            xj_controller_step(
                c,
                alpha.as_ptr(),
                n,
                alpha_dot.as_ptr(),
                n,
                f_ext.as_ptr(),
                2,
                q.as_ptr(),
                q_dot.as_ptr(),
                q_ddot.as_ptr(),
                m,
                fd_ptr,
                nfd,
                1e-3,
                out.as_mut_ptr(),
                nc,
            )
        };
        let meas = Measurement { alpha: &alpha, alpha_dot: &alpha_dot, f_ext: Some(&f_ext) };
        let rf = Reference { q: &q, q_dot: &q_dot, q_ddot: &q_ddot, force: fd.as_ref().map(|f| f.as_slice()) };
        match core.step(&meas, &rf, 1e-3) {
            Ok(f) => {
                assert_eq!(s, OK, "{table}: input {k}: the core stepped, the ABI did not");
                assert_eq!(out.as_slice(), f, "{table}: input {k}: tensions differ");
                compared += 1;
            }
            Err(_) => {
                assert_ne!(s, OK, "{table}: input {k}: the ABI stepped, the core did not");
                failed_both += 1;
                continue;
            }
        }
        let mut d = XjDiagnostics::default();
        let (mut gamma, mut w, mut sat) = (vec![0.0; n + nc], vec![0.0; n + 3], vec![0u8; nc]);
        let s = unsafe { xj_controller_diagnostics(c, &mut d, gamma.as_mut_ptr(), n + nc, w.as_mut_ptr(), n + 3, sat.as_mut_ptr(), nc) };
        assert_eq!(s, OK);
        let cd = core.diagnostics();
        assert_eq!(&gamma[..d.n_gamma], cd.gamma.as_slice(), "{table}: Gamma");
        assert_eq!(&w[..d.n_w], cd.w.as_slice(), "{table}: w");
        assert_eq!(d.lambda.to_bits(), cd.lambda.to_bits(), "{table}: lambda");
        assert_eq!(d.min_cable, cd.min_cable.map_or(-1, |c| c as i32));
        assert_eq!(d.in_contact != 0, cd.in_contact);
        assert!(sat.iter().zip(&cd.saturated).all(|(a, b)| (*a != 0) == *b));
        let mut state = vec![0.0; core.n_state()];
        assert_eq!(unsafe { xj_controller_get_state(c, state.as_mut_ptr(), state.len()) }, OK);
        assert_eq!(state.as_slice(), core.state(), "{table}: state");
    }
    assert!(compared > 900, "{table}: only {compared} of 1000 inputs stepped ({failed_both} failed in both)");
    unsafe {
        xj_controller_free(c);
        xj_robot_free(r);
    }
}

#[test]
fn every_controller_steps_as_the_core_on_1000_random_inputs() {
    compare("4j3c-force", "kind = \"task-ctc\"\nf_max = 200.0", None);
    compare("4j3c-force", "kind = \"pctc\"\nomega = 12.0", None);
    compare("4j3c-force", "kind = \"phfmc\"\nforce_outputs = \"x\"\nf_max = 200.0", Some(3.0));
    compare("4j3c-force", "kind = \"admittance\"\nk_d = 100.0", None);
    compare("4j3c-force", "kind = \"contact-supervisor\"\nkp_force = 0.1\nki_force = 10.0\nf_desired = [3.0]", Some(3.0));
    compare("3x-fully-actuated", "kind = \"joint-ctc\"", None);
    compare("6j4c", "kind = \"pctc\"\noutputs = \"xyg\"", None);
}
