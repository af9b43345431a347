//! Recognising figure data by its shape rather than by a fixed schema, so the report draws a
//! figure wherever a producer writes data of that shape:
//! - a region of attraction: an object with `xs`, `ys` (numbers) and `survive` (rows of booleans),
//!   optionally `x_label`, `y_label`, `title`;
//! - a disturbance-width sweep: an array of objects each with a numeric `width`; every other
//!   numeric field is a series (e.g. `lqr`, `ppo_median`, `ppo_worst`), `episodes` the denominator;
//! - energy drift: a key `energy_drift` holding `{series: [[step, percent], …] | [percent, …]}`.

use crate::report::figures::{heatmap::Grid, lines::Series};
use serde_json::Value;

/// Every value in `v` (itself included) for which `pred` holds, with its key path.
pub fn find_all<'a>(v: &'a Value, pred: &dyn Fn(&Value) -> bool) -> Vec<(String, &'a Value)> {
    let mut out = Vec::new();
    walk(v, String::new(), pred, &mut out);
    out
}

fn walk<'a>(v: &'a Value, path: String, pred: &dyn Fn(&Value) -> bool, out: &mut Vec<(String, &'a Value)>) {
    if pred(v) {
        out.push((path.clone(), v));
    }
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let p = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                walk(x, p, pred, out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                walk(x, format!("{path}[{i}]"), pred, out);
            }
        }
        _ => {}
    }
}

fn numbers(v: Option<&Value>) -> Option<Vec<f64>> {
    v?.as_array()?.iter().map(Value::as_f64).collect()
}

/// A region-of-attraction grid, if `v` has that shape.
pub fn grid(v: &Value) -> Option<Grid> {
    let xs = numbers(v.get("xs"))?;
    let ys = numbers(v.get("ys"))?;
    let survive: Option<Vec<Vec<bool>>> = v
        .get("survive")?
        .as_array()?
        .iter()
        .map(|r| r.as_array()?.iter().map(Value::as_bool).collect())
        .collect();
    Some(Grid { xs, ys, survive: survive? })
}

/// Whether `v` is a region-of-attraction grid.
pub fn is_grid(v: &Value) -> bool {
    grid(v).is_some()
}

/// The width field of a sweep row.
fn width(row: &Value) -> Option<f64> {
    row.get("width").and_then(Value::as_f64)
}

/// Whether `v` is a disturbance-width sweep.
pub fn is_width_sweep(v: &Value) -> bool {
    matches!(v, Value::Array(a) if a.len() >= 2 && a.iter().all(|r| width(r).is_some()))
}

/// The sweep's series (one per numeric column other than `width` and `episodes`) and the
/// episode count if the rows state one.
pub fn width_series(v: &Value) -> Option<(Vec<Series>, Option<u64>)> {
    let rows = v.as_array()?;
    let mut names: Vec<String> = Vec::new();
    for r in rows {
        for (k, x) in r.as_object()? {
            if x.is_number() && k != "width" && k != "episodes" && !names.contains(k) {
                names.push(k.clone());
            }
        }
    }
    let series = names
        .into_iter()
        .map(|n| Series {
            points: rows.iter().filter_map(|r| Some((width(r)?, r.get(&n)?.as_f64()?))).collect(),
            name: n,
        })
        .collect();
    let episodes = rows.iter().find_map(|r| r.get("episodes").and_then(Value::as_u64));
    Some((series, episodes))
}

/// Energy-drift series found under any `energy_drift` key.
pub fn energy(v: &Value) -> Vec<Series> {
    let mut out = Vec::new();
    for (_, obj) in find_all(v, &|x| x.get("energy_drift").is_some_and(Value::is_object)) {
        for (name, pts) in obj["energy_drift"].as_object().into_iter().flatten() {
            let points: Vec<(f64, f64)> = match pts.as_array() {
                Some(a) => a
                    .iter()
                    .enumerate()
                    .filter_map(|(i, p)| match p {
                        Value::Array(pair) if pair.len() == 2 => Some((pair[0].as_f64()?, pair[1].as_f64()?)),
                        other => Some((i as f64, other.as_f64()?)),
                    })
                    .collect(),
                None => continue,
            };
            out.push(Series { name: name.clone(), points });
        }
    }
    out
}

/// `v` with the data that figures draw replaced by a note, so the generic tables show the
/// labels and scalars around a figure but not thousands of raw grid cells.
pub fn pruned(v: &Value) -> Value {
    if let Some(g) = grid(v) {
        let mut m: serde_json::Map<String, Value> = v
            .as_object()
            .into_iter()
            .flatten()
            .filter(|(k, _)| !matches!(k.as_str(), "xs" | "ys" | "survive"))
            .map(|(k, x)| (k.clone(), x.clone()))
            .collect();
        let note = format!("{} × {} grid, drawn as a map", g.xs.len(), g.ys.len());
        m.insert("survive".into(), Value::String(note));
        return Value::Object(m);
    }
    match v {
        Value::Object(m) => Value::Object(
            m.iter()
                .map(|(k, x)| {
                    if k == "energy_drift" && x.is_object() {
                        (k.clone(), Value::String("drawn as a figure".into()))
                    } else {
                        (k.clone(), pruned(x))
                    }
                })
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.iter().map(pruned).collect()),
        other => other.clone(),
    }
}

/// A run's steps-to-threshold: `Some(steps)`, or `None` when it never got there.
pub fn steps_to_threshold(run: &Value) -> Option<f64> {
    run.get("steps_to_threshold").and_then(Value::as_f64)
}

/// The training budget a study states (`budget` or `total_timesteps`, anywhere in it).
pub fn budget(v: &Value) -> Option<f64> {
    find_all(v, &|x| x.get("budget").or(x.get("total_timesteps")).is_some_and(Value::is_number))
        .first()
        .and_then(|(_, o)| o.get("budget").or(o.get("total_timesteps")).and_then(Value::as_f64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn shapes_are_recognised_where_they_sit() {
        let doc = json!({
            "basin": {"xs": [0.0, 1.0], "ys": [0.0, 1.0], "survive": [[true, false], [true, true]]},
            "widened": [{"width": 0.5, "lqr": 0, "ppo": 12, "episodes": 200}, {"width": 1.0, "lqr": 0, "ppo": 48}],
            "mujoco": {"energy_drift": {"explicit": [0.1, 0.2], "semi": [[0, 0.0], [10, 1.5]]}},
            "config": {"total_timesteps": 150000}
        });
        assert_eq!(find_all(&doc, &is_grid).len(), 1);
        let sweeps = find_all(&doc, &is_width_sweep);
        assert_eq!(sweeps.len(), 1);
        let (series, eps) = width_series(sweeps[0].1).unwrap();
        assert_eq!(series.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(), ["lqr", "ppo"]);
        assert_eq!(series[1].points, vec![(0.5, 12.0), (1.0, 48.0)]);
        assert_eq!(eps, Some(200));
        let e = energy(&doc);
        assert_eq!(e.len(), 2);
        assert_eq!(e[1].points[1], (10.0, 1.5));
        assert_eq!(budget(&doc), Some(150000.0));
        assert_eq!(steps_to_threshold(&json!({"steps_to_threshold": null})), None);
        let p = pruned(&doc);
        assert_eq!(p["basin"]["survive"], json!("2 × 2 grid, drawn as a map"));
        assert!(p["basin"].get("xs").is_none());
        assert_eq!(p["mujoco"]["energy_drift"], json!("drawn as a figure"));
        assert_eq!(p["widened"], doc["widened"]);
    }
}
