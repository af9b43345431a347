//! The further plants' measurements as a document: per plant, the controllers side by side
//! (nominal return, how often the goal is met, the time to it, the region of attraction), the
//! profile of the classical controller against the PPO median, and the seeds' training.

use super::limit::{no_certificate, survival_clause, survival_doc, SURVIVAL_AXIS};
use super::{PlantReport, PlantsReport, Row};
use polebench_doc::figures::grid::Grid;
use polebench_doc::figures::survival::Survival;
use polebench_doc::fmt::sig;
use polebench_doc::{Doc, Figure, Table};
use polebench_measure::profile::{layout::figure, oriented_ratio, AxisFigure};
use polebench_measure::roa::Map;
use polebench_stats::quantile::median_range;
use polebench_stats::{median, Bounded, KmMedian};

fn steps(b: &Bounded) -> String {
    format!("{b:.0}")
}

fn km_cell(m: &Option<KmMedian>) -> String {
    match m {
        Some(m) => format!("{} [{}, {}]", steps(&m.median), steps(&m.low), steps(&m.high)),
        None => "— (the goal is lasting)".into(),
    }
}

impl PlantReport {
    /// The PPO seeds' median of `f`, with the smallest and largest seed's (NaN without seeds).
    pub fn ppo_median(&self, f: impl Fn(&Row) -> f64) -> (f64, f64, f64) {
        let v: Vec<f64> = self.ppo.iter().map(f).collect();
        median_range(&v).unwrap_or((f64::NAN, f64::NAN, f64::NAN))
    }

    /// Each PPO seed's figure on the classical controller's axis `a` against the classical
    /// figure, oriented so that > 1 is more robust (a seed without a figure counts as 0).
    fn ratios(&self, a: &AxisFigure) -> Vec<f64> {
        self.ppo.iter().filter_map(|r| oriented_ratio(r.axis_value(&a.id), a.value, a.direction)).collect()
    }

    /// The profile axis on which the PPO median fares worst against the classical controller:
    /// its id, label and the oriented ratio (> 1 is more robust than the classical controller).
    pub fn weakest_axis(&self) -> Option<(String, String, f64)> {
        let classical = self.classical.first()?;
        let mut worst: Option<(String, String, f64)> = None;
        for a in &classical.profile.axes {
            let ratios = self.ratios(a);
            if ratios.len() != self.ppo.len() || ratios.is_empty() {
                continue;
            }
            let m = median(&ratios);
            if worst.as_ref().is_none_or(|w| m < w.2) {
                worst = Some((a.id.clone(), a.label.clone(), m));
            }
        }
        worst
    }

    fn controllers_table(&self) -> Table {
        let cells = self.roa.points * self.roa.points;
        let mut t = Table::new([
            "controller",
            "nominal return, mean (min)",
            "goal met (of episodes)",
            "time to goal, KM median [95 %] (steps)",
            "region of attraction: area (points)",
            "mirror mismatches",
        ]);
        for r in &self.classical {
            t.row([
                r.label.clone(),
                format!("{} ({})", sig(r.nominal.mean, 5), sig(r.nominal.min, 5)),
                format!("{} of {}", r.nominal.successes, r.nominal.episodes),
                km_cell(&r.nominal.time_to_goal),
                format!("{} ({} of {cells})", sig(r.map.area, 4), r.map.surviving_points),
                r.map.mirror_mismatch.to_string(),
            ]);
        }
        if !self.ppo.is_empty() {
            let range = |(m, lo, hi): (f64, f64, f64), d: usize| {
                format!("{} [{}, {}]", sig(m, d), sig(lo, d), sig(hi, d))
            };
            let km =
                self.ppo_median(|r| r.nominal.time_to_goal.as_ref().map_or(f64::NAN, |k| k.median.value));
            t.row([
                format!("PPO, median of {} seeds [min, max]", self.ppo.len()),
                range(self.ppo_median(|r| r.nominal.mean), 5),
                range(self.ppo_median(|r| r.nominal.successes as f64), 3),
                if km.0.is_nan() { "—".into() } else { range(km, 4) },
                range(self.ppo_median(|r| r.map.area), 4),
                range(self.ppo_median(|r| r.map.mirror_mismatch as f64), 3),
            ]);
        }
        t
    }

    fn profile_table(&self) -> Option<Table> {
        let c = self.classical.first()?;
        let mut head = vec!["axis".to_string()];
        head.extend(self.classical.iter().map(|r| r.label.clone()));
        head.push("PPO median (of the seeds with a figure)".into());
        head.push(format!(
            "median over seeds of PPO / {}, a seed without a figure as 0 (> 1: more robust)",
            c.label
        ));
        let mut t = Table::new(head);
        for (i, a) in c.profile.axes.iter().enumerate() {
            // The seeds with a figure on this axis (as `compare`'s profile table takes them).
            let vals: Vec<f64> = self.ppo.iter().filter_map(|r| r.axis_value(&a.id)).collect();
            let ratios = self.ratios(a);
            let ratio = if ratios.is_empty() { "—".into() } else { sig(median(&ratios), 3) };
            let mut row = vec![a.label.clone()];
            row.extend(self.classical.iter().map(|r| r.profile.axes.get(i).map_or("—".into(), figure)));
            let missing = self.ppo.len() - vals.len();
            row.push(match (vals.is_empty(), missing) {
                (true, _) => "— (no seed has a figure)".into(),
                (false, 0) => sig(median(&vals), 4),
                (false, m) => {
                    format!("{} ({m} of {} seeds without a figure)", sig(median(&vals), 4), self.ppo.len())
                }
            });
            row.push(ratio);
            t.row(row);
        }
        Some(t)
    }

    fn seeds_para(&self) -> String {
        let s = &self.seeds;
        let solved = s.runs.iter().filter(|r| r.steps_to_threshold.is_some()).count();
        let budget = s.runs.iter().map(|r| r.env_steps).max().unwrap_or(0);
        let f = &s.figures;
        format!(
            "Training: {solved} of {} seeds reached the threshold ({} over the last 100 episodes) within {budget} steps. \
             Steps to threshold, unsolved seeds censored at the steps they ran: median {} (IQR {} to {}); \
             Kaplan–Meier median {} [{}, {}] (95 %, exponential Greenwood). Settings: {}.",
            s.runs.len(),
            sig(self.threshold, 4),
            steps(&f.median),
            steps(&f.iqr[0]),
            steps(&f.iqr[1]),
            steps(&f.km_median.median),
            steps(&f.km_median.low),
            steps(&f.km_median.high),
            self.settings,
        )
    }

    fn seeds_table(&self) -> Table {
        let mut t = Table::new([
            "seed",
            "steps to threshold",
            "greedy evaluation at the end of training",
            "nominal return, mean",
            "goal met",
            "region of attraction (points)",
        ]);
        for (run, row) in self.seeds.runs.iter().zip(&self.ppo) {
            t.row([
                run.seed.to_string(),
                run.steps_to_threshold.map_or(format!("> {} (censored)", run.env_steps), |s| s.to_string()),
                sig(run.greedy_eval_mean, 5),
                sig(row.nominal.mean, 5),
                format!("{} of {}", row.nominal.successes, row.nominal.episodes),
                row.map.surviving_points.to_string(),
            ]);
        }
        t
    }

    /// The seed whose region of attraction is the lower median of the seeds' (ties: the
    /// earlier seed).
    fn median_area_seed(&self) -> Option<&Row> {
        let mut order: Vec<&Row> = self.ppo.iter().collect();
        order.sort_by_key(|r| r.map.surviving_points);
        order.get(order.len().checked_sub(1)? / 2).copied()
    }

    fn grid(&self, m: &Map) -> Grid {
        let (cols, rows) = self.roa_axes;
        Grid {
            title: m.label.clone(),
            x_desc: cols.label().into(),
            y_desc: rows.label().into(),
            xs: self.roa.values(),
            ys: self.roa.row_values(),
            survive: m.cells(),
        }
    }

    /// The classical controller's map beside the median-area PPO seed's.
    fn maps(&self) -> Vec<Figure> {
        let picks = [("classical", self.classical.first()), ("median", self.median_area_seed())];
        picks
            .into_iter()
            .filter_map(|(role, r)| {
                let r = r?;
                let caption = format!(
                    "{}{}: the goal met from {} of {} starts (area {}). Green = met, grey = not.",
                    r.label,
                    if role == "median" { " (the median-area seed)" } else { "" },
                    r.map.surviving_points,
                    self.roa.points * self.roa.points,
                    sig(r.map.area, 4),
                );
                Some(Figure::new(format!("plants-{}-roa-{role}", self.plant), caption, self.grid(&r.map)))
            })
            .collect()
    }

    /// For a swing-up: the Kaplan–Meier curves of the time to the goal over the reset episodes,
    /// each classical controller's beside the PPO seed with the median time.
    fn time_to_goal_figure(&self) -> Option<Figure> {
        let median_seed = {
            let mut timed: Vec<&Row> = self.ppo.iter().filter(|r| r.nominal.time_to_goal.is_some()).collect();
            timed.sort_by(|a, b| {
                let t = |r: &Row| r.nominal.time_to_goal.as_ref().map_or(f64::NAN, |k| k.median.value);
                t(a).total_cmp(&t(b))
            });
            timed.get(timed.len().checked_sub(1)? / 2).copied()
        };
        let rows = self.classical.iter().chain(median_seed).filter(|r| !r.nominal.arrivals.is_empty());
        let groups: Vec<(String, Vec<Option<f64>>)> = rows
            .map(|r| {
                let name = match r.seed {
                    Some(_) => format!("{} (the median seed)", r.label),
                    None => r.label.clone(),
                };
                (name, r.nominal.arrivals.iter().map(|a| a.map(f64::from)).collect())
            })
            .collect();
        if groups.is_empty() {
            return None;
        }
        let limit = self.classical.first().map_or(0, |r| r.nominal.episodes);
        let plot = Survival {
            title: format!("{}: time to the goal", self.describe),
            groups,
            budget: self.max_steps as f64,
            x_desc: "step".into(),
            y_desc: "fraction of episodes at the goal".into(),
            thousands: false,
        };
        Some(Figure::new(
            format!("plants-{}-time-to-goal", self.plant),
            format!(
                "Kaplan–Meier estimate of the fraction of the {limit} reset episodes at the goal by each step, with its 95 % \
                 band; an episode that never meets the goal is censored at step {}.",
                self.max_steps
            ),
            plot,
        ))
    }

    /// The physical limit's part of the section: the certificates there are, or why there are none.
    fn limit_doc(&self, d: &mut Doc) {
        let limit = self.limit.as_ref();
        if let Some(s) = limit.and_then(|l| l.swing_up.as_ref().map(|s| l.swing_up_doc(s))) {
            d.append(s);
        } else if let Some(w) = limit.and_then(|l| l.survival.as_ref()) {
            let mut rows: Vec<(String, Option<f64>)> =
                self.classical.iter().map(|r| (r.label.clone(), r.axis_value(SURVIVAL_AXIS))).collect();
            let (median, n) = self.ppo_survival_median();
            rows.push((format!("PPO seeds (median of {n})"), median));
            d.append(survival_doc(w, &rows));
        } else if let Some(why) = no_certificate(&self.plant) {
            d.para(why);
        }
    }

    /// The README's clause on the limit, where there is one.
    fn limit_clause(&self) -> Option<String> {
        let l = self.limit.as_ref()?;
        if l.swing_up.is_some() {
            return l.swing_up_clause();
        }
        let w = l.survival.as_ref()?;
        let c = self.classical.first()?;
        Some(survival_clause(w, (&c.label, c.axis_value(SURVIVAL_AXIS)), self.ppo_survival_median().0))
    }

    /// The median of the PPO seeds' figures on the witness's axis, and how many seeds have one.
    fn ppo_survival_median(&self) -> (Option<f64>, usize) {
        let v: Vec<f64> = self.ppo.iter().filter_map(|r| r.axis_value(SURVIVAL_AXIS)).collect();
        ((!v.is_empty()).then(|| median(&v)), v.len())
    }

    /// This plant's section.
    pub fn doc(&self) -> Doc {
        let mut d = Doc::new();
        d.heading(2, self.describe.clone());
        let (cols, rows) = self.roa_axes;
        let row_extent = self.roa.row_extent.unwrap_or(self.roa.extent);
        d.para(format!(
            "An episode succeeds when it {}. Nominal figures are over {} episodes from the plant's reset distribution; \
             the region of attraction is a {n} × {n} grid over {} ∈ [−{}, {}] (columns) and {} ∈ [−{}, {}] (rows), \
             every other component 0, each point one greedy episode; a mirror mismatch is a point whose outcome \
             differs from that of the point reflected through the origin. The profile perturbs the origin on its \
             initial-state axes and starts every other axis from {:?}.",
            self.goal_words,
            self.classical.first().map_or(0, |r| r.nominal.episodes),
            cols.label(),
            sig(self.roa.extent, 4),
            sig(self.roa.extent, 4),
            rows.label(),
            sig(row_extent, 4),
            sig(row_extent, 4),
            self.profile_start,
            n = self.roa.points,
        ));
        d.table(self.controllers_table());
        if let Some(f) = self.time_to_goal_figure() {
            d.figure(f);
        }
        d.figures(self.maps());
        if let Some(t) = self.profile_table() {
            d.table(t);
        }
        self.limit_doc(&mut d);
        d.para(self.seeds_para());
        d.table(self.seeds_table());
        d
    }
}

impl PlantsReport {
    /// Every plant's section, after the answer table and its sentences.
    pub fn doc(&self) -> Doc {
        let mut d = Doc::new();
        d.heading(1, "The further plants: where pen and paper stop working");
        d.table(self.answer());
        d.list(self.sentences());
        for p in &self.plants {
            d.append(p.doc());
        }
        d
    }
}

/// The classical controller's figure and the PPO median's on what tells them apart on `p`: the
/// time to the goal for a swing-up (smaller is better), the region of attraction otherwise
/// (larger is better): `(name, classical, PPO median, smaller is better)`.
fn separating(p: &PlantReport) -> Option<(&'static str, f64, f64, bool)> {
    let c = p.classical.first()?;
    Some(match &c.nominal.time_to_goal {
        Some(km) => {
            let ppo =
                p.ppo_median(|r| r.nominal.time_to_goal.as_ref().map_or(f64::NAN, |k| k.median.value)).0;
            ("time to goal (KM median, steps)", km.median.value, ppo, true)
        }
        None => ("region-of-attraction area", c.map.area, p.ppo_median(|r| r.map.area).0, false),
    })
}

impl PlantsReport {
    /// The README's table: one row per plant, the classical controller against the PPO median.
    pub fn answer(&self) -> Table {
        let mut t = Table::new([
            "plant",
            "classical controller",
            "nominal return: classical / PPO median",
            "time to goal (steps) or region-of-attraction area: classical / PPO median",
            "weakest profile axis of PPO (median ratio to classical)",
        ]);
        for p in &self.plants {
            let Some(c) = p.classical.first() else { continue };
            let (name, cv, pv, steps) = separating(p).unwrap_or(("", f64::NAN, f64::NAN, true));
            let show = |v: f64| if steps { format!("{v:.0}") } else { sig(v, 4) };
            let weakest =
                p.weakest_axis().map_or("—".into(), |(_, label, r)| format!("{label} ({})", sig(r, 3)));
            t.row([
                p.describe.clone(),
                c.label.clone(),
                format!("{} / {}", sig(c.nominal.mean, 5), sig(p.ppo_median(|r| r.nominal.mean).0, 5)),
                format!("{name}: {} / {}", show(cv), show(pv)),
                weakest,
            ]);
        }
        t
    }

    /// One sentence per plant, from the figures: whether learning bought anything there.
    pub fn sentences(&self) -> Vec<String> {
        self.plants.iter().filter_map(sentence).collect()
    }
}

/// Whether the PPO median beats the classical controller on nominal return and on the figure
/// that separates them, in words.
fn sentence(p: &PlantReport) -> Option<String> {
    let c = p.classical.first()?;
    let (_, cv, pv, smaller_better) = separating(p)?;
    let ret = p.ppo_median(|r| r.nominal.mean).0;
    let better_return = ret > c.nominal.mean;
    let better_figure = if smaller_better { pv < cv } else { pv > cv };
    let verdict = match (better_return, better_figure) {
        (true, true) => "learning bought something here",
        (false, false) => "learning bought nothing here",
        _ => "learning traded one figure for the other here",
    };
    let figure = if smaller_better {
        format!("reaches the goal in a median {pv:.0} steps against {cv:.0}")
    } else {
        format!("holds a region of attraction of area {} against {}", sig(pv, 3), sig(cv, 3))
    };
    let limit = p.limit_clause().map_or(String::new(), |c| format!(" The limit: {c}."));
    Some(format!(
        "{}: the PPO median of {} seeds returns {} against {}'s {} and {figure}; {verdict}.{limit}",
        p.describe,
        p.ppo.len(),
        sig(ret, 4),
        c.label,
        sig(c.nominal.mean, 4),
    ))
}
