//! Every result type round-trips: the files the program wrote before results were tagged
//! documents (`tests/fixtures/legacy`, untagged, NaN as `null`) read into today's types, and
//! writing them again gives the same data field by field; a value with NaN and ±∞ in it is
//! written and read back unchanged; the robust study's answer, recomputed from its stored rows
//! by today's code, is the sentence the old code wrote.

use polebench::baseline::Baseline;
use polebench::checks::Checks;
use polebench::compare::animations::Picks;
use polebench::compare::CompareReport;
use polebench::robust::{table, RobustReport};
use polebench::rundir::{self, data_differences, Read, Tagged};
use polebench::study::Summary;
use serde::Serialize;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/legacy").join(name)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("polebench-results-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Read `name` as `T` through the run directory's reader, write it with today's writer, and
/// return the value read back from what was written.
fn legacy_round_trip<T: Tagged + Serialize>(name: &str) -> T {
    let spec = &T::SPEC;
    let path = fixture(name);
    let value: T = match rundir::read(&path) {
        Read::Found(v) => v,
        other => panic!("{name}: {:?}", other.map_debug()),
    };
    let out = tmp(name).join(spec.file);
    polebench::io::write_json(&out, &value).unwrap();
    let old: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let new: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let d = data_differences(&old, &new);
    assert!(d.is_empty(), "{name}: {d:?}");
    assert_eq!(new["format"], spec.format, "{name} is written with today's tag");
    rundir::require(&out).unwrap()
}

trait MapDebug {
    fn map_debug(&self) -> String;
}

impl<T> MapDebug for Read<T> {
    fn map_debug(&self) -> String {
        match self {
            Read::Missing => "missing".into(),
            Read::Outdated(t) => format!("outdated {t}"),
            Read::Unreadable(e) => format!("unreadable {e}"),
            Read::Found(_) => "found".into(),
        }
    }
}

/// Write `v`, read it back, and check the JSON text is unchanged (NaN-aware: it is text).
fn nan_round_trip<T: Tagged + Serialize>(v: &T) {
    let spec = &T::SPEC;
    let out = tmp(&format!("nan-{}", spec.file)).join(spec.file);
    polebench::io::write_json(&out, v).unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("\"NaN\"") && text.contains("\"inf\"") && text.contains("\"-inf\""),
        "{}",
        spec.file
    );
    let back: T = rundir::require(&out).unwrap();
    assert_eq!(serde_json::to_string_pretty(&back).unwrap() + "\n", text, "{}", spec.file);
}

#[test]
fn checks_and_the_lqr_baseline() {
    let mut c: Checks = legacy_round_trip("checks.json");
    assert_eq!(c.groups.keys().collect::<Vec<_>>(), ["env", "lqr", "mujoco"]);
    let cs = c.groups.get_mut("env").unwrap();
    cs[0].value = Some(f64::NAN);
    cs[1].value = Some(f64::INFINITY);
    cs[2].value = Some(f64::NEG_INFINITY);
    nan_round_trip(&c);

    let mut b: Baseline = legacy_round_trip("lqr_baseline.json");
    assert!((b.k[2] + 30.594563).abs() < 1e-6, "K = {:?}", b.k);
    // A weighting that does not converge leaves non-finite figures behind.
    b.last_rel_change = f64::NAN;
    b.cross_check.p_rel_diff = f64::INFINITY;
    b.basin.bang_bang.theta.minus_threshold = Some(f64::NEG_INFINITY);
    nan_round_trip(&b);
}

#[test]
fn summaries_compare_and_demo_picks() {
    for name in ["summary_discrete.json", "summary_continuous.json"] {
        let mut s: Summary = legacy_round_trip(name);
        // An all-censored comparison has no log-rank statistic; a zero median, no ratio.
        let row = s.ablations.last_mut().unwrap();
        row.log_rank.as_mut().unwrap().p = f64::NAN;
        row.ratio = f64::INFINITY;
        row.ratio_ci.as_mut().unwrap().low = f64::NEG_INFINITY;
        nan_round_trip(&s);
    }
    let mut c: CompareReport = legacy_round_trip("compare.json");
    assert_eq!(c.nominal.ppo.len(), 16);
    c.nominal.ppo_median = f64::NAN;
    c.roa.ratio_median = Some(f64::INFINITY);
    c.critical.theta_dot.ppo_worst.value = f64::NEG_INFINITY;
    nan_round_trip(&c);

    let mut p: Picks = legacy_round_trip("picks.json");
    p.seeds[0].critical_theta_dot = f64::NAN;
    p.seeds[1].critical_theta_dot = f64::INFINITY;
    p.theta_dot0 = f64::NEG_INFINITY;
    nan_round_trip(&p);
}

#[test]
fn robust_reads_its_nulls_as_nan_and_recomputes_the_same_answer() {
    let legacy = std::fs::read_to_string(fixture("robust.json")).unwrap();
    assert!(legacy.contains("\"polebench-robust-1\"") && legacy.contains("null"));
    let mut r: RobustReport = legacy_round_trip("robust.json");
    // Bootstrap ratios of failure counts whose resampled medians are 0: the old file's nulls.
    let nan_ratio =
        r.rows.iter().flat_map(|row| &row.failures).filter_map(|m| m.vs_default.as_ref()?.ratio.as_ref());
    assert!(nan_ratio.clone().any(|c| c.high.is_nan()), "the fixture's null reads as NaN");
    let again = table::answer(&r.rows, &r.lqr, r.budget);
    assert_eq!(again, r.answer, "today's answer() from the stored rows");
    r.evaluation_wall_s = f64::INFINITY;
    r.rows[0].theta_dot.ci.low = f64::NEG_INFINITY;
    nan_round_trip(&r);
}

#[test]
fn the_documents_of_the_legacy_results_render() {
    let c: CompareReport = rundir::require(&fixture("compare.json")).unwrap();
    let md = polebench::doc::markdown::render(&c.doc());
    assert!(md.starts_with("# LQR against PPO") && md.contains("| critical θ̇₀ (rad/s) | 2.169 |"), "{md}");
    let r: RobustReport = rundir::require(&fixture("robust.json")).unwrap();
    let html = polebench::doc::html::render(&r.doc());
    assert!(html.contains("<b>Answer.</b>") && html.contains("data-figure=\"robust-widened\""));
}
