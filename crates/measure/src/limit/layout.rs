//! The physical limit as a document: the report's "physical limit" section. The limit on each
//! axis with LQR's, the receding-horizon controller's and (from `compare.json`) the PPO
//! median's figure as fractions of it; each end's certificate and what it was checked against;
//! the witnesses' trajectories and the refutations' open branches as figures; the achievable
//! region with LQR's and the median-area seed's regions drawn over it; the cost per step. Read
//! off a [`LimitReport`], the witness files and what a comparison adds ([`Compared`]); nothing
//! here searches.

use super::axis::AxisLimit;
use super::fraction::{interval, of, pct};
use super::roa::RoaLimit;
use super::witness::Witness;
use super::LimitReport;
use crate::roa::Map;
use polebench_doc::figures::grid::{Reach, Region};
use polebench_doc::figures::lines::{Lines, Series};
use polebench_doc::fmt::loadavg;
use polebench_doc::{Doc, Figure, Table};
use polebench_plants::cartpole::Params;

/// An axis's name as prose.
fn symbol(axis: &str) -> &str {
    match axis {
        "theta_dot" => "θ̇₀ (rad/s)",
        "x_dot" => "ẋ₀ (m/s)",
        "theta" => "θ₀ (rad)",
        other => other,
    }
}

/// What a comparison of controllers (`compare.json`) adds to the section: one more row per axis,
/// and the region-of-attraction maps to draw over the achievable region.
pub struct Compared<'a> {
    /// `(axis name, label, critical value)`: a controller's figure on that axis.
    pub rows: Vec<(&'static str, String, f64)>,
    /// The comparison's grid: θ̇₀ values (columns) and ẋ₀ values (rows).
    pub xs: &'a [f64],
    pub ys: &'a [f64],
    /// `(role, map)` of the maps to draw, LQR's first.
    pub maps: Vec<(&'a str, &'a Map)>,
}

fn limits_table(axes: &[AxisLimit], compare: Option<&Compared>) -> Table {
    let mut t = Table::new([
        "axis",
        "physical limit [witness, refutation]",
        "gap",
        "controller",
        "critical value",
        "fraction of the physical limit",
    ]);
    for a in axes {
        let lim = Some([a.lower, a.upper]);
        let mut rows: Vec<(String, Option<f64>)> =
            a.controllers.iter().map(|c| (c.label.clone(), c.critical)).collect();
        let extra = compare.map_or(&[][..], |c| &c.rows[..]);
        rows.extend(extra.iter().filter(|r| r.0 == a.axis).map(|(_, l, v)| (l.clone(), Some(*v))));
        for (i, (label, v)) in rows.into_iter().enumerate() {
            let head = if i == 0 {
                [symbol(&a.axis).to_string(), interval(lim, 9), format!("{:.2e}", a.gap)]
            } else {
                Default::default()
            };
            let value = v.map_or("—".into(), |v| format!("{v:.6}"));
            t.row(head.into_iter().chain([label, value, pct(of(v, lim))]));
        }
    }
    t
}

/// Each end's certificate and the independent checks behind it.
fn certificates(d: &mut Doc, a: &AxisLimit) {
    let (w, r, s) = (&a.witness, &a.refutation, &a.refutation.search);
    d.heading(3, symbol(&a.axis).to_string());
    let mut items = vec![
        format!(
            "**lower {:.9}** (witness): {} survives all 500 steps when its actions are replayed on the exact \
             plant (max |x| {:.4} m, max |θ| {:.4} rad); the actions and states are in `{}`.",
            w.value, w.found_by, w.max_abs_x, w.max_abs_theta, w.file
        ),
        format!(
            "**upper {:.9}** (refutation): {}. Every action sequence has terminated by step {}; {} states \
             explored; branches closed: {} by the termination test, {} by the pole bound, {} by the track bound; \
             {} bit-identical states merged.{}",
            r.value,
            r.method,
            s.horizon,
            s.states_explored,
            s.terminated,
            s.pole_pruned,
            s.track_pruned,
            s.duplicates_merged,
            if s.covers_larger { " Every closure also closes it from any larger value, so those are refuted too." } else { "" }
        ),
    ];
    if let Some(b) = &r.brute_force {
        items.push(format!(
            "Refutation against brute force with no bound at all: all {} sequences of {} steps replayed on the plant, \
             {} survive (the search says 0).",
            b.sequences, b.steps, b.survivors
        ));
    }
    if a.axis == "x_dot" {
        items.push(
            "What limits the gap: the refutation's depth K. The search follows every sequence exactly for K steps and \
             hands each open state to the track bound, whose grid of (θ, θ̇) cells lets the abstract pole lean back a \
             little sooner than any real one can; the later the hand-over, the less that free authority is worth, \
             but the open states to follow grow with K (`polebench limit --axis x_dot --x-dot-depth K`). On the lower \
             side, no witness search tried beats the receding-horizon controller's own start."
                .to_string(),
        );
    }
    items.push(format!("Wall time {:.1} s.", a.wall_s));
    d.list(items);
}

/// The witness's |θ| and |x| as percentages of their termination limits, step by step.
fn witness_figure(axis: &str, w: &Witness) -> Figure {
    let p = Params::default();
    let trace = |k: usize, limit: f64| -> Vec<(f64, f64)> {
        let start = std::iter::once(&w.start);
        start.chain(&w.states).enumerate().map(|(t, s)| (t as f64, 100.0 * s[k].abs() / limit)).collect()
    };
    let lines = Lines {
        title: format!("Witness at {} = {:.6}", symbol(axis), w.value),
        x_desc: "step".into(),
        y_desc: "% of the termination limit".into(),
        series: vec![
            Series { name: "|θ| / 12°".into(), points: trace(2, p.theta_threshold) },
            Series { name: "|x| / 2.4 m".into(), points: trace(0, p.x_threshold) },
        ],
    };
    Figure::new(
        format!("limit-witness-{axis}"),
        format!(
            "The lower end's witness, found by {}: its {} actions replayed again by the report, states equal bit \
             for bit, no termination (100 % = where CartPole-v1 terminates).",
            w.found_by,
            w.actions.len()
        ),
        lines,
    )
}

/// Branches still open after each step of every refutation: all reach zero.
fn refutation_figure(axes: &[AxisLimit]) -> Figure {
    let series = axes
        .iter()
        .map(|a| Series {
            name: format!("{} = {:.6}", symbol(&a.axis), a.upper),
            points: std::iter::once((0.0, 1.0))
                .chain(
                    a.refutation
                        .search
                        .open_per_depth
                        .iter()
                        .enumerate()
                        .map(|(k, &n)| ((k + 1) as f64, n as f64)),
                )
                .collect(),
        })
        .collect();
    let lines = Lines {
        title: "Refutations: states still open after each step".into(),
        x_desc: "step".into(),
        y_desc: "open states".into(),
        series,
    };
    Figure::new(
        "limit-refutation",
        "At each axis's upper end the search starts from one state and expands both actions; a branch closes on \
         CartPole-v1's termination test or a sound bound. Zero open states is the refutation.",
        lines,
    )
}

/// `m`'s region (or none) over the achievable one, cell by cell.
fn region(r: &RoaLimit, m: Option<&Map>, title: String) -> Region {
    let cells = r
        .rows
        .iter()
        .enumerate()
        .map(|(j, row)| {
            let survives = |i: usize| m.is_some_and(|m| m.survive[j].as_bytes().get(i) == Some(&b'1'));
            row.chars()
                .enumerate()
                .map(|(i, c)| match c {
                    _ if survives(i) => Reach::Survives,
                    'W' => Reach::Achievable,
                    'R' => Reach::Refuted,
                    _ => Reach::Undecided,
                })
                .collect()
        })
        .collect();
    Region {
        title,
        x_desc: "θ̇₀ (rad/s)".into(),
        y_desc: "ẋ₀ (m/s)".into(),
        xs: r.xs.clone(),
        ys: r.ys.clone(),
        cells,
    }
}

fn roa_part(d: &mut Doc, r: &RoaLimit, compare: Option<&Compared>) {
    let n = r.xs.len();
    d.heading(2, "Achievable region of attraction");
    d.para(format!(
        "Each start (θ̇₀, ẋ₀) of `compare`'s {n}×{n} grid over [{}, {}]² is survivable (a witness: LQR's episode {}, \
         the receding-horizon controller's {}, a beam search's {}), refuted ({}) or undecided within the budget ({}). \
         Achievable area {:.2}–{:.2} (rad/s)·(m/s); LQR's {} points are {} of it. Wall time {:.1} s.",
        r.xs[0],
        r.xs[n - 1],
        r.decided_by.lqr,
        r.decided_by.mpc,
        r.decided_by.beam,
        r.refuted,
        r.undecided,
        r.area_low,
        r.area_high,
        r.lqr_points,
        pct(r.lqr_fraction_low.zip(r.lqr_fraction_high).map(|(a, b)| [a, b])),
        r.wall_s
    ));
    let caption =
        "Green: the controller survives 500 steps; blue: achievable (a witness) but the controller falls; \
                   orange: undecided; grey: every action sequence terminates.";
    let same = compare.filter(|c| c.xs == r.xs && c.ys == r.ys);
    let picks: Vec<(&str, &Map)> = same.map_or(vec![], |c| c.maps.clone());
    if picks.is_empty() {
        let why = if compare.is_some() { "compare.json is on another grid" } else { "no compare.json" };
        let f = region(r, None, "The achievable region".into());
        d.figure(Figure::new("limit-roa", format!("{caption} ({why}: no controller drawn.)"), f));
        return;
    }
    let figures = picks.into_iter().zip(["lqr", "median"]).map(|((role, m), id)| {
        let title = format!("{role} over the limit: {}", m.label);
        Figure::new(
            format!("limit-roa-{id}"),
            format!("{role}, {} points. {caption}", m.surviving_points),
            region(r, Some(m), title),
        )
    });
    d.figures(figures.collect());
}

fn cost_part(d: &mut Doc, c: &super::MpcCost) {
    d.heading(2, "What getting close costs: time per control step");
    let mut t = Table::new(["controller", "µs per step", "receding horizon is … × slower"]);
    t.row([
        format!("receding horizon (MPC), horizon {}", c.horizon),
        format!("{:.2}", c.mpc_us),
        String::new(),
    ]);
    t.row(["LQR bang-bang".to_string(), format!("{:.4}", c.lqr_us), format!("{:.0}", c.mpc_over_lqr)]);
    t.row([
        "PPO network (64×64, greedy)".to_string(),
        format!("{:.3}", c.policy_us),
        format!("{:.1}", c.mpc_over_policy),
    ]);
    d.table(t);
    d.para(format!(
        "Wall clock over the {} states of one LQR episode, on a shared machine (load averages below): the ratios are \
         indicative; `polebench bench` measures speed.",
        c.states
    ));
}

impl LimitReport {
    /// `limit.md` and what `polebench limit` prints: the section's document in Markdown (its
    /// figures left out, as the Markdown renderer does for every document).
    pub fn markdown(&self) -> String {
        polebench_doc::markdown::render(&self.doc(&[], None))
    }

    /// The section: `witnesses` are the files the axes name (those that could be read and
    /// replayed), `compare` what the comparison adds (fractions and maps).
    pub fn doc(&self, witnesses: &[(String, Witness)], compare: Option<&Compared>) -> Doc {
        let mut d = Doc::new();
        d.heading(1, "The physical limit");
        d.para(format!(
            "How far is each controller from what any controller could do? {}. The limit on each axis lies between a \
             *witness* (500 actions replayed on the exact plant without termination) and a *refutation* (every action \
             sequence terminates: an exhaustive search whose branches close only on the termination test or a sound \
             bound).",
            self.plant
        ));
        if !self.axes.is_empty() {
            d.table(limits_table(&self.axes, compare));
            d.heading(2, "Certificates, and what each was checked against");
            for a in &self.axes {
                certificates(&mut d, a);
            }
            d.para(
                "Independent checks: each witness is replayed by `polebench limit` before it is written and again by this \
                 report (states compared bit for bit); `tests/limit_replay.py` replays the committed witnesses in \
                 gymnasium's CartPole-v1; a short refutation is replayed by brute force over every sequence with no \
                 bound; and no controller in `compare.json` may survive a start the limit refutes.",
            );
            let figs: Vec<Figure> = witnesses.iter().map(|(axis, w)| witness_figure(axis, w)).collect();
            d.figures(figs);
            d.figure(refutation_figure(&self.axes));
        }
        if let Some(r) = &self.roa {
            roa_part(&mut d, r, compare);
        }
        if let Some(c) = &self.mpc_cost {
            cost_part(&mut d, c);
        }
        d.para(format!(
            "Wall time {:.1} s on {} threads; load average {} at the start.",
            self.timing.wall_s,
            self.timing.threads,
            loadavg(self.timing.loadavg_start)
        ));
        d
    }
}
