//! Closed intervals of `f64` with outward rounding, just enough arithmetic for the track bound
//! ([`super::track`]) to bound the pole subsystem's terms over a whole cell of states.
//!
//! Every operation computes the round-to-nearest result and then steps one ulp outward
//! (`next_down` / `next_up`), which encloses the exact result because round-to-nearest errs by
//! at most half an ulp. The transcendental functions step two ulps further out, covering libm's
//! documented error of under one ulp for `sin`, `cos` and `tan` on the small arguments used here.

/// `[lo, hi]`, `lo ≤ hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
}

fn out(lo: f64, hi: f64) -> Interval {
    Interval { lo: lo.next_down(), hi: hi.next_up() }
}

impl Interval {
    /// `[lo, hi]` exactly as given.
    pub fn new(lo: f64, hi: f64) -> Self {
        debug_assert!(lo <= hi, "interval [{lo}, {hi}]");
        Interval { lo, hi }
    }

    /// The one point `v`.
    pub fn point(v: f64) -> Self {
        Interval { lo: v, hi: v }
    }

    /// The smallest interval holding both.
    pub fn hull(self, o: Interval) -> Self {
        Interval { lo: self.lo.min(o.lo), hi: self.hi.max(o.hi) }
    }

    /// `k · self` for an exact constant `k`.
    pub fn scale(self, k: f64) -> Self {
        Interval::point(k) * self
    }

    /// `self²`, which is never negative.
    pub fn square(self) -> Self {
        let (a, b) = (self.lo.abs(), self.hi.abs());
        let hi = (a * a).max(b * b).next_up();
        let lo = if self.lo <= 0.0 && self.hi >= 0.0 { 0.0 } else { (a * a).min(b * b).next_down() };
        Interval { lo: lo.max(0.0), hi }
    }

    /// `sec θ · tan θ`, the derivative of `sec`: odd and increasing on (−π/2, π/2), so its
    /// range over the interval is spanned by the end points.
    pub fn sec_tan(self) -> Self {
        debug_assert!(self.lo > -1.5 && self.hi < 1.5);
        let f = |x: f64| x.tan() / x.cos();
        // tan and cos each within one ulp, the quotient rounded once: three ulps, and one more.
        let widen = |mut v: f64, up: bool| {
            for _ in 0..4 {
                v = if up { v.next_up() } else { v.next_down() };
            }
            v
        };
        Interval { lo: widen(f(self.lo), false), hi: widen(f(self.hi), true) }
    }
}

impl std::ops::Add for Interval {
    type Output = Interval;
    fn add(self, o: Interval) -> Interval {
        out(self.lo + o.lo, self.hi + o.hi)
    }
}

impl std::ops::Mul for Interval {
    type Output = Interval;
    fn mul(self, o: Interval) -> Interval {
        let c = [self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi];
        let lo = c.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        out(lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encloses_exact_results_on_a_sample() {
        // 0.1 + 0.2 is not exactly representable; the enclosure must hold the two neighbours
        // of the rounded sum, and a product's sign cases must come out ordered.
        let s = Interval::point(0.1) + Interval::point(0.2);
        assert!(s.lo < 0.1 + 0.2 && s.hi > 0.1 + 0.2);
        let p = Interval::new(-2.0, 3.0) * Interval::new(-5.0, 1.0);
        assert!(p.lo <= -15.0 && p.hi >= 10.0 && p.lo > -15.1 && p.hi < 10.1);
        let q = Interval::new(-2.0, 3.0).square();
        assert_eq!(q.lo, 0.0);
        assert!(q.hi >= 9.0);
        let st = Interval::new(-0.2, 0.1).sec_tan();
        let exact = |x: f64| x.sin() / (x.cos() * x.cos());
        assert!(st.lo <= exact(-0.2) && st.hi >= exact(0.1));
    }
}
