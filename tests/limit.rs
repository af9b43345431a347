//! The physical limit: witnesses replay, refutations agree with brute force, bounds never refute
//! a start that is survivable, and `polebench limit` behaves like every other command.

mod common;

use common::polebench;
use polebench::basin::{bisect_study, episode, Axis};
use polebench::cartpole::CartPole;
use polebench::cartpole::{Integrator, Params};
use polebench::compare::roa::outcomes;
use polebench::limit::refute::{refute, survivors, RefuteOptions};
use polebench::limit::roa::{self, RoaLimitOptions};
use polebench::limit::witness::{lqr_law, BeamOptions};
use polebench::limit::{self, Mpc, TrackBound, TrackOptions, Witness};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

fn witness(axis: &str) -> Witness {
    polebench::io::read_json(&fixture(&format!("limit_{axis}_witness.json"))).unwrap()
}

fn small_track() -> TrackBound {
    TrackBound::build(&TrackOptions {
        theta_cells: 80,
        rate_cells: 120,
        widths: vec![40],
        remaining_from: 60,
        remaining_to: 120,
        remaining_step: 10,
    })
    .unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("polebench-limit-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn committed_witnesses_survive_500_steps_beyond_lqr() {
    let (lqr, _) = lqr_law();
    for (name, axis) in [("theta_dot", Axis::ThetaDot), ("x_dot", Axis::XDot)] {
        let w = witness(name);
        w.verify().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(
            w.start,
            polebench::cartpole::start(axis, w.value),
            "{name}: the start is the origin perturbed on its axis"
        );
        assert_eq!((w.actions.len(), w.states.len()), (500, 500));
        let p = Params::default();
        assert!(w.states.iter().all(|s| !p.is_terminal(s)));
        // Beyond what LQR survives on the same axis (its bisection, as `polebench lqr` runs it).
        let lqr_critical =
            bisect_study(&lqr, &CartPole::new(p, Integrator::Explicit), axis).critical.unwrap();
        assert!(w.value > lqr_critical, "{name}: witness {} not beyond LQR's {lqr_critical}", w.value);
    }
}

#[test]
fn a_tampered_witness_is_refused() {
    let mut w = witness("x_dot");
    w.states[250][0] += 1e-12;
    assert!(w.verify().unwrap_err().to_string().contains("state 251 differs"));
    let mut w = witness("x_dot");
    w.actions.pop();
    assert!(w.verify().is_err());
    let mut w = witness("x_dot");
    w.start[1] += 0.2; // the same actions from a faster start run off the track
    assert!(w.verify().is_err());
}

#[test]
fn witnesses_replay_through_the_rollout_command_and_in_python() {
    for name in ["theta_dot", "x_dot"] {
        let w = witness(name);
        let state = w.start.map(|v| v.to_string()).join(",");
        let actions = w.actions.iter().map(|a| a.to_string()).collect::<Vec<_>>().join(",");
        let (code, out, err) = polebench(&["rollout", "--state", &state, "--actions", &actions, "--json"]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert!(v["terminated"].as_array().unwrap().iter().all(|t| t == false));
        let states: Vec<[f64; 4]> = serde_json::from_value(v["states"].clone()).unwrap();
        assert_eq!(states, w.states, "{name}: rollout's states differ from the witness's");
        // A second implementation: CartPole-v1's step in plain Python floats.
        let py = std::process::Command::new("python3")
            .arg(fixture("../limit_replay.py"))
            .arg(fixture(&format!("limit_{name}_witness.json")))
            .output()
            .expect("python3 is needed for this test (CI installs CPython)");
        assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    }
}

#[test]
fn search_with_pruning_agrees_with_brute_force() {
    let k = 12;
    for v in [1.5, 2.15, 2.2, 2.222, 2.2221, 2.25, 2.6] {
        let s0 = polebench::cartpole::start(Axis::ThetaDot, v);
        // No bound: the open states after each step are exactly the sequences that survive it.
        let plain =
            RefuteOptions { max_depth: k, max_states: u64::MAX, pole_bound: false, track_bound: false };
        let r = refute(s0, &plain, None, None);
        for (d, open) in r.open_per_depth.iter().enumerate() {
            assert_eq!(*open, survivors(s0, d as u32 + 1), "θ̇₀ = {v}, step {}", d + 1);
        }
        // With the pole bound: a refutation must leave no survivor of its horizon, and an open
        // search must have reached a state that really is alive.
        let pruned = RefuteOptions { pole_bound: true, ..plain };
        let b = refute(s0, &pruned, None, Some(Axis::ThetaDot));
        if b.refuted {
            assert_eq!(
                survivors(s0, b.horizon),
                0,
                "θ̇₀ = {v}: refuted, yet a sequence survives {}",
                b.horizon
            );
            assert!(b.states_explored <= r.states_explored);
        } else {
            assert!(survivors(s0, k) > 0, "θ̇₀ = {v}: every sequence fails within {k}, the search missed it");
        }
    }
    // The figure: at θ̇₀ = 2.25 all 2^8 sequences have terminated within 8 steps.
    assert_eq!(survivors(polebench::cartpole::start(Axis::ThetaDot, 2.25), 8), 0);
}

#[test]
fn refutations_hold_where_they_must_and_never_where_a_witness_exists() {
    let tb = small_track();
    let opts = RefuteOptions { max_depth: 30, max_states: 200_000, pole_bound: true, track_bound: true };
    let r = refute(polebench::cartpole::start(Axis::XDot, 3.5), &opts, Some(&tb), Some(Axis::XDot));
    assert!(r.refuted && r.covers_larger && r.track_pruned > 0, "{r:?}");
    let r = refute(polebench::cartpole::start(Axis::ThetaDot, 2.3), &opts, Some(&tb), Some(Axis::ThetaDot));
    assert!(r.refuted && r.covers_larger && r.pole_pruned > 0, "{r:?}");
    // Survivable starts (each with a witness) must never be refuted, whatever the bounds.
    let (lqr, _) = lqr_law();
    let p = Params::default();
    let mut starts: Vec<[f64; 4]> = vec![witness("theta_dot").start, witness("x_dot").start];
    starts.extend([[0.0, 2.4, 0.0, 0.0], [0.0, 1.0, 0.0, 1.0], [0.0, -1.5, 0.0, 1.2], [0.0, 0.0, 0.15, 0.0]]);
    for s in starts {
        let survivable = witness("theta_dot").start == s
            || witness("x_dot").start == s
            || episode(&lqr, &CartPole::new(p, Integrator::Explicit), s, 500).survived;
        assert!(survivable, "{s:?} should have a witness");
        let r = refute(s, &opts, Some(&tb), None);
        assert!(!r.refuted, "refuted a survivable start {s:?}: {r:?}");
    }
}

#[test]
fn the_achievable_region_holds_every_controller_and_is_mirror_consistent() {
    let tb = small_track();
    let opts = RoaLimitOptions {
        points: 9,
        beam: BeamOptions { width: 100, ..BeamOptions::default() },
        ..Default::default()
    };
    let g = roa::run(&opts, Some(&tb)).unwrap();
    assert_eq!(g.witnessed + g.refuted + g.undecided, 81);
    // LQR's map on compare's grid (compare's own code) lies inside the achievable region.
    let (lqr, _) = lqr_law();
    let map: Vec<String> = outcomes(&lqr, &Params::default(), Integrator::Explicit, &g.xs)
        .iter()
        .map(|r| r.iter().map(|&b| if b { '1' } else { '0' }).collect())
        .collect();
    let (lo, hi) = g.fraction(&map).unwrap();
    assert!(lo <= hi && hi <= 1.0 && lo > 0.3, "LQR's fraction {lo}..{hi}");
    assert_eq!(hi, g.lqr_points as f64 / g.witnessed as f64);
    // The plant is mirror-symmetric, so a witness and a refutation at mirror points contradict.
    let n = g.rows.len();
    let at = |j: usize, i: usize| g.rows[j].as_bytes()[i];
    for j in 0..n {
        for i in 0..n {
            let pair = (at(j, i), at(n - 1 - j, n - 1 - i));
            assert!(pair != (b'W', b'R'), "cell ({i}, {j}) survivable but its mirror refuted");
        }
    }
    // A map claiming a refuted point is an error, not a fraction.
    let mut bad = map.clone();
    bad[0] = "1".repeat(n);
    assert!(g.fraction(&bad).is_err());
    assert!(g.fraction(&map[..n - 1]).is_err());
}

#[test]
fn mpc_survives_where_lqr_falls() {
    let p = Params::default();
    let (lqr, _) = lqr_law();
    let mpc = Mpc::new(7).unwrap();
    for s in [polebench::cartpole::start(Axis::ThetaDot, 2.2), polebench::cartpole::start(Axis::XDot, 2.7)] {
        assert!(!episode(&lqr, &CartPole::new(p, Integrator::Explicit), s, 500).survived);
        assert!(episode(&mpc, &CartPole::new(p, Integrator::Explicit), s, 500).survived, "{s:?}");
    }
    assert!(Mpc::new(0).is_err() && Mpc::new(21).is_err());
}

#[test]
fn cli_rejects_bad_input_and_writes_nothing() {
    let d = tmp("bad");
    let runs = d.to_str().unwrap();
    for args in [
        vec!["limit", "--axis", "sideways", "--runs", runs],
        vec!["limit", "--roa-points", "2", "--runs", runs],
        vec!["limit", "--roa-points", "many", "--runs", runs],
        vec!["limit", "--axis", "x_dot", "--x-dot-depth", "0", "--runs", runs],
        vec!["limit", "--axis", "x_dot", "--x-dot-depth", "401", "--runs", runs],
        vec!["limit", "--axis", "x_dot", "--x-dot-states", "0", "--runs", runs],
    ] {
        let (code, out, err) = polebench(&args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert_eq!(err.lines().count(), 1, "one line: {err}");
        assert!(!d.exists(), "{args:?} wrote into {runs}");
    }
    std::fs::write(std::env::temp_dir().join("polebench-limit-a-file"), "x").unwrap();
    let file = std::env::temp_dir().join("polebench-limit-a-file");
    let (code, _, err) = polebench(&["limit", "--axis", "theta", "--runs", file.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a directory"));
}

#[test]
fn cli_writes_report_and_witness_that_read_back() {
    let d = tmp("theta");
    let (code, out, err) = polebench(&["limit", "--axis", "theta", "--runs", d.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let printed: limit::LimitReport = serde_json::from_str(&out).unwrap();
    let back = limit::read(&d).unwrap();
    assert_eq!(printed, back);
    let a = back.axis(Axis::Theta).unwrap();
    assert!(a.lower <= a.upper && a.gap < 1e-9, "{} .. {}", a.lower, a.upper);
    // Past 12° every sequence terminates at the first step, and the brute force agrees.
    assert!(a.upper > Params::default().theta_threshold);
    assert_eq!(a.refutation.brute_force.as_ref().map(|b| b.survivors), Some(0));
    let w: Witness = polebench::io::read_json(&d.join(&a.witness.file)).unwrap();
    w.verify().unwrap();
    assert_eq!(w.value, a.lower);
    assert!(std::fs::read_to_string(d.join(limit::files::MARKDOWN))
        .unwrap()
        .contains("# The physical limit"));
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 32: a partial `limit` after another merges into its `limit.json`: every part it did
/// not recompute stays, with the settings and the witness it was computed with.
#[test]
fn a_partial_limit_merges_into_the_result_already_there() {
    let d = tmp("merge");
    let runs = d.to_str().unwrap();
    let run = |args: &[&str]| {
        let (code, _, err) = polebench(&[&["limit", "--runs", runs][..], args].concat());
        assert_eq!(code, 0, "{args:?}: {err}");
        err
    };
    run(&["--axis", "theta_dot"]);
    run(&["--axis", "roa", "--roa-points", "5"]);
    let first = limit::read(&d).unwrap();
    let err = run(&["--axis", "theta"]);
    assert!(
        err.contains("kept from the limit.json already there") && err.contains("theta_dot, roa"),
        "{err}"
    );
    let merged = limit::read(&d).unwrap();
    assert_eq!(merged.options.axes, ["theta_dot", "theta"]);
    assert_eq!(merged.axis(Axis::ThetaDot), first.axis(Axis::ThetaDot), "the kept axis, unchanged");
    assert!(merged.axis(Axis::Theta).is_some());
    assert_eq!(merged.roa, first.roa, "the grid, unchanged");
    assert!(merged.options.roa && merged.options.roa_grid.points == 5, "its own settings kept");
    assert_eq!(merged.track, first.track, "the track bound the grid used");
    for a in &merged.axes {
        let w: Witness = polebench::io::read_json(&d.join(&a.witness.file)).unwrap();
        assert_eq!(w.value, a.lower, "{}'s witness is the file it names", a.axis);
    }
    let md = std::fs::read_to_string(d.join(limit::files::MARKDOWN)).unwrap();
    assert_eq!(md, merged.markdown(), "the Markdown is the merged result's");
    // Recomputing a part replaces it: the grid at another size.
    run(&["--axis", "roa", "--roa-points", "7"]);
    let again = limit::read(&d).unwrap();
    assert_eq!(again.options.roa_grid.points, 7);
    assert_eq!(again.axes, merged.axes, "both axes kept");
    let _ = std::fs::remove_dir_all(&d);
}

/// The `<section id="ID">` of a report page.
fn section<'a>(page: &'a str, id: &str) -> &'a str {
    let at = page.find(&format!("<section id=\"{id}\"")).unwrap_or_else(|| panic!("no section {id}"));
    &page[at..at + page[at..].find("</section>").unwrap()]
}

#[test]
fn the_report_shows_the_limit_and_every_basin_figure_as_a_fraction_of_it() {
    use polebench::compare::CompareReport;
    use polebench::rundir;
    let d = tmp("report");
    std::fs::create_dir_all(&d).unwrap();
    // What `compare` really wrote on the full study (tests/fixtures/legacy/README.md), on the
    // 51×51 grid the limit classifies by default.
    std::fs::copy(fixture("legacy/compare.json"), d.join("compare.json")).unwrap();
    let opts = limit::LimitOptions {
        axes: vec!["theta_dot".into()],
        track: TrackOptions { theta_cells: 80, rate_cells: 120, widths: vec![40], ..TrackOptions::default() },
        mpc_cost: false,
        ..Default::default()
    };
    let (report, ws) =
        limit::run(&opts, &polebench::ppo::Policy::init(&Default::default(), 0), &|_| {}).unwrap();
    limit::write(&d, &report, &ws).unwrap();
    let c: CompareReport = rundir::require(&d.join("compare.json")).unwrap();
    let f = polebench::compare::of_limit::of_compare(&report, &c, "limit.json").unwrap();
    // Two computations of LQR's region: compare's episodes and the limit's own classification.
    let g = report.roa.as_ref().unwrap();
    assert_eq!(c.roa.lqr.surviving_points, g.lqr_points);
    assert_eq!(f.lqr.roa, Some([g.lqr_fraction_low.unwrap(), g.lqr_fraction_high.unwrap()]));
    let a = report.axis(Axis::ThetaDot).unwrap();
    let lqr = c.critical.theta_dot.lqr.critical.unwrap();
    assert_eq!(f.lqr.theta_dot, Some([lqr / a.upper, lqr / a.lower]));
    let med = c.critical.theta_dot.ppo_median;
    assert_eq!(f.ppo_median.theta_dot, Some([med / a.upper, med / a.lower]));
    assert_eq!((f.x_dot, f.lqr.x_dot), (None, None), "ẋ₀ was not computed");
    for (p, m) in f.ppo.iter().zip(&c.roa.ppo) {
        let n = m.surviving_points as f64;
        assert_eq!(
            p.roa,
            Some([n / (g.witnessed + g.undecided) as f64, n / g.witnessed as f64]),
            "{}",
            p.label
        );
    }
    let pct = |x: f64| format!("{:.1} %", 100.0 * x);
    let (lqr_pct, med_pct) = (pct(lqr / a.lower), pct(med / a.lower));
    assert_eq!((lqr_pct.as_str(), med_pct.as_str()), ("97.6 %", "48.8 %"));

    let page = polebench::report::build(&d);
    let s = section(&page, "limit");
    for id in ["limit-witness-theta_dot", "limit-refutation", "limit-roa-lqr", "limit-roa-median"] {
        assert!(s.contains(&format!("data-figure=\"{id}\"")), "figure {id} missing");
    }
    assert!(s.contains(&format!("<td>{lqr_pct}</td>")) && s.contains(&format!("<td>{med_pct}</td>")), "{s}");
    let cmp = section(&page, "compare");
    assert!(cmp.contains(&format!("LQR {lqr_pct} · PPO median {med_pct}")), "{cmp}");
    assert!(cmp.contains("area / physical limit"));

    // A policy claiming a start the limit refutes is a contradiction, reported, not a fraction.
    let mut bad = c.clone();
    let refuted = g.rows.iter().position(|r| r.starts_with('R')).unwrap();
    bad.roa.ppo[0].survive[refuted].replace_range(0..1, "1");
    assert!(polebench::compare::of_limit::of_compare(&report, &bad, "limit.json").is_err());
    polebench::io::write_json(&d.join("compare.json"), &bad).unwrap();
    let page = polebench::report::build(&d);
    assert!(section(&page, "compare").contains("fraction of the physical limit left out"));
    let _ = std::fs::remove_dir_all(&d);
}

/// The receding-horizon controller's robustness profile (a cheap horizon, tiny budgets): every
/// single-episode figure whose bracket was valid survives at its last-survived value and fails
/// at its last-failed one when the controller is re-run through a plain episode loop here, on
/// constants built here (the profile's lockstep runner and `Perturbation` are not used), and
/// its θ̇₀ figure is `basin`'s sequential bisection.
#[test]
fn mpc_profile_brackets_resimulate_through_a_plain_loop() {
    use polebench::basin::{bisect, Knob, Verdict};
    use polebench::cartpole::{explicit_euler, State};
    use polebench::control::{Action, Controller};
    let mpc = Mpc::new(2).unwrap();
    let opts = polebench::profile::Options {
        iterations: 8,
        noisy_episodes: 4,
        noisy_iterations: 2,
        roa: polebench::compare::RoaOptions { points: 5, ..Default::default() },
        ..Default::default()
    };
    let prof = polebench::profile::measure(&mpc, &opts).unwrap();
    let plain = |id: &str, v: f64, start: State| -> bool {
        let mut p = Params::default();
        let mut delay = 0;
        match id.split('_').next().unwrap() {
            "length" => {
                p.length = 0.5 * v;
                p.polemass_length = p.masspole * p.length;
            }
            "masscart" => {
                p.masscart = v;
                p.total_mass = p.masspole + p.masscart;
            }
            "gravity" => p.gravity = 9.8 * v,
            "force" => p.force_mag = 10.0 * v,
            "delay" => delay = v as usize,
            other => panic!("{other}"),
        }
        let mut queue = std::collections::VecDeque::new();
        let mut s = start;
        for _ in 0..500 {
            let a = mpc.act(&s);
            if queue.is_empty() {
                queue.extend(std::iter::repeat_n(a, delay));
            }
            queue.push_back(a);
            let f = match queue.pop_front().unwrap() {
                Action::Discrete(a) => {
                    if a == 1 {
                        p.force_mag
                    } else {
                        -p.force_mag
                    }
                }
                Action::Force(f) => f,
            };
            s = explicit_euler(&p, &s, f);
            if s[0].abs() > p.x_threshold || s[2].abs() > p.theta_threshold {
                return false;
            }
        }
        true
    };
    let mut checked = 0;
    for a in &prof.axes {
        let ours =
            ["length", "masscart", "gravity", "force", "delay"].contains(&a.id.split('_').next().unwrap());
        if a.episodes != 1 || matches!(a.knob, Knob::Start(_)) || !ours || a.verdict != Verdict::Found {
            continue;
        }
        assert!(
            plain(&a.id, a.survived, opts.start.clone().try_into().unwrap()),
            "{} survives at {}",
            a.id,
            a.survived
        );
        assert!(
            !plain(&a.id, a.failed, opts.start.clone().try_into().unwrap()),
            "{} fails at {}",
            a.id,
            a.failed
        );
        checked += 1;
    }
    assert!(checked >= 4, "{:#?}", prof.axes);
    let td = prof.axis("theta_dot0").unwrap();
    let seq = bisect(
        &mpc,
        &CartPole::new(Params::default(), Integrator::Explicit),
        Axis::ThetaDot,
        td.bracket,
        td.iterations,
        500,
    );
    assert_eq!(seq.critical, td.value, "θ̇₀: profile against the sequential bisection");
}

/// The ẋ₀ refutation's own search is what `polebench limit` uses on that axis, and only there.
#[test]
fn the_x_dot_axis_has_its_own_deeper_refutation() {
    let o = limit::AxisOptions::default();
    assert!(o.refute_options(Axis::XDot).max_depth > o.refute.max_depth);
    assert_eq!(o.refute_options(Axis::ThetaDot), &o.refute);
    // Files written before the field existed read back with it absent (the shared search).
    let mut json = serde_json::to_value(&o).unwrap();
    json.as_object_mut().unwrap().remove("x_dot_refute");
    let old: limit::AxisOptions = serde_json::from_value(json).unwrap();
    assert_eq!(old.refute_options(Axis::XDot), &o.refute);
    // Deeper is only ever tighter, never unsound: with the full-size track bound the ẋ₀ search
    // must still leave the committed witness's start open.
    let tb = TrackBound::build(&TrackOptions::default()).unwrap();
    let deep = RefuteOptions { max_states: 300_000, ..*o.refute_options(Axis::XDot) };
    let r = refute(witness("x_dot").start, &deep, Some(&tb), Some(Axis::XDot));
    assert!(!r.refuted && r.open > 0, "refuted the ẋ₀ witness's start: {r:?}");
}
