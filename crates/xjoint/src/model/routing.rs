//! Generated cable routings for design studies: a routing strategy and a split
//! of the joints into metamodules give the route words of every cable
//! ([`routing_cables`], [`Robot::with_routing`]), and [`metamodule_splits`]
//! lists the splits of n joints into groups.
//!
//! The robots of the papers share one architecture (seed 001 §2.1, seed 003
//! §2.2): a metamodule is a group of consecutive joints pulled on the right by
//! one cable attached to the top bar of its last joint, and one long cable on
//! the left antagonises them. The strategies differ in how a cable crosses the
//! joints below the ones it pulls (seed 003 §2.2, Fig. 3):
//!
//! | strategy | left cable | right cable of metamodule g, below g |
//! | --- | --- | --- |
//! | `side-routed` | along every left side | along the right sides, through the springs (case c') |
//! | `hybrid` (the 3-X robot, 3J3C, 6J4C) | along every left side | along the diagonal bars (strut-routed, case d) |
//! | `strut-routed` | along the top metamodule's left sides, strut-routed below | along the diagonal bars |
//!
//! In `strut-routed` every cable acts, but for the pulleys' small couplings,
//! only on the joints it is side-routed along: the lower metamodules have their
//! right cable alone, and the springs as antagonists.

use crate::error::{Error, Result};
use crate::model::replace::{replaced_spec, ParameterValue};
use crate::model::robot::{Robot, MAX_CABLES, MAX_JOINTS};
use crate::model::spec::CableSpec;

/// How cables cross the joints below the ones they pull (see the module table).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoutingStrategy {
    /// `side-routed`: below the joints it pulls, a right cable runs along the right sides, through the springs (case c').
    SideRouted,
    /// `hybrid` (the 3-X robot, 3J3C, 6J4C): below the joints it pulls, a right cable is strut-routed along the diagonal bars (case d).
    Hybrid,
    /// `strut-routed`: as `hybrid`, and the left cable is strut-routed below the top metamodule.
    StrutRouted,
}

impl RoutingStrategy {
    /// Every strategy, in the order of the module table.
    pub const ALL: [RoutingStrategy; 3] = [RoutingStrategy::SideRouted, RoutingStrategy::Hybrid, RoutingStrategy::StrutRouted];

    /// The name used in study files and tables.
    pub fn name(self) -> &'static str {
        match self {
            RoutingStrategy::SideRouted => "side-routed",
            RoutingStrategy::Hybrid => "hybrid",
            RoutingStrategy::StrutRouted => "strut-routed",
        }
    }

    /// The strategy of a name; the error lists the names.
    pub fn parse(name: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name).ok_or_else(|| {
            Error::input(
                "strategy",
                format!("unknown routing strategy '{name}'; use one of {}", Self::ALL.map(|s| format!("'{}'", s.name())).join(", ")),
            )
        })
    }
}

const PALETTE: [&str; 8] = ["tab:red", "tab:green", "tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan"];

fn check_split(split: &[usize]) -> Result<usize> {
    if split.is_empty() {
        return Err(Error::input("split", "give the number of joints of each metamodule, from the base (at least one)"));
    }
    if let Some(k) = split.iter().position(|&s| s == 0) {
        return Err(Error::input(format!("split[{k}]"), "a metamodule needs at least one joint, got 0"));
    }
    if split.len() + 1 > MAX_CABLES {
        return Err(Error::input("split", format!("{} metamodules need {} cables; at most {MAX_CABLES}", split.len(), split.len() + 1)));
    }
    let n = split.iter().try_fold(0usize, |acc, &s| acc.checked_add(s)).filter(|&n| n <= MAX_JOINTS);
    n.ok_or_else(|| Error::input("split", format!("at most {MAX_JOINTS} joints in all (xjoint::MAX_JOINTS)")))
}

/// The cables of a strategy and a split (joints per metamodule, from the base):
/// the left cable first ("left"), then the right cable of each metamodule
/// ("right1", "right2", ...), as in the tension vector f.
pub fn routing_cables(strategy: RoutingStrategy, split: &[usize]) -> Result<Vec<CableSpec>> {
    let n = check_split(split)?;
    let top_start = n - split[split.len() - 1];
    let left_route = (0..n)
        .map(|i| match strategy {
            RoutingStrategy::StrutRouted if i < top_start => "diagonal",
            _ => "left",
        })
        .map(String::from)
        .collect();
    let mut cables =
        vec![CableSpec { name: "left".into(), color: Some("tab:blue".into()), route: left_route, attach_joint: None, around: None }];
    let mut start = 0;
    for (g, &size) in split.iter().enumerate() {
        let below = if strategy == RoutingStrategy::SideRouted { "right" } else { "diagonal" };
        let route = (0..n)
            .map(|i| {
                if i < start {
                    below
                } else if i < start + size {
                    "right"
                } else {
                    "none"
                }
                .to_string()
            })
            .collect();
        cables.push(CableSpec {
            name: format!("right{}", g + 1),
            color: Some(PALETTE[g % PALETTE.len()].into()),
            route,
            attach_joint: None,
            around: None,
        });
        start += size;
    }
    Ok(cables)
}

/// Every split of `n_joints` joints into `groups` metamodules of at least
/// `min_size` joints each, in lexicographic order (the compositions of n).
pub fn metamodule_splits(n_joints: usize, groups: usize, min_size: usize) -> Result<Vec<Vec<usize>>> {
    if n_joints == 0 || n_joints > MAX_JOINTS {
        return Err(Error::input("n_joints", format!("must be in 1..={MAX_JOINTS}, got {n_joints}")));
    }
    if groups == 0 || groups > n_joints {
        return Err(Error::input("groups", format!("must be in 1..={n_joints} (the number of joints), got {groups}")));
    }
    let min_size = min_size.max(1);
    if groups.saturating_mul(min_size) > n_joints {
        return Err(Error::input(
            "min_size",
            format!("{groups} metamodules of at least {min_size} joints need more than {n_joints} joints"),
        ));
    }
    // the count is C(n - groups (min - 1) - 1, groups - 1); refuse lists too long to hold
    const MAX_SPLITS: usize = 1_000_000;
    let (free, k) = (n_joints - groups * min_size + groups - 1, groups - 1);
    let mut count = 1.0f64;
    for j in 0..k {
        count *= (free - j) as f64 / (j + 1) as f64;
    }
    if count > MAX_SPLITS as f64 {
        return Err(Error::input("groups", format!("{count:.3e} splits; at most {MAX_SPLITS} (raise min_size or lower groups)")));
    }
    let mut out = Vec::new();
    let mut current = Vec::with_capacity(groups);
    fn extend(remaining: usize, groups_left: usize, min_size: usize, current: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if groups_left == 1 {
            current.push(remaining);
            out.push(current.clone());
            current.pop();
            return;
        }
        for size in min_size..=remaining - min_size * (groups_left - 1) {
            current.push(size);
            extend(remaining - size, groups_left - 1, min_size, current, out);
            current.pop();
        }
    }
    extend(n_joints, groups, min_size, &mut current, &mut out);
    Ok(out)
}

impl Robot {
    /// A copy of this robot with the cables of a generated routing (see the
    /// module documentation), `split.iter().sum()` joints and the parameters
    /// `changes` (as [`Robot::replace`]), validated once as a file would be.
    /// Per-joint lists (springs, bar masses) must then have that many values,
    /// and per-cable lists (dry friction, elasticity) `split.len() + 1`: give
    /// them in `changes`, or as scalars.
    pub fn with_routing(&self, strategy: RoutingStrategy, split: &[usize], changes: &[(&str, ParameterValue)]) -> Result<Robot> {
        let mut spec = replaced_spec(self.spec(), changes, self.name())?;
        spec.joints = check_split(split)?;
        spec.cables = routing_cables(strategy, split)?;
        Robot::from_spec(spec)
    }

    /// A copy of this robot with other cables (a routing written out) and the
    /// parameters `changes`, validated once; per-cable lists must have one value
    /// per new cable.
    pub fn with_cables(&self, cables: Vec<CableSpec>, changes: &[(&str, ParameterValue)]) -> Result<Robot> {
        let mut spec = replaced_spec(self.spec(), changes, self.name())?;
        spec.cables = cables;
        Robot::from_spec(spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn routes(cables: &[CableSpec]) -> Vec<Vec<String>> {
        cables.iter().map(|c| c.route.clone()).collect()
    }

    #[test]
    fn hybrid_routing_is_the_papers_robots() {
        for (preset, split) in [("3j3c-prototype", vec![2, 1]), ("6j4c", vec![2, 2, 2]), ("3x-fully-actuated", vec![1, 1, 1])] {
            let robot = crate::model::presets::load(preset).unwrap();
            let mut theirs = routes(&robot.spec().cables);
            let mut ours = routes(&routing_cables(RoutingStrategy::Hybrid, &split).unwrap());
            theirs.sort();
            ours.sort();
            assert_eq!(theirs, ours, "{preset}");
        }
    }

    #[test]
    fn strategies_keep_the_metamodules() {
        let base = crate::model::presets::load("3x-fully-actuated").unwrap();
        for strategy in RoutingStrategy::ALL {
            let robot = base.with_routing(strategy, &[1, 1, 1], &[]).unwrap();
            assert_eq!(robot.metamodules().groups, vec![vec![0], vec![1], vec![2]], "{}", strategy.name());
        }
        let chain = crate::model::presets::load("6j4c").unwrap();
        for strategy in RoutingStrategy::ALL {
            let robot = chain.with_routing(strategy, &[1, 3, 2], &[]).unwrap();
            assert_eq!(robot.metamodules().groups, vec![vec![0], vec![1, 2, 3], vec![4, 5]], "{}", strategy.name());
        }
    }

    #[test]
    fn splits_are_every_composition() {
        // brute force: every tuple of sizes in min..=n whose sum is n
        let (n, groups, min) = (7, 3, 2);
        let mut brute = Vec::new();
        for a in min..=n {
            for b in min..=n {
                for c in min..=n {
                    if a + b + c == n {
                        brute.push(vec![a, b, c]);
                    }
                }
            }
        }
        assert_eq!(metamodule_splits(n, groups, min).unwrap(), brute);
        assert_eq!(metamodule_splits(10, 3, 1).unwrap().len(), 36); // C(9, 2)
        assert_eq!(metamodule_splits(5, 5, 1).unwrap(), vec![vec![1; 5]]);
    }

    #[test]
    fn bad_splits_and_strategies_are_named_errors() {
        let base = crate::model::presets::load("3x-fully-actuated").unwrap();
        let message = |e: Error| e.to_string();
        assert!(message(base.with_routing(RoutingStrategy::Hybrid, &[], &[]).unwrap_err()).contains("split"));
        assert!(message(base.with_routing(RoutingStrategy::Hybrid, &[1, 0, 2], &[]).unwrap_err()).contains("split[1]"));
        // the 3-X robot's springs are given per joint: a 4-joint split says which list is short
        assert!(message(base.with_routing(RoutingStrategy::Hybrid, &[2, 1, 1], &[]).unwrap_err()).contains("k_left"));
        // and its dry friction per cable: three metamodules need four cables
        assert!(message(base.with_routing(RoutingStrategy::Hybrid, &[2, 1], &[]).unwrap_err()).contains("f_s"));
        assert!(message(RoutingStrategy::parse("diagonal").unwrap_err()).contains("side-routed"));
        // the per-joint lists given with the routing: validated once, together
        let four = base
            .with_routing(
                RoutingStrategy::Hybrid,
                &[2, 1, 1],
                &[("k_left", ParameterValue::Number(300.0)), ("k_right", ParameterValue::List(vec![600.0, 200.0, 200.0, 200.0]))],
            )
            .unwrap();
        assert_eq!(four.n_joints(), 4);
        assert!(message(metamodule_splits(4, 3, 2).unwrap_err()).contains("min_size"));
        assert!(message(metamodule_splits(1000, 40, 1).unwrap_err()).contains("splits"));
    }
}
