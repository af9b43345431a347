//! `polebench render` from the command line: the outcome it prints agrees with stepping the
//! plant by hand (no `Env`, no renderer), each extension gives its format, and bad input is a
//! one-line usage error that leaves existing files alone.

use polebench::cartpole::CartPole;
use polebench::cartpole::{step, Integrator, Params};
use std::process::{Command, Output};

fn render(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_polebench")).arg("render").args(args).output().unwrap()
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("polebench-render-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// The balance law stepped by hand from the origin with θ̇₀: (fell at step, peak |θ| / limit %).
fn by_hand(theta_dot0: f64) -> (Option<u32>, f64) {
    let p = Params::default();
    let mut s = [0.0, 0.0, 0.0, theta_dot0];
    let mut peak: f64 = 0.0;
    for t in 1..=500 {
        let a = u8::from(s[2] + 0.5 * s[3] > 0.0);
        s = step(&p, Integrator::Explicit, &s, p.action_force(a));
        peak = peak.max(s[2].abs());
        if p.is_terminal(&s) {
            return (Some(t), 100.0 * peak / p.theta_threshold);
        }
    }
    (None, 100.0 * peak / p.theta_threshold)
}

#[test]
fn printed_outcome_matches_the_plant_stepped_by_hand() {
    for v in ["0.4", "1.5"] {
        let out = tmp(&format!("b{v}.svg"));
        let o = render(&[
            "--controller",
            "balance",
            "--zero-init",
            "--theta-dot0",
            v,
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout);
        let (fell, peak) = by_hand(v.parse().unwrap());
        let expect = match fell {
            Some(n) => format!("falls at step {n} ("),
            None => "survives 500 steps".to_string(),
        };
        assert!(text.contains(&expect), "θ̇₀ {v}: printed {text:?}, by hand {expect:?}");
        assert!(
            text.contains(&format!("peak |θ| {peak:.0} % of the limit")),
            "θ̇₀ {v}: {text:?} vs {peak:.0}"
        );
    }
}

#[test]
fn the_extension_picks_the_format() {
    for (ext, magic) in [("gif", "GIF89a"), ("svg", "<svg"), ("html", "<!DOCTYPE html>")] {
        let out = tmp(&format!("f.{ext}"));
        let o =
            render(&["--controller", "balance", "--seed", "3", "--steps", "60", "-o", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let bytes = std::fs::read(&out).unwrap();
        assert!(bytes.starts_with(magic.as_bytes()), "{ext}");
        assert!(String::from_utf8_lossy(&o.stdout).contains("survives 60 steps"));
    }
}

#[test]
fn bad_input_is_a_usage_error_and_overwrites_nothing() {
    let keep = tmp("keep.png");
    std::fs::write(&keep, "keep").unwrap();
    let cases: [(&[&str], &str); 4] = [
        (&["--controller", "balance", "-o", keep.to_str().unwrap()], "extension 'png'"),
        (
            &["--controller", "lqr", "--ckpt", "c.safetensors", "-o", "x.gif"],
            "--ckpt is only for --controller ppo",
        ),
        (&["--controller", "pid", "-o", "x.gif"], "'pid' is not one of"),
        (&["--controller", "balance", "--steps", "0", "-o", "x.gif"], "--steps"),
    ];
    for (args, msg) in cases {
        let o = render(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(msg) && err.lines().count() == 1,
            "{args:?}: {err}"
        );
    }
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "keep");
    assert!(!std::path::Path::new("x.gif").exists());
}

#[test]
fn a_ppo_checkpoint_renders_and_acts_as_the_loaded_policy() {
    // An untrained policy is enough to test the plumbing: what `render` prints must be the
    // episode the same policy gives when run directly through `basin::episode`.
    let policy = polebench::ppo::Policy::init(&polebench::ppo::Config::default(), 7);
    let ckpt = tmp("p.safetensors");
    std::fs::write(&ckpt, polebench::ppo::checkpoint_bytes(&policy).unwrap()).unwrap();
    let out = tmp("p.svg");
    let o = render(&[
        "--controller",
        "ppo",
        "--ckpt",
        ckpt.to_str().unwrap(),
        "--zero-init",
        "--theta-dot0",
        "0.3",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = Params::default();
    let e = polebench::basin::episode(
        &policy,
        &CartPole::new(p, Integrator::Explicit),
        [0.0, 0.0, 0.0, 0.3],
        500,
    );
    let printed = String::from_utf8_lossy(&o.stdout);
    let expect =
        if e.survived { "survives 500 steps".to_string() } else { format!("falls at step {}", e.steps) };
    assert!(printed.contains(&expect) && printed.contains("PPO seed 7"), "{printed} vs {expect}");
    // The wrong family for the checkpoint's head, and a missing --ckpt, are usage errors.
    for (args, message) in [
        (
            vec![
                "--controller",
                "ppo",
                "--ckpt",
                ckpt.to_str().unwrap(),
                "--family",
                "continuous",
                "-o",
                "y.svg",
            ],
            "--family discrete",
        ),
        (vec!["--controller", "ppo", "-o", "y.svg"], "needs --ckpt"),
    ] {
        let o = render(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.starts_with("error: ") && err.contains(message) && err.lines().count() == 1,
            "{message}: {err}"
        );
    }
    assert!(!std::path::Path::new("y.svg").exists());
}
