//! `limit.md` and what `polebench limit` prints: plain Markdown, laid out by [`render`] alone so
//! that the whole printout can move onto the document model in one piece.

use super::axis::AxisLimit;
use super::{LimitReport, MpcCost, RoaLimit, TrackSummary};
use std::fmt::Write;

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".into(), |v| format!("{v:.digits$}"))
}

fn pct_range(lo: Option<f64>, hi: Option<f64>) -> String {
    match (lo, hi) {
        (Some(a), Some(b)) => format!("{:.2}–{:.2} %", 100.0 * a, 100.0 * b),
        _ => "—".into(),
    }
}

fn axes(out: &mut String, axes: &[AxisLimit]) {
    let _ = writeln!(out, "## Along each axis, from the exact origin\n");
    let _ = writeln!(out, "| axis | lower (witness) | upper (refutation) | gap | controller | critical | fraction of the limit |");
    let _ = writeln!(out, "|---|---:|---:|---:|---|---:|---:|");
    for a in axes {
        for (i, c) in a.controllers.iter().enumerate() {
            let (name, lo, hi, gap) = if i == 0 {
                (
                    a.axis.as_str(),
                    format!("{:.9}", a.lower),
                    format!("{:.9}", a.upper),
                    format!("{:.2e}", a.gap),
                )
            } else {
                ("", String::new(), String::new(), String::new())
            };
            let _ = writeln!(
                out,
                "| {name} | {lo} | {hi} | {gap} | {} | {} | {} |",
                c.label,
                opt(c.critical, 6),
                pct_range(c.fraction_low, c.fraction_high)
            );
        }
    }
    let _ = writeln!(out);
    for a in axes {
        let w = &a.witness;
        let r = &a.refutation;
        let s = &r.search;
        let _ = writeln!(out, "### {}\n", a.axis);
        let _ = writeln!(
            out,
            "- **lower {:.9}**: {} survives 500 steps on replay (max |x| {:.4} m, max |θ| {:.4} rad); `{}`.",
            w.value, w.found_by, w.max_abs_x, w.max_abs_theta, w.file
        );
        let _ = writeln!(
            out,
            "- **upper {:.9}**: {}. Every sequence has terminated by step {}; {} states explored, \
             branches closed: {} terminated, {} by the pole bound, {} by the track bound; {} \
             duplicates merged. {}",
            r.value,
            r.method,
            s.horizon,
            s.states_explored,
            s.terminated,
            s.pole_pruned,
            s.track_pruned,
            s.duplicates_merged,
            if s.covers_larger {
                "Every closure carries over to larger values, so all of them are refuted too."
            } else {
                ""
            }
        );
        if let Some(b) = &r.brute_force {
            let _ = writeln!(
                out,
                "- cross-check without any bound: all {} sequences of {} steps replayed, {} survive.",
                b.sequences, b.steps, b.survivors
            );
        }
        let _ = writeln!(out, "- wall time {:.1} s.\n", a.wall_s);
    }
}

fn roa(out: &mut String, r: &RoaLimit) {
    let n = r.xs.len();
    let _ = writeln!(out, "## Achievable region of attraction\n");
    let _ = writeln!(
        out,
        "Grid {n}×{n} over θ̇₀, ẋ₀ ∈ [{}, {}] (compare's points): {} survivable by witness \
         (LQR {}, MPC {}, beam {}), {} refuted, {} undecided. Achievable area {:.2}–{:.2} (rad/s)·(m/s); \
         LQR's {} points are {} of it. Wall time {:.1} s.\n",
        r.xs[0],
        r.xs[n - 1],
        r.witnessed,
        r.decided_by.lqr,
        r.decided_by.mpc,
        r.decided_by.beam,
        r.refuted,
        r.undecided,
        r.area_low,
        r.area_high,
        r.lqr_points,
        pct_range(r.lqr_fraction_low, r.lqr_fraction_high),
        r.wall_s
    );
    let _ = writeln!(
        out,
        "Rows ẋ₀ from {} (top) to {}, columns θ̇₀ left to right; W witness, R refuted, ? undecided:\n",
        r.ys[n - 1],
        r.ys[0]
    );
    let _ = writeln!(out, "```");
    for row in r.rows.iter().rev() {
        let _ = writeln!(out, "{row}");
    }
    let _ = writeln!(out, "```\n");
}

fn cost(out: &mut String, c: &MpcCost) {
    let _ = writeln!(out, "## Cost per control step (wall clock, shared machine)\n");
    let _ = writeln!(out, "| controller | µs per step | MPC is … × slower |");
    let _ = writeln!(out, "|---|---:|---:|");
    let _ = writeln!(out, "| MPC, horizon {} | {:.2} | |", c.horizon, c.mpc_us);
    let _ = writeln!(out, "| LQR bang-bang | {:.4} | {:.0} |", c.lqr_us, c.mpc_over_lqr);
    let _ = writeln!(out, "| PPO network (64×64, greedy) | {:.3} | {:.1} |", c.policy_us, c.mpc_over_policy);
    let _ = writeln!(out, "\nOver the {} states of one LQR episode.\n", c.states);
}

fn track(out: &mut String, t: &TrackSummary) {
    let _ = writeln!(
        out,
        "Track bound: {}×{} cells over |θ| ≤ 12°, |θ̇| ≤ {:.2} rad/s ({} of {} wholly pole-doomed), built in {:.1} s.\n",
        t.theta_cells, t.rate_cells, t.rate_bound, t.dead_cells, t.cells, t.build_s
    );
}

/// The whole report as Markdown.
pub fn render(r: &LimitReport) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# The physical limit\n");
    let _ = writeln!(
        out,
        "{}. *lower*: an action sequence replayed on the exact plant; *upper*: every sequence \
         terminates (exhaustive search; branches close only on the termination test or a sound \
         bound).\n",
        r.plant
    );
    if !r.axes.is_empty() {
        axes(&mut out, &r.axes);
    }
    if let Some(t) = &r.track {
        track(&mut out, t);
    }
    if let Some(g) = &r.roa {
        roa(&mut out, g);
    }
    if let Some(c) = &r.mpc_cost {
        cost(&mut out, c);
    }
    let load =
        |l: Option<[f64; 3]>| l.map_or("unknown".into(), |l| format!("{:.2} {:.2} {:.2}", l[0], l[1], l[2]));
    let _ = writeln!(
        out,
        "Wall time {:.1} s on {} threads; load average {} at the start, {} at the end (the machine is shared: \
         times are indicative).",
        r.timing.wall_s,
        r.timing.threads,
        load(r.timing.loadavg_start),
        load(r.timing.loadavg_end)
    );
    out
}
