//! How much the widened-sweep failure counts move with the draw of the 200 initial states:
//! LQR bang-bang at each width over state seeds 0..30 (`compare` uses seed 0, as `lqr` does).
//! `cargo run --release --example lqr_widened_spread`

use polebench::baseline::WIDENED_W;
use polebench::basin;
use polebench::cartpole::CartPole;
use polebench::cartpole::{Integrator, Params};
use polebench::lqr::{design, Weights};

fn main() {
    let p = Params::default();
    let lqr = design(&p, &Weights::identity()).bang_bang();
    println!(
        "| width | seed 0 | min | median | max (failures of 200, state seeds 0..30) |\n|---|---|---|---|---|"
    );
    for w in WIDENED_W {
        let f: Vec<f64> = (0..30)
            .map(|s| {
                basin::widened_sweep(&lqr, &CartPole::new(p, Integrator::Explicit), w, 200, s).failures as f64
            })
            .collect();
        let (lo, hi) = f.iter().fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        println!("| {w} | {} | {lo} | {} | {hi} |", f[0], polebench::stats::median(&f));
    }
}
