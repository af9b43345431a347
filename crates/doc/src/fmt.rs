//! Numbers as the documents print them, one rule per kind of number, so a figure reads the
//! same in the terminal, in a `.md` file and in the report.

/// `x` to `sig` significant digits, plain notation between 1e-3 and 1e6, scientific outside;
/// "—" when absent.
pub fn sig(x: f64, sig: usize) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e6).contains(&a) {
        return format!("{x:.*e}", sig.saturating_sub(1));
    }
    let decimals = (sig as i32 - 1 - a.log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// An optional number to `digits` significant digits, "—" when absent.
pub fn sig_or_dash(x: Option<f64>, digits: usize) -> String {
    x.map(|v| sig(v, digits)).unwrap_or_else(|| "—".into())
}

/// An optional number to `digits` decimals, "—" when absent.
pub fn fixed(x: Option<f64>, digits: usize) -> String {
    x.map_or("—".into(), |v| format!("{v:.digits$}"))
}

/// A number as a person reads it (the one formatter, [`polebench_core::fmt::num`]).
pub use polebench_core::fmt::num;

use polebench_stats::Style;

/// A p-value: three decimals from 0.001 up, else two significant figures in e-notation.
pub fn p_value(p: f64) -> String {
    if p >= 0.001 {
        format!("{p:.3}")
    } else {
        format!("{p:.1e}")
    }
}

/// A p-value that may be a bound, in [`p_value`]'s style: "≤ 1.0e-4" for one at most 1e-4
/// (rounded up, so the bound printed still holds), the plain p when exact.
pub fn p_bounded(p: &polebench_stats::Bounded) -> String {
    let style = if p.value >= 0.001 { Style::Fixed(3) } else { Style::Sci(1) };
    p.display(style, "")
}

/// A whole number of environment steps (rounded).
pub fn steps(x: f64) -> String {
    format!("{x:.0}")
}

/// A comma-free list of numbers, e.g. `[0.5, 1, 1.5]`.
pub fn list(xs: &[f64], f: impl Fn(f64) -> String) -> String {
    format!("[{}]", xs.iter().map(|x| f(*x)).collect::<Vec<_>>().join(", "))
}

/// The 1, 5 and 15-minute load averages, or "unknown".
pub fn loadavg(l: Option<[f64; 3]>) -> String {
    l.map_or("unknown".into(), |l| format!("{:.2} {:.2} {:.2}", l[0], l[1], l[2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_naturally() {
        assert_eq!(num(62144.0), "62144");
        assert_eq!(num(0.983919), "0.983919");
        assert_eq!(num(2.6e-15), "2.600e-15");
        assert_eq!(num(1.5), "1.5");
        assert_eq!(sig(2.169320341729921, 4), "2.169");
        assert_eq!(sig(0.983919, 3), "0.984");
        assert_eq!(sig(3.08e-12, 3), "3.08e-12");
        assert_eq!(sig_or_dash(None, 3), "—");
        assert_eq!(p_value(0.0286), "0.029");
        assert_eq!(p_value(1e-5), "1.0e-5");
        let at_most = |value| polebench_stats::Bounded { value, kind: polebench_stats::BoundKind::AtMost };
        assert_eq!(p_bounded(&at_most(9.999_900_000_999_991e-5)), "≤ 1.0e-4");
        assert_eq!(p_bounded(&at_most(1.0 / 100_001.0)), "≤ 1.0e-5");
        assert_eq!(p_bounded(&at_most(0.012_34)), "≤ 0.013");
        assert_eq!(p_bounded(&polebench_stats::Bounded::exact(0.012_34)), "0.012");
        assert_eq!(fixed(Some(1.2345), 2), "1.23");
        assert_eq!(list(&[0.5, 1.0], num), "[0.5, 1]");
        assert_eq!(loadavg(Some([1.0, 0.5, 0.25])), "1.00 0.50 0.25");
    }
}
