//! How the LQR design responds to its weights: the study's weightings, and how far the
//! *direction* of `K` turns as `R` varies (the Riccati equation is not linear in `R`). What
//! the weightings do on the plant (return, critical θ̇₀) is measured in
//! [`polebench_measure::baseline::sensitivity`].

use super::mat::{dot, Vec4};
use super::Weights;

/// The study's four state weightings, with their names.
pub fn study_q_rows() -> Vec<(&'static str, Weights)> {
    vec![
        ("I4", Weights { q: [1.0, 1.0, 1.0, 1.0], r: 1.0 }),
        ("diag(1,1,10,10) pole-weighted", Weights { q: [1.0, 1.0, 10.0, 10.0], r: 1.0 }),
        ("diag(10,10,1,1) cart-weighted", Weights { q: [10.0, 10.0, 1.0, 1.0], r: 1.0 }),
        ("diag(0,0,1,1) pole only", Weights { q: [0.0, 0.0, 1.0, 1.0], r: 1.0 }),
    ]
}

/// The study's input weights, 0.01 → 100.
pub const STUDY_R: [f64; 5] = [0.01, 0.1, 1.0, 10.0, 100.0];

/// `K / |K|`.
pub fn unit(k: &Vec4) -> Vec4 {
    let n = dot(k, k).sqrt();
    k.map(|v| v / n)
}

/// Angle between two unit vectors, computed from the chord so it stays accurate when small.
pub fn angle(u: &Vec4, v: &Vec4) -> f64 {
    let d: Vec4 = std::array::from_fn(|i| u[i] - v[i]);
    2.0 * (0.5 * dot(&d, &d).sqrt()).min(1.0).asin()
}

/// How far a list of unit gain directions turns: `max_i |first[i] − last[i]|` (the measure the
/// write-up's 0.130 is in), the angle from first to last, and the largest pairwise angle.
pub fn rotation(dirs: &[Vec4]) -> (f64, f64, f64) {
    let (Some(f), Some(l)) = (dirs.first(), dirs.last()) else { return (0.0, 0.0, 0.0) };
    let entry = (0..4).map(|i| (f[i] - l[i]).abs()).fold(0.0, f64::max);
    let mut pairwise: f64 = 0.0;
    for a in dirs {
        for b in dirs {
            pairwise = pairwise.max(angle(a, b));
        }
    }
    (entry, angle(f, l), pairwise)
}
