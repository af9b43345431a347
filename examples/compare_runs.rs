//! Are two run directories the same data? `cargo run --release --example compare_runs OLD NEW`
//! walks every result file of OLD and compares it with the same file in NEW: JSON field by field
//! ([`polebench::rundir::data_differences`]), checkpoints byte for byte, metric CSVs column by
//! column except `steps_per_s`. The differences it allows, each named in its line:
//! - a format tag added or bumped, and non-finite numbers spelled out;
//! - machine measurements ([`VOLATILE_KEYS`]: wall times, load averages, threads);
//! - what is derived from them: a run record's `checksum` (over its own fields, wall times
//!   included) and its `artifacts` hash of the metrics CSV (whose `steps_per_s` is a wall time;
//!   the CSV itself is compared);
//! - `source_digest`, the identity of the code a profile was measured by;
//! - the run directory's own path inside a string (OLD's path read as NEW's);
//! - `notes`, prose written from the data beside it (with the run's timings in it).
//!
//! Markdown, SVG, HTML and logs are documents, not data, and are not compared. Prints one line
//! per file and a tally; exits 1 if any file differs or is missing.

use polebench::rundir::{data_differences, VOLATILE_KEYS};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut entries: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

/// The values under volatile keys, in document order.
fn volatile_values(v: &Value, out: &mut Vec<Value>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                if VOLATILE_KEYS.contains(&k.as_str()) {
                    out.push(x.clone());
                } else {
                    volatile_values(x, out);
                }
            }
        }
        Value::Array(a) => a.iter().for_each(|x| volatile_values(x, out)),
        _ => {}
    }
}

/// `checks.json`: the throughput checks (ids `T…`: steps per second with the load they ran
/// under) measure the machine; take them out of every group. Returns how many were taken.
fn drop_throughput_checks(v: &mut Value) -> usize {
    let mut n = 0;
    if let Some(groups) = v.as_object_mut() {
        for list in groups.values_mut().filter_map(Value::as_array_mut) {
            let before = list.len();
            list.retain(|c| !c.get("id").and_then(Value::as_str).is_some_and(|id| id.starts_with('T')));
            n += before - list.len();
        }
    }
    n
}

/// Keys a run of the same code may hold other values under, beyond the machine measurements:
/// values derived from those measurements, the code's identity, and prose.
const DERIVED_KEYS: [&str; 4] = ["checksum", "artifacts", "source_digest", "notes"];

/// Take the [`DERIVED_KEYS`] out of both documents wherever either has them; returns which
/// differed.
fn drop_derived(old: &mut Value, new: &mut Value, out: &mut Vec<&'static str>) {
    match (old, new) {
        (Value::Object(a), Value::Object(b)) => {
            for k in DERIVED_KEYS {
                let (x, y) = (a.remove(k), b.remove(k));
                if x != y && !out.contains(&k) {
                    out.push(k);
                }
            }
            for (k, x) in a.iter_mut() {
                if let Some(y) = b.get_mut(k) {
                    drop_derived(x, y, out);
                }
            }
        }
        (Value::Array(a), Value::Array(b)) => a.iter_mut().zip(b).for_each(|(x, y)| drop_derived(x, y, out)),
        _ => {}
    }
}

/// `v` with every string's `from` (a run directory's path) read as `to`.
fn moved(v: &Value, from: &str, to: &str) -> Value {
    match v {
        Value::String(s) => Value::String(s.replace(from, to)),
        Value::Array(a) => Value::Array(a.iter().map(|x| moved(x, from, to)).collect()),
        Value::Object(m) => Value::Object(m.iter().map(|(k, x)| (k.clone(), moved(x, from, to))).collect()),
        other => other.clone(),
    }
}

/// What the allowed differences of a same-data JSON file were.
fn allowed(old: &Value, new: &Value, new_text: &str) -> Vec<&'static str> {
    let mut why = Vec::new();
    if old.get("format") != new.get("format") {
        why.push("format tag");
    }
    if ["\"NaN\"", "\"inf\"", "\"-inf\""].iter().any(|t| new_text.contains(t)) {
        why.push("non-finite spelled out");
    }
    let (mut va, mut vb) = (Vec::new(), Vec::new());
    volatile_values(old, &mut va);
    volatile_values(new, &mut vb);
    if va != vb {
        why.push("machine measurements");
    }
    why
}

fn csv_without_volatile(text: &str) -> Vec<Vec<String>> {
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    let keep: Vec<bool> =
        rows.first().map_or(vec![], |h| h.iter().map(|c| !VOLATILE_KEYS.contains(c)).collect());
    rows.iter()
        .map(|r| r.iter().zip(&keep).filter(|(_, k)| **k).map(|(c, _)| c.to_string()).collect())
        .collect()
}

/// `Ok(note)` for the same data, `Err(why)` otherwise; `roots` are the two run directories.
fn compare(old: &Path, new: &Path, roots: (&str, &str)) -> Result<String, String> {
    let ext = old.extension().and_then(|e| e.to_str()).unwrap_or("");
    let a = std::fs::read(old).map_err(|e| format!("unreadable: {e}"))?;
    let b = std::fs::read(new).map_err(|_| "missing in NEW".to_string())?;
    if a == b {
        return Ok("identical bytes".into());
    }
    match ext {
        "json" => {
            let va: Value = serde_json::from_slice(&a).map_err(|e| format!("OLD not JSON: {e}"))?;
            let mut vb: Value = serde_json::from_slice(&b).map_err(|e| format!("NEW not JSON: {e}"))?;
            let mut va = moved(&va, roots.0, roots.1);
            let timed = drop_throughput_checks(&mut va) + drop_throughput_checks(&mut vb);
            let mut derived = Vec::new();
            drop_derived(&mut va, &mut vb, &mut derived);
            let d = data_differences(&va, &vb);
            if d.is_empty() {
                let mut why = allowed(&va, &vb, &String::from_utf8_lossy(&b));
                let layout_only = why.is_empty();
                if timed > 0 {
                    why.push("throughput checks T1, T2 left out");
                }
                why.extend(derived);
                if roots.0 != roots.1 && String::from_utf8_lossy(&a).contains(roots.0) {
                    why.push("run directory's path");
                }
                if layout_only && why.is_empty() {
                    why.push("layout only");
                }
                Ok(format!("same data ({})", why.join(", ")))
            } else {
                Err(format!("{} differences, first {}", d.len(), d[..d.len().min(3)].join("; ")))
            }
        }
        "csv" => {
            let same = csv_without_volatile(&String::from_utf8_lossy(&a))
                == csv_without_volatile(&String::from_utf8_lossy(&b));
            same.then(|| "same data (steps_per_s differs)".to_string()).ok_or_else(|| "metrics differ".into())
        }
        _ => Err("bytes differ".into()),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [old, new] = args.as_slice() else {
        eprintln!("usage: compare_runs OLD NEW");
        std::process::exit(2);
    };
    let (old, new) = (Path::new(old), Path::new(new));
    let mut all = Vec::new();
    files(old, &mut all);
    let mut tally: std::collections::BTreeMap<String, usize> = Default::default();
    let mut bad = 0;
    for f in &all {
        let rel = f.strip_prefix(old).unwrap();
        let ext = f.extension().and_then(|e| e.to_str()).unwrap_or("");
        if !["json", "safetensors", "csv"].contains(&ext) {
            *tally.entry(format!("{ext}: document, not compared")).or_default() += 1;
            continue;
        }
        let roots = (old.to_str().unwrap_or_default(), new.to_str().unwrap_or_default());
        match compare(f, &new.join(rel), roots) {
            Ok(note) => {
                let quiet = rel.components().count() > 3 && note == "identical bytes";
                if !quiet {
                    println!("{:<60} {note}", rel.display());
                }
                *tally.entry(format!("{ext}: {note}")).or_default() += 1;
            }
            Err(why) => {
                bad += 1;
                println!("{:<60} DIFFERENT: {why}", rel.display());
                *tally.entry(format!("{ext}: DIFFERENT")).or_default() += 1;
            }
        }
    }
    println!("\ntally:");
    for (k, n) in &tally {
        println!("  {n:>5}  {k}");
    }
    if bad > 0 {
        std::process::exit(1);
    }
}
