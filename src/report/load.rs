//! Reading the run directory for the report. Nothing here fails the report: a missing file is
//! `None` (the section says "no data yet"), an unreadable one is reported in its section.

use serde_json::{Map, Value};
use std::path::Path;

/// What a section got from disk.
pub enum Loaded {
    Missing,
    Unreadable(String),
    Found(Value),
}

impl Loaded {
    /// The value, if there is one.
    pub fn value(self) -> (Option<Value>, Option<String>) {
        match self {
            Loaded::Missing => (None, None),
            Loaded::Unreadable(e) => (None, Some(e)),
            Loaded::Found(v) => (Some(v), None),
        }
    }
}

/// One JSON file.
pub fn json(runs: &Path, rel: &str) -> Loaded {
    let path = runs.join(rel);
    if !path.exists() {
        return Loaded::Missing;
    }
    match crate::io::read_json::<Value>(&path) {
        Ok(v) => Loaded::Found(v),
        Err(e) => Loaded::Unreadable(e.to_string()),
    }
}

/// A study directory, `<family>/<config>/seed<k>.json` plus `summary.json`, as
/// `{"configs": {config: [RunResult, …]}, "summary": …}`, runs sorted by seed.
/// Unreadable run files are listed under `"unreadable"` rather than dropped silently.
pub fn study(runs: &Path, rel: &str) -> Loaded {
    let dir = runs.join(rel);
    let Ok(entries) = std::fs::read_dir(&dir) else { return Loaded::Missing };
    let mut configs = Map::new();
    let mut unreadable = Vec::new();
    let mut names: Vec<_> = entries.flatten().filter(|e| e.path().is_dir()).map(|e| e.path()).collect();
    names.sort();
    for cdir in names {
        let Ok(files) = std::fs::read_dir(&cdir) else { continue };
        let mut runs_here: Vec<Value> = Vec::new();
        for f in files.flatten().map(|e| e.path()) {
            let name = f.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            if !(name.starts_with("seed") && name.ends_with(".json")) {
                continue;
            }
            match crate::io::read_json::<Value>(&f) {
                Ok(v) => runs_here.push(v),
                Err(e) => unreadable.push(Value::String(e.to_string())),
            }
        }
        runs_here.sort_by_key(|r| r.get("seed").and_then(Value::as_u64).unwrap_or(u64::MAX));
        if !runs_here.is_empty() {
            let cname = cdir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            configs.insert(cname, Value::Array(runs_here));
        }
    }
    let summary = match json(&dir, "summary.json") {
        Loaded::Found(v) => v,
        Loaded::Unreadable(e) => {
            unreadable.push(Value::String(e));
            Value::Null
        }
        Loaded::Missing => Value::Null,
    };
    if configs.is_empty() && summary.is_null() && unreadable.is_empty() {
        return Loaded::Missing;
    }
    let mut m = Map::new();
    m.insert("configs".into(), Value::Object(configs));
    m.insert("summary".into(), summary);
    if !unreadable.is_empty() {
        m.insert("unreadable".into(), Value::Array(unreadable));
    }
    Loaded::Found(Value::Object(m))
}

/// The demo animations: every `*.svg` in the directory, `{file stem: svg text}`, sorted.
pub fn svgs(runs: &Path, rel: &str) -> Loaded {
    let Ok(entries) = std::fs::read_dir(runs.join(rel)) else { return Loaded::Missing };
    let mut files: Vec<_> =
        entries.flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|x| x == "svg")).collect();
    files.sort();
    let mut m = Map::new();
    for f in files {
        if let Ok(text) = std::fs::read_to_string(&f) {
            let stem = f.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            m.insert(stem, Value::String(text));
        }
    }
    if m.is_empty() {
        Loaded::Missing
    } else {
        Loaded::Found(Value::Object(m))
    }
}
