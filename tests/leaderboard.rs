//! The leaderboard end to end on the committed zoo with small searches: every family's row, the
//! reference at 1, the JSON read back, the leaderboard block (docs/leaderboard.md), and its figures cross-checked against
//! `compare`'s independent bisection (`basin::bisect_study`, single episodes) for the same
//! controllers — the profile's lockstep batched search must find the same critical θ̇₀ and ẋ₀.

#![cfg(feature = "onnx")]

use polebench::basin::{self, Axis};
use polebench::cartpole::CartPole;
use polebench::cartpole::{Integrator, Params};
use polebench::leaderboard::{self, layout, Kind, Leaderboard};
use polebench::rundir::{self, RunDir};
use std::path::Path;
use std::process::Command;

const SMALL: [&str; 6] = ["--iterations", "4", "--noisy-episodes", "4", "--roa-points", "5"];

fn zoo() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("zoo")
}

#[test]
fn the_command_writes_the_board_and_the_readme_block_from_the_same_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let readme = tmp.path().join("README.md");
    std::fs::write(&readme, format!("# x\n\n{}\nold\n{}\n\nrest\n", layout::BEGIN, layout::END)).unwrap();
    let runs = tmp.path().join("runs");
    let o = Command::new(env!("CARGO_BIN_EXE_polebench"))
        .args(["leaderboard", "--runs"])
        .arg(&runs)
        .arg("--zoo")
        .arg(zoo())
        .arg("--readme")
        .arg(&readme)
        .args(SMALL)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let board: Leaderboard = rundir::require(&RunDir::new(&runs).file(&rundir::LEADERBOARD)).unwrap();
    let kinds: Vec<Kind> = board.rows.iter().map(|r| r.kind).collect();
    assert_eq!(kinds, [[Kind::Lqr; 3].as_slice(), &[Kind::Mpc], &[Kind::Zoo; 4]].concat());
    // The receding-horizon family's cost per step, from this run's profiles; and no limit file
    // to divide by here, said so.
    let cost = board.mpc_cost.as_ref().expect("the MPC family's cost");
    assert!(cost.family.starts_with("MPC, horizon 4"), "{cost:?}");
    let lqr = cost.against.iter().find(|(what, _)| what == "LQR").expect("LQR's cost beside it");
    assert!(cost.us_per_step > 0.0 && lqr.1 > 0.0, "{cost:?}");
    assert!(board.limit_fractions.is_none(), "no limit file in this run directory");
    let md = std::fs::read_to_string(runs.join("leaderboard.md")).unwrap();
    assert!(md.contains("| controller | µs per plant step | MPC's time over it |"), "{md}");
    assert!(
        board.notes.iter().any(|n| n.starts_with("no fraction of the physical limit")),
        "{:?}",
        board.notes
    );
    assert_eq!(board.axes.len(), 16);
    assert!(board.notes.iter().any(|n| n.contains("polebench PPO left out")), "{:?}", board.notes);
    // The reference row is 1 wherever LQR has a positive figure.
    for (a, c) in board.axes.iter().zip(&board.rows[0].cells) {
        if c.median > 0.0 {
            assert_eq!(
                (c.ratio_median, c.ratio_min, c.ratio_max),
                (Some(1.0), Some(1.0), Some(1.0)),
                "{}",
                a.id
            );
        } else {
            assert_eq!(c.ratio_median, None, "{}", a.id);
        }
    }
    // Zoo rows: five seeds each, labelled by manifest name.
    for r in &board.rows[4..] {
        assert_eq!(r.members.len(), 5, "{}", r.family);
    }
    let text = std::fs::read_to_string(&readme).unwrap();
    assert!(text.starts_with("# x\n\n") && text.ends_with("\n\nrest\n") && !text.contains("\nold\n"));
    let block = board.readme_block();
    assert!(text.contains(&block), "the README holds the block the board writes");
    assert!(block.contains("region-of-attraction area") && block.contains("sb3 dqn (5 seeds)"));
    let md = std::fs::read_to_string(RunDir::new(&runs).markdown_of(&rundir::LEADERBOARD)).unwrap();
    assert!(md.contains("| initial θ̇₀ (rad/s) |"), "{md}");
}

#[test]
fn profile_figures_match_compares_bisection_for_the_same_controllers() {
    let g = leaderboard::gather(&RunDir::new(tempfile::tempdir().unwrap().path()), Some(&zoo())).unwrap();
    let opts = polebench::profile::Options { iterations: 4, noisy_episodes: 4, ..Default::default() };
    let p = Params::default();
    let picked: Vec<_> = g
        .sources
        .iter()
        .filter(|s| s.kind == Kind::Lqr || s.name.starts_with("sb3 dqn"))
        .flat_map(|s| s.members.iter().take(2))
        .collect();
    assert_eq!(picked.len(), 5);
    for e in picked {
        let (label, c) = (&e.label, &e.controller);
        let prof = polebench::profile::measure(c.as_ref(), &opts).unwrap();
        for (id, axis) in [("theta_dot0", Axis::ThetaDot), ("x_dot0", Axis::XDot)] {
            let b = basin::bisect_study(c.as_ref(), &CartPole::new(p, Integrator::Explicit), axis);
            assert_eq!(prof.value(id), b.critical, "{label} {id}");
        }
        let grid =
            polebench::compare::roa::outcomes(c.as_ref(), &p, Integrator::Explicit, &opts.roa.values());
        let area = grid.iter().flatten().filter(|&&s| s).count() as f64 * (0.2f64 * 0.2);
        assert!((prof.roa.area - area).abs() < 1e-9, "{label}: {} vs {area}", prof.roa.area);
    }
}

#[test]
fn the_docs_hold_a_program_written_leaderboard_with_every_axis_filled() {
    // The block moved from README.md to docs/leaderboard.md (`leaderboard --readme` writes it
    // into whichever file it is given); its markers still name README.md, as the program does.
    let page =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/leaderboard.md")).unwrap();
    let a = page.find(layout::BEGIN).expect("docs/leaderboard.md has the leaderboard block")
        + layout::BEGIN.len();
    let block = &page[a..page.find(layout::END).unwrap()];
    let rows: Vec<&str> = block.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| axis")).collect();
    assert_eq!(rows.len(), 16, "{block}");
    for r in &rows {
        let cells: Vec<&str> = r.trim_matches('|').split(" | ").map(str::trim).collect();
        assert!(cells.len() >= 6 && cells.iter().all(|c| !c.is_empty()), "{r}");
    }
    assert!(block.contains("Written by `polebench leaderboard --readme README.md`"), "{block}");
    assert!(block.contains("sb3 dqn") && block.contains("polebench PPO"), "{block}");
}
