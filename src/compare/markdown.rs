//! The comparison as Markdown tables: what `polebench compare` prints and writes to
//! `compare.md`. Every number comes from the [`CompareReport`] it is given.

use super::{AxisRow, CompareReport, Map, Pick};
use std::fmt::Write;

fn pick(p: &Pick, digits: usize) -> String {
    format!("{:.digits$} ({})", p.value, p.label)
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".into(), |x| format!("{x:.digits$}"))
}

fn axis_line(out: &mut String, name: &str, unit: &str, r: &AxisRow) {
    let _ = writeln!(
        out,
        "| critical {name} | {} {unit} | {:.3} {unit} | {} | {} | {} | {} / {:.3} |",
        opt(r.lqr.critical, 3),
        r.ppo_median,
        pick(&r.ppo_best, 3),
        pick(&r.ppo_worst, 3),
        opt(r.median_ratio_to_lqr, 2),
        opt(r.lqr.smallest_failing, 2),
        r.grid_ppo_median,
    );
}

/// A map as text: `#` survives, `.` falls; top row is the largest ẋ₀.
pub fn ascii_map(m: &Map) -> String {
    m.survive.iter().rev().map(|r| r.replace('1', "#").replace('0', ".") + "\n").collect()
}

/// All the tables.
pub fn render(r: &CompareReport) -> String {
    let mut s = String::new();
    let o = &r.options;
    let n = r.nominal.ppo.len();
    let _ = writeln!(s, "# LQR against PPO on the basin of attraction\n");
    let _ = writeln!(
        s,
        "{} against {n} policies, greedy actions, {} plant, CartPole-v1's termination test, 500 steps.\n",
        r.controllers[0], r.integrator
    );
    let _ = writeln!(s, "## Nominal return and critical disturbance\n");
    let _ = writeln!(
        s,
        "Bisection from the exact origin on [0, 4], 60 halvings; grid = smallest failing value on a grid of \
         spacing {} from 0 to the bisection's failing end (LQR / PPO median).\n",
        o.grid_spacing
    );
    let _ =
        writeln!(s, "| | LQR | PPO median | PPO best | PPO worst | median / LQR | grid smallest failing |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    let nm = &r.nominal;
    let _ = writeln!(
        s,
        "| nominal return, {} episodes | {:.1} | {:.1} | {} | {} | {:.3} | |",
        o.nominal_episodes,
        nm.lqr.mean,
        nm.ppo_median,
        pick(&nm.ppo_best, 1),
        pick(&nm.ppo_worst, 1),
        nm.ppo_median / nm.lqr.mean
    );
    axis_line(&mut s, "θ̇₀", "rad/s", &r.critical.theta_dot);
    axis_line(&mut s, "ẋ₀", "m/s", &r.critical.x_dot);

    let _ = writeln!(
        s,
        "\n## Failures out of {} episodes, initial velocities widened\n\nThe same {} initial states for every \
         controller at each width (positions U(−0.05, 0.05), seed {}).\n",
        o.widened_episodes, o.widened_episodes, o.state_seed
    );
    let _ = writeln!(s, "| velocities | LQR | PPO median | PPO best | PPO worst | states (FNV-1a) |");
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for w in &r.widened {
        let _ = writeln!(
            s,
            "| U(−{0:.1}, {0:.1}) | {1} | {2} | {3} | {4} | {5} |",
            w.width,
            w.lqr,
            w.ppo_median,
            pick(&w.ppo_best, 0),
            pick(&w.ppo_worst, 0),
            w.states_fnv
        );
    }

    let _ = writeln!(
        s,
        "\n## Same disturbance, three controllers: θ̇₀ = {} rad/s from the exact origin\n",
        r.demo.theta_dot0
    );
    let _ = writeln!(s, "| controller | outcome | peak abs θ |");
    let _ = writeln!(s, "|---|---|---|");
    for d in &r.demo.rows {
        let outcome = match d.fell_at_s {
            None => format!("survives {} steps", d.steps),
            Some(t) => format!("falls at step {} ({t:.2} s)", d.steps),
        };
        let _ = writeln!(
            s,
            "| {} ({}) | {outcome} | {:.0} % of the limit |",
            d.label, d.role, d.peak_pct_of_limit
        );
    }

    let roa = &r.roa;
    let _ = writeln!(
        s,
        "\n## Region of attraction over (θ̇₀, ẋ₀)\n\n{}×{} grid on [{:.1}, {:.1}]² (spacing {:.3}), from the otherwise \
         exact origin. Area in (rad/s)·(m/s); mirror = points whose outcome differs at (−θ̇₀, −ẋ₀).\n",
        roa.xs.len(),
        roa.ys.len(),
        roa.xs[0],
        roa.xs[roa.xs.len() - 1],
        roa.xs[1] - roa.xs[0]
    );
    let _ = writeln!(s, "| controller | surviving points | area | area / LQR | mirror mismatches |");
    let _ = writeln!(s, "|---|---|---|---|---|");
    for m in std::iter::once(&roa.lqr).chain(&roa.ppo) {
        let _ = writeln!(
            s,
            "| {} | {} | {:.2} | {} | {} |",
            m.label,
            m.surviving_points,
            m.area,
            opt(m.ratio_to_lqr, 3),
            m.mirror_mismatch
        );
    }
    let _ = writeln!(
        s,
        "\nArea ratio PPO / LQR: median {}, range [{}, {}].\n",
        opt(roa.ratio_median, 3),
        opt(roa.ratio_min, 3),
        opt(roa.ratio_max, 3)
    );
    let _ = writeln!(s, "{} (θ̇₀ →, ẋ₀ ↑, `#` survives):\n\n```\n{}```", roa.lqr.label, ascii_map(&roa.lqr));

    let st = &r.stochastic;
    let _ = writeln!(s, "\n## Greedy against stochastic (sampling) policy\n\n{}.\n", st.definition);
    let _ = writeln!(
        s,
        "| policy | θ̇₀ greedy | θ̇₀ stochastic | P(survive) at greedy θ̇₀ | ẋ₀ greedy | ẋ₀ stochastic | P(survive) at greedy ẋ₀ |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for p in &st.ppo {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            p.label,
            opt(p.theta_dot.greedy, 3),
            opt(p.theta_dot.stochastic, 3),
            opt(p.theta_dot.p_survive_at_greedy_critical, 2),
            opt(p.x_dot.greedy, 3),
            opt(p.x_dot.stochastic, 3),
            opt(p.x_dot.p_survive_at_greedy_critical, 2),
        );
    }
    let _ = writeln!(
        s,
        "| **median** | {:.3} | {:.3} | | {:.3} | {:.3} | |",
        st.theta_dot_greedy_median, st.theta_dot_median, st.x_dot_greedy_median, st.x_dot_median
    );

    let _ = writeln!(s, "\n## Per policy\n");
    let _ = writeln!(
        s,
        "| policy | nominal | θ̇₀ bisection | θ̇₀ grid | ẋ₀ bisection | ẋ₀ grid | ROA / LQR | widened failures ({}) |",
        r.widened.iter().map(|w| format!("{}", w.width)).collect::<Vec<_>>().join(", ")
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for (i, nom) in r.nominal.ppo.iter().enumerate() {
        let (td, xd) = (&r.critical.theta_dot.ppo[i], &r.critical.x_dot.ppo[i]);
        let _ = writeln!(
            s,
            "| {} | {:.1} | {} | {} | {} | {} | {} | {} |",
            nom.label,
            nom.stats.mean,
            opt(td.critical, 3),
            opt(td.smallest_failing, 2),
            opt(xd.critical, 3),
            opt(xd.smallest_failing, 2),
            opt(r.roa.ppo[i].ratio_to_lqr, 3),
            r.widened.iter().map(|w| w.ppo[i].to_string()).collect::<Vec<_>>().join(" / ")
        );
    }
    let t = &r.timing;
    let _ = writeln!(
        s,
        "\nWall time {:.2} s (nominal {:.2}, critical {:.2}, widened {:.2}, ROA {:.2}, stochastic {:.2}) on {} threads, \
         load average {}.",
        t.wall_s,
        t.phases.nominal_s,
        t.phases.critical_s,
        t.phases.widened_s,
        t.phases.roa_s,
        t.phases.stochastic_s,
        t.threads,
        t.loadavg.map_or("unknown".into(), |l| format!("{:.2} {:.2} {:.2}", l[0], l[1], l[2]))
    );
    s
}
