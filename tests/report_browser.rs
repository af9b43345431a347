//! The report in a real browser: build a report from a run directory in the real schemas (see
//! [`real_schema_runs`]; every section filled, the demo drawn by the demo stage), open it in headless Chromium,
//! and check from inside the page that every expected figure is there with a non-empty drawing,
//! that the page raised no errors and loaded no resources, and that the demo animations play. A screenshot is kept for people.
//!
//! Without Chromium the test fails when `CI` is set and is skipped (saying why) otherwise.

use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_polebench")
}

fn write(path: &Path, v: &serde_json::Value) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, serde_json::to_string_pretty(v).unwrap()).unwrap();
}

fn polebench(args: &[&str], dir: &Path) -> std::process::Output {
    let o = Command::new(bin()).args(args).current_dir(dir).output().unwrap();
    assert!(o.status.success(), "polebench {args:?} failed: {}", String::from_utf8_lossy(&o.stderr));
    o
}

/// A run directory in the real schemas: checks and the LQR baseline from the real commands,
/// both study families from the study driver with its synthetic stand-in trainer (real run
/// files and summaries, no training), untrained PPO checkpoints beside the baseline runs so the
/// demo stage has policies to draw, and compare/robust files in the shapes their sections read
/// (`width` rows, region-of-attraction grids, per-seed critical θ̇₀), since `compare` is not in
/// this build.
fn real_schema_runs(dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    let checks = polebench(&["verify", "all", "--json"], dir);
    std::fs::write(dir.join("checks.json"), &checks.stdout).unwrap();
    polebench(&["lqr", "--out", "."], dir);
    for family in ["discrete", "continuous"] {
        polebench(
            &[
                "study",
                "--family",
                family,
                "--mode",
                "all",
                "--out",
                "study",
                "--ignore-load",
                "--synthetic-trainer-not-ppo",
            ],
            dir,
        );
    }
    let config = polebench::ppo::Config::default();
    for seed in [3u64, 5] {
        let policy = polebench::ppo::Policy::init(&config, seed);
        let path = dir.join(format!("study/discrete/baseline/seed{seed}.safetensors"));
        std::fs::write(path, polebench::ppo::checkpoint_bytes(&policy).unwrap()).unwrap();
    }
    // The real comparison on the two untrained checkpoints (coarse ROA grid to stay fast).
    polebench(&["compare", "--runs", ".", "--seeds", "3,5", "--roa-points", "11"], dir);
    write(&dir.join("robust.json"), &robust_fixture());
    let lines = polebench::report::demo::write(dir).unwrap();
    assert_eq!(lines.len(), 3, "{lines:?}");
}

/// `robust.json` as `polebench study --mode robust` writes it (format `polebench-robust-1`), two
/// variants, only the fields the report reads plus a few beside them.
fn robust_fixture() -> serde_json::Value {
    let widths = [0.5, 1.0, 1.5, 2.0, 2.5];
    let measure = |median: f64, lqr: f64, verdict: &str| {
        json!({"ci": {"median": median, "low": 0.9 * median, "high": 1.1 * median, "level": 0.95, "replicates": 10000},
               "lqr": lqr, "vs_lqr": [median / lqr, 0.9 * median / lqr, 1.1 * median / lqr], "verdict": verdict,
               "vs_default": {"permutation": {"observed_diff": 0.1, "p": 0.03, "method": "monte_carlo", "draws": 100000, "extreme": 2999}, "ratio": null},
               "values": [median, median]})
    };
    let row = |config: &str, label: &str, k: f64| {
        json!({"config": config, "label": label, "searched": null,
               "nominal_steps": {"solved": 2, "runs": 2, "median_display": "18432",
                                 "measure": {"ci": {"median": 18432.0, "low": 16384.0, "high": 20480.0}, "lqr": null, "vs_lqr": null, "verdict": null, "vs_default": null, "values": []}},
               "theta_dot": measure(2.17 * k, 2.17, "short"), "x_dot": measure(2.44 * k, 2.44, "short"),
               "roa_ratio": measure(k, 1.0, "short"),
               "failures": widths.iter().map(|w| measure(60.0 * w / k, 16.0 * w * w, "short")).collect::<Vec<_>>(),
               "reaches_lqr": false, "seeds": []})
    };
    json!({"format": "polebench-robust-1", "trainer": "ppo", "budget": 150000, "definitions": ["intervals: bootstrap"],
           "lqr": {"theta_dot": 2.17, "x_dot": 2.44, "roa_points": 321, "roa_area": 20.06, "widths": widths,
                   "failures": widths.iter().map(|w| (16.0 * w * w) as u64).collect::<Vec<_>>(), "episodes": 200},
           "search": [], "rows": [row("default", "default starts", 0.5), row("push_a1", "pushes", 0.9)],
           "answer": {"variants_reaching_lqr": [], "checkpoints_reaching_lqr": [], "closest": "push_a1",
                      "statement": "No learned variant reaches LQR's basin. Closest: `push_a1`."},
           "roa_points": 41, "evaluation_wall_s": 1.0, "threads": 1, "loadavg": null})
}

const EXPECTED: &[&str] = &[
    "checks-energy",
    "search-dots",
    "search-km",
    "seeds-dots",
    "seeds-km",
    "ablations-dots",
    "ablations-km",
    "continuous-dots",
    "continuous-km",
    "compare-widened",
    "compare-spread",
    "compare-roa-lqr",
    "compare-roa-worst",
    "compare-roa-median",
    "compare-roa-best",
    "robust-widened",
    "demo-lqr",
    "demo-ppo_worst",
    "demo-ppo_best",
];

const PROBE: &str = r#"<script>
window.__errors = [];
window.addEventListener('error', e => window.__errors.push(String(e.message || (e.target && e.target.outerHTML) || e.type)), true);
const cartX = () => [...document.querySelectorAll('g.cart')].map(g => {
  const list = g.transform.animVal;
  return list.numberOfItems > 0 ? list.getItem(0).matrix.e : null;
});
// SMIL timelines start after `load`, so measure in the first animation frame.
window.addEventListener('load', () => requestAnimationFrame(() => {
  let probe;
  try {
    // Seek each animation's clock rather than wait: the cart must be elsewhere at 0 s and 1 s.
    const episodes = [...document.querySelectorAll('svg.episode')];
    episodes.forEach(s => s.setCurrentTime(0));
    const cartAtLoad = cartX();
    episodes.forEach(s => s.setCurrentTime(1));
    const figures = [...document.querySelectorAll('[data-figure]')].map(f => {
      const s = f.querySelector('svg');
      const r = s ? s.getBoundingClientRect() : {width: 0, height: 0};
      return {name: f.dataset.figure, width: r.width, height: r.height,
              shapes: s ? s.querySelectorAll('line,polyline,path,rect,circle,polygon,text').length : 0};
    });
    probe = {errors: window.__errors, figures,
      resources: performance.getEntriesByType('resource').map(r => r.name),
      nodata: document.querySelectorAll('.nodata').length,
      figerrors: document.querySelectorAll('.figerror').length,
      sections: document.querySelectorAll('section').length,
      cart_at_load: cartAtLoad, cart_later: cartX()};
  } catch (e) {
    probe = {fatal: String(e && e.stack || e)};
  }
  const pre = document.createElement('pre');
  pre.id = 'probe';
  pre.textContent = JSON.stringify(probe);
  document.body.appendChild(pre);
}));
</script>"#;

fn chromium() -> Option<PathBuf> {
    ["chromium", "chromium-browser"].iter().find_map(|name| {
        let out = Command::new("sh").arg("-c").arg(format!("command -v {name}")).output().ok()?;
        out.status.success().then(|| PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
    })
}

fn headless(browser: &Path, profile: &Path) -> Command {
    let mut c = Command::new(browser);
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--hide-scrollbars",
    ])
    .arg(format!("--user-data-dir={}", profile.display()));
    c
}

#[test]
fn report_opens_in_chromium_with_every_figure_and_no_errors() {
    let Some(browser) = chromium() else {
        if std::env::var_os("CI").is_some() {
            panic!("chromium is not installed but CI is set: .ci/run must install Debian's chromium");
        }
        eprintln!("skipping report_browser: no chromium on PATH (install Debian's chromium to run it)");
        return;
    };
    let dir = std::env::temp_dir().join(format!("polebench-report-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let runs = dir.join("runs");
    real_schema_runs(&runs);
    let report = runs.join("report.html");
    let st =
        Command::new(bin()).args(["report", "--runs"]).arg(&runs).arg("-o").arg(&report).output().unwrap();
    assert!(st.status.success(), "report failed: {}", String::from_utf8_lossy(&st.stderr));
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(!html.contains("<script"), "the report itself must carry no script");

    // The probed copy: the probe goes first in <head> so it sees every error.
    let probed = dir.join("probed.html");
    std::fs::write(&probed, html.replacen("<head>", &format!("<head>{PROBE}"), 1)).unwrap();
    let out = headless(&browser, &dir.join("profile-dom"))
        .arg("--virtual-time-budget=3000")
        .arg("--dump-dom")
        .arg(format!("file://{}", probed.display()))
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&out.stdout);
    let start = dom.find("<pre id=\"probe\">").unwrap_or_else(|| {
        panic!("no probe in the dumped DOM (chromium stderr: {})", String::from_utf8_lossy(&out.stderr))
    });
    let body = &dom[start + "<pre id=\"probe\">".len()..];
    let text =
        body[..body.find("</pre>").unwrap()].replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&");
    let probe: serde_json::Value = serde_json::from_str(&text).unwrap();

    assert!(probe.get("fatal").is_none(), "the probe itself failed: {}", probe["fatal"]);
    eprintln!(
        "probe: {} figures, {} sections",
        probe["figures"].as_array().map_or(0, Vec::len),
        probe["sections"]
    );
    assert_eq!(probe["errors"], json!([]), "the page raised errors");
    assert_eq!(probe["resources"], json!([]), "the page fetched resources; it must be self-contained");
    assert_eq!(probe["nodata"], 0, "every section has data in this run directory");
    assert_eq!(probe["figerrors"], 0, "a figure could not be drawn");
    assert_eq!(probe["sections"], 9);
    let figures = probe["figures"].as_array().unwrap();
    for name in EXPECTED {
        let f =
            figures.iter().find(|f| f["name"] == *name).unwrap_or_else(|| panic!("figure {name} missing"));
        assert!(
            f["width"].as_f64().unwrap() > 100.0 && f["height"].as_f64().unwrap() > 100.0,
            "{name} drawn empty: {f}"
        );
        assert!(f["shapes"].as_u64().unwrap() >= 10, "{name} has almost nothing in it: {f}");
    }
    assert_eq!(figures.len(), EXPECTED.len(), "unexpected figures: {figures:?}");
    // The demo animations play: seeking the LQR animation (θ̇₀ = 1.5) to 1 s moves its cart.
    let (early, late) = (&probe["cart_at_load"], &probe["cart_later"]);
    assert_eq!(early.as_array().map(Vec::len), Some(3), "three animated carts expected: {early}");
    eprintln!("demo carts at 0 s {early}, at 1 s {late}");
    assert_ne!(early[0], late[0], "the LQR demo's cart did not move: {early} -> {late}");

    // The screenshot, of the report as shipped (no probe), kept beside it for a person to look at.
    let png = runs.join("report.png");
    let out = headless(&browser, &dir.join("profile-shot"))
        .arg("--window-size=1200,3000")
        .arg(format!("--screenshot={}", png.display()))
        .arg(format!("file://{}", report.display()))
        .output()
        .unwrap();
    let bytes = std::fs::read(&png).unwrap_or_else(|_| {
        panic!("no screenshot written (chromium stderr: {})", String::from_utf8_lossy(&out.stderr))
    });
    assert_eq!(&bytes[1..4], b"PNG");
    assert!(bytes.len() > 20_000, "screenshot suspiciously small ({} bytes)", bytes.len());
    eprintln!("screenshot: {}", png.display());
    if std::env::var_os("POLEBENCH_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
}
