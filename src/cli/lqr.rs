//! `polebench lqr [--q a,b,c,d] [--r v] [--json] [--out DIR]`: design the LQR baseline, measure
//! it (return, basin, widened sweeps, and for the study's weighting the Q and R tables), print
//! the tables or the JSON, and write the report atomically to `DIR/lqr_baseline.json` (another
//! weighting goes to its own `DIR/lqr_q…_r….json`, so it never replaces the baseline).

use super::{CliError, CliResult};
use polebench::basin::GridScan;
use polebench::lqr::baseline::{self, AxisBasin, Baseline, BaselineConfig, ControllerBasin, OtherPlant};
use polebench::lqr::{linearise, riccati, Weights};
use polebench::plant::Params;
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
    /// Directory the report is written to.
    #[arg(long, default_value = "runs")]
    out: PathBuf,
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
            args.fine_spacing
        )));
    }
    let cfg = BaselineConfig {
        weights,
        sensitivity: is_study,
        fine_spacing: args.fine_spacing,
        ..BaselineConfig::study()
    };
    let p = Params::default();
    let t0 = Instant::now();
    let report = baseline::run(&p, &cfg);
    let wall = t0.elapsed().as_secs_f64();
    let name = if is_study {
        "lqr_baseline.json".to_string()
    } else {
        format!("lqr_q{}_{}_{}_{}_r{}.json", q[0], q[1], q[2], q[3], r)
    };
    let path = args.out.join(name);
    polebench::io::write_json(&path, &report)?;
    if args.json {
        println!("{}", serde_json::to_string(&report).map_err(|e| CliError::Failed(e.to_string()))?);
    } else {
        print!("{}", render(&p, &cfg, &report));
        println!("\nwrote {}", path.display());
        println!(
            "wall time {wall:.2} s (release, {} rayon threads; load average {})",
            rayon::current_num_threads(),
            loadavg()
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

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unavailable".into())
}

fn opt(v: Option<f64>, prec: usize) -> String {
    v.map_or("none".into(), |x| format!("{x:.prec$}"))
}

fn vec4(v: &[f64; 4]) -> String {
    format!("[{}]", v.iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(", "))
}

fn grid(g: &GridScan) -> String {
    format!(
        "Δ={:.0e} on [{:.6}, {:.6}]: smallest failing {}, largest surviving {}, {} flips{}",
        g.spacing,
        g.from,
        g.to,
        opt(g.smallest_failing, 6),
        opt(g.largest_surviving, 6),
        g.flips,
        g.flip_range.map_or(String::new(), |(a, b)| format!(" between {a:.6} and {b:.6}"))
    )
}

fn axis_lines(out: &mut String, name: &str, a: &AxisBasin) {
    let b = &a.bisection;
    *out += &format!(
        "  {name:<12} bisection on [{}, {}], {} iterations: {}\n",
        b.bracket.0,
        b.bracket.1,
        b.iterations,
        opt(b.critical, 6)
    );
    *out += &format!("  {:<12} coarse grid {}\n", "", grid(&a.coarse));
    *out += &format!("  {:<12} fine grid   {}\n", "", grid(&a.fine));
}

fn controller_lines(out: &mut String, c: &ControllerBasin) {
    *out += &format!("{} on the {} plant\n", c.controller, c.integrator);
    axis_lines(out, "θ̇₀ (rad/s)", &c.theta_dot);
    axis_lines(out, "ẋ₀ (m/s)", &c.x_dot);
    *out += &format!(
        "  {:<12} bisection on [0, 4], 60 iterations: {} (termination limit {:.6}, difference {})\n",
        "θ₀ (rad)",
        opt(c.theta.bisection.critical, 6),
        c.theta.theta_threshold,
        c.theta.minus_threshold.map_or("none".into(), |d| format!("{d:.1e}"))
    );
}

fn other_lines(out: &mut String, o: &OtherPlant) {
    *out += &format!(
        "{} on the {} plant (bisection [0, 4] × 60): θ̇₀ {}  ẋ₀ {}  θ₀ {}\n",
        o.controller,
        o.integrator,
        opt(o.theta_dot.critical, 4),
        opt(o.x_dot.critical, 4),
        opt(o.theta.critical, 4)
    );
}

fn render(p: &Params, cfg: &BaselineConfig, b: &Baseline) -> String {
    let w = &b.weights;
    let mut out = format!(
        "LQR, Q = diag({}, {}, {}, {}), R = {}; linearised about upright with M = total mass {}, \
         D = l(4/3 − m/M) = {:.7}; Ad = I + τAc, Bd = τBc (τ = {})\n",
        w.q[0],
        w.q[1],
        w.q[2],
        w.q[3],
        w.r,
        p.total_mass,
        linearise::effective_length(p),
        p.tau
    );
    out += &format!(
        "Riccati recursion (P₀ = Q, symmetrised each sweep, stop at max|ΔP|/max|P| < {:.0e}): {} sweeps, {}, last relative change {:.3e}\n",
        riccati::DEFAULT_TOL,
        b.sweeps,
        if b.converged { "converged" } else { "NOT CONVERGED" },
        b.last_rel_change
    );
    out += &format!(
        "  predicted from the contraction ρ² = {:.5} per sweep: {}\n",
        b.rho * b.rho,
        b.predicted_sweeps.map_or("no contraction (ρ ≥ 1)".into(), |s| format!("{s:.0} sweeps"))
    );
    out += &format!("K = {}\n", vec4(&b.k));
    out += "P =\n";
    for row in &b.p {
        out += &format!("  {}\n", row.iter().map(|x| format!("{x:>14.6}")).collect::<String>());
    }
    out += &format!(
        "closed-loop eigenvalues: {}\n",
        b.eigenvalues.iter().map(|[re, im]| format!("{re:.6}{im:+.6}i")).collect::<Vec<_>>().join(", ")
    );
    out += &format!("ρ(Ad − Bd·K) = {:.6}\n", b.rho);
    let c = &b.cross_check;
    out += &format!(
        "cross-check, {} ({} iterations, {}): max|ΔP|/max|P| = {:.2e}, max|ΔK|/max|K| = {:.2e}\n",
        c.method,
        c.iterations,
        if c.converged { "converged" } else { "not converged" },
        c.p_rel_diff,
        c.k_rel_diff
    );
    out += &format!(
        "return, bang-bang on the explicit plant, {} episodes from U(−0.05, 0.05)⁴ (seed {}): mean {:.1}, min {}, max {}, {} failures\n\n",
        b.ret.episodes, cfg.seed, b.ret.mean, b.ret.min, b.ret.max, b.ret.failures
    );
    out += "Basin, perturbing one component from the exact origin; survive = no termination in 500 steps\n";
    controller_lines(&mut out, &b.basin.bang_bang);
    controller_lines(&mut out, &b.basin.clipped);
    other_lines(&mut out, &b.basin.bang_bang_semi_implicit);
    other_lines(&mut out, &b.basin.clipped_semi_implicit);
    out += &format!(
        "\nWidened sweep, bang-bang, 200 episodes (x, θ from U(−0.05, 0.05), ẋ, θ̇ from U(−w, w), seed {}):\n",
        cfg.seed
    );
    out += "  w     failures\n";
    for s in &b.widened {
        out += &format!("  {:<5} {}/{}\n", s.w, s.failures, s.episodes);
    }
    if let Some(rows) = &b.q_table {
        out += &format!(
            "\nQ sensitivity (R = 1, bang-bang, explicit plant; return and |x| over the {} nominal episodes)\n",
            cfg.sensitivity_episodes
        );
        out += &format!(
            "  {:<32} {:>7} {:>8} {:>8} {:>15} {:>10} {:>16}\n",
            "Q", "sweeps", "ρ", "return", "critical θ̇₀", "max |x|", "median max |x|"
        );
        for r in rows {
            out += &format!(
                "  {:<32} {:>7} {:>8.4} {:>8.1} {:>15} {:>10.3} {:>16.3}{}\n",
                r.name,
                r.sweeps,
                r.rho,
                r.ret.mean,
                opt(r.critical_theta_dot, 2),
                r.max_abs_x,
                r.ret.median_max_abs_x,
                if r.converged { "" } else { "  (recursion did not converge)" }
            );
        }
    }
    if let Some(s) = &b.r_sweep {
        out += &format!(
            "\nR sensitivity (Q = I4, bang-bang, explicit plant, return over {} nominal episodes)\n",
            cfg.sensitivity_episodes
        );
        out += &format!(
            "  {:<7} {:<46} {:>7} {:>8} {:>8} {:>16}\n",
            "R", "K", "sweeps", "ρ", "return", "angle from R₀"
        );
        for r in &s.rows {
            out += &format!(
                "  {:<7} {:<46} {:>7} {:>8.4} {:>8.1} {:>16.4}\n",
                r.r,
                vec4(&r.k),
                r.sweeps,
                r.rho,
                r.ret.mean,
                r.angle_from_first
            );
        }
        out += &format!(
            "  normalised gain direction K/|K| from R = {} to R = {}: max entry change {:.4}, angle {:.4} rad (largest pairwise {:.4}); mean return spread {:.1}\n",
            s.rows.first().map_or(0.0, |r| r.r),
            s.rows.last().map_or(0.0, |r| r.r),
            s.rotation,
            s.rotation_angle,
            s.max_pairwise_angle,
            s.return_spread
        );
    }
    out
}
