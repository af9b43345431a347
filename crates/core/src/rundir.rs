//! The run directory: the one owner of every path, file name and format tag under it. Every
//! producer writes through a [`RunDir`] and every reader (the report, `compare`, the demo stage,
//! `reproduce`) finds files through the same one, so a file is named in exactly one place.
//!
//! ```text
//! RUNS/checks.json                                   polebench verify all --json
//! RUNS/lqr_baseline.json                             polebench lqr (another weighting: lqr_q…_r….json)
//! RUNS/study/<family>/<config>/seed<k>.{json,safetensors,csv}
//! RUNS/study/<family>/summary.{json,md}              polebench study
//! RUNS/study/discrete/robust/<variant>/…             polebench study --mode robust (runs, compare.json)
//! RUNS/compare.{json,md}                             polebench compare
//! RUNS/robust.{json,md}                              polebench study --mode robust
//! RUNS/limit.{json,md}, limit/<axis>_witness.json     polebench limit
//! RUNS/leaderboard.{json,md}                         polebench leaderboard
//! RUNS/demo/{lqr,ppo_worst,ppo_best}.svg, picks.json  reproduce's demo stage
//! RUNS/logs/<stage>.log                              reproduce
//! RUNS/report.html                                   polebench report
//! ```
//!
//! A study given only its own root (`polebench study --out X`) is [`RunDir::study_only`]: its
//! studies go to `X/<family>/…` and the robust study's `robust.{json,md}` into `X` itself —
//! inside the directory given, never above it.
//!
//! Each JSON result carries a `format` tag ([`Spec::format`]). [`read`] accepts the current tag
//! and the earlier ones listed in [`Spec::readable`] (an untagged file is the layout from before
//! tags, readable where `""` is listed); anything else is [`Read::Outdated`], which the report
//! shows as "run X to fill this". Non-finite numbers are written as `"NaN"`, `"inf"`, `"-inf"`
//! ([`crate::io::float`]); files older than that wrote `null`, which reads as NaN.

use serde::de::DeserializeOwned;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// One kind of result file: its name, its format tag, the tags it still reads, and the command
/// that writes it (what a reader is told to run when it is missing or outdated).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Spec {
    pub file: &'static str,
    pub format: &'static str,
    /// Earlier tags whose layout the current types still read; `""` = no tag at all.
    pub readable: &'static [&'static str],
    pub producer: &'static str,
}

pub const CHECKS: Spec = Spec {
    file: "checks.json",
    format: "polebench-checks-1",
    readable: &[""],
    producer: "polebench verify all --json > RUNS/checks.json",
};
pub const LQR_BASELINE: Spec = Spec {
    file: "lqr_baseline.json",
    format: "polebench-lqr-baseline-1",
    readable: &[""],
    producer: "polebench lqr --runs RUNS",
};
pub const SUMMARY: Spec = Spec {
    file: "summary.json",
    format: "polebench-summary-3",
    readable: &["polebench-summary-2", "polebench-summary-1", ""],
    producer: "polebench study --runs RUNS",
};
pub const COMPARE: Spec = Spec {
    file: "compare.json",
    format: "polebench-compare-1",
    readable: &[],
    producer: "polebench compare --runs RUNS",
};
/// Version 2 spells non-finite numbers out; version 1 wrote them as `null`.
pub const ROBUST: Spec = Spec {
    file: "robust.json",
    format: "polebench-robust-2",
    readable: &["polebench-robust-1"],
    producer: "polebench study --mode robust --runs RUNS",
};
/// The physical limit (issue 19); its witnesses sit in `RUNS/limit/` ([`RunDir::limit_witness`]).
pub const LIMIT: Spec = Spec {
    file: "limit.json",
    format: "polebench-limit-1",
    readable: &[],
    producer: "polebench limit --runs RUNS",
};
pub const LEADERBOARD: Spec = Spec {
    file: "leaderboard.json",
    format: "polebench-leaderboard-1",
    readable: &[],
    producer: "polebench leaderboard --runs RUNS --zoo zoo",
};
/// The further plants' measurements (issue 31); each plant's PPO runs sit in `RUNS/plants/<plant>/`.
pub const PLANTS: Spec = Spec {
    file: "plants.json",
    format: "polebench-plants-1",
    readable: &[],
    producer: "polebench plants --runs RUNS",
};
pub const DEMO_PICKS: Spec = Spec {
    file: "picks.json",
    format: "polebench-demo-picks-1",
    readable: &[""],
    producer: "polebench reproduce --runs RUNS (its demo stage)",
};

/// The study families' directory names (`ppo::Family::as_str`).
pub const DISCRETE: &str = "discrete";
pub const CONTINUOUS: &str = "continuous";

/// The extensions of one training run's files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunFile {
    Record,
    Checkpoint,
    Metrics,
}

impl RunFile {
    pub fn ext(self) -> &'static str {
        match self {
            RunFile::Record => "json",
            RunFile::Checkpoint => "safetensors",
            RunFile::Metrics => "csv",
        }
    }
}

/// `seed<k>.<ext>`: one run's file name inside its configuration directory.
pub fn seed_file(seed: u64, kind: RunFile) -> String {
    format!("seed{seed}.{}", kind.ext())
}

/// The seed of a run file's name (`seed12.json` → 12), if it is one of `kind`.
pub fn parse_seed_file(name: &str, kind: RunFile) -> Option<u64> {
    name.strip_prefix("seed")?.strip_suffix(kind.ext())?.strip_suffix('.')?.parse().ok()
}

/// The demo animations, in the order the report shows them.
pub const DEMO_NAMES: [&str; 3] = ["lqr", "ppo_worst", "ppo_best"];

/// The configuration directory of the study baseline (the checkpoints `compare` reads).
pub const BASELINE_CONFIG: &str = "baseline";

/// A run directory.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunDir {
    root: PathBuf,
    study: PathBuf,
}

/// A weight as a file name shows it: as written (`10`, `0.1`) while that is short, else in
/// exponent form (`1e300`, not 301 digits a file system refuses). Both read back exactly.
fn weight_in_name(w: f64) -> String {
    let plain = w.to_string();
    if plain.len() <= 12 {
        plain
    } else {
        format!("{w:e}")
    }
}

impl RunDir {
    /// `root` with its studies under `root/study`.
    pub fn new(root: impl Into<PathBuf>) -> Self {
        let root = root.into();
        RunDir { study: root.join("study"), root }
    }

    /// A study root on its own (`study --out X`): studies in `X/<family>`, and every file the
    /// study writes beside them inside `X`.
    pub fn study_only(root: impl Into<PathBuf>) -> Self {
        let root = root.into();
        RunDir { study: root.clone(), root }
    }

    pub fn root(&self) -> &Path {
        &self.root
    }

    /// A top-level file of `spec`.
    pub fn file(&self, spec: &Spec) -> PathBuf {
        self.root.join(spec.file)
    }

    /// The Markdown beside a JSON result (`compare.json` → `compare.md`).
    pub fn markdown_of(&self, spec: &Spec) -> PathBuf {
        self.file(spec).with_extension("md")
    }

    /// Another LQR weighting's report, so it never replaces the baseline's.
    pub fn lqr_weighting(&self, q: [f64; 4], r: f64) -> PathBuf {
        let [a, b, c, d] = q.map(weight_in_name);
        self.root.join(format!("lqr_q{a}_{b}_{c}_{d}_r{}.json", weight_in_name(r)))
    }

    pub fn study_root(&self) -> &Path {
        &self.study
    }

    /// One study family's directory (`family` is its name: `discrete`, `continuous`).
    pub fn family(&self, family: &str) -> PathBuf {
        self.study.join(family)
    }

    pub fn config(&self, family: &str, config: &str) -> PathBuf {
        self.family(family).join(config)
    }

    pub fn run_file(&self, family: &str, config: &str, seed: u64, kind: RunFile) -> PathBuf {
        self.config(family, config).join(seed_file(seed, kind))
    }

    pub fn summary(&self, family: &str) -> PathBuf {
        self.family(family).join(SUMMARY.file)
    }

    pub fn summary_markdown(&self, family: &str) -> PathBuf {
        self.summary(family).with_extension("md")
    }

    /// The discrete baseline's checkpoints (what `compare` and the demo stage load).
    pub fn baseline_checkpoints(&self) -> PathBuf {
        self.config(DISCRETE, BASELINE_CONFIG)
    }

    /// The robust study's runs, one directory per variant.
    pub fn robust_runs(&self) -> PathBuf {
        self.family(DISCRETE).join("robust")
    }

    /// One robust variant's comparison with LQR (`search` = on the search seeds).
    pub fn robust_compare(&self, variant: &str, search: bool) -> PathBuf {
        let name = if search { "compare_search.json" } else { COMPARE.file };
        self.robust_runs().join(variant).join(name)
    }

    /// The witness of one axis of the physical limit (`theta_dot`, `x_dot`, `theta`).
    pub fn limit_witness(&self, axis: &str) -> PathBuf {
        self.root.join(format!("limit/{axis}_witness.json"))
    }

    pub fn demo_dir(&self) -> PathBuf {
        self.root.join("demo")
    }

    pub fn demo_svg(&self, name: &str) -> PathBuf {
        self.demo_dir().join(format!("{name}.svg"))
    }

    pub fn demo_picks(&self) -> PathBuf {
        self.demo_dir().join(DEMO_PICKS.file)
    }

    pub fn logs(&self) -> PathBuf {
        self.root.join("logs")
    }

    pub fn log(&self, stage: &str) -> PathBuf {
        self.logs().join(format!("{}.log", stage.replace(' ', "_")))
    }

    /// Where the further plants' PPO runs go: `RUNS/plants/`, one directory per plant inside.
    pub fn plant_runs(&self) -> PathBuf {
        self.root.join("plants")
    }

    pub fn report(&self) -> PathBuf {
        self.root.join("report.html")
    }
}

/// What reading one result file found.
#[derive(Debug)]
pub enum Read<T> {
    Missing,
    /// A format this build does not read (the tag found).
    Outdated(String),
    /// Present but not readable: the error, naming the file.
    Unreadable(String),
    Found(T),
}

#[derive(Deserialize)]
struct Tag {
    #[serde(default)]
    format: Option<serde_json::Value>,
}

/// Whether `spec` reads a file tagged `tag` (`None` = untagged).
pub fn accepts(spec: &Spec, tag: Option<&str>) -> bool {
    let t = tag.unwrap_or("");
    t == spec.format || spec.readable.contains(&t)
}

/// A result type with a format tag: what it is written as, and where its tag lives.
pub trait Tagged: DeserializeOwned {
    const SPEC: Spec;
    fn format_mut(&mut self) -> &mut String;
}

/// Read a result file of type `T` at `path`, checking its format tag first. A file of an
/// earlier readable layout comes back as today's value, tagged with today's format, so writing
/// it again writes today's layout.
pub fn read<T: Tagged>(path: &Path) -> Read<T> {
    let spec = &T::SPEC;
    if !path.exists() {
        return Read::Missing;
    }
    let tag: Tag = match crate::io::read_json(path) {
        Ok(t) => t,
        Err(e) => return Read::Unreadable(e.to_string()),
    };
    let text = match &tag.format {
        None => None,
        Some(serde_json::Value::String(s)) => Some(s.clone()),
        Some(other) => return Read::Outdated(other.to_string()),
    };
    if !accepts(spec, text.as_deref()) {
        return Read::Outdated(text.unwrap_or_else(|| "no format tag".into()));
    }
    match crate::io::read_json::<T>(path) {
        Ok(mut v) => {
            *v.format_mut() = spec.format.to_string();
            Read::Found(v)
        }
        Err(e) => Read::Unreadable(e.to_string()),
    }
}

/// [`read`] as a `Result`: missing, outdated and unreadable files are errors naming the file.
pub fn require<T: Tagged>(path: &Path) -> crate::Result<T> {
    let spec = &T::SPEC;
    let fix = format!("; run `{}` to write it", spec.producer);
    match read::<T>(path) {
        Read::Found(v) => Ok(v),
        Read::Missing => Err(crate::Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, format!("no such file{fix}")),
        )),
        Read::Outdated(tag) => Err(crate::Error::Corrupt {
            path: path.into(),
            detail: format!("format {tag} is not {}{fix}", spec.format),
        }),
        // The reader's message names the file already: not wrapped in it a second time.
        Read::Unreadable(e) => {
            let prefix = format!("{}: ", path.display());
            let detail = e.strip_prefix(&prefix).map(str::to_string).unwrap_or(e);
            Err(crate::Error::Corrupt { path: path.into(), detail })
        }
    }
}

/// Keys whose values are measurements of the machine, not of the controllers: wall-clock
/// times (of a run, a stage, a profile, a nominal check, the track bound's build, the
/// leaderboard's scheduling estimate, the receding-horizon controller's cost per step and its
/// ratios), load averages and thread counts. Two runs of the same study differ only there.
pub const VOLATILE_KEYS: &[&str] = &[
    "wall_s",
    "evaluation_wall_s",
    "loadavg",
    "loadavg_start",
    "loadavg_end",
    "threads",
    "phases",
    "steps_per_s",
    "nominal_check_s",
    "build_s",
    "start_s",
    "expected_s",
    "mpc_us",
    "lqr_us",
    "policy_us",
    "mpc_over_lqr",
    "mpc_over_policy",
];

/// Where two versions of one result file hold different data, one line per difference,
/// leaving out the differences the format history allows: a `format` tag added or bumped at the
/// top level, a non-finite number written as `null` before and as `"NaN"`/`"inf"`/`"-inf"` now,
/// and the [`VOLATILE_KEYS`]. Numbers are compared exactly (as parsed `f64`).
pub fn data_differences(old: &serde_json::Value, new: &serde_json::Value) -> Vec<String> {
    let mut out = Vec::new();
    diff(old, new, "", &mut out);
    out
}

fn diff(old: &serde_json::Value, new: &serde_json::Value, path: &str, out: &mut Vec<String>) {
    use serde_json::Value as V;
    match (old, new) {
        (V::Object(a), V::Object(b)) => {
            for (k, va) in a {
                let p = format!("{path}/{k}");
                match b.get(k) {
                    _ if VOLATILE_KEYS.contains(&k.as_str()) => {}
                    Some(vb) if path.is_empty() && k == "format" && va != vb => {}
                    Some(vb) => diff(va, vb, &p, out),
                    None => out.push(format!("{p}: missing now")),
                }
            }
            for k in b.keys().filter(|k| !a.contains_key(*k)) {
                let allowed = VOLATILE_KEYS.contains(&k.as_str()) || (path.is_empty() && k == "format");
                if !allowed {
                    out.push(format!("{path}/{k}: new field"));
                }
            }
        }
        (V::Array(a), V::Array(b)) if a.len() == b.len() => {
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                diff(x, y, &format!("{path}/{i}"), out);
            }
        }
        (V::Null, V::String(s)) if ["NaN", "inf", "-inf"].contains(&s.as_str()) => {}
        (V::Number(x), V::Number(y)) if x.as_f64() == y.as_f64() => {}
        (a, b) if a == b => {}
        (a, b) => out.push(format!("{path}: {a} then, {b} now")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_is_the_documented_one_and_study_only_stays_inside_its_root() {
        let r = RunDir::new("runs");
        assert_eq!(r.file(&COMPARE), Path::new("runs/compare.json"));
        assert_eq!(r.markdown_of(&ROBUST), Path::new("runs/robust.md"));
        assert_eq!(r.summary_markdown(CONTINUOUS), Path::new("runs/study/continuous/summary.md"));
        assert_eq!(
            r.run_file(DISCRETE, "no_clip", 7, RunFile::Checkpoint),
            Path::new("runs/study/discrete/no_clip/seed7.safetensors")
        );
        assert_eq!(
            r.robust_compare("push_a1", true),
            Path::new("runs/study/discrete/robust/push_a1/compare_search.json")
        );
        assert_eq!(r.demo_picks(), Path::new("runs/demo/picks.json"));
        assert_eq!(r.file(&LIMIT), Path::new("runs/limit.json"));
        assert_eq!(r.limit_witness("x_dot"), Path::new("runs/limit/x_dot_witness.json"));
        assert_eq!(r.log("discrete study"), Path::new("runs/logs/discrete_study.log"));
        let x = RunDir::study_only("elsewhere/x");
        assert_eq!(x.file(&ROBUST), Path::new("elsewhere/x/robust.json"));
        assert_eq!(x.family(DISCRETE), Path::new("elsewhere/x/discrete"));
        assert_eq!(lqr_name(&r), "runs/lqr_q10_10_1_1_r0.1.json");
        // Issue 15: `lqr --q 1e300,…` failed on a 300-digit file name after computing everything.
        let huge = r.lqr_weighting([1e300, 1.0, 1e-300, 0.000123456789012], 1e-20);
        assert_eq!(huge, Path::new("runs/lqr_q1e300_1_1e-300_1.23456789012e-4_r1e-20.json"));
        assert_eq!(parse_seed_file("seed12.json", RunFile::Record), Some(12));
        assert_eq!(parse_seed_file("seed12.json.tmp", RunFile::Record), None);
        assert_eq!(parse_seed_file("seedx.json", RunFile::Record), None);
    }

    fn lqr_name(r: &RunDir) -> String {
        r.lqr_weighting([10.0, 10.0, 1.0, 1.0], 0.1).display().to_string()
    }

    #[test]
    fn only_the_allowed_differences_are_left_out() {
        use serde_json::json;
        let old = json!({"a": 1.5, "r": null, "wall_s": 3.0, "x": [1, 2], "s": {"p": 0.5}});
        let new = json!({"format": "t-1", "a": 1.5, "r": "NaN", "wall_s": 9.0, "x": [1, 2], "s": {"p": 0.5}});
        assert!(data_differences(&old, &new).is_empty());
        let changed = json!({"a": 1.25, "r": "inf", "x": [1], "s": {"p": 0.5, "q": 1}});
        let d = data_differences(&old, &changed);
        assert_eq!(d, ["/a: 1.5 then, 1.25 now", "/s/q: new field", "/x: [1,2] then, [1] now"], "{d:?}");
        assert_eq!(data_differences(&json!({"s": {"format": 1}}), &json!({"s": {"format": 2}})).len(), 1);
    }

    #[derive(Debug, Deserialize)]
    struct Robustish {
        #[serde(default)]
        format: String,
    }

    impl Tagged for Robustish {
        const SPEC: Spec = ROBUST;
        fn format_mut(&mut self) -> &mut String {
            &mut self.format
        }
    }

    #[derive(Debug, Deserialize)]
    struct Compareish {}

    impl Tagged for Compareish {
        const SPEC: Spec = COMPARE;
        fn format_mut(&mut self) -> &mut String {
            unreachable!("never found in this test")
        }
    }

    #[test]
    fn tags_decide_what_is_read() {
        let dir = std::env::temp_dir().join(format!("polebench-rundir-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("robust.json");
        assert!(matches!(read::<Robustish>(&p), Read::Missing));
        for (text, ok) in [
            (r#"{"format": "polebench-robust-2", "x": 1}"#, true),
            (r#"{"format": "polebench-robust-1", "x": 1}"#, true),
            (r#"{"format": "polebench-robust-0"}"#, false),
            (r#"{"x": 1}"#, false),
            (r#"{"format": 3}"#, false),
        ] {
            std::fs::write(&p, text).unwrap();
            let r = read::<Robustish>(&p);
            assert_eq!(matches!(r, Read::Found(_)), ok, "{text}: {r:?}");
            if let Read::Found(v) = r {
                assert_eq!(v.format, ROBUST.format, "read as today's layout");
                continue;
            }
            assert!(matches!(r, Read::Outdated(_)), "{text}");
        }
        assert!(accepts(&CHECKS, None) && !accepts(&COMPARE, None));
        std::fs::write(&p, "{oops").unwrap();
        assert!(matches!(read::<Robustish>(&p), Read::Unreadable(_)));
        let e = require::<Compareish>(&dir.join("compare.json")).unwrap_err().to_string();
        assert!(e.contains("compare.json") && e.contains("polebench compare"), "{e}");
        let e = require::<Robustish>(&p).unwrap_err().to_string();
        assert_eq!(e.matches("robust.json").count(), 1, "the path once: {e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
