//! The report in a real browser: build a report from a run directory in the real schemas (see
//! [`real_schema_runs`]; every section filled, the demo drawn by the demo stage), open it in headless Chromium,
//! and check from inside the page that every expected figure is there with a non-empty drawing,
//! that the page raised no errors and loaded no resources, and that the demo animations play. A screenshot is kept for people.
//!
//! Without Chromium the test fails when `CI` is set and is skipped (saying why) otherwise.

#[path = "common/chromium.rs"]
mod chromium;

use polebench::compare::CompareReport;
use polebench::robust::{table, RobustReport};
use polebench::rundir::{self, RunDir};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_polebench")
}

fn polebench(args: &[&str], dir: &Path) -> std::process::Output {
    let o = Command::new(bin()).args(args).current_dir(dir).output().unwrap();
    assert!(o.status.success(), "polebench {args:?} failed: {}", String::from_utf8_lossy(&o.stderr));
    o
}

/// A run directory in the real schemas: checks and the LQR baseline from the real commands,
/// both study families from the study driver with its synthetic stand-in trainer (real run
/// files and summaries, no training), untrained PPO checkpoints beside the baseline runs, the
/// real comparison of them, the demo stage's animations and picks, and a robust study's result
/// assembled from the robust study's own table functions on the real comparison (training the
/// robust variants is too slow for this test).
fn real_schema_runs(dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    let checks = polebench(&["verify", "all", "--json"], dir);
    std::fs::write(dir.join("checks.json"), &checks.stdout).unwrap();
    polebench(&["lqr", "--runs", "."], dir);
    for family in ["discrete", "continuous"] {
        polebench(
            &[
                "study",
                "--family",
                family,
                "--mode",
                "all",
                "--runs",
                ".",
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
    // The physical limit on the comparison's grid, then the real comparison on the two untrained
    // checkpoints (coarse ROA grid to stay fast), which reads the limit for its fractions.
    polebench(&["limit", "--runs", ".", "--roa-points", "11"], dir);
    polebench(&["compare", "--runs", ".", "--seeds", "3,5", "--roa-points", "11"], dir);
    let rd = RunDir::new(dir);
    let compare: CompareReport = rundir::require(&rd.file(&rundir::COMPARE)).unwrap();
    polebench::io::write_json(&rd.file(&rundir::ROBUST), &robust_report(&compare)).unwrap();
    let lines = polebench::compare::animations::write(&rd).unwrap();
    assert_eq!(lines.len(), 3, "{lines:?}");
    let small = ["--iterations", "4", "--noisy-episodes", "4", "--roa-points", "5"];
    polebench(&[&["leaderboard", "--runs", "."][..], &small].concat(), dir);
    let plants =
        ["--plant", "pendulum", "--seeds", "2", "--episodes", "4", "--roa-points", "3", "--ignore-load"];
    polebench(&[&["plants", "--runs", "."][..], &plants].concat(), dir);
}

/// A robust study's result with two variants of four seeds each, made by the robust study's own
/// table functions, with LQR's figures from the real comparison.
fn robust_report(compare: &CompareReport) -> RobustReport {
    let lqr = table::lqr_figures(compare);
    let seeds = |k: f64| -> Vec<table::SeedFigures> {
        (0..4u64)
            .map(|s| table::SeedFigures {
                seed: s,
                nominal_steps: Some(18_000 + 1000 * s),
                train_steps: Some(20_000 + 1000 * s),
                theta_dot: k * lqr.theta_dot * (0.9 + 0.05 * s as f64),
                x_dot: k * lqr.x_dot,
                roa_ratio: k,
                failures: lqr.failures.iter().map(|f| f + (10.0 / k) as u32 + s as u32).collect(),
                nominal_return: 500.0,
                final_width: None,
                pushes: 0,
                nominal_check_env_steps: 2000,
            })
            .collect()
    };
    let base = seeds(0.5);
    let rows = vec![
        table::row("default", "default starts", None, base.clone(), None, &lqr, 150_000, 0),
        table::row(
            "push_a1",
            "pushes |Δθ̇| ≤ 1",
            Some("push".into()),
            seeds(0.9),
            Some(&base),
            &lqr,
            150_000,
            1,
        ),
    ];
    let answer = table::answer(&rows, &lqr, 150_000);
    RobustReport {
        format: rundir::ROBUST.format.into(),
        trainer: "ppo".into(),
        budget: 150_000,
        definitions: vec!["intervals: bootstrap".into()],
        lqr,
        search: vec![],
        rows,
        answer,
        roa_points: 11,
        evaluation_wall_s: 1.0,
        threads: 1,
        loadavg: None,
    }
}

const EXPECTED: &[&str] = &[
    "answer-roa",
    "checks-energy",
    "leaderboard",
    "search-dots",
    "search-km",
    "seeds-dots",
    "seeds-km",
    "ablations-dots",
    "ablations-km",
    "discrete-seed-count",
    "continuous-dots",
    "continuous-km",
    "continuous-seed-count",
    "compare-widened",
    "compare-spread",
    "compare-roa-lqr",
    "compare-roa-worst",
    "compare-roa-median",
    "compare-roa-best",
    "limit-witness-theta_dot",
    "limit-witness-x_dot",
    "limit-witness-theta",
    "limit-refutation",
    "limit-roa-lqr",
    "limit-roa-median",
    "robust-widened",
    "plants-pendulum-time-to-goal",
    "plants-pendulum-roa-classical",
    "plants-pendulum-roa-median",
    "demo-lqr",
    "demo-ppo_worst",
    "demo-ppo_best",
];

/// Tables per section in the old report of the full baseline run (`runs/report.html`, 25).
const OLD_TABLES: &[(&str, u64)] = &[
    ("checks", 4),
    ("lqr", 6),
    ("search", 1),
    ("seeds", 2),
    ("ablations", 1),
    ("continuous", 3),
    ("compare", 6),
    ("limit", 2),
    ("robust", 1),
    ("demo", 1),
];

/// Text at least 12 px on screen, one size per figure kind, every colour from the palette.
fn legible_same_sized_and_in_the_palette(figures: &[serde_json::Value]) {
    let palette: Vec<String> =
        polebench::doc::palette::all().into_iter().map(polebench::doc::palette::hex).collect();
    let mut sizes: std::collections::BTreeMap<String, (f64, f64)> = Default::default();
    for f in figures {
        let min = f["min_text_px"].as_f64().unwrap_or(f64::INFINITY);
        assert!(min >= 12.0 - 1e-9, "{}: text drawn at {min:.2} px", f["name"]);
        for c in f["colours"].as_array().unwrap() {
            assert!(
                palette.contains(&c.as_str().unwrap().to_string()),
                "{}: colour {c} is not the palette's",
                f["name"]
            );
        }
        let kind = f["kind"].as_str().unwrap_or("?").to_string();
        let size = (f["width"].as_f64().unwrap(), f["height"].as_f64().unwrap());
        let first = *sizes.entry(kind.clone()).or_insert(size);
        assert_eq!(first, size, "{}: a {kind} figure of another size", f["name"]);
    }
}

/// The layout checks of the probe, over every figure: how many figures each check caught, and
/// what, printed before the test fails on any.
fn laid_out_without_clipping_overlap_or_covered_data(figures: &[serde_json::Value]) {
    let checks = [
        ("outside", "text outside its figure"),
        ("overlaps", "text labels overlapping"),
        ("legend_over", "a legend box over drawn marks"),
    ];
    let mut faults = Vec::new();
    for (key, what) in checks {
        let caught: Vec<String> = figures
            .iter()
            .filter_map(|f| {
                let found = f["layout"][key].as_array()?;
                (!found.is_empty()).then(|| format!("{} ({}): {}", f["name"], f["kind"], json!(found)))
            })
            .collect();
        eprintln!("layout check \"{what}\": {} of {} figures caught", caught.len(), figures.len());
        for c in &caught {
            eprintln!("  {c}");
        }
        faults.extend(caught.into_iter().map(|c| format!("{what}: {c}")));
    }
    assert!(faults.is_empty(), "{} layout faults:\n{}", faults.len(), faults.join("\n"));
}

const PROBE: &str = r#"<script>
window.__errors = [];
window.addEventListener('error', e => window.__errors.push(String(e.message || (e.target && e.target.outerHTML) || e.type)), true);
const cartX = () => [...document.querySelectorAll('g.cart')].map(g => {
  const list = g.transform.animVal;
  return list.numberOfItems > 0 ? list.getItem(0).matrix.e : null;
});
// The layout checks every figure gets, whatever its kind, on the geometry Chromium drew: text
// inside the figure, no two text labels overlapping, and no legend box over anything drawn. A
// legend box is a `g.legend` (the figures' own legends) or a translucent white rectangle (the box
// a plotting library draws for a legend inside the plot); what it may not cover is any other
// shape (points, lines, bars, cells, axes, grid lines) but a background.
const inside = (r, box, tol) => r.left >= box.left - tol && r.right <= box.right + tol
  && r.top >= box.top - tol && r.bottom <= box.bottom + tol;
const overlap = (a, b, tol) => Math.min(a.right, b.right) - Math.max(a.left, b.left) > tol
  && Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top) > tol;
// A shape's box may have no height or width (a horizontal or vertical line): it touches a box
// when the two intervals meet on both axes and overlap on one.
const touches = (a, b) => {
  const dx = Math.min(a.right, b.right) - Math.max(a.left, b.left);
  const dy = Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top);
  return dx >= 0 && dy >= 0 && dx + dy > 0.5;
};
const words = t => (t.textContent || '').trim().slice(0, 40);
function layoutFaults(svg) {
  const box = svg.getBoundingClientRect();
  const texts = [...svg.querySelectorAll('text')].filter(t => (t.textContent || '').trim())
    .map(t => ({t, r: t.getBoundingClientRect()})).filter(x => x.r.width > 0);
  const outside = texts.filter(x => !inside(x.r, box, 0.5)).map(x => words(x.t));
  const overlaps = [];
  texts.forEach((a, i) => texts.slice(i + 1).forEach(b => {
    if (overlap(a.r, b.r, 1)) overlaps.push(words(a.t) + ' / ' + words(b.t));
  }));
  const white = e => e.tagName === 'rect' && /^#fff(fff)?$/i.test(e.getAttribute('fill') || '');
  const background = e => white(e) && parseFloat(e.getAttribute('opacity') || '1') === 1;
  const translucent = e => white(e) && !background(e);
  const legends = [...svg.querySelectorAll('g.legend')].concat([...svg.querySelectorAll('rect')].filter(translucent));
  const shapes = [...svg.querySelectorAll('circle,ellipse,line,polyline,path,rect,polygon')]
    .filter(e => !background(e) && !legends.some(l => l === e || l.contains(e)));
  const legend_over = [];
  legends.forEach(l => {
    const r = l.getBoundingClientRect();
    const hit = shapes.filter(e => touches(r, e.getBoundingClientRect()));
    if (hit.length) legend_over.push(`legend box covers ${hit.length} shapes (${hit[0].tagName} first)`);
  });
  return {outside, overlaps, legend_over};
}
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
      // On-screen text size: the computed font size times how much the page scales the drawing.
      const scale = s && s.viewBox.baseVal && s.viewBox.baseVal.width ? r.width / s.viewBox.baseVal.width : 1;
      const sizes = s ? [...s.querySelectorAll('text')].map(t => parseFloat(getComputedStyle(t).fontSize) * scale) : [];
      const colours = s ? [...s.querySelectorAll('*')].flatMap(e => ['fill', 'stroke'].map(a => e.getAttribute(a)))
        .filter(c => c && c.startsWith('#')).map(c => c.toLowerCase()) : [];
      return {name: f.dataset.figure, kind: f.dataset.kind, width: r.width, height: r.height,
              shapes: s ? s.querySelectorAll('line,polyline,path,rect,circle,polygon,text').length : 0,
              min_text_px: sizes.length ? Math.min(...sizes) : null, colours: [...new Set(colours)],
              layout: s ? layoutFaults(s) : null};
    });
    const tables = Object.fromEntries([...document.querySelectorAll('section')].map(sec =>
      [sec.id, sec.querySelectorAll('table').length]));
    // Notes hold a sentence or two: one with more figures than about five should be a table.
    const crowded = [...document.querySelectorAll('p[class]')].map(p => p.textContent)
      .filter(t => (t.match(/\d+(?:[.,]\d+)*/g) || []).length > 6).map(t => t.slice(0, 80));
    probe = {errors: window.__errors, figures, tables, crowded,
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

/// `html` opened in headless Chromium with the probe inserted (first in `<head>`, so that it sees
/// every error): what the probe found, read from the dumped DOM.
fn probe(browser: &Path, html: &str, dir: &Path) -> serde_json::Value {
    let probed = dir.join("probed.html");
    std::fs::write(&probed, html.replacen("<head>", &format!("<head>{PROBE}"), 1)).unwrap();
    let out = headless(browser, &dir.join("profile-dom"))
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
    serde_json::from_str(&text).unwrap()
}

#[test]
fn report_opens_in_chromium_with_every_figure_and_no_errors() {
    let Some(browser) = chromium::or_skip("report_browser") else { return };
    let dir = std::env::temp_dir().join(format!("polebench-report-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let runs = dir.join("runs");
    real_schema_runs(&runs);
    let report = runs.join("report.html");
    let st =
        Command::new(bin()).args(["report", "--runs"]).arg(&runs).arg("-o").arg(&report).output().unwrap();
    assert!(st.status.success(), "report failed: {}", String::from_utf8_lossy(&st.stderr));
    let html = std::fs::read_to_string(&report).unwrap();
    // The answer opens the page: its table and region-of-attraction figure come before the
    // contents and before any check.
    let at = |needle: &str| html.find(needle).unwrap_or_else(|| panic!("no {needle} in the report"));
    assert!(at("<section id=\"answer\">") < at("<nav>") && at("<nav>") < at("<section id=\"checks\">"));
    assert!(at("data-figure=\"answer-roa\"") < at("<nav>"));
    assert!(!html.contains("<script"), "the report itself must carry no script");

    let probe = probe(&browser, &html, &dir);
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
    assert_eq!(probe["sections"], 13);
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
    // Every table the report showed before the results became documents, section by section
    // (the old report of a full run: 4, 6, 1, 2, 1, 3, 6, 1, 1 — 25 tables), still shows.
    eprintln!("tables per section: {}", probe["tables"]);
    for (section, before) in OLD_TABLES {
        let now = probe["tables"][section].as_u64().unwrap_or(0);
        assert!(now >= *before, "section {section}: {now} tables, the old report had {before}");
    }
    legible_same_sized_and_in_the_palette(figures);
    laid_out_without_clipping_overlap_or_covered_data(figures);
    assert_eq!(probe["crowded"], json!([]), "notes with more than six figures (make them tables)");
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

/// The layout checks on a report of a full `reproduce` (every figure the report can hold), and
/// screenshots of its leaderboard figure and its LQR region-of-attraction map for the docs:
/// `POLEBENCH_REPORT=runs/report.html POLEBENCH_SHOTS=docs/img cargo test --release --test
/// report_browser -- --ignored`. Ignored by default: it needs a full run directory.
#[test]
#[ignore]
fn a_full_reports_figures_are_laid_out_without_faults() {
    let Some(browser) = chromium::or_skip("report_browser") else { return };
    let report =
        PathBuf::from(std::env::var("POLEBENCH_REPORT").expect("POLEBENCH_REPORT names a report.html"));
    let html = std::fs::read_to_string(&report).unwrap();
    let dir = std::env::temp_dir().join(format!("polebench-full-report-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let probe = probe(&browser, &html, &dir);
    assert!(probe.get("fatal").is_none(), "the probe itself failed: {}", probe["fatal"]);
    assert_eq!(probe["errors"], json!([]), "the page raised errors");
    let figures = probe["figures"].as_array().unwrap();
    eprintln!("{} figures in {}", figures.len(), report.display());
    let shots = std::env::var_os("POLEBENCH_SHOTS").map(PathBuf::from);
    if let Some(shots) = &shots {
        std::fs::create_dir_all(shots).unwrap();
        for (name, file) in [("leaderboard", "leaderboard.png"), ("compare-roa-lqr", "roa-lqr.png")] {
            screenshot_figure(&browser, &html, name, &dir, &shots.join(file));
        }
    }
    eprintln!("notes with more than six figures: {}", probe["crowded"]);
    laid_out_without_clipping_overlap_or_covered_data(figures);
    assert_eq!(probe["crowded"], json!([]), "notes with more than six figures (make them tables)");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The figure `name` of `html` alone on a page, at its own size, as a PNG at `png`.
fn screenshot_figure(browser: &Path, html: &str, name: &str, dir: &Path, png: &Path) {
    let at = html.find(&format!("data-figure=\"{name}\"")).unwrap_or_else(|| panic!("no figure {name}"));
    let start = at + html[at..].find("<svg").unwrap();
    let end = start + html[start..].find("</svg>").unwrap() + "</svg>".len();
    let svg = &html[start..end];
    let size = |attr: &str| -> u32 {
        let at = svg.find(&format!("{attr}=\"")).unwrap() + attr.len() + 2;
        svg[at..at + svg[at..].find('"').unwrap()].parse().unwrap()
    };
    let page = dir.join(format!("{name}.html"));
    std::fs::write(&page, format!("<!doctype html><html><body style=\"margin:0\">{svg}</body></html>"))
        .unwrap();
    let out = headless(browser, &dir.join("profile-figure"))
        .arg(format!("--window-size={},{}", size("width"), size("height")))
        .arg(format!("--screenshot={}", png.display()))
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap();
    let bytes = std::fs::read(png).unwrap_or_else(|_| {
        panic!("no screenshot of {name} (chromium stderr: {})", String::from_utf8_lossy(&out.stderr))
    });
    assert_eq!(&bytes[1..4], b"PNG");
    eprintln!("screenshot of {name}: {}", png.display());
}
