fn main() {
    for name in xjoint::presets::names() {
        let robot = xjoint::presets::load(name).unwrap();
        for start in [None, Some(vec![0.5; robot.n_joints()]), Some(vec![-0.7; robot.n_joints()])] {
            match robot.rest_pose(start.as_deref()) {
                Ok(r) => println!("{name}: {:.3?} it {} res {:.1e} kmin {:.3}", r.alpha.iter().map(|a| a.to_degrees()).collect::<Vec<_>>(), r.iterations, r.residual, r.min_stiffness),
                Err(e) => println!("{name}: {e}"),
            }
        }
    }
}
