//! The LQR baseline as a document: the design (weights, K, P, ρ, eigenvalues, the recursion
//! against doubling), nominal return, the basin of both laws on both plants with the grid scans
//! that show its ragged edge, the widened sweep, and the Q and R tables. `polebench lqr` prints
//! it; the report's LQR section is the same document.

use super::{AxisBasin, Baseline, ControllerBasin, OtherPlant};
use crate::basin::{Bisection, GridScan};
use polebench_control::lqr::{linearise, riccati};
use polebench_doc::figures::lines::{Lines, Series};
use polebench_doc::fmt::{fixed, num};
use polebench_doc::{Doc, Figure, Table};
use polebench_plants::cartpole::Params;

fn vec4(v: &[f64; 4], digits: usize) -> String {
    format!("[{}]", v.iter().map(|x| format!("{x:.digits$}")).collect::<Vec<_>>().join(", "))
}

fn opt(v: Option<f64>) -> String {
    fixed(v, 6)
}

impl Baseline {
    /// The whole report; `p` is the plant it was designed on (the linearisation's constants are
    /// printed from it), `widened_figure` draws the LQR-only widened chart (the report leaves it
    /// to the comparison once there is one).
    pub fn doc(&self, p: &Params, widened_figure: bool) -> Doc {
        let mut d = Doc::new();
        d.heading(1, "LQR baseline");
        let w = &self.weights;
        d.para(format!(
            "Q = diag({}, {}, {}, {}), R = {}; linearised about upright with M = total mass {}, D = l(4/3 − m/M) = {:.7}; \
             Ad = I + τAc, Bd = τBc (τ = {}).",
            w.q[0], w.q[1], w.q[2], w.q[3], w.r, p.total_mass, linearise::effective_length(p), p.tau
        ));
        d.table(self.design_table());
        let mut pt = Table::new(["P", "x", "ẋ", "θ", "θ̇"]);
        for (name, row) in ["x", "ẋ", "θ", "θ̇"].iter().zip(&self.p) {
            pt.row(std::iter::once(format!("**{name}**")).chain(row.iter().map(|x| format!("{x:.6}"))));
        }
        d.table(pt);
        self.basin_part(&mut d);
        self.widened_part(&mut d, widened_figure);
        self.q_part(&mut d);
        self.r_part(&mut d);
        d
    }

    fn design_table(&self) -> Table {
        let eig = self.eigenvalues.iter().map(|[re, im]| format!("{re:.6}{im:+.6}i")).collect::<Vec<_>>();
        let c = &self.cross_check;
        let r = &self.ret;
        let seed = self.widened.first().map_or("—".into(), |w| w.seed.to_string());
        let mut t = Table::new(["", "value"]);
        t.row([
            "weights Q (diagonal), R".into(),
            format!("diag({}), R = {}", self.weights.q.map(num).join(", "), num(self.weights.r)),
        ]);
        t.row(["gain K (u = −Kx, x = [x, ẋ, θ, θ̇])".into(), vec4(&self.k, 6)]);
        t.row(["closed-loop spectral radius ρ(Ad − Bd K)".to_string(), format!("{:.6}", self.rho)]);
        t.row(["closed-loop eigenvalues".to_string(), eig.join(", ")]);
        if let Some(o) = &self.open_loop {
            t.row(["open loop: free cart-pole divergence rate".to_string(), o.describe()]);
        }
        t.row([
            "Riccati recursion".to_string(),
            format!(
                "P₀ = Q, symmetrised each sweep, stop at max|ΔP|/max|P| < {:.0e}: {} sweeps, {}, last relative change {:.3e}; \
                 predicted from the contraction ρ² = {:.5} per sweep: {}",
                riccati::DEFAULT_TOL,
                self.sweeps,
                if self.converged { "converged" } else { "NOT CONVERGED" },
                self.last_rel_change,
                self.rho * self.rho,
                self.predicted_sweeps.map_or("no contraction (ρ ≥ 1)".into(), |s| format!("{s:.0} sweeps"))
            ),
        ]);
        t.row([
            "cross-check".to_string(),
            format!(
                "{} ({} iterations, {}): max|ΔP|/max|P| = {:.2e}, max|ΔK|/max|K| = {:.2e}",
                c.method,
                c.iterations,
                if c.converged { "converged" } else { "not converged" },
                c.p_rel_diff,
                c.k_rel_diff
            ),
        ]);
        t.row([
            "return, bang-bang, explicit plant".to_string(),
            format!(
                "{} episodes from U(−0.05, 0.05)⁴ (seed {seed}): mean {:.1}, min {}, max {}, {} failures; max |x| {:.3} m \
                 (median of per-episode max {:.3} m)",
                r.episodes, r.mean, r.min, r.max, r.failures, r.max_abs_x, r.median_max_abs_x
            ),
        ]);
        t
    }

    fn basin_part(&self, d: &mut Doc) {
        let b = &self.basin;
        d.heading(2, "Basin: critical disturbance from the exact origin");
        d.para(
            "One component perturbed from the exact origin; survive = no termination in 500 steps. Bisection on [0, 4], \
             60 halvings. The survive set is not monotone near the edge: the fine grid counts how often the outcome \
             flips, so a single critical value is only meaningful with its bracket.",
        );
        let mut t = Table::new([
            "controller",
            "θ̇₀ (rad/s)",
            "θ̇₀ fine grid",
            "ẋ₀ (m/s)",
            "ẋ₀ fine grid",
            "θ₀ (rad)",
            "θ₀ − limit",
        ]);
        for c in [&b.bang_bang, &b.clipped] {
            t.row(controller_row(c));
        }
        for o in [&b.bang_bang_semi_implicit, &b.clipped_semi_implicit] {
            t.row(other_row(o));
        }
        d.table(t);
        let mut g = Table::new([
            "controller",
            "axis",
            "grid",
            "on",
            "spacing",
            "smallest failing",
            "largest surviving",
            "flips",
            "flips between",
        ]);
        for c in [&b.bang_bang, &b.clipped] {
            for (axis, a) in [("θ̇₀ (rad/s)", &c.theta_dot), ("ẋ₀ (m/s)", &c.x_dot)] {
                for (which, s) in [("coarse", &a.coarse), ("fine", &a.fine)] {
                    g.row(grid_row(&c.controller, axis, which, s));
                }
            }
        }
        d.table(g);
    }

    fn widened_part(&self, d: &mut Doc, figure: bool) {
        if self.widened.is_empty() {
            return;
        }
        let seed = self.widened[0].seed;
        d.heading(2, "Widened initial velocities");
        d.para(format!(
            "Bang-bang, x and θ from U(−0.05, 0.05), ẋ and θ̇ from U(−w, w) (seed {seed}): the same initial states at \
             every width, failures out of the episodes."
        ));
        let mut t = Table::new(["half-width w", "failures", "episodes"]);
        for s in &self.widened {
            t.row([num(s.w), s.failures.to_string(), s.episodes.to_string()]);
        }
        d.table(t);
        if figure {
            let points = self.widened.iter().map(|s| (s.w, s.failures as f64)).collect();
            let series = vec![Series { name: "LQR bang-bang".into(), points }];
            d.figure(Figure::new(
                "lqr-widened",
                "LQR bang-bang only (no comparison yet): failures out of the same widened initial states at each width.",
                Lines::failures_vs_width(series, Some(self.widened[0].episodes)),
            ));
        }
    }

    fn q_part(&self, d: &mut Doc) {
        let Some(rows) = &self.q_table else { return };
        let eps = rows.first().map_or(0, |r| r.ret.episodes);
        d.heading(2, "Q sensitivity (R = 1)");
        d.para(format!("Bang-bang on the explicit plant; return and |x| over {eps} nominal episodes."));
        let head = [
            "Q",
            "K",
            "sweeps",
            "ρ",
            "mean return",
            "critical θ̇₀ (rad/s)",
            "max |x| (m)",
            "median max |x| (m)",
            "converged",
        ];
        let mut t = Table::new(head);
        for r in rows {
            t.row([
                r.name.clone(),
                vec4(&r.k, 5),
                r.sweeps.to_string(),
                format!("{:.4}", r.rho),
                format!("{:.1}", r.ret.mean),
                fixed(r.critical_theta_dot, 2),
                format!("{:.3}", r.max_abs_x),
                format!("{:.3}", r.ret.median_max_abs_x),
                if r.converged { "yes" } else { "no (recursion did not converge)" }.into(),
            ]);
        }
        d.table(t);
    }

    fn r_part(&self, d: &mut Doc) {
        let Some(s) = &self.r_sweep else { return };
        let eps = s.rows.first().map_or(0, |r| r.ret.episodes);
        d.heading(2, format!("R sensitivity (Q = diag({}))", s.q.map(num).join(", ")));
        d.para(format!("Bang-bang on the explicit plant, return over {eps} nominal episodes."));
        let mut t = Table::new([
            "R",
            "K",
            "K / |K|",
            "angle from first (rad)",
            "sweeps",
            "ρ",
            "mean return",
            "max |x| (m)",
        ]);
        for r in &s.rows {
            t.row([
                num(r.r),
                vec4(&r.k, 6),
                vec4(&r.direction, 4),
                format!("{:.4}", r.angle_from_first),
                r.sweeps.to_string(),
                format!("{:.4}", r.rho),
                format!("{:.1}", r.ret.mean),
                format!("{:.3}", r.ret.max_abs_x),
            ]);
        }
        d.table(t);
        d.para(format!(
            "Normalised gain direction K/|K| from R = {} to R = {}: max entry change {:.4}, angle {:.4} rad = {:.3}° \
             (largest pairwise {:.4} rad); spread of bang-bang mean return over the sweep {:.1}.",
            s.rows.first().map_or(0.0, |r| r.r),
            s.rows.last().map_or(0.0, |r| r.r),
            s.rotation,
            s.rotation_angle,
            s.rotation_angle.to_degrees(),
            s.max_pairwise_angle,
            s.return_spread
        ));
    }
}

fn fine(a: &AxisBasin) -> String {
    let g = &a.fine;
    let range =
        g.flip_range.map_or("no flips".into(), |(lo, hi)| format!("{} flips in [{lo:.6}, {hi:.6}]", g.flips));
    format!("smallest failing {}, {range} (spacing {:.0e})", opt(g.smallest_failing), g.spacing)
}

fn crit(b: &Bisection) -> String {
    opt(b.critical)
}

fn controller_row(c: &ControllerBasin) -> Vec<String> {
    vec![
        format!("{} on the {} plant", c.controller, c.integrator),
        crit(&c.theta_dot.bisection),
        fine(&c.theta_dot),
        crit(&c.x_dot.bisection),
        fine(&c.x_dot),
        crit(&c.theta.bisection),
        c.theta
            .minus_threshold
            .map_or("—".into(), |v| format!("{v:.1e} (limit {:.6})", c.theta.theta_threshold)),
    ]
}

fn other_row(o: &OtherPlant) -> Vec<String> {
    let only = "bisection only".to_string();
    vec![
        format!("{} on the {} plant", o.controller, o.integrator),
        crit(&o.theta_dot),
        only.clone(),
        crit(&o.x_dot),
        only,
        crit(&o.theta),
        "—".into(),
    ]
}

fn grid_row(controller: &str, axis: &str, which: &str, g: &GridScan) -> Vec<String> {
    vec![
        controller.to_string(),
        axis.to_string(),
        which.to_string(),
        format!("[{:.6}, {:.6}]", g.from, g.to),
        format!("{:.0e}", g.spacing),
        opt(g.smallest_failing),
        opt(g.largest_surviving),
        g.flips.to_string(),
        g.flip_range.map_or("—".into(), |(a, b)| format!("{a:.6} and {b:.6}")),
    ]
}

#[cfg(test)]
mod tests {
    use super::super::{run, BaselineConfig};
    use polebench_doc::{html, markdown};
    use polebench_plants::cartpole::Params;

    #[test]
    fn every_figure_of_the_baseline_is_in_the_document() {
        let p = Params::default();
        let cfg = BaselineConfig {
            episodes: 10,
            coarse_points: 41,
            fine_spacing: 0.01,
            sensitivity_episodes: 5,
            ..BaselineConfig::study()
        };
        let b = run(&p, &cfg);
        let md = markdown::render(&b.doc(&p, true));
        assert!(md.contains(&format!("{:.6}", b.k[2])) && md.contains(&format!("{:.6}", b.rho)), "{md}");
        assert!(md.contains("structured doubling") && md.contains("0.6212121"));
        let crit = b.basin.bang_bang.theta_dot.bisection.critical.unwrap();
        assert!(md.contains(&format!("{crit:.6}")));
        let doc = b.doc(&p, true);
        let rows: Vec<usize> = doc.tables().map(|t| t.rows.len()).collect();
        // design (with the open loop), P, basin (2 laws × 2 plants), grid scans (2 laws × 2 axes ×
        // 2 grids), widened, Q, R
        assert_eq!(rows, [8, 4, 4, 8, 5, 4, 5]);
        assert!(md.contains("| open loop: free cart-pole divergence rate | √(g/D) = 3.971852"), "{md}");
        assert!(
            md.contains("## Q sensitivity") && md.contains("pole only") && md.contains("## R sensitivity")
        );
        let h = html::render(&b.doc(&p, true));
        assert!(h.contains("data-figure=\"lqr-widened\""));
        assert!(!html::render(&b.doc(&p, false)).contains("data-figure"));
    }
}
