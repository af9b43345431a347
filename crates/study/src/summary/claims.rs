//! The write-up's ablation figures and the rule for what this study may say about each. A
//! claim is **not reproduced** only where the 95 % interval of the censor-true median ratio
//! excludes the write-up's figure; where the interval contains it and excludes 1 the claim is
//! **reproduced**; where it contains both the figure and 1 the study is **inconclusive** (it
//! cannot tell the claimed effect from none). An interval end that censoring only bounds
//! ("> 2.3") excludes nothing on its open side.

use crate::Family;
use polebench_stats::{BoundKind, Bounded, BoundedCi};
use serde::{Deserialize, Serialize};

/// Where the figures come from.
pub const SOURCE: &str = "the original write-up's ablation tables (16 seeds each)";

/// (family, config, ratio to the baseline, a lower bound?) as the write-up printed them: the
/// discrete table (no advantage normalisation 1.04×, no GAE 1.11×, no ratio clipping 2.34×) and
/// the continuous one (1.01×, 1.13×, and no clipping 0/16 solved, ">150 000", 2.35×).
const WRITE_UP: [(Family, &str, f64, bool); 6] = [
    (Family::Discrete, "no_adv_norm", 1.04, false),
    (Family::Discrete, "no_gae", 1.11, false),
    (Family::Discrete, "no_clip", 2.34, false),
    (Family::Continuous, "no_adv_norm", 1.01, false),
    (Family::Continuous, "no_gae", 1.13, false),
    (Family::Continuous, "no_clip", 2.35, true),
];

/// What the study says about one write-up figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Reproduced,
    Inconclusive,
    NotReproduced,
}

/// One write-up figure and the verdict on it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// The write-up's ratio ("> 2.35" when it printed a censored bound).
    pub write_up: Bounded,
    pub verdict: Verdict,
}

impl Claim {
    /// The sentence a table cell or a README line may use.
    pub fn wording(&self) -> String {
        let x = self.write_up.display_with(|v| format!("{v:.2}×"));
        match self.verdict {
            Verdict::Reproduced => {
                format!("reproduced: the interval contains the write-up's {x} and excludes 1")
            }
            Verdict::Inconclusive => {
                format!("inconclusive: the interval contains both the write-up's {x} and 1 (no effect)")
            }
            Verdict::NotReproduced => format!("not reproduced: the interval excludes the write-up's {x}"),
        }
    }
}

/// The write-up's figure for `config` of `family`, if it printed one.
pub fn write_up(family: Family, config: &str) -> Option<Bounded> {
    WRITE_UP.iter().find(|c| c.0 == family && c.1 == config).map(|&(_, _, v, bound)| {
        if bound {
            Bounded::greater(v)
        } else {
            Bounded::exact(v)
        }
    })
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

/// The rule of the module text.
pub fn verdict(ci: &BoundedCi, claim: &Bounded) -> Verdict {
    if excludes(ci, claim.value, !claim.is_exact()) {
        Verdict::NotReproduced
    } else if excludes(ci, 1.0, false) {
        Verdict::Reproduced
    } else {
        Verdict::Inconclusive
    }
}

/// The claim on `config` of `family` judged by `ci`, if the write-up made one.
pub fn judge(family: Family, config: &str, ci: &BoundedCi) -> Option<Claim> {
    write_up(family, config).map(|w| Claim { write_up: w, verdict: verdict(ci, &w) })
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

    /// The two cases and the third outcome.
    #[test]
    fn the_wording_rule() {
        let claim = e(1.13);
        assert_eq!(verdict(&ci(e(0.99), e(1.17)), &claim), Verdict::Inconclusive);
        assert_eq!(verdict(&ci(e(0.92), e(1.08)), &claim), Verdict::NotReproduced);
        assert_eq!(verdict(&ci(e(1.05), e(1.2)), &claim), Verdict::Reproduced);
        assert_eq!(verdict(&ci(e(1.14), e(1.3)), &claim), Verdict::NotReproduced);
        // an upper end censoring only bounds from below rules nothing out above it
        assert_eq!(verdict(&ci(e(1.5), Bounded::greater(2.0)), &e(2.34)), Verdict::Reproduced);
        // a censored claim "> 2.35": excluded only by an interval wholly at or below 2.35
        let bound = Bounded::greater(2.35);
        assert_eq!(verdict(&ci(e(1.2), e(2.3)), &bound), Verdict::NotReproduced);
        assert_eq!(verdict(&ci(e(1.2), e(2.4)), &bound), Verdict::Reproduced);
        assert_eq!(verdict(&ci(Bounded::greater(2.0), Bounded::greater(2.4)), &bound), Verdict::Reproduced);
    }

    #[test]
    fn claims_are_per_family() {
        assert_eq!(write_up(Family::Discrete, "no_gae"), Some(e(1.11)));
        assert_eq!(write_up(Family::Continuous, "no_gae"), Some(e(1.13)));
        assert_eq!(write_up(Family::Continuous, "no_clip"), Some(Bounded::greater(2.35)));
        assert_eq!(write_up(Family::Discrete, "no_multi_epoch"), None);
    }
}
