//! The figures the published study summaries rest on — bootstrap intervals, permutation
//! p-values (exhaustive and Monte Carlo), Kaplan–Meier, log-rank, the false-positive rate — as
//! bit patterns, written by this file at commit 45fa963 (before issue 14 added the censoring-
//! aware estimators beside them, and shared the resampling and split code). The summaries are
//! pinned by an independent recomputation, so these functions must not move by a single bit.
//! `STATS_PIN_WRITE=1` rewrites the fixture (only ever on purpose, with the reason in the commit).

use polebench::stats::*;

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/stats_pinned_bits.txt");

fn check_or_write(out: &str) {
    if std::env::var_os("STATS_PIN_WRITE").is_some() {
        std::fs::write(FIXTURE, out).unwrap();
        return;
    }
    let want = std::fs::read_to_string(FIXTURE).unwrap();
    for (i, (got, want)) in out.lines().zip(want.lines()).enumerate() {
        assert_eq!(got, want, "line {} of {FIXTURE}", i + 1);
    }
    assert_eq!(out.lines().count(), want.lines().count());
}

#[test]
fn existing_estimators_are_bit_identical() {
    let a: Vec<f64> = (0..16)
        .map(|i| 60_000.0 + 731.0 * ((i * 7) % 16) as f64 + if i % 5 == 0 { 90_001.0 } else { 0.0 })
        .collect();
    let b: Vec<f64> = (0..16).map(|i| 58_000.0 + 613.0 * ((i * 5) % 16) as f64).collect();
    let mut out = String::new();
    let r = median_ratio_ci(&a, &b, 0.95, 3000, 0, 4);
    out += &format!("{:?} {:?} {:?}\n", r.ratio.to_bits(), r.low.to_bits(), r.high.to_bits());
    let m = median_ci(&a, 0.95, 3000, 0, 5);
    out += &format!("{:?} {:?} {:?}\n", m.median.to_bits(), m.low.to_bits(), m.high.to_bits());
    let t = median_diff_test(&a, &b, 0, 6, 20_000);
    out += &format!("{:?} {} {}\n", t.p.to_bits(), t.extreme, t.draws);
    let t = median_diff_test(&a[..7], &b[..8], 0, 6, 20_000);
    out += &format!("{:?} {} {}\n", t.p.to_bits(), t.extreme, t.draws);
    let obs = |v: &[f64]| {
        v.iter().map(|&x| Observation { time: x.min(150_000.0), event: x < 150_000.0 }).collect::<Vec<_>>()
    };
    for p in kaplan_meier(&obs(&a)) {
        out += &format!("{} {} {}\n", p.time, p.at_risk, p.solved_fraction.to_bits());
    }
    let lr = log_rank(&obs(&a), &obs(&b));
    out += &format!("{} {} {}\n", lr.chi2.to_bits(), lr.p.to_bits(), lr.variance.to_bits());
    let f = false_positive_rate(&a, 8, 0.05, 50, 200, 3);
    out += &format!("{}\n", f.rate.to_bits());
    check_or_write(&out);
}
