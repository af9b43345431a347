//! The write-up's figures and the rule for what this study may say about each. A claim is judged
//! by a 95 % interval of the study's figure for the same thing (the censor-true median ratio for
//! steps, the difference of greedy-return medians for final performance), against the value that
//! means "no effect" (1 for a ratio, 0 for a difference).
//!
//! **A claim of an effect** (the write-up's test rejected at 0.05, or it printed no p):
//! * **not reproduced** where the interval excludes the write-up's figure;
//! * **reproduced** where the interval is known to contain it and excludes "no effect". Known
//!   to contain means an exact figure with the lower end known to be at or below it and the
//!   upper end at or above it: an end that censoring only bounds ("> 2.31") may lie on either
//!   side of a figure it is near, so it never shows containment, and a write-up figure that is
//!   itself a bound ("> 2.35") has no value to contain;
//! * **an effect, figure unchecked** where the interval excludes "no effect" but containment
//!   cannot be shown: only "the interval excludes 1" can be said;
//! * **inconclusive** elsewhere (the interval contains "no effect" and does not exclude the
//!   figure).
//!
//! **A claim of no effect** (the write-up's p ≥ 0.05) can never be shown by an interval that
//! contains 1, so it is judged by an equivalence test ([`polebench_stats::tost_log_ratio`], TOST
//! on the log ratio of the groups' steps, margin ±[`MARGIN_PCT`] %, declared before looking):
//! **reproduced** where TOST shows equivalence at α = 0.05, **not reproduced** where the interval
//! excludes 1 (an effect where the write-up found none), **inconclusive** elsewhere. TOST needs
//! every run solved in both groups (a censored run has no steps to take the log of).
//!
//! An interval end that censoring only bounds ("> 2.3") excludes nothing on its open side.

use crate::Family;
use polebench_stats::{BoundKind, Bounded, BoundedCi, Style, Tost};
use serde::{Deserialize, Serialize};

/// Where the figures come from.
pub const SOURCE: &str = "the original write-up's ablation tables (16 seeds each) and its text";

/// The equivalence margin for a claim of no effect: ±10 % on the log scale, a ratio in
/// [1/1.1, 1.1]. Declared here, before any run is judged by it.
pub const MARGIN_PCT: f64 = 10.0;
/// The level of every test here.
pub const ALPHA: f64 = 0.05;

/// The equivalence margin δ on the log scale.
pub fn margin() -> f64 {
    (1.0 + MARGIN_PCT / 100.0).ln()
}

/// What a write-up figure measures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// The ratio of steps-to-threshold medians to the baseline's, on the study's seeds.
    #[default]
    StepsRatio,
    /// The difference of final greedy-return medians from the baseline's, in points.
    GreedyReturnDiff,
    /// The ratio of steps-to-threshold medians to the baseline's, on the search's seeds.
    SearchStepsRatio,
}

impl Measure {
    /// The value of no effect.
    pub fn null(self) -> f64 {
        match self {
            Measure::GreedyReturnDiff => 0.0,
            _ => 1.0,
        }
    }

    /// A figure of this measure: "2.34×", "−100.0 points".
    pub fn show(self, b: &Bounded) -> String {
        match self {
            Measure::GreedyReturnDiff => b.display(Style::Fixed(1), " points"),
            _ => b.display(Style::Fixed(2), "×"),
        }
    }
}

/// One write-up figure: where, what it measures, its value (a bound where it printed one), its
/// p where it printed one, and its words where the figure is the text's.
struct WriteUp {
    family: Family,
    config: &'static str,
    measure: Measure,
    figure: f64,
    bound: bool,
    p: Option<f64>,
    text: Option<&'static str>,
}

const fn ratio(family: Family, config: &'static str, figure: f64, bound: bool, p: Option<f64>) -> WriteUp {
    WriteUp { family, config, measure: Measure::StepsRatio, figure, bound, p, text: None }
}

/// The write-up's figures: the discrete ablation table (no advantage normalisation 1.04×, p 0.054;
/// no GAE 1.11×, p 0.0006; no ratio clipping 2.34×, p 0.0001), the continuous one (1.01×, p 0.73;
/// 1.13×, p 0.0032; no clipping 0/16 solved, "> 150 000", 2.35×), and two sentences of its text:
/// the truncation bootstrap is worth "about 100 points of final performance", and an initial
/// log σ of 0 costs "about 50 % more steps" than −1.
const WRITE_UP: [WriteUp; 8] = [
    ratio(Family::Discrete, "no_adv_norm", 1.04, false, Some(0.054)),
    ratio(Family::Discrete, "no_gae", 1.11, false, Some(0.0006)),
    ratio(Family::Discrete, "no_clip", 2.34, false, Some(0.0001)),
    ratio(Family::Continuous, "no_adv_norm", 1.01, false, Some(0.73)),
    ratio(Family::Continuous, "no_gae", 1.13, false, Some(0.0032)),
    ratio(Family::Continuous, "no_clip", 2.35, true, None),
    WriteUp {
        family: Family::Discrete,
        config: "no_bootstrap",
        measure: Measure::GreedyReturnDiff,
        figure: -100.0,
        bound: false,
        p: None,
        text: Some("dropping the truncation bootstrap costs about 100 points of final performance"),
    },
    WriteUp {
        family: Family::Continuous,
        config: "init_log_std0",
        measure: Measure::SearchStepsRatio,
        figure: 1.5,
        bound: false,
        p: None,
        text: Some("an initial log σ of 0 costs about 50 % more steps than −1"),
    },
];

/// What the study says about one write-up figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Reproduced,
    Inconclusive,
    NotReproduced,
    /// The interval excludes "no effect" but cannot be shown to contain the figure (format 3).
    EffectOnly,
}

/// One write-up figure and the verdict on it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// The write-up's figure ("> 2.35" when it printed a censored bound).
    pub write_up: Bounded,
    pub verdict: Verdict,
    /// What the figure measures (format 3; older files: the steps ratio).
    #[serde(default)]
    pub measure: Measure,
    /// The write-up's p, where it printed one; ≥ 0.05 makes the claim one of no effect.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub write_up_p: Option<f64>,
    /// The write-up's words, where the figure is from its text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub text: Option<String>,
    /// The interval judged, where it is not the row's ratio interval (`effects.ratio`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub study: Option<BoundedCi>,
    /// The equivalence test of a claim of no effect (absent where TOST does not exist).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub equivalence: Option<Tost>,
}

impl Claim {
    /// Whether the write-up claimed no effect.
    pub fn is_null(&self) -> bool {
        self.write_up_p.is_some_and(|p| p >= ALPHA)
    }

    /// The sentence a table cell or a README line may use.
    pub fn wording(&self) -> String {
        let x = self.measure.show(&self.write_up);
        let none = match self.measure {
            Measure::GreedyReturnDiff => "0 (no effect)",
            _ => "1 (no effect)",
        };
        if self.is_null() {
            return self.null_wording(&x);
        }
        match self.verdict {
            Verdict::Reproduced => format!("reproduced: the interval contains the write-up's {x} and excludes {none}"),
            Verdict::EffectOnly => format!(
                "an effect: the interval excludes {none}; whether it contains the write-up's {x} cannot be said \
                 (an end, or the figure, is a bound)"
            ),
            Verdict::Inconclusive => {
                format!("inconclusive: the interval contains {none} and does not exclude the write-up's {x}")
            }
            Verdict::NotReproduced => format!("not reproduced: the interval excludes the write-up's {x}"),
        }
    }

    fn null_wording(&self, x: &str) -> String {
        let p = self.write_up_p.unwrap_or(f64::NAN);
        let claim = format!("the write-up's {x} (p {p}, no effect)");
        let tost = self.equivalence.as_ref().map(|t| {
            format!(
                "TOST p {} at ±{MARGIN_PCT:.0} %; geometric-mean ratio {:.2} [{:.2}, {:.2}], {:.0} % interval",
                polebench_doc::fmt::p_value(t.p),
                t.ratio,
                t.ratio_low,
                t.ratio_high,
                100.0 * (1.0 - 2.0 * t.alpha)
            )
        });
        let tost = tost.unwrap_or_else(|| "no TOST: a group has a censored run".into());
        match self.verdict {
            Verdict::Reproduced => format!("reproduced: {claim}; equivalence within ±{MARGIN_PCT:.0} % shown ({tost})"),
            Verdict::NotReproduced => format!("not reproduced: {claim}; the interval excludes 1 ({tost})"),
            _ => format!(
                "inconclusive: {claim}; the interval contains 1, but equivalence within ±{MARGIN_PCT:.0} % is not \
                 shown ({tost})"
            ),
        }
    }
}

/// Whether `config` of `family` has a write-up figure of `measure`.
pub fn has_claim(family: Family, config: &str, measure: Measure) -> bool {
    entry(family, config).is_some_and(|w| w.measure == measure)
}

fn entry(family: Family, config: &str) -> Option<&'static WriteUp> {
    WRITE_UP.iter().find(|c| c.family == family && c.config == config)
}

/// The write-up's figure for `config` of `family`, if it printed one.
pub fn write_up(family: Family, config: &str) -> Option<Bounded> {
    entry(family, config).map(|w| if w.bound { Bounded::greater(w.figure) } else { Bounded::exact(w.figure) })
}

/// Whether the interval rules out every value of (x, ∞) (`open`) or x itself.
fn excludes(ci: &BoundedCi, x: f64, open: bool) -> bool {
    let below = matches!(ci.low.kind, BoundKind::Exact | BoundKind::Greater | BoundKind::AtLeast)
        && !open
        && x < ci.low.value;
    let above = matches!(ci.high.kind, BoundKind::Exact | BoundKind::Less | BoundKind::AtMost)
        && if open { ci.high.value <= x } else { x > ci.high.value };
    below || above
}

/// Whether the interval is known to contain x: its lower end at or below x (exact, or an upper
/// bound at or below x) and its upper end at or above x (exact, or a lower bound at or above x).
fn contains(ci: &BoundedCi, x: f64) -> bool {
    let low =
        matches!(ci.low.kind, BoundKind::Exact | BoundKind::Less | BoundKind::AtMost) && ci.low.value <= x;
    let high = matches!(ci.high.kind, BoundKind::Exact | BoundKind::Greater | BoundKind::AtLeast)
        && ci.high.value >= x;
    low && high
}

/// Whether the interval rules out the value of no effect, `null`.
pub fn excludes_null(ci: &BoundedCi, null: f64) -> bool {
    excludes(ci, null, false)
}

/// The rule of the module text for a claim of an effect, `null` the value of no effect.
pub fn verdict(ci: &BoundedCi, claim: &Bounded, null: f64) -> Verdict {
    if excludes(ci, claim.value, !claim.is_exact()) {
        Verdict::NotReproduced
    } else if !excludes(ci, null, false) {
        Verdict::Inconclusive
    } else if claim.is_exact() && contains(ci, claim.value) {
        Verdict::Reproduced
    } else {
        Verdict::EffectOnly
    }
}

/// The rule of the module text for a claim of no effect.
pub fn null_verdict(ci: &BoundedCi, tost: Option<&Tost>) -> Verdict {
    if excludes(ci, 1.0, false) {
        Verdict::NotReproduced
    } else if tost.is_some_and(Tost::equivalent) {
        Verdict::Reproduced
    } else {
        Verdict::Inconclusive
    }
}

/// What a claim is judged on: the interval of its measure (`study`, when it is not the row's
/// ratio interval `ratio`) and the steps of both groups for the equivalence test (`None` where a
/// run is censored).
pub struct Evidence<'a> {
    pub ratio: &'a BoundedCi,
    pub study: Option<BoundedCi>,
    pub steps: Option<(Vec<f64>, Vec<f64>)>,
}

/// The claim on `config` of `family` judged on `ev`, if the write-up made one.
pub fn judge(family: Family, config: &str, ev: Evidence) -> Option<Claim> {
    let w = entry(family, config)?;
    let write_up = write_up(family, config)?;
    let ci = ev.study.as_ref().unwrap_or(ev.ratio);
    let null_claim = w.p.is_some_and(|p| p >= ALPHA);
    let equivalence = if null_claim {
        ev.steps.as_ref().and_then(|(a, b)| polebench_stats::tost_log_ratio(a, b, margin(), ALPHA))
    } else {
        None
    };
    let verdict = if null_claim {
        null_verdict(ci, equivalence.as_ref())
    } else {
        verdict(ci, &write_up, w.measure.null())
    };
    Some(Claim {
        write_up,
        verdict,
        measure: w.measure,
        write_up_p: w.p,
        text: w.text.map(String::from),
        study: ev.study,
        equivalence,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ci(low: Bounded, high: Bounded) -> BoundedCi {
        BoundedCi { point: low, low, high, level: 0.95, replicates: 1 }
    }
    fn e(v: f64) -> Bounded {
        Bounded::exact(v)
    }
    fn g(v: f64) -> Bounded {
        Bounded::greater(v)
    }

    /// The two cases and the other outcomes.
    #[test]
    fn the_wording_rule() {
        let claim = e(1.13);
        assert_eq!(verdict(&ci(e(0.99), e(1.17)), &claim, 1.0), Verdict::Inconclusive);
        assert_eq!(verdict(&ci(e(0.92), e(1.08)), &claim, 1.0), Verdict::NotReproduced);
        assert_eq!(verdict(&ci(e(1.05), e(1.2)), &claim, 1.0), Verdict::Reproduced);
        assert_eq!(verdict(&ci(e(1.14), e(1.3)), &claim, 1.0), Verdict::NotReproduced);
        // an upper end known to be above the figure shows it; one bounded below the figure does not
        assert_eq!(verdict(&ci(e(1.5), g(2.5)), &e(2.34), 1.0), Verdict::Reproduced);
        assert_eq!(verdict(&ci(e(1.5), g(2.0)), &e(2.34), 1.0), Verdict::EffectOnly);
        // a censored claim "> 2.35": excluded only by an interval wholly at or below 2.35
        let bound = g(2.35);
        assert_eq!(verdict(&ci(e(1.2), e(2.3)), &bound, 1.0), Verdict::NotReproduced);
        // a figure that is itself a bound has no value to contain
        assert_eq!(verdict(&ci(e(1.2), e(2.4)), &bound, 1.0), Verdict::EffectOnly);
        assert_eq!(verdict(&ci(g(2.0), g(2.4)), &bound, 1.0), Verdict::EffectOnly);
    }

    /// The no_clip case: both ends lower bounds ([> 2.31, > 2.48] against 2.34×) show an
    /// effect and nothing about the figure; so does a lower end that is a bound below the figure
    /// with an exact upper end, and an upper end "< x" above the figure.
    #[test]
    fn a_bounded_end_never_shows_containment() {
        assert_eq!(verdict(&ci(g(2.313), g(2.476)), &e(2.34), 1.0), Verdict::EffectOnly);
        assert_eq!(verdict(&ci(g(2.1), e(2.6)), &e(2.34), 1.0), Verdict::EffectOnly);
        let less = Bounded { value: 2.6, kind: BoundKind::Less };
        assert_eq!(verdict(&ci(e(2.1), less), &e(2.34), 1.0), Verdict::EffectOnly);
        // a lower end "≤ 2.2" is below the figure but may be below 1 too
        let at_most = Bounded { value: 2.2, kind: BoundKind::AtMost };
        assert!(contains(&ci(at_most, e(2.6)), 2.34));
        assert_eq!(verdict(&ci(at_most, e(2.6)), &e(2.34), 1.0), Verdict::Inconclusive);
        let c = Claim {
            write_up: e(2.34),
            verdict: Verdict::EffectOnly,
            measure: Measure::StepsRatio,
            write_up_p: Some(0.0001),
            text: None,
            study: None,
            equivalence: None,
        };
        assert!(c.wording().starts_with("an effect: the interval excludes 1"), "{}", c.wording());
        assert!(
            c.wording().contains("whether it contains the write-up's 2.34× cannot be said"),
            "{}",
            c.wording()
        );
    }

    /// A greedy-return difference: no effect is 0, and [0, 0] excludes the write-up's −100.
    #[test]
    fn differences_are_judged_against_zero() {
        assert_eq!(verdict(&ci(e(0.0), e(0.0)), &e(-100.0), 0.0), Verdict::NotReproduced);
        assert_eq!(verdict(&ci(e(-130.0), e(-20.0)), &e(-100.0), 0.0), Verdict::Reproduced);
        assert_eq!(verdict(&ci(e(-130.0), e(5.0)), &e(-100.0), 0.0), Verdict::Inconclusive);
    }

    /// A claim of no effect: reproduced only by an equivalence test, refuted by an interval
    /// excluding 1, inconclusive otherwise (the continuous no_adv_norm case, and one of each).
    #[test]
    fn null_claims_need_an_equivalence_test() {
        let base: Vec<f64> = (0..16).map(|i| 62_000.0 + 300.0 * ((i * 7) % 16) as f64).collect();
        let near: Vec<f64> = base.iter().map(|v| v * 1.01).collect();
        let ev = |steps: Option<(Vec<f64>, Vec<f64>)>, c: BoundedCi| (c, steps);
        let (c, steps) = ev(Some((near.clone(), base.clone())), ci(e(0.95), e(1.07)));
        let claim =
            judge(Family::Continuous, "no_adv_norm", Evidence { ratio: &c, study: None, steps }).unwrap();
        assert!(claim.is_null());
        assert_eq!(claim.verdict, Verdict::Reproduced, "{claim:?}");
        assert!(claim.wording().contains("equivalence within ±10 % shown"), "{}", claim.wording());
        // the same interval with a spread too wide for ±10 %
        let wide: Vec<f64> =
            base.iter().enumerate().map(|(i, v)| v * if i % 2 == 0 { 0.7 } else { 1.4 }).collect();
        let claim = judge(
            Family::Continuous,
            "no_adv_norm",
            Evidence { ratio: &c, study: None, steps: Some((wide, base.clone())) },
        )
        .unwrap();
        assert_eq!(claim.verdict, Verdict::Inconclusive);
        assert!(claim.equivalence.as_ref().is_some_and(|t| !t.equivalent()));
        // censored runs: no TOST, inconclusive; an interval excluding 1 refutes the null claim
        let claim =
            judge(Family::Discrete, "no_adv_norm", Evidence { ratio: &c, study: None, steps: None }).unwrap();
        assert_eq!((claim.verdict, claim.equivalence.is_none()), (Verdict::Inconclusive, true));
        assert!(claim.wording().contains("no TOST"));
        let shifted = ci(e(1.05), e(1.2));
        let claim =
            judge(Family::Discrete, "no_adv_norm", Evidence { ratio: &shifted, study: None, steps: None })
                .unwrap();
        assert_eq!(claim.verdict, Verdict::NotReproduced);
        // an effect claim is never judged by TOST
        let claim = judge(
            Family::Continuous,
            "no_gae",
            Evidence { ratio: &c, study: None, steps: Some((near, base)) },
        )
        .unwrap();
        assert!(!claim.is_null() && claim.equivalence.is_none());
    }

    #[test]
    fn claims_are_per_family() {
        assert_eq!(write_up(Family::Discrete, "no_gae"), Some(e(1.11)));
        assert_eq!(write_up(Family::Continuous, "no_gae"), Some(e(1.13)));
        assert_eq!(write_up(Family::Continuous, "no_clip"), Some(g(2.35)));
        assert_eq!(write_up(Family::Discrete, "no_multi_epoch"), None);
        assert!(has_claim(Family::Discrete, "no_bootstrap", Measure::GreedyReturnDiff));
        assert!(has_claim(Family::Continuous, "init_log_std0", Measure::SearchStepsRatio));
        assert!(!has_claim(Family::Discrete, "init_log_std0", Measure::SearchStepsRatio));
    }
}
