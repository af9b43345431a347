//! The comparison as a document: what `polebench compare` prints, `compare.md` holds and the
//! report's "LQR against PPO" section shows. Nominal return and the critical disturbances with
//! their grid check, the widened sweep with its chart, the per-seed spread against LQR, the
//! three-controller demo, the regions of attraction (LQR and the worst, median-area and best
//! seed as maps, every seed's area in a table), the stochastic against the greedy basin, and
//! every policy's figures. Every number is read from the [`CompareReport`].

use super::{AxisRow, CompareReport, Map, Pick};
use polebench_doc::figures::lines::{Lines, Series};
use polebench_doc::figures::spread::{Column, Spread};
use polebench_doc::fmt::{fixed, loadavg};
use polebench_doc::{Doc, Figure, Table};

fn pick(p: &Pick, digits: usize) -> String {
    format!("{:.digits$} ({})", p.value, p.label)
}

fn axis_row(name: &str, unit: &str, r: &AxisRow) -> Vec<String> {
    vec![
        format!("critical {name}"),
        format!("{} {unit}", fixed(r.lqr.critical, 3)),
        format!("{:.3} {unit}", r.ppo_median),
        pick(&r.ppo_best, 3),
        pick(&r.ppo_worst, 3),
        fixed(r.median_ratio_to_lqr, 2),
        format!("{} / {:.3}", fixed(r.lqr.smallest_failing, 2), r.grid_ppo_median),
    ]
}

/// A map as text: `#` survives, `.` falls; top row is the largest ẋ₀.
pub fn ascii_map(m: &Map) -> String {
    m.survive.iter().rev().map(|r| r.replace('1', "#").replace('0', ".") + "\n").collect()
}

/// How the comparison's text names its policies, by what they are: polebench's own PPO
/// checkpoints ("PPO seed"), or imported files and mixtures ("policy"), so that a zoo or an
/// ONNX file is not called a PPO seed.
pub struct Words {
    /// Heading: "PPO" or "trained policies".
    pub title: &'static str,
    /// Before "median"/"best"/"worst": "PPO" or "policy".
    pub group: &'static str,
    /// One of them in a sentence: "PPO seed" or "policy".
    pub member: &'static str,
    /// Several in a sentence: "PPO seeds" or "policies".
    pub members: &'static str,
    /// After a count or "best": "seeds"/"seed" or "policies"/"policy".
    pub short: &'static str,
    pub short_one: &'static str,
}

impl CompareReport {
    /// [`Words`] for this comparison's policies (a file written before `policies` existed holds
    /// checkpoints only).
    pub fn words(&self) -> Words {
        let all_ppo = self.policies.values().all(|f| f.input.as_ref().is_none_or(|i| i.format != "onnx"));
        if all_ppo {
            Words {
                title: "PPO",
                group: "PPO",
                member: "PPO seed",
                members: "PPO seeds",
                short: "seeds",
                short_one: "seed",
            }
        } else {
            Words {
                title: "trained policies",
                group: "policy",
                member: "policy",
                members: "policies",
                short: "policies",
                short_one: "policy",
            }
        }
    }

    /// The whole comparison.
    pub fn doc(&self) -> Doc {
        let mut d = Doc::new();
        let w = self.words();
        d.heading(1, format!("LQR against {} on the basin of attraction", w.title));
        d.para(format!(
            "{} against {} policies, greedy actions, {} plant, CartPole-v1's termination test, 500 steps.",
            self.controllers[0],
            self.nominal.ppo.len(),
            self.integrator
        ));
        self.inputs_part(&mut d);
        d.heading(2, "The answer");
        d.table(self.answer());
        if let Some(l) = &self.limit {
            d.para(l.note());
        }
        self.critical_part(&mut d);
        self.widened_part(&mut d);
        self.demo_part(&mut d);
        self.roa_part(&mut d);
        self.stochastic_part(&mut d);
        self.per_policy_part(&mut d);
        if let Some(p) = &self.profile {
            p.doc_part(&mut d, &w);
        }
        let t = &self.timing;
        d.para(format!(
            "Wall time {:.2} s (nominal {:.2}, critical {:.2}, widened {:.2}, ROA {:.2}, stochastic {:.2}, profile {:.2}) on {} threads, load average {}.",
            t.wall_s,
            t.phases.nominal_s,
            t.phases.critical_s,
            t.phases.widened_s,
            t.phases.roa_s,
            t.phases.stochastic_s,
            t.phases.profile_s,
            t.threads,
            loadavg(t.loadavg)
        ));
        d
    }

    fn critical_part(&self, d: &mut Doc) {
        let (o, nm, w) = (&self.options, &self.nominal, self.words());
        d.heading(2, "Nominal return and critical disturbance");
        d.para(format!(
            "Nominal return: mean over {} episodes from CartPole-v1's reset distribution. Critical disturbance: bisection \
             from the exact origin on [0, 4], 60 halvings; grid = smallest failing value on a grid of spacing {} from 0 \
             to the bisection's failing end (LQR / {} median).",
            o.nominal_episodes, o.grid_spacing, w.group
        ));
        let mut t = Table::new([
            "",
            "LQR",
            &format!("{} median", w.group),
            &format!("{} best", w.group),
            &format!("{} worst", w.group),
            "median / LQR",
            "grid smallest failing",
        ]);
        t.row([
            format!("nominal return, {} episodes", o.nominal_episodes),
            format!("{:.1} ({} failures)", nm.lqr.mean, nm.lqr.failures),
            format!("{:.1}", nm.ppo_median),
            pick(&nm.ppo_best, 1),
            pick(&nm.ppo_worst, 1),
            format!("{:.3}", nm.ppo_median / nm.lqr.mean),
            String::new(),
        ]);
        t.row(axis_row("θ̇₀", "rad/s", &self.critical.theta_dot));
        t.row(axis_row("ẋ₀", "m/s", &self.critical.x_dot));
        if let Some(l) = &self.limit {
            l.critical_column(&mut t);
        }
        d.table(t);
        let col = |name: &str, a: &AxisRow| Column {
            name: name.into(),
            reference: a.lqr.critical.unwrap_or(f64::NAN),
            values: a.ppo.iter().filter_map(|p| p.critical).collect(),
        };
        let cols = vec![
            col("critical θ̇₀ (rad/s)", &self.critical.theta_dot),
            col("critical ẋ₀ (m/s)", &self.critical.x_dot),
        ];
        let below = |c: &Column| c.values.iter().filter(|v| **v < c.reference).count();
        let counts: Vec<String> = cols
            .iter()
            .map(|c| format!("{}: {} of {} {} below LQR", c.name, below(c), c.values.len(), w.short))
            .collect();
        d.figure(Figure::new(
            "compare-spread",
            format!("One dot per {} (bisection); dashed line: LQR's value. {}.", w.member, counts.join("; ")),
            Spread {
                title: "Critical disturbance per seed".into(),
                y_desc: "critical value".into(),
                reference: "LQR".into(),
                cols,
            },
        ));
    }

    fn widened_part(&self, d: &mut Doc) {
        let (o, w) = (&self.options, self.words());
        let (med, best, worst) =
            (format!("{} median", w.group), format!("{} best", w.group), format!("{} worst", w.group));
        d.heading(2, format!("Failures out of {} episodes, initial velocities widened", o.widened_episodes));
        d.para(format!(
            "The same {} initial states for every controller at each width (velocities from U(−w, w), positions from \
             U(−0.05, 0.05), seed {}; their FNV-1a hash shown).",
            o.widened_episodes, o.state_seed
        ));
        let mut t = Table::new(["velocities", "LQR", &med, &best, &worst, "states (FNV-1a)"]);
        for w in &self.widened {
            t.row([
                format!("U(−{0:.1}, {0:.1})", w.width),
                w.lqr.to_string(),
                w.ppo_median.to_string(),
                pick(&w.ppo_best, 0),
                pick(&w.ppo_worst, 0),
                format!("`{}`", w.states_fnv),
            ]);
        }
        d.table(t);
        let series = |name: &str, f: &dyn Fn(&super::WidenedRow) -> f64| Series {
            name: name.into(),
            points: self.widened.iter().map(|w| (w.width, f(w))).collect(),
        };
        let all = vec![
            series("LQR", &|w| w.lqr as f64),
            series(&med, &|w| w.ppo_median),
            series(&worst, &|w| w.ppo_worst.value),
        ];
        d.figure(Figure::new(
            "compare-widened",
            format!(
                "Failures against the half-width w: LQR, the median over the {}, and the worst {} at each width.",
                w.members, w.short_one
            ),
            Lines::failures_vs_width(all, self.widened.first().map(|w| w.episodes)),
        ));
    }

    fn demo_part(&self, d: &mut Doc) {
        d.heading(
            2,
            format!(
                "Same disturbance, three controllers: θ̇₀ = {} rad/s from the exact origin",
                self.demo.theta_dot0
            ),
        );
        let mut t = Table::new(["role", "controller", "outcome", "peak |θ|, % of limit"]);
        for r in &self.demo.rows {
            let outcome = match r.fell_at_s {
                None => format!("survives {} steps", r.steps),
                Some(s) => format!("falls at step {} ({s:.2} s)", r.steps),
            };
            let tone = if r.survived { polebench_doc::Tone::Pass } else { polebench_doc::Tone::Fail };
            t.rows.push(vec![
                r.role.clone().into(),
                r.label.clone().into(),
                polebench_doc::Cell::toned(outcome, tone),
                format!("{:.0} %", r.peak_pct_of_limit).into(),
            ]);
        }
        d.table(t);
    }

    fn roa_part(&self, d: &mut Doc) {
        let (roa, w) = (&self.roa, self.words());
        d.heading(2, "Region of attraction over (θ̇₀, ẋ₀)");
        let (first, last) = (roa.xs[0], roa.xs[roa.xs.len() - 1]);
        d.para(format!(
            "{}×{} grid on [{first:.1}, {last:.1}]² (spacing {:.3}) from the otherwise exact origin; a point survives when the \
             episode lasts 500 steps. Area in (rad/s)·(m/s) = surviving points × cell area ({:.3}); mirror = points whose \
             outcome differs at (−θ̇₀, −ẋ₀).",
            roa.xs.len(),
            roa.ys.len(),
            roa.xs[1] - roa.xs[0],
            roa.cell_area
        ));
        let maps = roa.picks().into_iter().zip(["lqr", "worst", "median", "best"]).map(|((role, m), id)| {
            let ratio = m.ratio_to_lqr.map(|r| format!(" (ratio to LQR {r:.3})")).unwrap_or_default();
            Figure::new(
                format!("compare-roa-{id}"),
                format!("{role}: {} surviving points, area {:.2}{ratio}. Green = survived 500 steps, grey = failed.", m.surviving_points, m.area),
                roa.grid(m, format!("{role}: {}", m.label)),
            )
        });
        d.figures(maps.collect());
        let mut t = Table::new(["controller", "surviving points", "area", "area / LQR", "mirror mismatches"]);
        for m in std::iter::once(&roa.lqr).chain(&roa.ppo) {
            t.row([
                m.label.clone(),
                m.surviving_points.to_string(),
                format!("{:.2}", m.area),
                fixed(m.ratio_to_lqr, 3),
                m.mirror_mismatch.to_string(),
            ]);
        }
        if let Some(l) = &self.limit {
            l.area_column(&mut t);
        }
        d.table(t);
        d.para(format!(
            "Area ratio {} / LQR: median {}, range [{}, {}].",
            w.group,
            fixed(roa.ratio_median, 3),
            fixed(roa.ratio_min, 3),
            fixed(roa.ratio_max, 3),
        ));
        d.text_map(format!("{} as text (θ̇₀ →, ẋ₀ ↑, `#` survives):", roa.lqr.label), ascii_map(&roa.lqr));
    }

    /// What each policy file was and how its outputs were read (when the files are known).
    fn inputs_part(&self, d: &mut Doc) {
        let known: Vec<_> =
            self.policies.iter().filter_map(|(l, f)| f.input.as_ref().map(|i| (l, i))).collect();
        if known.is_empty() {
            return;
        }
        d.heading(2, "Policies and how they were read");
        let mut t = Table::new(["policy", "file", "format", "output", "rule", "normalisation"]);
        for (label, i) in known {
            let file = format!("`{}`", i.file);
            t.row([label, &file, &i.format, &i.output, &i.rule, &i.normalisation].map(|s| s.to_string()));
        }
        d.table(t.grouped());
    }

    fn stochastic_part(&self, d: &mut Doc) {
        let st = &self.stochastic;
        d.heading(2, "Greedy against stochastic (sampling) policy");
        if st.ppo.is_empty() {
            d.para("No policy here samples: imported files are read greedily only.");
            return;
        }
        d.para(format!("{}.", st.definition));
        let head = [
            "policy",
            "θ̇₀ greedy",
            "θ̇₀ stochastic",
            "P(survive) at greedy θ̇₀",
            "ẋ₀ greedy",
            "ẋ₀ stochastic",
            "P(survive) at greedy ẋ₀",
        ];
        let mut t = Table::new(head);
        for p in &st.ppo {
            t.row([
                p.label.clone(),
                fixed(p.theta_dot.greedy, 3),
                fixed(p.theta_dot.stochastic, 3),
                fixed(p.theta_dot.p_survive_at_greedy_critical, 2),
                fixed(p.x_dot.greedy, 3),
                fixed(p.x_dot.stochastic, 3),
                fixed(p.x_dot.p_survive_at_greedy_critical, 2),
            ]);
        }
        t.row([
            "**median**".to_string(),
            format!("{:.3}", st.theta_dot_greedy_median),
            format!("{:.3}", st.theta_dot_median),
            String::new(),
            format!("{:.3}", st.x_dot_greedy_median),
            format!("{:.3}", st.x_dot_median),
            String::new(),
        ]);
        d.table(t);
    }

    fn per_policy_part(&self, d: &mut Doc) {
        d.heading(2, "Per policy");
        let widths = self.widened.iter().map(|w| w.width.to_string()).collect::<Vec<_>>().join(", ");
        let head = ["policy", "nominal", "θ̇₀ bisection", "θ̇₀ grid", "ẋ₀ bisection", "ẋ₀ grid", "ROA / LQR"];
        let mut t =
            Table::new(head.iter().map(|s| s.to_string()).chain([format!("widened failures ({widths})")]));
        for (i, nom) in self.nominal.ppo.iter().enumerate() {
            let (td, xd) = (&self.critical.theta_dot.ppo[i], &self.critical.x_dot.ppo[i]);
            t.row([
                nom.label.clone(),
                format!("{:.1}", nom.stats.mean),
                fixed(td.critical, 3),
                fixed(td.smallest_failing, 2),
                fixed(xd.critical, 3),
                fixed(xd.smallest_failing, 2),
                fixed(self.roa.ppo.get(i).and_then(|m| m.ratio_to_lqr), 3),
                self.widened.iter().map(|w| w.ppo[i].to_string()).collect::<Vec<_>>().join(" / "),
            ]);
        }
        if let Some(l) = &self.limit {
            l.per_policy_columns(&mut t);
        }
        d.table(t);
    }
}

impl CompareReport {
    /// The answer in one table: LQR against the median over the policies and the best one, on
    /// nominal return, critical θ̇₀ and ẋ₀, and region-of-attraction area.
    pub fn answer(&self) -> Table {
        let (nm, td, xd, roa) = (&self.nominal, &self.critical.theta_dot, &self.critical.x_dot, &self.roa);
        let (n, w) = (self.nominal.ppo.len(), self.words());
        let mut t = Table::new([
            "",
            "LQR (bang-bang)",
            &format!("{}, median of {n} {}", w.group, w.short),
            &format!("{}, best {}", w.group, w.short_one),
        ]);
        t.row([
            format!("nominal return ({} episodes)", self.options.nominal_episodes),
            format!("{:.1}", nm.lqr.mean),
            format!("{:.1}", nm.ppo_median),
            pick(&nm.ppo_best, 1),
        ]);
        t.row([
            "critical θ̇₀ (rad/s)".to_string(),
            fixed(td.lqr.critical, 3),
            format!("{:.3}", td.ppo_median),
            pick(&td.ppo_best, 3),
        ]);
        t.row([
            "critical ẋ₀ (m/s)".to_string(),
            fixed(xd.lqr.critical, 3),
            format!("{:.3}", xd.ppo_median),
            pick(&xd.ppo_best, 3),
        ]);
        let areas: Vec<f64> = roa.ppo.iter().map(|m| m.area).collect();
        let best =
            roa.picks().last().map(|(_, m)| format!("{:.2} ({})", m.area, m.label)).unwrap_or_default();
        t.row([
            "region-of-attraction area, (rad/s)·(m/s)".to_string(),
            format!("{:.2}", roa.lqr.area),
            format!("{:.2}", polebench_stats::median(&areas)),
            best,
        ]);
        if let Some(l) = &self.limit {
            l.answer_columns(&mut t);
        }
        t
    }

    /// LQR's region of attraction beside the median-area seed's, as one drawing.
    pub fn answer_figure(&self) -> Figure {
        let picks = self.roa.picks();
        let grids = picks.iter().filter(|(role, _)| *role == "LQR" || *role == "median-area seed");
        let grids = grids.map(|(role, m)| self.roa.grid(m, format!("{role}: {}", m.label))).collect();
        Figure::new(
            "answer-roa",
            "Region of attraction over (θ̇₀, ẋ₀) from the exact origin: green = survived 500 steps, grey = failed.",
            polebench_doc::figures::grid::Panels { grids },
        )
    }
}
