//! The plant's checks, asserted. (The golden fixture they compare with is written by
//! `cargo run --release --example write_golden_fixture`, never by a test run.)

use polebench::checks::env as env_checks;

#[test]
fn all_fifteen_env_checks_pass() {
    let checks = env_checks::run_all();
    assert_eq!(checks.len(), 15, "ids: {:?}", checks.iter().map(|c| &c.id).collect::<Vec<_>>());
    for c in &checks {
        assert!(c.pass, "check {} failed: {} measured {} (bound {})", c.id, c.what, c.measured, c.bound);
    }
}

/// Measurement 9 against an f64 re-derivation written here: CartPole-v1's equations from the
/// published source (not `polebench::cartpole`), both Euler orderings, the balancing law, the same
/// starts. Tolerance 1e-12 relative: the same operations in a different order of code.
#[test]
fn integrator_gap_matches_an_independent_derivation() {
    use polebench::checks::integrator_gap as gap;
    let (g, mc, mp, l, f, tau) = (9.8f64, 1.0f64, 0.1f64, 0.5f64, 10.0f64, 0.02f64);
    let acc = |s: [f64; 4], force: f64| {
        let (c, si) = (s[2].cos(), s[2].sin());
        let temp = (force + mp * l * s[3] * s[3] * si) / (mc + mp);
        let tha = (g * si - c * temp) / (l * (4.0 / 3.0 - mp * c * c / (mc + mp)));
        (temp - mp * l * tha * c / (mc + mp), tha)
    };
    let run = |mut s: [f64; 4], semi: bool| {
        for _ in 0..25 {
            let force = if s[2] + 0.5 * s[3] > 0.0 { f } else { -f };
            let (xa, tha) = acc(s, force);
            if semi {
                s[1] += tau * xa;
                s[0] += tau * s[1];
                s[3] += tau * tha;
                s[2] += tau * s[3];
            } else {
                s = [s[0] + tau * s[1], s[1] + tau * xa, s[2] + tau * s[3], s[3] + tau * tha];
            }
        }
        s[2]
    };
    let starts = gap::starts(1983);
    assert_eq!(starts.len(), 1000);
    let want = starts.iter().map(|s| (run(*s, false) - run(*s, true)).abs()).sum::<f64>() / 1000.0;
    let c = gap::check(1983);
    let got = c.value.unwrap();
    assert!(((got - want) / want).abs() < 1e-12, "check 9 {got} vs re-derived {want}");
    assert!(c.measured.contains("write-up 7.8e-3 rad (3.7 %)"), "{}", c.measured);
    // the share is of the 12° failure angle
    assert!(
        c.measured.contains(&format!("{:.2} %", 100.0 * want / (12.0f64).to_radians())),
        "{}",
        c.measured
    );
}
