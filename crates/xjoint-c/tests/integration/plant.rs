//! The C plant's options: joint stops hold a joint that the free plant lets go;
//! bad stops are refused with the core's message.

use std::ffi::CString;

use xjoint_c::*;

const OK: i32 = XjStatus::XJ_OK as i32;

unsafe fn joint0_after(r: *mut XjRobot, stops: &[XjJointStop], alpha0: &[f64]) -> f64 {
    let po = XjPlantOptions { joint_stops: stops.as_ptr(), n_joint_stops: stops.len(), ..XjPlantOptions::DEFAULT };
    let mut p = std::ptr::null_mut();
    unsafe {
        assert_eq!(xj_plant_new(r, &po, &mut p), OK);
        assert_eq!(xj_plant_set_rest(p, alpha0.as_ptr(), 4), OK);
        assert_eq!(xj_plant_set_commands(p, [40.0, 10.0, 10.0].as_ptr(), 3, std::ptr::null_mut()), OK);
        assert_eq!(xj_plant_step(p, 1e-4, 3000), OK);
        let (mut a, mut ad, mut ee, mut fe) = ([0.0; 4], [0.0; 4], [0.0; 3], [0.0; 2]);
        assert_eq!(xj_plant_observe(p, a.as_mut_ptr(), 4, ad.as_mut_ptr(), 4, ee.as_mut_ptr(), 3, fe.as_mut_ptr(), 2), OK);
        xj_plant_free(p);
        a[0]
    }
}

#[test]
fn a_joint_stop_holds_the_joint() {
    let name = CString::new("4j3c-force").unwrap();
    let mut r = std::ptr::null_mut();
    assert_eq!(unsafe { xj_robot_from_preset(name.as_ptr(), &mut r) }, OK);
    let alpha0 = [0.1, 0.1, 0.1, 0.1];
    let free = unsafe { joint0_after(r, &[], &alpha0) };
    assert!((free - alpha0[0]).abs() > 0.1, "the free joint moved by {}", free - alpha0[0]);
    let stop = XjJointStop { joint: 0, lower: alpha0[0] - 0.02, upper: alpha0[0] + 0.02, stiffness: 2000.0, damping: 20.0 };
    let held = unsafe { joint0_after(r, &[stop], &alpha0) };
    assert!((held - alpha0[0]).abs() < 0.03, "the stopped joint moved by {}", held - alpha0[0]);
    // refused: a joint that does not exist, lower >= upper, NaN, a NULL array with a count
    for bad in [
        XjJointStop { joint: 4, ..stop },
        XjJointStop { lower: 0.3, upper: 0.2, ..stop },
        XjJointStop { lower: f64::NAN, ..stop },
        XjJointStop { stiffness: 0.0, ..stop },
    ] {
        let po = XjPlantOptions { joint_stops: &bad, n_joint_stops: 1, ..XjPlantOptions::DEFAULT };
        let mut p = std::ptr::null_mut();
        assert_eq!(unsafe { xj_plant_new(r, &po, &mut p) }, XjStatus::XJ_ERR_INVALID as i32, "{bad:?}");
        assert!(p.is_null());
    }
    let po = XjPlantOptions { n_joint_stops: 1, ..XjPlantOptions::DEFAULT };
    let mut p = std::ptr::null_mut();
    assert_eq!(unsafe { xj_plant_new(r, &po, &mut p) }, XjStatus::XJ_ERR_NULL as i32);
    let mut msg = [0 as std::ffi::c_char; 256];
    assert_eq!(unsafe { xj_last_error(msg.as_mut_ptr(), 256) }, OK);
    let text = unsafe { std::ffi::CStr::from_ptr(msg.as_ptr()) }.to_str().unwrap();
    assert!(text.contains("joint_stops"), "{text}");
    unsafe { xj_robot_free(r) };
}
