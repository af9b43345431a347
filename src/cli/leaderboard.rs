//! `polebench leaderboard [--runs DIR] [--zoo DIR] [--readme FILE] [--mpc-horizon H] [--json]`: every
//! controller family (LQR under three weightings, the receding-horizon controller, the study's PPO seeds, the robust study's closest variant,
//! each zoo algorithm) measured on the whole robustness profile; writes `DIR/leaderboard.json`
//! and `DIR/leaderboard.md` atomically and, with `--readme`, the README's leaderboard block.
//! Everything is loaded and checked (zoo sha256s, the README's markers) before anything runs.
//! `--rewrite` measures nothing and lays out an existing `leaderboard.json` again.

use super::{CliError, CliResult};
use polebench::leaderboard::{self, layout};
use polebench::profile;
use polebench::rundir::{self, RunDir};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Run directory: checkpoints read from it, the leaderboard written into it.
    #[arg(long, default_value = "runs")]
    runs: PathBuf,
    /// A zoo directory (DIR/manifest.json, every sha256 checked): one row per algorithm.
    #[arg(long, value_name = "DIR")]
    zoo: Option<PathBuf>,
    /// Also replace the leaderboard block of this README (between its markers).
    #[arg(long, value_name = "FILE")]
    readme: Option<PathBuf>,
    /// Halvings of the single-episode model-mismatch and actuation axes (1 to 60).
    #[arg(long, default_value_t = profile::Options::default().iterations)]
    iterations: u32,
    /// Episodes per test of the noise and push axes (1 to 2000).
    #[arg(long, default_value_t = profile::Options::default().noisy_episodes)]
    noisy_episodes: u32,
    /// Points per axis of the region-of-attraction grid (3 to 401).
    #[arg(long, default_value_t = profile::Options::default().roa.points)]
    roa_points: u32,
    /// Horizon of the receding-horizon controller's family (0 leaves it out; `polebench limit`
    /// uses 7, which costs about ten times as much per step).
    #[arg(long, default_value_t = polebench::leaderboard::mpc::HORIZON)]
    mpc_horizon: u32,
    /// Measure nothing: rewrite leaderboard.md (and the README block with --readme) from the
    /// run directory's existing leaderboard.json.
    #[arg(long)]
    rewrite: bool,
    /// Print the leaderboard as JSON instead of tables.
    #[arg(long)]
    json: bool,
}

/// The profile's options from the flags, each checked against the library's bounds.
fn options(a: &Args) -> Result<profile::Options, CliError> {
    use profile::bounds::{ITERATIONS, NOISY_EPISODES, ROA_POINTS};
    let mut o = profile::Options {
        iterations: ITERATIONS.check_flag(a.iterations).map_err(CliError::Usage)?,
        noisy_episodes: NOISY_EPISODES.check_flag(a.noisy_episodes).map_err(CliError::Usage)?,
        ..profile::Options::default()
    };
    o.roa.points = ROA_POINTS.check_flag(a.roa_points).map_err(CliError::Usage)?;
    Ok(o)
}

/// The receding-horizon family, right after the LQR rows (or a note that it was left out).
fn add_mpc(g: &mut leaderboard::Gathered, horizon: u32) -> Result<(), CliError> {
    if horizon == 0 {
        g.notes.push("MPC left out (--mpc-horizon 0)".into());
        return Ok(());
    }
    if horizon > 8 {
        return Err(CliError::Usage(format!("--mpc-horizon is {horizon} (need 0..=8)")));
    }
    let at = g.sources.iter().take_while(|s| s.kind == leaderboard::Kind::Lqr).count();
    g.sources.insert(at, polebench::leaderboard::mpc::source(horizon)?);
    Ok(())
}

pub fn run(a: Args) -> CliResult {
    let opts = options(&a)?;
    if a.runs.exists() && !a.runs.is_dir() {
        return Err(CliError::Usage(format!("--runs {}: not a directory", a.runs.display())));
    }
    let rd = RunDir::new(&a.runs);
    let _lock = super::lock_runs(&a.runs)?;
    // The README is checked before the hours of measuring, and written only after them.
    let readme_text = match &a.readme {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).map_err(|e| CliError::Failed(format!("{}: {e}", p.display())))?;
            polebench::report::readme::splice_between(&text, layout::BEGIN, layout::END, "")?;
            Some((p, text))
        }
        None => None,
    };
    let board = if a.rewrite {
        rundir::require::<leaderboard::Leaderboard>(&rd.file(&rundir::LEADERBOARD))?
    } else {
        let mut gathered = leaderboard::gather(&rd, a.zoo.as_deref())?;
        add_mpc(&mut gathered, a.mpc_horizon)?;
        let quiet = a.json;
        let mut board = leaderboard::build(&gathered, &opts, &|line| {
            if !quiet {
                eprintln!("leaderboard: {line}");
            }
        })?;
        board.mpc_cost = polebench::leaderboard::mpc::cost(&board.families, board.timing.loadavg);
        let source = rd.file(&rundir::LIMIT).display().to_string();
        match polebench::limit::read_for_fractions(&rd) {
            Ok(l) => board.limit_fractions = Some(layout::limit_brackets(&board, &l, &source)),
            Err(why) => board.notes.push(why),
        }
        board
    };
    let (json_path, md_path) = (rd.file(&rundir::LEADERBOARD), rd.markdown_of(&rundir::LEADERBOARD));
    let md = polebench::doc::markdown::render(&board.doc());
    let spliced = match &readme_text {
        Some((p, text)) => {
            let block = board.readme_block();
            Some((p, polebench::report::readme::splice_between(text, layout::BEGIN, layout::END, &block)?))
        }
        None => None,
    };
    if a.rewrite {
        polebench::io::write_atomic(&md_path, md.as_bytes())?;
    } else {
        let text = polebench::io::json_text(&json_path, &board)?;
        polebench::io::write_pair((&json_path, text.as_bytes()), (&md_path, md.as_bytes()))?;
    }
    if let Some((p, text)) = &spliced {
        polebench::io::write_atomic(p, text.as_bytes())?;
    }
    if a.json {
        println!("{}", serde_json::to_string(&board).map_err(|e| CliError::Failed(e.to_string()))?);
    } else {
        print!("{md}");
        let readme = spliced.map(|(p, _)| format!(" and {}", p.display())).unwrap_or_default();
        let json = if a.rewrite { String::new() } else { format!("{} and ", json_path.display()) };
        println!("\nwrote {json}{}{readme}", md_path.display());
    }
    Ok(())
}
