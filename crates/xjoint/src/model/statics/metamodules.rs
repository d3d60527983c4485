//! Metamodules, the joint groups that share their side-routed cables, and the
//! matrix T of the reduced angles, alpha = T alpha_R (seed 001 Eqs. 3-5).

use nalgebra::DMatrix;

use crate::model::robot::Robot;

/// A joint group sharing the same set of side-routed cables (seed 001 §2.1).
#[derive(Clone, Debug, PartialEq)]
pub struct Metamodules {
    /// Joint indices of each metamodule, from the base.
    pub groups: Vec<Vec<usize>>,
    /// T (n_joints x n_groups) with alpha = T alpha_R for degenerate robots (seed 001 Eq. 3).
    pub t: DMatrix<f64>,
}

impl Robot {
    /// Metamodules: joints grouped by the set of cables routed along their sides.
    pub fn metamodules(&self) -> Metamodules {
        let n = self.n_joints;
        let key = |i: usize| -> Vec<(usize, &'static str)> {
            self.cables
                .iter()
                .enumerate()
                .filter(|(_, c)| matches!(c.segments[i].word(), "left" | "right"))
                .map(|(j, c)| (j, c.segments[i].word()))
                .collect()
        };
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut last_key = None;
        for i in 0..n {
            let k = key(i);
            if last_key.as_ref() == Some(&k) {
                groups.last_mut().expect("a group exists").push(i);
            } else {
                groups.push(vec![i]);
                last_key = Some(k);
            }
        }
        let mut t = DMatrix::zeros(n, groups.len());
        for (g, joints) in groups.iter().enumerate() {
            for &i in joints {
                t[(i, g)] = 1.0;
            }
        }
        Metamodules { groups, t }
    }
}
