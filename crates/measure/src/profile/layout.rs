//! The profile as a document: one table of every axis with its figure, the ends of its last
//! bracket and its protocol, and the cost of the measurement.

use super::{AxisFigure, Direction, Profile};
use crate::basin::Verdict;
use polebench_doc::fmt::sig;
use polebench_doc::{Doc, Table};

/// The figure as a table cell: `≥ b` when the whole bracket survived, `—` when nothing did.
pub fn figure(a: &AxisFigure) -> String {
    let unit = if a.unit.is_empty() { String::new() } else { format!(" {}", a.unit) };
    match (a.verdict, a.value) {
        (Verdict::Found, Some(v)) => format!("{}{unit}", sig(v, 6)),
        (Verdict::SurvivesBracket, Some(v)) => {
            let bound = if a.direction == Direction::Up { "≥" } else { "≤" };
            format!("{bound} {}{unit} (whole bracket survived)", sig(v, 6))
        }
        _ => "— (fails at the nominal end)".into(),
    }
}

impl Profile {
    /// The profile of one controller as a document.
    pub fn doc(&self) -> Doc {
        let mut d = Doc::new();
        d.heading(3, format!("Robustness profile: {}", self.controller));
        let mut t = Table::new(["axis", "direction", "figure", "last survived / failed", "protocol"]);
        for a in &self.axes {
            let dir = match a.direction {
                Direction::Up => "up",
                Direction::Down => "down",
            };
            t.row([
                a.label.clone(),
                dir.to_string(),
                figure(a),
                format!("{} / {}", sig(a.survived, 6), sig(a.failed, 6)),
                a.protocol.clone(),
            ]);
        }
        t.row([
            "region of attraction (θ̇₀, ẋ₀)".to_string(),
            String::new(),
            format!("{} (rad/s)·(m/s)", sig(self.roa.area, 4)),
            format!("{} of {} points", self.roa.surviving_points, self.roa.points * self.roa.points),
            format!(
                "grid of {} × {} starts over [−{e}, {e}]² from the exact origin, 500 steps each",
                self.roa.points,
                self.roa.points,
                e = self.roa.extent
            ),
        ]);
        d.table(t);
        d.para(format!(
            "Cost: {} controller calls for {} plant steps, {:.2} s wall.",
            self.cost.batch_calls, self.cost.steps, self.cost.wall_s
        ));
        d
    }
}
