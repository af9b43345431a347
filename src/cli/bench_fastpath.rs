//! `polebench bench screen|loss-kernels [--pairs N]`: a fast path's headline figure
//! timed with the piece on and off in interleaved pairs ([`polebench::bench::fastpath`]), with
//! both sides' medians, their range, the ratio and the load average.
//!
//! - `screen`: the leaderboard of `--run-dir` with `--zoo` (as `polebench
//!   leaderboard --runs DIR --zoo DIR` measures it, nothing written), then `bench import`'s ONNX
//!   profile of the export of `--ckpt`;
//! - `loss-kernels`: one whole training run, seed 0, of each family (or of `--family`), as
//!   `polebench train --seed 0` runs it (nothing written).

use super::{CliError, CliResult};
use polebench::bench::fastpath::{self, Pairs, Piece, Spread};
use polebench::ppo::Family;
use std::path::Path;

/// What the pairs of one figure say beside their times.
struct Timed {
    pairs: Pairs,
    /// Lines printed under the times (what each side measured, whether the figures agree).
    notes: Vec<String>,
}

/// The leaderboard and the import profile with `piece` on and off.
pub fn boards(piece: Piece, pairs: usize, run_dir: &Path, zoo: &Path, ckpt: &Path, json: bool) -> CliResult {
    let mut timed = vec![leaderboard(piece, pairs, run_dir, zoo)?];
    timed.extend(import(piece, pairs, ckpt)?);
    print(&timed, json);
    Ok(())
}

/// One training run of each of `families` with the loss kernels on and off.
pub fn training(pairs: usize, families: &[Family], json: bool) -> CliResult {
    let mut timed = Vec::new();
    for &family in families {
        let cfg = polebench::ppo::Config::of_family(family);
        let figure = format!(
            "one {} training run, seed 0, {} env steps (`polebench train --family {} --seed 0`, nothing written)",
            family.as_str(),
            cfg.budget,
            family.as_str()
        );
        let (p, on, off) = fastpath::pairs(Piece::LossKernels, &figure, pairs, || {
            let r = polebench::ppo::robust::train(&cfg, 0)?;
            Ok(((r.env_steps, r.steps_to_threshold, r.greedy_eval_mean), r.timing.update_s))
        })?;
        type Run = ((u64, Option<u64>, f64), f64);
        let say = |v: &[Run]| {
            let (steps, stt, eval) = v[0].0;
            let stt = stt.map_or("none".into(), |s| s.to_string());
            let update: Vec<f64> = v.iter().map(|r| r.1).collect();
            let update = polebench::stats::quantile::median(&update);
            format!(
                "{steps} env steps, steps to threshold {stt}, greedy evaluation mean {eval:.1}, \
                 update phase median {update:.3} s"
            )
        };
        let mut notes = vec![format!("on: {}", say(&on)), format!("off: {}", say(&off))];
        if [&on, &off].iter().any(|v| v.windows(2).any(|w| w[0].0 != w[1].0)) {
            notes.push("THE RUNS OF ONE SIDE DIFFER from each other (they should not)".into());
        }
        notes.push(format!(
            "loss kernels used on the on side: {}",
            if polebench::nn::isa::avx512_available() { "yes" } else { "no (no AVX-512: both sides alike)" }
        ));
        timed.push(Timed { pairs: p, notes });
    }
    print(&timed, json);
    Ok(())
}

/// The leaderboard as `polebench leaderboard --runs RUN_DIR --zoo ZOO` measures it with its
/// default options (profiles reused from the run's compare.json where that command would).
fn leaderboard(piece: Piece, pairs: usize, run_dir: &Path, zoo: &Path) -> Result<Timed, CliError> {
    use polebench::leaderboard::{self, Kind};
    let rd = polebench::rundir::RunDir::new(run_dir);
    let opts = polebench::profile::Options::default();
    let horizon = polebench::leaderboard::mpc::HORIZON;
    let figure = format!(
        "the leaderboard of {} with --zoo {} (default options, MPC horizon {horizon}, nothing written)",
        run_dir.display(),
        zoo.display()
    );
    let (p, on, off) = fastpath::pairs(piece, &figure, pairs, || {
        let mut g = leaderboard::gather(&rd, Some(zoo))?;
        // The receding-horizon family, where `polebench leaderboard` adds it.
        let at = g.sources.iter().take_while(|s| s.kind == Kind::Lqr).count();
        g.sources.insert(at, polebench::leaderboard::mpc::source(horizon)?);
        let board = leaderboard::build(&g, &opts, &|_| {})?;
        let onnx = board.families.iter().filter(|f| f.kind == Kind::Zoo).flat_map(|f| &f.members);
        let (states, calls) =
            onnx.fold((0, 0), |(s, c), m| (s + m.profile.cost.steps, c + m.profile.cost.batch_calls));
        Ok((board.rows, board.timing.reused, states, calls))
    })?;
    let (rows, reused, _, _) = &on[0];
    let agree = on.iter().chain(&off).all(|(r, u, _, _)| r == rows && u == reused);
    let counts =
        |v: &[(Vec<leaderboard::Row>, usize, u64, u64)]| format!("{} states in {} calls", v[0].2, v[0].3);
    let notes = vec![
        format!(
            "{} rows, {reused} members reused from {} in every run; the zoo's ONNX members stepped: on {}, off {}",
            rows.len(),
            rd.file(&polebench::rundir::COMPARE).display(),
            counts(&on),
            counts(&off)
        ),
        if agree {
            "every run's leaderboard rows are identical, on and off".into()
        } else {
            "THE LEADERBOARD ROWS DIFFER between runs (they should not)".into()
        },
    ];
    Ok(Timed { pairs: p, notes })
}

#[cfg(not(feature = "onnx"))]
fn import(_piece: Piece, _pairs: usize, _ckpt: &Path) -> Result<Option<Timed>, CliError> {
    Ok(None)
}

/// Profiles per timed run of the import figure: one lasts some tens of milliseconds.
#[cfg(feature = "onnx")]
const IMPORT_BLOCK: usize = 10;

/// `bench import`'s ONNX profile of `ckpt`'s export (the policy loaded once), [`IMPORT_BLOCK`]
/// times per timed run; `None`, said on stderr, where the checkpoint is not there.
#[cfg(feature = "onnx")]
fn import(piece: Piece, pairs: usize, ckpt: &Path) -> Result<Option<Timed>, CliError> {
    use polebench::policy::PolicyFile;
    if !ckpt.is_file() {
        eprintln!("bench: {} not found, so no import profile (pass --ckpt)", ckpt.display());
        return Ok(None);
    }
    let policy = polebench::ppo::load_checkpoint(ckpt)?;
    let bytes = polebench::policy::onnx::export::export(&policy, ckpt)?.bytes;
    let onnx = PolicyFile::from_onnx_bytes(&bytes, Path::new("(its ONNX export)"))?;
    let opts = super::bench_import::profile_options();
    let figure = format!(
        "`bench import`'s ONNX profile of the export of {} (iterations 12, 40 noisy episodes, ROA 21×21), \
         {IMPORT_BLOCK} profiles per run",
        ckpt.display()
    );
    let (p, on, off) = fastpath::pairs(piece, &figure, pairs, || {
        let mut prof = polebench::profile::measure(&onnx, &opts)?;
        for _ in 1..IMPORT_BLOCK {
            prof = polebench::profile::measure(&onnx, &opts)?;
        }
        let figures: Vec<Option<f64>> = prof.axes.iter().map(|a| a.value).collect();
        Ok((figures, prof.roa.area, prof.cost.steps, prof.cost.batch_calls))
    })?;
    let (figures, area, _, _) = &on[0];
    let agree = on.iter().chain(&off).all(|(f, a, _, _)| f == figures && a == area);
    let counts = |v: &[(Vec<Option<f64>>, f64, u64, u64)]| format!("{} states in {} calls", v[0].2, v[0].3);
    let notes = vec![
        format!("stepped: on {}, off {}", counts(&on), counts(&off)),
        if agree {
            "every run's profile figures are identical, on and off".into()
        } else {
            "THE PROFILE FIGURES DIFFER between runs (they should not)".into()
        },
    ];
    Ok(Some(Timed { pairs: p, notes }))
}

fn print(timed: &[Timed], json: bool) {
    if json {
        let v: Vec<_> =
            timed.iter().map(|t| serde_json::json!({"pairs": t.pairs, "notes": t.notes})).collect();
        println!("{}", serde_json::Value::Array(v));
        return;
    }
    for t in timed {
        let p = &t.pairs;
        println!("bench {}: {}", piece_name(p.piece), p.piece.describe());
        println!("  figure: {}", p.figure);
        let plural = if p.pairs == 1 { "" } else { "s" };
        println!(
            "  {} pair{plural}, on then off, interleaved, after one untimed run, in this process",
            p.pairs
        );
        for (name, side) in [("on ", &p.on), ("off", &p.off)] {
            let all = side.wall_s.iter().map(|s| format!("{s:.3}")).collect::<Vec<_>>().join(", ");
            let cpu = side.cpu.map(|c| format!("; process CPU {}", spread(c))).unwrap_or_default();
            println!("  {name}: wall {}{cpu}; every wall: {all}", spread(side.wall));
        }
        let cpu = match (p.cpu_ratio, p.cpu_saving()) {
            (Some(r), Some(s)) => format!("; CPU {r:.3}× (saves {:.1} %)", 100.0 * s),
            _ => String::new(),
        };
        println!(
            "  off / on, medians: wall {:.3}× (the piece saves {:.1} % of the wall time){cpu}",
            p.wall_ratio,
            100.0 * p.wall_saving()
        );
        let ratio = |s: Spread| format!("median {:.3}× (min {:.3}, max {:.3})", s.median, s.min, s.max);
        let cpu = p.cpu_pair_ratio.map(|c| format!("; CPU {}", ratio(c))).unwrap_or_default();
        println!("  off / on within each pair: wall {}{cpu}", ratio(p.wall_pair_ratio));
        for n in &t.notes {
            println!("  {n}");
        }
        for (when, l) in [("before", p.loadavg_before), ("after", p.loadavg_after)] {
            if let Some(l) = l {
                println!("  load average {when}: {:.2} {:.2} {:.2} (machine shared)", l[0], l[1], l[2]);
            }
        }
    }
}

fn spread(s: Spread) -> String {
    format!("median {:.3} s (min {:.3}, max {:.3})", s.median, s.min, s.max)
}

fn piece_name(p: Piece) -> &'static str {
    match p {
        Piece::Screen => "screen",
        Piece::LossKernels => "loss-kernels",
    }
}
