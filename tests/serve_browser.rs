//! `polebench serve` in a real browser: start the server on a free port over a run directory the
//! real `compare` wrote, open the page in headless Chromium driven through its DevTools protocol
//! (over a pipe),
//! click the map cell of `compare.json`'s demo start (θ̇₀ = 1.5, ẋ₀ = 0), where LQR survives and
//! the worst seed fails, and check that both animations play, that the failure step shown is
//! `compare.json`'s, that moving a slider re-runs the episode as the server's plant computes it,
//! that nothing was fetched from elsewhere and that the console stayed clean.
//!
//! Without Chromium the test fails when `CI` is set and is skipped (saying why) otherwise.

#[path = "common/chromium.rs"]
mod chromium;
#[path = "common/compared.rs"]
mod compared;
#[path = "common/serve.rs"]
mod serve;

use serve::{serve, Killed};

use polebench::compare::CompareReport;
use polebench::rundir::{self, RunDir};
use polebench::watch::{episode, Catalogue, Request};
use serde_json::{json, Value};
use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::os::fd::{AsRawFd, FromRawFd};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// One DevTools session on one page, over Chromium's `--remote-debugging-pipe` (commands on its
/// file descriptor 3, answers and events on 4, each message ending in a NUL byte): commands in
/// order, events kept for the checks.
struct Page {
    to_browser: File,
    from_browser: BufReader<File>,
    session: String,
    next: u64,
    events: Vec<Value>,
}

/// A pipe whose two ends close on exec (the child gets copies on 3 and 4 instead).
fn pipe() -> (File, File) {
    let mut fds = [0; 2];
    assert_eq!(unsafe { libc::pipe2(fds.as_mut_ptr(), libc::O_CLOEXEC) }, 0, "pipe2 failed");
    unsafe { (File::from_raw_fd(fds[0]), File::from_raw_fd(fds[1])) }
}

impl Page {
    /// Headless Chromium with a fresh profile, its first tab attached in flat mode.
    fn open(browser: &Path, profile: &Path) -> (Killed, Page) {
        let (commands_read, commands_write) = pipe();
        let (answers_read, answers_write) = pipe();
        let (theirs_in, theirs_out) = (commands_read.as_raw_fd(), answers_write.as_raw_fd());
        let mut command = Command::new(browser);
        command
            .args(["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-sync"])
            .args([
                "--disable-background-networking",
                "--disable-component-update",
                "--remote-debugging-pipe",
            ])
            // A page the browser thinks is hidden or occluded gets no animation frames.
            .args(["--disable-renderer-backgrounding", "--disable-backgrounding-occluded-windows"])
            .arg("--disable-background-timer-throttling")
            .arg(format!("--user-data-dir={}", profile.display()))
            .arg("--window-size=1400,1000")
            .arg("about:blank")
            .stderr(Stdio::null());
        // SAFETY: only fcntl and dup2 between fork and exec, both async-signal-safe. The ends
        // are first copied above 10, so that neither is already 3 or 4 (a dup2 onto itself would
        // keep its close-on-exec flag); the copies on 3 and 4 do not close on exec.
        unsafe {
            command.pre_exec(move || {
                let (a, b) =
                    (libc::fcntl(theirs_in, libc::F_DUPFD, 10), libc::fcntl(theirs_out, libc::F_DUPFD, 10));
                if a < 0 || b < 0 || libc::dup2(a, 3) < 0 || libc::dup2(b, 4) < 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
        let child = command.spawn().unwrap();
        drop((commands_read, answers_write));
        let mut page = Page {
            to_browser: commands_write,
            from_browser: BufReader::new(answers_read),
            session: String::new(),
            next: 0,
            events: Vec::new(),
        };
        // The browser's own first tab, brought to the front: a tab in the background gets no
        // animation frames, and the page animates with them.
        let targets = page.call("Target.getTargets", json!({}));
        let tab = targets["targetInfos"].as_array().unwrap().iter().find(|t| t["type"] == "page").cloned();
        let target = match tab {
            Some(t) => t["targetId"].clone(),
            None => page.call("Target.createTarget", json!({"url": "about:blank"}))["targetId"].clone(),
        };
        let attached = page.call("Target.attachToTarget", json!({"targetId": target, "flatten": true}));
        page.session = attached["sessionId"].as_str().unwrap().to_string();
        for domain in ["Runtime.enable", "Log.enable", "Network.enable", "Page.enable", "Page.bringToFront"] {
            page.call(domain, json!({}));
        }
        page.call("Emulation.setFocusEmulationEnabled", json!({"enabled": true}));
        (Killed(child), page)
    }

    /// Send `method` and wait for its result, keeping every event that arrives meanwhile.
    fn call(&mut self, method: &str, params: Value) -> Value {
        self.next += 1;
        let id = self.next;
        let mut msg = json!({"id": id, "method": method, "params": params});
        if !self.session.is_empty() {
            msg["sessionId"] = json!(self.session);
        }
        let mut bytes = msg.to_string().into_bytes();
        bytes.push(0);
        self.to_browser.write_all(&bytes).unwrap();
        loop {
            let mut text = Vec::new();
            let n = self.from_browser.read_until(0, &mut text).unwrap();
            assert!(n > 0, "chromium closed its DevTools pipe");
            text.pop();
            let v: Value = serde_json::from_slice(&text).unwrap();
            if v["id"] == id {
                assert!(v.get("error").is_none(), "{method}: {}", v["error"]);
                return v["result"].clone();
            }
            self.events.push(v);
        }
    }

    /// The value of `expression` in the page.
    fn eval(&mut self, expression: &str) -> Value {
        let r = self.call(
            "Runtime.evaluate",
            json!({"expression": expression, "returnByValue": true, "awaitPromise": true}),
        );
        assert!(r.get("exceptionDetails").is_none(), "{expression}: {}", r["exceptionDetails"]);
        r["result"]["value"].clone()
    }

    /// Evaluate `expression` until it is true, for at most `limit`.
    fn wait_for(&mut self, expression: &str, limit: Duration) {
        let start = Instant::now();
        while self.eval(expression) != json!(true) {
            if start.elapsed() > limit {
                let shown = self.eval(SHOWN);
                let raised: Vec<&Value> =
                    self.events.iter().filter(|e| e["method"] == "Runtime.exceptionThrown").collect();
                eprintln!("the page raised: {raised:?}");
                panic!("still not true after {limit:?}: {expression}\nthe page shows: {shown}");
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    fn click(&mut self, x: f64, y: f64) {
        for kind in ["mousePressed", "mouseReleased"] {
            let p = json!({"type": kind, "x": x, "y": y, "button": "left", "clickCount": 1});
            self.call("Input.dispatchMouseEvent", p);
        }
    }
}

/// What the page shows of its state, for a failure message.
const SHOWN: &str = "['left-result', 'right-result', 'error', 'start'].map(id => { const e = document.getElementById(id); \
    return id + ': ' + (e ? e.textContent + ' ' + JSON.stringify(e.dataset || {}) : 'missing'); }).join(' | ') \
    + ' | episodes: ' + (state.runs ? 'loaded' : 'not loaded') + ', animating: ' + Boolean(state.frame) \
    + ', visibility: ' + document.visibilityState";

/// The controller id of a `compare` label ("PPO seed 3" → "ppo-seed-3").
fn id_of(label: &str) -> String {
    label.strip_prefix("PPO seed ").map_or("lqr".into(), |k| format!("ppo-seed-{k}"))
}

#[test]
fn a_click_on_the_map_plays_both_controllers_from_that_start() {
    let Some(browser) = chromium::or_skip("serve_browser") else { return };
    let dir = tempfile::tempdir().unwrap();
    compared::compared_runs(dir.path(), 21);
    let report: CompareReport = rundir::require(&RunDir::new(dir.path()).file(&rundir::COMPARE)).unwrap();
    let demo = &report.demo;
    let worst = demo.rows.iter().find(|r| r.role == "worst seed").expect("a worst seed in the demo");
    assert!(demo.rows[0].survived && !worst.survived, "the demo start must split LQR and the worst seed");
    let (i, j) = (
        report.roa.xs.iter().position(|&x| x == demo.theta_dot0).expect("θ̇₀ = 1.5 on the 21-point grid"),
        report.roa.ys.iter().position(|&y| y == 0.0).unwrap(),
    );

    let (_server, url) = serve(dir.path());
    let (_chromium, mut page) = Page::open(&browser, &dir.path().join("profile"));
    page.call("Page.navigate", json!({"url": format!("{url}/")}));
    page.wait_for("document.body && document.body.dataset.ready === 'yes'", Duration::from_secs(20));
    let right = id_of(&worst.label);
    page.eval(&format!("(() => {{ const s = document.getElementById('right'); s.value = '{right}'; s.dispatchEvent(new Event('change')); return true; }})()"));

    // Click the centre of cell (i, j): columns left to right, rows bottom to top.
    let geometry = page.eval(&format!(
        "(() => {{ const b = document.getElementById('map').getBoundingClientRect(); return [b.left, b.top, b.width, b.height, {}, {}]; }})()",
        report.roa.xs.len(),
        report.roa.ys.len()
    ));
    let g: Vec<f64> = geometry.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let (x, y) = (g[0] + (i as f64 + 0.5) * g[2] / g[4], g[1] + (g[5] - 1.0 - j as f64 + 0.5) * g[3] / g[5]);
    page.click(x, y);
    let result = |side: &str, key: &str| format!("document.getElementById('{side}-result').dataset.{key}");
    page.wait_for(
        &format!("Number({}) > 0 && Number({}) > 0", result("left", "frame"), result("right", "frame")),
        Duration::from_secs(20),
    );

    // The worst seed's failure step is compare.json's, and its animation ends there; LQR's plays on.
    let failed_at = page.eval(&result("right", "failedAt"));
    assert_eq!(failed_at, json!(worst.steps.to_string()), "the failure step shown is not compare.json's");
    page.wait_for(&format!("{} === '{}'", result("right", "frame"), worst.steps), Duration::from_secs(20));
    let early: u64 = page.eval(&result("left", "frame")).as_str().unwrap().parse().unwrap();
    std::thread::sleep(Duration::from_millis(400));
    let later: u64 = page.eval(&result("left", "frame")).as_str().unwrap().parse().unwrap();
    assert!(later > early, "LQR's animation stopped at frame {early}");
    assert_eq!(page.eval(&result("left", "survived")), json!("true"));

    // A slider: half the force. The episode shown is the server plant's for that request.
    page.eval("(() => { const k = document.getElementById('knob-force'); k.value = '0.5'; k.dispatchEvent(new Event('input')); k.dispatchEvent(new Event('change')); return true; })()");
    let cat = Catalogue::open(dir.path()).unwrap();
    let mut weak = Request::nominal(demo.theta_dot0, 0.0);
    weak.knobs[2] = 0.5;
    let expected = episode(cat.entry("lqr").unwrap().controller.as_ref(), &weak).unwrap();
    let shown = expected.failed_at.map_or(String::new(), |s| s.to_string());
    page.wait_for(
        &format!(
            "{} === '{shown}' && {} === '{}'",
            result("left", "failedAt"),
            result("left", "survived"),
            expected.survived
        ),
        Duration::from_secs(20),
    );

    // A refused request shows the server's one-line message.
    page.eval("(() => { const k = document.getElementById('knob-delay'); k.max = '99'; k.value = '60'; k.dispatchEvent(new Event('change')); return true; })()");
    page.wait_for(
        "document.getElementById('error').textContent.includes('[0, 50]')",
        Duration::from_secs(20),
    );

    if let Some(shots) = std::env::var_os("POLEBENCH_SHOTS") {
        let png = page.call("Page.captureScreenshot", json!({"format": "png"}));
        use base64::Engine;
        let bytes = base64::engine::general_purpose::STANDARD.decode(png["data"].as_str().unwrap()).unwrap();
        std::fs::write(Path::new(&shots).join("serve.png"), bytes).unwrap();
    }

    // Nothing fetched from elsewhere, no error in the console or the page.
    let events = std::mem::take(&mut page.events);
    for e in &events {
        match e["method"].as_str() {
            Some("Network.requestWillBeSent") => {
                let u = e["params"]["request"]["url"].as_str().unwrap_or("");
                assert!(u.starts_with(&url) || u == "about:blank", "fetched from elsewhere: {u}");
            }
            Some("Runtime.exceptionThrown") => panic!("the page raised: {}", e["params"]["exceptionDetails"]),
            Some("Runtime.consoleAPICalled") if e["params"]["type"] == "error" => {
                panic!("console error: {}", e["params"]["args"])
            }
            Some("Log.entryAdded") if e["params"]["entry"]["level"] == "error" => {
                // The refused request above is a 400 the page expects; anything else is an error.
                let text = e["params"]["entry"]["text"].as_str().unwrap_or("");
                assert!(text.contains("400"), "console error: {text}");
            }
            _ => {}
        }
    }
}
