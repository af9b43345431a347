//! The sine and cosine of one angle in one C library call. glibc's `sincos` runs the same
//! routines as its `sin` and `cos` (the test below holds it to that, bit for bit, on a million
//! angles), at about the cost of one of them; the plants that need both of the same angle (the
//! double cart-pole's two poles at every RK4 stage, Acrobot-v1's θ₂) take them here.
//! `bench env --plant` measures what it buys (docs/performance.md).

extern "C" {
    fn sincos(x: f64, sin: *mut f64, cos: *mut f64);
}

/// `(sin x, cos x)`, bit for bit as `x.sin()` and `x.cos()`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let (mut s, mut c) = (0.0, 0.0);
    // SAFETY: `sincos` writes one f64 through each pointer, both to live locals, and reads
    // nothing else.
    unsafe { sincos(x, &mut s, &mut c) };
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::sin_cos;
    use rand::Rng;

    #[test]
    fn one_call_gives_the_bits_of_two() {
        let mut rng = polebench_core::rng::stream(0, polebench_core::rng::Stream::Checks(320));
        let specials = [0.0, -0.0, std::f64::consts::PI, 1e-300, 1e22, f64::NAN, f64::INFINITY, -7.5];
        let wide: Vec<f64> = (0..500_000).map(|_| rng.random_range(-1e3..1e3)).collect();
        let near: Vec<f64> = (0..500_000).map(|_| rng.random_range(-4.0..4.0)).collect();
        for x in specials.into_iter().chain(wide).chain(near) {
            let (s, c) = sin_cos(x);
            assert_eq!((s.to_bits(), c.to_bits()), (x.sin().to_bits(), x.cos().to_bits()), "x = {x:e}");
        }
    }
}
