//! Figures that censored data may only bound. A run still unsolved when it stopped after c
//! steps has a first passage somewhere above c, so any statistic that such a value reaches is
//! known only from one side. [`Bounded`] carries that: `Exact` when no censored value can move
//! the figure, `Greater`/`AtLeast` for a lower bound (strict or not), `Less`/`AtMost` for an
//! upper bound (a ratio whose denominator is censored), `Undetermined` when neither side is
//! bounded (a ratio of two censored figures). Its `Display` prints "> 149504", "≥ 2.413" and so
//! on, honouring the formatter's precision.
//!
//! **How a bound is derived.** Every order statistic used here (a linear-interpolated quantile,
//! the interquartile mean) is a nondecreasing function of each sample value. Each value is known
//! to lie in an interval: `[x, x]` if exact, `(c, ∞)` if censored at c. Evaluating the statistic
//! on all lower ends gives a lower bound and on all upper ends an upper bound (`l_statistic`).
//! When the two agree the figure is exact. The lower bound is strict exactly when, in the order
//! the values take as each strictly-bounded one rises by an infinitesimal ε (ties: exact before
//! strict), a strictly-bounded value sits at a position the statistic gives positive weight.
//! Percentile-bootstrap ends are order statistics of replicate figures, so the same rule marks
//! them ([`quantile_bounded`]).

use std::fmt;

/// What is known about a figure relative to its `value`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundKind {
    /// The figure is `value`; no censored value reaches it.
    #[default]
    Exact,
    /// The figure is strictly above `value`.
    Greater,
    /// The figure is at or above `value`.
    AtLeast,
    /// The figure is strictly below `value`.
    Less,
    /// The figure is at or below `value`.
    AtMost,
    /// Censored values bound the figure from neither side (`value` is the naive number).
    Undetermined,
}

/// A figure and what censoring lets us say about it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bounded {
    pub value: f64,
    pub kind: BoundKind,
}

/// Which side of the truth a bound sits on, and whether it is strict.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Side {
    Exact,
    Lower { strict: bool },
    Upper { strict: bool },
    Neither,
}

impl Bounded {
    pub fn exact(value: f64) -> Self {
        Bounded { value, kind: BoundKind::Exact }
    }

    /// The bound for a value censored at `c`: strictly above c.
    pub fn greater(c: f64) -> Self {
        Bounded { value: c, kind: BoundKind::Greater }
    }

    pub fn is_exact(&self) -> bool {
        self.kind == BoundKind::Exact
    }

    /// "", ">", "≥", "<", "≤", or "?" for [`BoundKind::Undetermined`].
    pub fn prefix(&self) -> &'static str {
        match self.kind {
            BoundKind::Exact => "",
            BoundKind::Greater => ">",
            BoundKind::AtLeast => "≥",
            BoundKind::Less => "<",
            BoundKind::AtMost => "≤",
            BoundKind::Undetermined => "?",
        }
    }

    /// The figure printed with `fmt_value` for the number, e.g.
    /// `b.display_with(|v| format!("{v:.3}×"))` → "> 2.413×". Undetermined prints "undetermined".
    /// `fmt_value` rounds as it likes, so a bound goes through [`Bounded::display`] instead.
    pub fn display_with(&self, fmt_value: impl Fn(f64) -> String) -> String {
        match self.kind {
            BoundKind::Exact => fmt_value(self.value),
            BoundKind::Undetermined => "undetermined".into(),
            _ => format!("{} {}", self.prefix(), fmt_value(self.value)),
        }
    }

    /// The figure in `style` followed by `unit`, a bound rounded toward the side it bounds
    /// ([`round_toward`]): "> 2.47×" for a ratio above 2.4759, "≤ 1.0e-4" for a p at most 1e-4.
    pub fn display(&self, style: Style, unit: &str) -> String {
        let dir = match self.kind {
            BoundKind::Greater | BoundKind::AtLeast => Rounding::Down,
            BoundKind::Less | BoundKind::AtMost => Rounding::Up,
            BoundKind::Exact | BoundKind::Undetermined => Rounding::Nearest,
        };
        self.display_with(|v| format!("{}{unit}", round_toward(v, dir, style)))
    }

    fn side(&self) -> Side {
        match self.kind {
            BoundKind::Exact => Side::Exact,
            BoundKind::Greater => Side::Lower { strict: true },
            BoundKind::AtLeast => Side::Lower { strict: false },
            BoundKind::Less => Side::Upper { strict: true },
            BoundKind::AtMost => Side::Upper { strict: false },
            BoundKind::Undetermined => Side::Neither,
        }
    }

    fn from_side(value: f64, side: Side) -> Self {
        let kind = match side {
            Side::Exact => BoundKind::Exact,
            Side::Lower { strict: true } => BoundKind::Greater,
            Side::Lower { strict: false } => BoundKind::AtLeast,
            Side::Upper { strict: true } => BoundKind::Less,
            Side::Upper { strict: false } => BoundKind::AtMost,
            Side::Neither => BoundKind::Undetermined,
        };
        Bounded { value, kind }
    }

    /// The interval of values the truth may take: (lower end, lower strict, upper end, upper
    /// strict), with ±∞ for an open side.
    fn interval(&self) -> (f64, bool, f64, bool) {
        let v = self.value;
        match self.side() {
            Side::Exact => (v, false, v, false),
            Side::Lower { strict } => (v, strict, f64::INFINITY, false),
            Side::Upper { strict } => (f64::NEG_INFINITY, false, v, strict),
            Side::Neither => (f64::NEG_INFINITY, false, f64::INFINITY, false),
        }
    }

    /// self / other for figures that are positive (steps, medians, RMST): a lower bound over
    /// an exact or upper-bounded denominator stays a lower bound, an exact numerator over a
    /// lower-bounded denominator becomes an upper bound, and two lower bounds bound nothing.
    pub fn ratio(&self, other: &Bounded) -> Bounded {
        let flipped = match other.side() {
            Side::Lower { strict } => Side::Upper { strict },
            Side::Upper { strict } => Side::Lower { strict },
            s => s,
        };
        let side = match (self.side(), flipped) {
            (Side::Exact, s) | (s, Side::Exact) => s,
            (Side::Lower { strict: a }, Side::Lower { strict: b }) => Side::Lower { strict: a || b },
            (Side::Upper { strict: a }, Side::Upper { strict: b }) => Side::Upper { strict: a || b },
            _ => Side::Neither,
        };
        Bounded::from_side(self.value / other.value, side)
    }
}

impl fmt::Display for Bounded {
    /// "149504", "> 149504", "≥ 2.41" (with `{:.2}`, a bound rounded toward its side),
    /// "undetermined".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match f.precision() {
            Some(p) => f.write_str(&self.display(Style::Fixed(p), "")),
            None => f.write_str(&self.display_with(|v| format!("{v}"))),
        }
    }
}

/// How a number is printed: `Fixed(d)` decimals, or `Sci(d)` decimals of the mantissa in
/// e-notation ("1.0e-4" is `Sci(1)`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    Fixed(usize),
    Sci(usize),
}

/// Which way a printed number may move from the figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rounding {
    /// To the closest printable number (an exact figure).
    Nearest,
    /// To the largest printable number not above the figure (a lower bound stays one).
    Down,
    /// To the smallest printable number not below it (an upper bound stays one).
    Up,
}

/// `v` printed in `style`, rounded as `dir` says. The nearest printable number is taken first;
/// when it lies on the wrong side of `v`, the neighbouring one on the right side is printed (one
/// unit of the last printed digit away, which the formatter prints exactly).
pub fn round_toward(v: f64, dir: Rounding, style: Style) -> String {
    let print = |x: f64| match style {
        Style::Fixed(d) => format!("{x:.d$}"),
        Style::Sci(d) => format!("{x:.d$e}"),
    };
    let near = print(v);
    let Ok(printed) = near.parse::<f64>() else { return near };
    let wrong = match dir {
        Rounding::Nearest => false,
        Rounding::Down => printed > v,
        Rounding::Up => printed < v,
    };
    if !wrong || !v.is_finite() {
        return near;
    }
    let unit = match style {
        Style::Fixed(d) => 10f64.powi(-(d as i32)),
        Style::Sci(d) => {
            let exp: i32 = near.rsplit('e').next().and_then(|e| e.parse().ok()).unwrap_or(0);
            10f64.powi(exp - d as i32)
        }
    };
    print(if dir == Rounding::Down { printed - unit } else { printed + unit })
}

/// A nondecreasing statistic of a sorted sample, given as the positions it weighs (with
/// positive weight) for a sample of size n and the function computing it from the sorted
/// values. Only the weighed positions are read, so their arithmetic is exactly that of the
/// plain statistic.
pub(crate) struct LStatistic<'a> {
    pub(crate) weighed: &'a dyn Fn(usize) -> Vec<usize>,
    pub(crate) eval: &'a dyn Fn(&[f64]) -> f64,
}

/// The statistic of a sample of bounded values, bounded as the module documentation says.
/// With every value exact, the result is exact and bit-identical to `eval` on the sorted values.
pub(crate) fn l_statistic(values: &[Bounded], stat: &LStatistic) -> Bounded {
    let n = values.len();
    if n == 0 {
        return Bounded::exact(f64::NAN);
    }
    let weighed = (stat.weighed)(n);
    let ends: Vec<_> = values.iter().map(Bounded::interval).collect();
    // Lower ends, ties: non-strict before strict (the strict ones rise by ε).
    let mut lo: Vec<(f64, bool)> = ends.iter().map(|e| (e.0, e.1)).collect();
    lo.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    // Upper ends, ties: strict before non-strict (the strict ones fall by ε).
    let mut hi: Vec<(f64, bool)> = ends.iter().map(|e| (e.2, e.3)).collect();
    hi.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
    let side_value = |sorted: &[(f64, bool)]| -> (f64, bool) {
        if let Some(&(inf, _)) = weighed.iter().map(|&k| &sorted[k]).find(|e| e.0.is_infinite()) {
            return (inf, false);
        }
        // Unweighed positions may hold ±∞ but carry no weight; clamp them to the finite range
        // (which keeps the order) so that `eval` never forms 0·∞.
        let finite = sorted.iter().map(|e| e.0).filter(|x| x.is_finite());
        let (min, max) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        let xs: Vec<f64> = sorted.iter().map(|e| e.0.clamp(min, max)).collect();
        (((stat.eval)(&xs)), weighed.iter().any(|&k| sorted[k].1))
    };
    let (low, low_strict) = side_value(&lo);
    let (high, high_strict) = side_value(&hi);
    let side = if low.is_finite() && low == high {
        Side::Exact
    } else if low.is_finite() {
        Side::Lower { strict: low_strict }
    } else if high.is_finite() {
        return Bounded::from_side(high, Side::Upper { strict: high_strict });
    } else {
        Side::Neither
    };
    let value = if side == Side::Neither { (stat.eval)(&naive(values)) } else { low };
    Bounded::from_side(value, side)
}

/// The values sorted, bounds taken at face value (what `Undetermined` reports).
fn naive(values: &[Bounded]) -> Vec<f64> {
    let mut v: Vec<f64> = values.iter().map(|b| b.value).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// The type-7 (numpy linear) positions that the q-quantile of n sorted values weighs.
pub fn quantile_positions(n: usize, q: f64) -> Vec<usize> {
    let h = (n - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    if h > lo as f64 && lo + 1 < n {
        vec![lo, lo + 1]
    } else {
        vec![lo]
    }
}

/// The q-quantile (numpy linear, as [`super::quantile()`]) of bounded values.
pub fn quantile_bounded(values: &[Bounded], q: f64) -> Bounded {
    let weighed = |n: usize| quantile_positions(n, q);
    let eval = |s: &[f64]| super::quantile::quantile_sorted(s, q);
    l_statistic(values, &LStatistic { weighed: &weighed, eval: &eval })
}

/// The interquartile mean (as [`super::iqm`]: ⌊n/4⌋ dropped from each end) of bounded values.
pub fn iqm_bounded(values: &[Bounded]) -> Bounded {
    let weighed = |n: usize| (n / 4..n - n / 4).collect();
    l_statistic(values, &LStatistic { weighed: &weighed, eval: &super::quantile::iqm })
}

/// The fewest decimals (at least `min`, at most 9) at which every x of `xs` still prints on
/// its own side of `reference`: an interval end of 0.997 against a ratio of 1 needs three
/// ("0.997", where two would print "1.00" and hide that the interval contains 1).
pub fn decimals_keeping_side(xs: &[f64], reference: f64, min: usize) -> usize {
    let keeps = |d: usize| {
        xs.iter().all(|&x| {
            let printed: f64 = format!("{x:.d$}").parse().unwrap_or(x);
            printed.partial_cmp(&reference) == x.partial_cmp(&reference)
        })
    };
    (min..=9).find(|&d| keeps(d)).unwrap_or(9)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(v: f64) -> Bounded {
        Bounded::greater(v)
    }
    fn e(v: f64) -> Bounded {
        Bounded::exact(v)
    }

    #[test]
    fn display_marks_the_side() {
        assert_eq!(format!("{:.0}", g(149_504.0)), "> 149504");
        assert_eq!(format!("{:.2}", Bounded { value: 2.4149, kind: BoundKind::AtLeast }), "≥ 2.41");
        assert_eq!(format!("{}", e(3.5)), "3.5");
        assert_eq!(
            Bounded { value: 1.0, kind: BoundKind::AtMost }.display_with(|v| format!("{v:.1}×")),
            "≤ 1.0×"
        );
        assert_eq!(format!("{}", Bounded { value: 1.0, kind: BoundKind::Undetermined }), "undetermined");
    }

    /// A bound is never printed on the wrong side of itself: the "> 2.48" for a lower
    /// bound of 2.4759 (and 9.4194 → "> 9.41"), an upper bound rounded up, exact figures to the
    /// nearest, in fixed and in e-notation.
    #[test]
    fn bounds_round_toward_the_side_they_bound() {
        let b = |value, kind| Bounded { value, kind };
        assert_eq!(format!("{:.2}", g(2.475_887_652_358_240_5)), "> 2.47");
        assert_eq!(format!("{:.2}", g(9.4194)), "> 9.41");
        assert_eq!(format!("{:.2}", b(2.4759, BoundKind::AtLeast)), "≥ 2.47");
        assert_eq!(format!("{:.2}", b(0.9312, BoundKind::Less)), "< 0.94");
        assert_eq!(format!("{:.0}", b(148_756.4, BoundKind::AtMost)), "≤ 148757");
        assert_eq!(format!("{:.2}", e(2.4759)), "2.48");
        // a bound already on a printable number stays on it
        assert_eq!(format!("{:.2}", g(2.47)), "> 2.47");
        assert_eq!(format!("{:.0}", g(149_504.0)), "> 149504");
        assert_eq!(b(1.04e-4, BoundKind::AtMost).display(Style::Sci(1), ""), "≤ 1.1e-4");
        assert_eq!(b(9.99e-6, BoundKind::AtMost).display(Style::Sci(1), ""), "≤ 1.0e-5");
        assert_eq!(b(1.06e-4, BoundKind::AtLeast).display(Style::Sci(1), ""), "≥ 1.0e-4");
        assert_eq!(b(1.0e-4, BoundKind::AtLeast).display(Style::Sci(1), ""), "≥ 1.0e-4");
        assert_eq!(g(2.4759).display(Style::Fixed(2), "×"), "> 2.47×");
        // every lower bound prints at or below itself, every upper bound at or above
        for i in 0..5_000 {
            let v = 0.5 + i as f64 * 0.000_731_3;
            for d in 0..4 {
                let down: f64 = round_toward(v, Rounding::Down, Style::Fixed(d)).parse().unwrap();
                let up: f64 = round_toward(v, Rounding::Up, Style::Fixed(d)).parse().unwrap();
                assert!(down <= v && v <= up && up - down <= 10f64.powi(-(d as i32)) * 1.000_001, "{v} {d}");
            }
        }
    }

    #[test]
    fn decimals_show_which_side_of_one_an_end_is() {
        assert_eq!(decimals_keeping_side(&[0.997, 1.105], 1.0, 2), 3);
        assert_eq!(decimals_keeping_side(&[0.92, 1.08], 1.0, 2), 2);
        assert_eq!(decimals_keeping_side(&[1.0004, 1.2], 1.0, 2), 4);
        assert_eq!(decimals_keeping_side(&[1.0, 1.2], 1.0, 2), 2);
    }

    #[test]
    fn ratios_keep_the_side_they_can() {
        assert_eq!(g(10.0).ratio(&e(4.0)), Bounded { value: 2.5, kind: BoundKind::Greater });
        assert_eq!(e(10.0).ratio(&g(4.0)), Bounded { value: 2.5, kind: BoundKind::Less });
        assert_eq!(g(10.0).ratio(&g(4.0)).kind, BoundKind::Undetermined);
        assert_eq!(e(10.0).ratio(&e(4.0)), e(2.5));
        let at_most = Bounded { value: 4.0, kind: BoundKind::AtMost };
        assert_eq!(Bounded { value: 8.0, kind: BoundKind::AtLeast }.ratio(&at_most).kind, BoundKind::AtLeast);
    }

    #[test]
    fn quantiles_mark_what_a_censored_value_reaches() {
        let c = 100.0;
        // 4 exact, 1 censored: the median (position 2) is exact; Q3 (h = 3) is exact;
        // the 0.9 quantile (h = 3.6) interpolates into the censored value: > 40 + 0.6·60
        let s = [e(10.0), e(20.0), e(30.0), e(40.0), g(c)];
        assert_eq!(quantile_bounded(&s, 0.5), e(30.0));
        assert_eq!(quantile_bounded(&s, 0.75), e(40.0));
        let q9 = quantile_bounded(&s, 0.9);
        assert_eq!(q9.kind, BoundKind::Greater);
        assert!((q9.value - 76.0).abs() < 1e-12);
        // exactly half censored (n even): the median averages a real value and a censored one
        let half = [e(10.0), e(20.0), g(c), g(c)];
        assert_eq!(quantile_bounded(&half, 0.5), Bounded { value: 60.0, kind: BoundKind::Greater });
        // more than half: the median is a censored value itself
        let most = [e(10.0), g(c), g(c)];
        assert_eq!(quantile_bounded(&most, 0.5), g(c));
        // the IQM of 8 keeps positions 2..6: one censored value among them marks it
        let iq = [e(1.0), e(2.0), e(3.0), e(4.0), e(5.0), g(c), g(c), g(c)];
        assert_eq!(
            iqm_bounded(&iq),
            Bounded { value: (3.0 + 4.0 + 5.0 + c) / 4.0, kind: BoundKind::Greater }
        );
        let iq_clean = [e(1.0), e(2.0), e(3.0), e(4.0), e(5.0), e(6.0), e(7.0), g(c)];
        assert_eq!(iqm_bounded(&iq_clean), e(4.5));
    }

    #[test]
    fn early_censoring_gives_a_non_strict_bound() {
        // censored at 1 before two exact values: the median is 5 if the censored run's true
        // value is in (1, 5], up to 6 otherwise: "≥ 5"
        let s = [g(1.0), e(5.0), e(6.0)];
        assert_eq!(quantile_bounded(&s, 0.5), Bounded { value: 5.0, kind: BoundKind::AtLeast });
    }

    #[test]
    fn exact_samples_are_bit_identical_to_the_plain_statistics() {
        let xs: Vec<f64> = (0..37).map(|i| ((i * 7919) % 101) as f64 * 1.37 + 0.1).collect();
        let b: Vec<Bounded> = xs.iter().map(|&x| e(x)).collect();
        for q in [0.0, 0.1, 0.25, 0.5, 0.75, 0.975, 1.0] {
            assert_eq!(quantile_bounded(&b, q), e(crate::quantile(&xs, q)));
        }
        assert_eq!(iqm_bounded(&b), e(crate::iqm(&xs)));
    }

    /// The bound is the definition checked by brute force: replace every censored value by
    /// values above its bound, compute the plain statistic, and confirm the bound holds (and is
    /// attained in the limit for the non-strict kind).
    #[test]
    fn bounds_hold_for_every_completion_of_the_censored_values() {
        use polebench_core::rng::{stream, Stream};
        use rand::Rng;
        let mut rng = stream(3, Stream::Stats(501));
        for trial in 0..400 {
            let n = 3 + trial % 13;
            let s: Vec<Bounded> = (0..n)
                .map(|_| {
                    let v = rng.random_range(0..20) as f64;
                    if rng.random_bool(0.35) {
                        g(v)
                    } else {
                        e(v)
                    }
                })
                .collect();
            for q in [0.25, 0.5, 0.75] {
                let b = quantile_bounded(&s, q);
                for _ in 0..30 {
                    let filled: Vec<f64> = s
                        .iter()
                        .map(|x| if x.is_exact() { x.value } else { x.value + rng.random_range(1e-6..30.0) })
                        .collect();
                    let t = crate::quantile(&filled, q);
                    let ok = match b.kind {
                        BoundKind::Exact => t == b.value,
                        BoundKind::Greater => t > b.value,
                        BoundKind::AtLeast => t >= b.value - 1e-12,
                        _ => false,
                    };
                    assert!(ok, "{s:?} q={q}: {b:?} but a completion gives {t}");
                }
            }
        }
    }
}
