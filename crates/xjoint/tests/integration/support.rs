//! Helpers shared by the integration tests (`crate::support` in each module).

use rand::{rngs::StdRng, Rng};
use xjoint::{presets, Data, Robot};

/// Every built-in preset.
pub fn all_presets() -> Vec<Robot> {
    presets::names().iter().map(|n| presets::load(n).unwrap()).collect()
}

/// `n` values drawn uniformly in (-bound, bound).
pub fn random_vector(n: usize, bound: f64, rng: &mut StdRng) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-bound..bound)).collect()
}

/// max |a - b| < tol, else a message with both vectors.
pub fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let err = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(err < tol, "{what}: {a:?} vs {b:?} (error {err:e})");
}

/// No force on the end effector (the plant's `External` closure).
pub fn no_force(_: &Data, _: &[f64]) -> [f64; 3] {
    [0.0; 3]
}

/// `count` evenly spaced values from `lo` to `hi`.
pub fn linspace(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    (0..count).map(|i| lo + (hi - lo) * i as f64 / (count - 1) as f64).collect()
}
