//! `polebench lqr [--q a,b,c,d] [--r v] [--json] [--runs DIR]`: design the LQR baseline, measure
//! it (return, basin, widened sweeps, and for the study's weighting the Q and R tables), print
//! its document or the JSON, and write the report atomically to `DIR/lqr_baseline.json` (another
//! weighting goes to its own `DIR/lqr_q…_r….json`, so it never replaces the baseline).

use super::{CliError, CliResult};
use polebench::baseline::{self, BaselineConfig};
use polebench::cartpole::Params;
use polebench::doc::fmt::loadavg;
use polebench::doc::markdown;
use polebench::lqr::Weights;
use polebench::rundir::{self, RunDir};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Diagonal of Q, four comma-separated weights ≥ 0 for x, ẋ, θ, θ̇ (default 1,1,1,1).
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// Input weight R > 0 (default 1).
    #[arg(long, allow_hyphen_values = true)]
    r: Option<String>,
    /// Print the report as JSON instead of tables.
    #[arg(long)]
    json: bool,
    /// Spacing of the fine grid over each basin edge (1e-6 resolves the study's flip window).
    #[arg(long, default_value_t = 1e-5)]
    fine_spacing: f64,
    /// Run directory the report is written to (`--out` is the same flag).
    #[arg(long, visible_alias = "out", default_value = "runs")]
    runs: PathBuf,
}

fn parse_q(text: &str) -> Result<[f64; 4], CliError> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 4 {
        return Err(CliError::Usage(format!(
            "--q needs 4 comma-separated weights (x,xd,th,thd), got {} in '{text}'",
            parts.len()
        )));
    }
    let mut q = [0.0; 4];
    for (i, (slot, part)) in q.iter_mut().zip(&parts).enumerate() {
        let v: f64 =
            part.parse().map_err(|_| CliError::Usage(format!("--q entry {i} '{part}' is not a number")))?;
        if !v.is_finite() || v < 0.0 {
            return Err(CliError::Usage(format!("--q entry {i} is '{part}' (need a finite weight ≥ 0)")));
        }
        *slot = v;
    }
    Ok(q)
}

fn parse_r(text: &str) -> Result<f64, CliError> {
    let v: f64 = text.trim().parse().map_err(|_| CliError::Usage(format!("--r '{text}' is not a number")))?;
    if !v.is_finite() || v <= 0.0 {
        return Err(CliError::Usage(format!("--r is '{text}' (need a finite weight > 0)")));
    }
    Ok(v)
}

pub fn run(args: Args) -> CliResult {
    let q = args.q.as_deref().map(parse_q).transpose()?.unwrap_or([1.0; 4]);
    let r = args.r.as_deref().map(parse_r).transpose()?.unwrap_or(1.0);
    let weights = Weights::new(q, r)?;
    let is_study = weights == Weights::identity();
    if !(args.fine_spacing.is_finite() && args.fine_spacing >= 1e-8 && args.fine_spacing <= 0.1) {
        return Err(CliError::Usage(format!(
            "--fine-spacing is {} (need a value in [1e-8, 0.1])",
            polebench::fmt::num(args.fine_spacing)
        )));
    }
    let cfg = BaselineConfig {
        weights,
        sensitivity: is_study,
        fine_spacing: args.fine_spacing,
        ..BaselineConfig::study()
    };
    // Where the report goes, and that it can go there, before the measurement (seconds of work).
    let rd = RunDir::new(&args.runs);
    let path = if is_study { rd.file(&rundir::LQR_BASELINE) } else { rd.lqr_weighting(q, r) };
    let _lock = super::lock_runs(&args.runs)?;
    polebench::io::check_writable(&args.runs)?;
    // A design that does not stabilise is refused before anything is measured or written.
    polebench::lqr::design_stabilising(&Params::default(), &weights)?;
    let p = Params::default();
    let t0 = Instant::now();
    let report = baseline::run(&p, &cfg);
    let wall = t0.elapsed().as_secs_f64();
    polebench::io::write_json(&path, &report)?;
    if args.json {
        println!("{}", serde_json::to_string(&report).map_err(|e| CliError::Failed(e.to_string()))?);
    } else {
        print!("{}", markdown::render(&report.doc(&p, false)));
        println!("\nwrote {}", path.display());
        println!(
            "wall time {wall:.2} s (release, {} rayon threads; load average {})",
            rayon::current_num_threads(),
            loadavg(polebench::clock::load_average())
        );
    }
    if !report.converged {
        return Err(CliError::Failed(format!(
            "the Riccati recursion did not converge in {} sweeps (last relative change {:.3e})",
            report.sweeps, report.last_rel_change
        )));
    }
    Ok(())
}
