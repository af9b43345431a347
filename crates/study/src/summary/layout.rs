//! The summary as a document. [`Summary::doc`] is `summary.md` (and what `polebench study`
//! prints): every section the study has, in study order. [`Summary::section`] is one part of it
//! for the report, with the figures drawn from the run files: steps-to-threshold per
//! configuration as dots with median and IQR, and Kaplan–Meier curves. Every number is read from
//! the summary (or, for the figures, from the runs it was computed from); nothing here computes a
//! statistic, so a new statistic is a field of [`Summary`], its computation, and its row here.

use super::effects_layout as fx;
use super::{is_synthetic, AblationRow, Runs, SeedStudy, Summary};
use crate::plan::{self, AA_SEEDS, BASELINE, SEARCH_SEEDS, STUDY_SEEDS};
use polebench_doc::figures::dots::{Dots, Group};
use polebench_doc::figures::survival::Survival;
use polebench_doc::fmt::{p_bounded, p_value, steps};
use polebench_doc::{Doc, Figure, Table, Tone};
use std::ops::Range;

/// The budget assumed for figures when a summary states none (the study's 150 000 steps).
pub const DEFAULT_BUDGET: u64 = 150_000;

/// A part of the summary the report shows as its own section.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The search table and its runs.
    Search,
    /// The baseline on the study's seeds, its A/A replicate and the false-positive rate.
    Seeds,
    /// One switch off at a time.
    Ablations,
    /// A whole continuous study beside the discrete baseline.
    Continuous,
}

/// The two tables of configurations compared with the baseline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Which {
    Ablations,
    Variants,
}

fn seeds_label(r: &Range<u64>) -> String {
    format!("{}–{}", r.start, r.end - 1)
}

/// How an `extra_medians` key reads in a heading.
fn extra_label(k: &str) -> String {
    match k {
        "final_sigma" => "final σ".into(),
        "saturation" => "saturation fraction".into(),
        other => other.replace('_', " "),
    }
}

/// Steps-to-threshold of `config` on `seeds` (`None` = never reached), seed order.
fn runs_of(runs: &Runs, config: &str, seeds: &Range<u64>) -> Vec<Option<f64>> {
    runs.range((config.to_string(), seeds.start)..(config.to_string(), seeds.end))
        .map(|(_, r)| r.steps_to_threshold.map(|s| s as f64))
        .collect()
}

impl Summary {
    /// `summary.md`: every section the study has.
    pub fn doc(&self) -> Doc {
        let mut d = Doc::new();
        d.heading(1, format!("Seed study — {} family", self.family.as_str()));
        self.preamble(&mut d);
        self.search_part(&mut d, None);
        self.seeds_part(&mut d, None);
        self.comparison_part(&mut d, Which::Ablations);
        self.comparison_part(&mut d, Which::Variants);
        self.endpoint_part(&mut d);
        if let Some(c) = &self.seed_count {
            fx::seed_count_part(&mut d, c, None);
        }
        self.km_part(&mut d);
        d.heading(2, "Definitions");
        d.list(self.definitions.iter().cloned());
        d
    }

    /// One part for the report, figures drawn from `runs`; `None` when the part has nothing to
    /// show. `discrete` (for [`Part::Continuous`]) is the discrete study, whose baseline is set
    /// beside this one.
    pub fn section(&self, part: Part, runs: &Runs, discrete: Option<&Summary>) -> Option<Doc> {
        let mut d = Doc::new();
        self.preamble(&mut d);
        let before = d.blocks.len();
        match part {
            Part::Search => self.search_part(&mut d, Some(runs)),
            Part::Seeds => self.seeds_part(&mut d, Some(runs)),
            Part::Ablations => {
                self.comparison_part(&mut d, Which::Ablations);
                self.comparison_figures(
                    &mut d,
                    runs,
                    &[Which::Ablations],
                    "ablations",
                    "Steps to threshold, ablations",
                );
                self.endpoint_part(&mut d);
                if let Some(c) = &self.seed_count {
                    fx::seed_count_part(&mut d, c, Some(self.family.as_str()));
                }
            }
            Part::Continuous => {
                self.versus_part(&mut d, discrete);
                self.comparison_part(&mut d, Which::Ablations);
                self.comparison_part(&mut d, Which::Variants);
                let both = [Which::Ablations, Which::Variants];
                self.comparison_figures(&mut d, runs, &both, "continuous", "Steps to threshold, continuous");
                self.endpoint_part(&mut d);
                if let Some(c) = &self.seed_count {
                    fx::seed_count_part(&mut d, c, Some(self.family.as_str()));
                }
            }
        }
        (d.blocks.len() > before).then_some(d)
    }

    fn budget_for_figures(&self) -> f64 {
        (if self.budget > 0 { self.budget } else { DEFAULT_BUDGET }) as f64
    }

    /// Where the Kaplan–Meier figures censor an unsolved run: the steps runs took (τ), or the
    /// budget for a summary that predates it.
    fn censoring_for_figures(&self) -> f64 {
        let groups = self.seeds.iter().filter_map(|b| b.censor_true.as_ref());
        let rows = self.ablations.iter().chain(&self.variants).filter_map(|r| r.censor_true.as_ref());
        groups.chain(rows).map(|f| f.tau).find(|t| *t > 0.0).unwrap_or_else(|| self.budget_for_figures())
    }

    fn preamble(&self, d: &mut Doc) {
        if is_synthetic(self) {
            d.note(
                Tone::Warn,
                "**SYNTHETIC TRAINER — NOT PPO.** These runs were drawn by a deterministic stand-in to exercise the \
                 study machinery; no figure below says anything about PPO.",
            );
        }
        d.para(format!("trainer `{}`, budget {} environment steps per run.", self.trainer, self.budget));
        if !self.missing.is_empty() {
            d.note(
                Tone::Warn,
                format!(
                    "partial study: {} planned runs have no file yet ({}); rerun the study to finish them.",
                    self.missing.len(),
                    self.missing.join(", ")
                ),
            );
        }
    }

    /// Dots and Kaplan–Meier curves of `groups` (those with runs), named `<id>-dots`/`<id>-km`.
    fn figures(&self, d: &mut Doc, groups: Vec<Group>, id: &str, title: &str) {
        let groups: Vec<Group> = groups.into_iter().filter(|g| !g.runs.is_empty()).collect();
        if groups.is_empty() {
            return;
        }
        let budget = self.budget_for_figures();
        let km: Vec<(String, Vec<Option<f64>>)> =
            groups.iter().map(|g| (g.name.clone(), g.runs.clone())).collect();
        d.figure(Figure::new(
            format!("{id}-dots"),
            format!(
                "One dot per seed; bar = median, whisker = interquartile range (numpy's linear quantiles). Hollow dots \
                 never reached threshold and count as {} (budget + 1), as in the study's statistics. Dashed line: the budget.",
                budget + 1.0
            ),
            Dots { title: title.into(), groups, budget },
        ));
        let censor = self.censoring_for_figures();
        d.figure(Figure::new(
            format!("{id}-km"),
            format!(
                "Fraction of seeds that have reached threshold by each environment step (1 − S(t)), shaded: its \
                 pointwise 95% exponential-Greenwood band (lifelines' convention). Runs that never got there are \
                 censored at the {censor:.0} steps they ran, so a curve that ends below 1 says how many failed."
            ),
            Survival::of_training(format!("{title}: Kaplan–Meier"), km, censor),
        ));
    }

    fn search_part(&self, d: &mut Doc, runs: Option<&Runs>) {
        if self.search.is_empty() {
            return;
        }
        d.heading(2, format!("Search (seeds {})", seeds_label(&SEARCH_SEEDS)));
        let head = [
            "config",
            "setting",
            "lr",
            "epochs",
            "minibatches",
            "solved",
            "steps-to-threshold, median",
            "IQR",
            "",
        ];
        let mut t = Table::new(head);
        for r in &self.search {
            t.row([
                r.config.clone(),
                r.label.clone(),
                r.lr.to_string(),
                r.epochs.to_string(),
                r.minibatches.to_string(),
                format!("{}/{}", r.solved, r.runs),
                r.median_display.clone(),
                match &r.censor_true_iqr {
                    Some([lo, hi]) => format!("[{}, {}]", fx::steps_b(lo), fx::steps_b(hi)),
                    None => format!("[{}, {}]", steps(r.iqr[0]), steps(r.iqr[1])),
                },
                adoption_mark(r),
            ]);
        }
        d.table(t);
        if let (Some(a), Some(b)) =
            (self.search.iter().find(|r| r.adopted), self.search.iter().find(|r| r.config == BASELINE))
        {
            if a.config != BASELINE {
                d.note(
                    Tone::Plain,
                    format!(
                        "the search's lowest median is `{}`'s ({} against `{BASELINE}`'s {}, {} seeds each), but the \
                         study does not adopt it: the plan fixes `{BASELINE}` (the write-up's adopted configuration) \
                         before the search runs, so the seed study, the ablations and the A/A runs do not wait for the \
                         search, and every comparison is against the configuration the write-up reports.",
                        a.config, a.median_display, b.median_display, a.runs
                    ),
                );
            }
        }
        if let Some(runs) = runs {
            let groups = self
                .search
                .iter()
                .map(|r| Group { name: r.config.clone(), runs: runs_of(runs, &r.config, &SEARCH_SEEDS) });
            self.figures(
                d,
                groups.collect(),
                "search",
                &format!("Steps to threshold, search seeds {}", seeds_label(&SEARCH_SEEDS)),
            );
        }
    }

    fn seeds_part(&self, d: &mut Doc, runs: Option<&Runs>) {
        let Some(b) = &self.seeds else { return };
        d.heading(2, format!("Seed study ({BASELINE}, seeds {})", seeds_label(&STUDY_SEEDS)));
        d.table(seed_table(&[(None, b)]));
        if let Some(f) = &b.censor_true {
            d.para("Censoring-aware figures (censored runs at the steps they ran; see the definitions):");
            d.table(fx::figures_table(&[(b.config.clone(), format!("{}/{}", b.solved, b.runs), f)]));
        }
        self.aa_part(d);
        if let Some(runs) = runs {
            let mut groups =
                vec![Group { name: "baseline 0–15".into(), runs: runs_of(runs, BASELINE, &STUDY_SEEDS) }];
            if self.aa.is_some() {
                groups
                    .push(Group {
                        name: "baseline 16–31".into(), runs: runs_of(runs, BASELINE, &AA_SEEDS)
                    });
            }
            self.figures(d, groups, "seeds", "Steps to threshold, baseline");
        }
    }

    fn aa_part(&self, d: &mut Doc) {
        if let Some(a) = &self.aa {
            d.heading(2, format!("A/A test (baseline seeds {} against seeds {})", a.seeds, a.against));
            let mut t = Table::new([
                "seeds",
                "against",
                "solved",
                "median steps",
                "ratio",
                "permutation p",
                "log-rank p (permutation)",
                "log-rank p (χ²)",
                "significant at 0.05",
            ]);
            t.row([
                a.seeds.clone(),
                a.against.clone(),
                format!("{}/{}", a.solved, a.runs),
                steps(a.median),
                format!("{:.3}×", a.ratio),
                p_bounded(&a.permutation.p_bounded()),
                a.log_rank_permutation.as_ref().map(fx::log_rank_cell).unwrap_or_default(),
                p_value(a.log_rank.p),
                if a.significant {
                    "**yes**: a valid test does this in 5% of A/A comparisons; look at the runs".into()
                } else {
                    "no (a valid test rejects 5% of A/A comparisons)".to_string()
                },
            ]);
            d.table(t);
        }
        if let Some(f) = &self.false_positive_rate {
            d.heading(2, "False-positive rate of the permutation test");
            d.para(format!(
                "{} simulated null experiments, two groups of {} drawn with replacement from {} pooled baseline runs, {} \
                 resamples per test: rejection rate at α = {} is {:.4} ± {:.4} (binomial standard error). Both groups \
                 come from one pool, so they are exchangeable and the permutation test is exact by construction: \
                 this checks the implementation, not the test's robustness to groups of unequal shape.",
                f.experiments, f.group_size, f.pooled_size, f.resamples_per_test, f.alpha, f.rate, f.std_error
            ));
        }
    }

    /// The second endpoint's table, when the runs carry the nominal check.
    fn endpoint_part(&self, d: &mut Doc) {
        if let Some(e) = &self.nominal_check {
            fx::endpoint_part(d, e);
        }
    }

    /// The ablation or the variant table.
    fn comparison_part(&self, d: &mut Doc, which: Which) {
        let (rows, what, heading) = match which {
            Which::Ablations => (
                &self.ablations,
                "ablation",
                "Ablations (one switch off, seeds 0–15, against the baseline's seeds 0–15)",
            ),
            Which::Variants => (
                &self.variants,
                "variant",
                "Variants (another action head, seeds 0–15, against the baseline's seeds 0–15)",
            ),
        };
        if rows.is_empty() {
            return;
        }
        d.heading(2, heading);
        if let (Some(t), Which::Ablations) = (&self.testing, which) {
            fx::testing_para(d, t);
        }
        d.table(comparison_table(rows, what));
        let figures: Vec<(String, String, &super::effects::GroupFigures)> = rows
            .iter()
            .filter_map(|r| {
                Some((r.config.clone(), format!("{}/{}", r.solved, r.runs), r.censor_true.as_ref()?))
            })
            .collect();
        if !figures.is_empty() {
            d.para(format!("Censoring-aware figures per {what} (censored runs at the steps they ran):"));
            d.table(fx::figures_table(&figures));
        }
        let search: &[super::SearchRow] = if which == Which::Ablations { &self.search } else { &[] };
        if let Some(t) = fx::claims_table(rows, search) {
            d.para(format!("The write-up's figures ({}) against this study:", super::claims::SOURCE));
            d.table(t);
        }
    }

    /// Figures of every configuration of `which`'s tables, in table order (the plan's baseline
    /// and ablations when the tables are empty).
    fn comparison_figures(&self, d: &mut Doc, runs: &Runs, which: &[Which], id: &str, title: &str) {
        let tables = which.iter().flat_map(|w| match w {
            Which::Ablations => &self.ablations,
            Which::Variants => &self.variants,
        });
        let mut order: Vec<String> = Vec::new();
        for r in tables {
            if !order.contains(&r.config) {
                order.push(r.config.clone());
            }
        }
        if order.is_empty() {
            let plan =
                std::iter::once(plan::baseline(self.family)).chain(plan::ablation_configs(self.family));
            order = plan.map(|c| c.name).collect();
        }
        let groups =
            order.iter().map(|c| Group { name: c.clone(), runs: runs_of(runs, c, &STUDY_SEEDS) }).collect();
        self.figures(d, groups, id, title);
    }

    /// The continuous baseline beside the discrete one.
    fn versus_part(&self, d: &mut Doc, discrete: Option<&Summary>) {
        let pair: Vec<(Option<&str>, &SeedStudy)> = [
            discrete.and_then(|s| s.seeds.as_ref()).map(|b| (Some("discrete"), b)),
            self.seeds.as_ref().map(|b| (Some(self.family.as_str()), b)),
        ]
        .into_iter()
        .flatten()
        .collect();
        if pair.is_empty() {
            return;
        }
        d.heading(2, "Baselines: discrete against continuous actions");
        d.table(seed_table(&pair));
        if pair.len() < 2 {
            d.note(
                Tone::NotRun,
                "no discrete seed study yet to set beside it: run `polebench study --mode seeds`",
            );
        }
    }

    fn km_part(&self, d: &mut Doc) {
        if self.kaplan_meier.is_empty() {
            return;
        }
        d.heading(2, "Kaplan–Meier: fraction of runs solved by step s");
        d.para(format!(
            "Unsolved runs are censored at the {:.0} steps they ran. Each curve as (step, fraction solved) at its \
             event steps:",
            self.censoring_for_figures()
        ));
        d.list(self.kaplan_meier.iter().map(|c| {
            let pts: Vec<String> = c
                .points
                .iter()
                .filter(|p| p.events > 0)
                .map(|p| format!("({}, {:.4})", steps(p.time), p.solved_fraction))
                .collect();
            let curve = if pts.is_empty() { "none solved".into() } else { pts.join(" ") };
            format!("`{}` seeds {}: {curve}", c.config, c.seeds)
        }));
    }
}

/// A search row's last cell: "**adopted**" where the data's pick is the study's configuration;
/// otherwise the pick is only the lowest median and the study's own configuration says so.
fn adoption_mark(r: &super::SearchRow) -> String {
    let used = r.used_by_study || r.config == BASELINE;
    match (r.adopted, used) {
        (true, true) => "**adopted**".into(),
        (true, false) => "lowest median (not adopted, see below)".into(),
        (false, true) => "**used by the study** (fixed by the plan)".into(),
        (false, false) => String::new(),
    }
}

/// The baseline's row(s): one per family when `rows` name one.
fn seed_table(rows: &[(Option<&str>, &SeedStudy)]) -> Table {
    let extra: std::collections::BTreeSet<&String> =
        rows.iter().flat_map(|(_, b)| b.extra_medians.keys()).collect();
    let family = rows.iter().any(|(f, _)| f.is_some());
    let mut head: Vec<String> = if family { vec!["family".into()] } else { Vec::new() };
    head.extend(
        [
            "config",
            "seeds",
            "solved",
            "steps-to-threshold, median",
            "IQR",
            "IQM",
            "greedy evaluation, median",
            "greedy evaluation, worst seed",
        ]
        .map(String::from),
    );
    head.extend(extra.iter().map(|k| format!("{}, median", extra_label(k))));
    let mut t = Table::new(head);
    for (f, b) in rows {
        let mut r: Vec<String> = f.map(|f| vec![f.to_string()]).unwrap_or_default();
        r.extend([
            b.config.clone(),
            seeds_label(&STUDY_SEEDS),
            format!("{}/{}", b.solved, b.runs),
            b.median_display.clone(),
            b.censor_true.as_ref().map_or_else(
                || format!("[{}, {}]", steps(b.iqr[0]), steps(b.iqr[1])),
                |f| format!("[{}, {}]", fx::steps_b(&f.iqr[0]), fx::steps_b(&f.iqr[1])),
            ),
            b.censor_true.as_ref().map_or_else(|| steps(b.iqm), |f| fx::steps_b(&f.iqm.point)),
            format!("{:.1}", b.greedy_eval_median),
            format!("{:.1}", b.greedy_eval_worst),
        ]);
        r.extend(
            extra.iter().map(|k| b.extra_medians.get(*k).map(|v| format!("{v:.4}")).unwrap_or_default()),
        );
        t.row(r);
    }
    t
}

/// Rows compared with the baseline, one column per numeric `extra` key (final σ, saturation, …).
fn comparison_table(rows: &[AblationRow], what: &str) -> Table {
    let extra: std::collections::BTreeSet<&String> =
        rows.iter().flat_map(|r| r.extra_medians.keys()).collect();
    let mut head: Vec<String> =
        ["config", what, "solved", "steps median", "IQM", "vs baseline"].map(String::from).to_vec();
    head.extend(fx::COMPARISON_HEAD.map(String::from));
    head.extend(extra.iter().map(|k| format!("{} (median)", extra_label(k))));
    let mut t = Table::new(head);
    for r in rows {
        let mut cells = vec![
            r.config.clone(),
            r.label.clone(),
            format!("{}/{}", r.solved, r.runs),
            r.median_display.clone(),
            r.censor_true.as_ref().map_or_else(|| steps(r.iqm), |f| fx::steps_b(&f.iqm.point)),
            r.ratio_display.clone(),
        ];
        cells.extend(fx::comparison_cells(r));
        cells.extend(
            extra.iter().map(|k| r.extra_medians.get(*k).map(|v| format!("{v:.4}")).unwrap_or_default()),
        );
        t.row(cells);
    }
    t
}
