//! polebench's estimators (src/stats) against figures computed once by lifelines, scipy, numpy
//! and statsmodels (tools/stats_reference.py → tests/fixtures/stats_reference.json, versions
//! recorded in the fixture). Each test states its tolerance and prints the largest difference
//! it measured (`cargo test --release --test stats_reference -- --nocapture`).

use polebench::stats::{self, BoundKind, Bounded, CensoredSample, Observation};
use serde_json::Value;

fn fixture() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/stats_reference.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("fixture")).expect("fixture is JSON")
}

fn observations(g: &Value) -> Vec<Observation> {
    let t = g["time"].as_array().unwrap();
    let e = g["event"].as_array().unwrap();
    t.iter()
        .zip(e)
        .map(|(t, e)| Observation { time: t.as_f64().unwrap(), event: e.as_bool().unwrap() })
        .collect()
}

fn group(f: &Value, name: &str) -> Vec<Observation> {
    observations(&f["groups"][name])
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// A lifelines time that may be infinite (null): exact, or "> last time" when infinite.
fn lifelines_time(v: &Value, last: f64) -> Bounded {
    v.as_f64().map_or(Bounded::greater(last), Bounded::exact)
}

fn report(what: &str, max: f64, tol: f64) {
    println!("{what}: max difference {max:.3e} (tolerance {tol:.0e})");
    assert!(max <= tol, "{what}: {max} > {tol}");
}

/// Survival and exponential-Greenwood band at every time of lifelines' timeline (which adds
/// t = 0, where S = 1 and the band is [1, 1]); tolerance 1e-13 absolute (lifelines forms S as
/// exp Σ log(1 − d/n), polebench as the product).
#[test]
fn kaplan_meier_bands_and_median_match_lifelines() {
    let f = fixture();
    let (mut max_s, mut max_band) = (0.0_f64, 0.0_f64);
    for (name, want) in f["km"].as_object().unwrap() {
        let obs = group(&f, name);
        let curve = stats::kaplan_meier_bands(&obs, 0.95);
        let timeline = floats(&want["timeline"]);
        let (s, lo, hi) = (floats(&want["survival"]), floats(&want["lower"]), floats(&want["upper"]));
        for (i, &t) in timeline.iter().enumerate() {
            let got = curve.iter().rev().find(|p| p.time <= t);
            let (gs, gl, gh) = got.map_or((1.0, 1.0, 1.0), |p| (p.survival, p.lower, p.upper));
            max_s = max_s.max((gs - s[i]).abs());
            max_band = max_band.max((gl - lo[i]).abs()).max((gh - hi[i]).abs());
        }
        // the plain curve the report draws is the same S
        for (p, q) in stats::kaplan_meier(&obs).iter().zip(&curve) {
            assert!((1.0 - p.solved_fraction - q.survival).abs() < 1e-15, "{name}");
        }
        let last = curve.last().unwrap().time;
        let m = stats::km_median(&obs, 0.95);
        assert_eq!(m.median, lifelines_time(&want["median"], last), "{name} median");
        assert_eq!(m.low, lifelines_time(&want["median_low"], last), "{name} median low");
        assert_eq!(m.high, lifelines_time(&want["median_high"], last), "{name} median high");
    }
    report("KM survival vs lifelines", max_s, 1e-13);
    report("KM exponential-Greenwood band vs lifelines", max_band, 1e-13);
}

/// RMST up to τ against lifelines' `restricted_mean_survival_time(kmf, t=τ)`; tolerance 1e-13
/// relative.
#[test]
fn rmst_matches_lifelines() {
    let f = fixture();
    let mut max = 0.0_f64;
    for (name, want) in f["km"].as_object().unwrap() {
        let got = stats::rmst(&group(&f, name), want["tau"].as_f64().unwrap());
        let w = want["rmst"].as_f64().unwrap();
        max = max.max(((got - w) / w).abs());
    }
    for pair in f["pairs"].as_array().unwrap().iter().filter(|p| p.get("rmst_ratio").is_some()) {
        let (a, b) = (group(&f, pair["a"].as_str().unwrap()), group(&f, pair["b"].as_str().unwrap()));
        let tau = f["steps_run"].as_f64().unwrap();
        let ci = stats::rmst_ratio_ci(&a, &b, tau, 0.95, 400, 0, 1);
        let w = pair["rmst_ratio"].as_f64().unwrap();
        max = max.max(((ci.estimate - w) / w).abs());
        assert!(ci.contains(ci.estimate), "{ci:?}");
    }
    report("RMST and RMST ratio vs lifelines (relative)", max, 1e-13);
}

/// The log-rank χ² against lifelines' `logrank_test` (1e-13 relative), its χ²₁ p (1e-12
/// relative); the permutation p of a 5-vs-6 case against an exhaustive enumeration of lifelines'
/// statistic over all 462 relabellings (exact: 1e-15).
#[test]
fn log_rank_matches_lifelines_and_its_permutation_enumeration() {
    let f = fixture();
    let (mut max_chi, mut max_p) = (0.0_f64, 0.0_f64);
    for pair in f["pairs"].as_array().unwrap() {
        let (a, b) = (group(&f, pair["a"].as_str().unwrap()), group(&f, pair["b"].as_str().unwrap()));
        let lr = stats::log_rank(&a, &b);
        let (wc, wp) = (pair["logrank_chi2"].as_f64().unwrap(), pair["logrank_p"].as_f64().unwrap());
        max_chi = max_chi.max(((lr.chi2 - wc) / wc).abs());
        max_p = max_p.max(((lr.p - wp) / wp).abs());
        // the permutation test reports the same statistic and a p never below its floor
        let perm = stats::permutation_log_rank(&a, &b, 0, 7, 2_000);
        assert_eq!(perm.chi2.to_bits(), lr.chi2.to_bits());
        assert!(perm.p >= perm.floor);
    }
    report("log-rank chi2 vs lifelines (relative)", max_chi, 1e-13);
    report("log-rank chi2 p vs lifelines (relative)", max_p, 1e-12);
    let pl = &f["permutation_logrank"];
    let t = stats::permutation_log_rank(&observations(&pl["a"]), &observations(&pl["b"]), 0, 0, 0);
    assert_eq!(t.draws, pl["splits"].as_u64().unwrap());
    let diff = (t.p - pl["p"].as_f64().unwrap()).abs().max((t.floor - pl["floor"].as_f64().unwrap()).abs());
    report("exact permutation log-rank p and floor vs enumeration of lifelines' statistic", diff, 1e-15);
}

/// Holm-adjusted p against statsmodels' `multipletests(method="holm")`; tolerance 1e-15.
#[test]
fn holm_matches_statsmodels() {
    let f = fixture();
    let mut max = 0.0_f64;
    for case in f["holm"].as_array().unwrap() {
        let got = stats::holm(&floats(&case["p"]));
        for (g, w) in got.iter().zip(floats(&case["adjusted"])) {
            max = max.max((g - w).abs());
        }
    }
    report("Holm adjusted p vs statsmodels", max, 1e-15);
}

/// P(X > Y) against a direct numpy count over all pairs and scipy's Mann–Whitney U/(nm), with
/// censored runs at a common bound placed above every solved run; tolerance 1e-15.
#[test]
fn probability_of_improvement_matches_numpy_and_scipy() {
    let f = fixture();
    let mut max = 0.0_f64;
    for pair in f["pairs"].as_array().unwrap().iter().filter(|p| p.get("improvement").is_some()) {
        let (a, b) = (group(&f, pair["a"].as_str().unwrap()), group(&f, pair["b"].as_str().unwrap()));
        let r = stats::probability_of_improvement(&a, &b, 0.95, 300, 0, 2);
        assert_eq!(r.indeterminate_pairs, 0);
        for key in ["direct", "mann_whitney"] {
            max = max.max((r.interval.estimate - pair["improvement"][key].as_f64().unwrap()).abs());
        }
        assert!(r.interval.low <= r.interval.estimate && r.interval.estimate <= r.interval.high);
    }
    report("probability of improvement vs numpy/scipy", max, 1e-15);
}

/// Quantiles (numpy linear) and the IQM (scipy `trim_mean(x, 0.25)`) of samples with censored
/// runs at the steps run: the value is the lower bound numpy gives with censored runs at their
/// bound (tolerance 0: the same arithmetic on integers), and it is marked "> …" exactly where
/// a censored run sits at a position the statistic weighs.
#[test]
fn censored_order_statistics_match_numpy_and_are_marked() {
    let f = fixture();
    let mut max = 0.0_f64;
    for (name, want) in f["order"].as_object().unwrap() {
        let s = CensoredSample::from_observations(group(&f, name));
        let [q1, q3] = s.iqr();
        for (got, key) in [(q1, "q25"), (s.median(), "q50"), (q3, "q75"), (s.iqm(), "iqm")] {
            let w = &want[key];
            max = max.max((got.value - w["value"].as_f64().unwrap()).abs());
            let kind =
                if w["censored_reaches"].as_bool().unwrap() { BoundKind::Greater } else { BoundKind::Exact };
            assert_eq!(got.kind, kind, "{name} {key}: {got:?}");
        }
    }
    report("censored quantiles and IQM vs numpy/scipy", max, 0.0);
}

/// Φ⁻¹ against scipy's `norm.ppf`; tolerance 1e-12 absolute.
#[test]
fn normal_quantile_matches_scipy() {
    let f = fixture();
    let mut max = 0.0_f64;
    for row in f["normal_quantile"].as_array().unwrap() {
        let got = stats::special::normal_quantile(row["p"].as_f64().unwrap());
        max = max.max((got - row["z"].as_f64().unwrap()).abs());
    }
    report("normal quantile vs scipy", max, 1e-12);
}

/// The equivalence test (TOST on the log ratio) against statsmodels' `ttost_ind(log a, log b,
/// −δ, δ, usevar="unequal")` (tools/tost_reference.py → tests/fixtures/tost_reference.json) on
/// the solved runs of the fixture's groups, cases on both sides of the margin; tolerance 1e-10
/// relative on each p (statsmodels takes scipy's t distribution, polebench its own incomplete
/// beta) and 1e-10 on the degrees of freedom.
#[test]
fn tost_matches_statsmodels() {
    let f = fixture();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/tost_reference.json");
    let r: Value = serde_json::from_str(&std::fs::read_to_string(path).expect("fixture")).expect("JSON");
    let solved = |name: &str, scale: f64| -> Vec<f64> {
        group(&f, name).iter().filter(|o| o.event).map(|o| o.time * scale).collect()
    };
    let (mut max_p, mut max_df, mut sides) = (0.0_f64, 0.0_f64, [0, 0]);
    for c in r["cases"].as_array().unwrap() {
        let a = solved(c["a"].as_str().unwrap(), c["scale"].as_f64().unwrap());
        let b = solved(c["b"].as_str().unwrap(), 1.0);
        let t = stats::tost_log_ratio(&a, &b, c["margin"].as_f64().unwrap(), 0.05).expect("a test");
        for (got, key) in [(t.p, "p"), (t.p_lower, "p_lower"), (t.p_upper, "p_upper")] {
            let want = c[key].as_f64().unwrap();
            max_p = max_p.max(((got - want) / want).abs());
        }
        max_df = max_df.max((t.df - c["df"].as_f64().unwrap()).abs());
        sides[t.equivalent() as usize] += 1;
    }
    report("TOST p (relative)", max_p, 1e-10);
    report("TOST Welch degrees of freedom", max_df, 1e-10);
    assert!(sides[0] > 0 && sides[1] > 0, "cases on both sides of the margin: {sides:?}");
}
