//! The one formatter of a number a person reads: every message and description that prints a
//! value a user gave (a flag, a config key, a file's field) goes through [`num`], so a huge or
//! tiny value prints in a few characters (`1.000e300`, never 301 digits) and a plain one as typed.
//! The documents' own number formats (`polebench_doc::fmt`) build on it.

/// A number as a person reads it: integers whole, others to six decimals (trailing zeros
/// dropped), very small or large ones in scientific notation; `NaN`, `inf`, `-inf` as such.
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    if x == x.trunc() && x.abs() < 1e15 {
        return format!("{}", x as i64);
    }
    let a = x.abs();
    if !(1e-3..1e6).contains(&a) {
        format!("{x:.3e}")
    } else {
        let s = format!("{x:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn huge_and_tiny_values_print_short() {
        assert_eq!(num(1e300), "1.000e300");
        assert_eq!(num(-1.7976931348623157e308), "-1.798e308");
        assert_eq!(num(1e-300), "1.000e-300");
        assert_eq!(num(0.1), "0.1");
        assert_eq!(num(10.0), "10");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(num(f64::NEG_INFINITY), "-inf");
        assert!([1e20, 1e16, 123456789.5, 5e-7].iter().all(|&v| num(v).len() <= 10));
    }
}
