//! Adam with PyTorch's bias correction and `eps` added after the square root, a linear
//! learning-rate schedule and global gradient-norm clipping. Buffers are allocated once.

use super::Real;

/// Adam state for one flat parameter vector.
#[derive(Clone, Debug)]
pub struct Adam<T> {
    m: Vec<T>,
    v: Vec<T>,
    t: i32,
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
}

impl<T: Real> Adam<T> {
    pub fn new(n: usize, eps: f64) -> Self {
        Adam { m: vec![T::ZERO; n], v: vec![T::ZERO; n], t: 0, beta1: 0.9, beta2: 0.999, eps }
    }

    /// One step at learning rate `lr`.
    pub fn step(&mut self, params: &mut [T], grad: &[T], lr: f64) {
        assert!(params.len() == self.m.len() && grad.len() == self.m.len());
        self.t += 1;
        let bc1 = 1.0 - self.beta1.powi(self.t);
        let bc2 = 1.0 - self.beta2.powi(self.t);
        let (b1, b2) = (T::from_f64(self.beta1), T::from_f64(self.beta2));
        let (c1, c2) = (T::ONE - b1, T::ONE - b2);
        let step = T::from_f64(lr / bc1);
        let inv_sqrt_bc2 = T::from_f64(1.0 / bc2.sqrt());
        let eps = T::from_f64(self.eps);
        let k = AdamConsts { b1, b2, c1, c2, step, inv_sqrt_bc2, eps };
        T::adam_update(params, grad, &mut self.m, &mut self.v, &k);
    }
}

/// The per-step constants of one Adam update.
#[derive(Clone, Copy, Debug)]
pub struct AdamConsts<T> {
    pub b1: T,
    pub b2: T,
    pub c1: T,
    pub c2: T,
    pub step: T,
    pub inv_sqrt_bc2: T,
    pub eps: T,
}

/// The elementwise Adam update (IEEE-exact operations only, so every vector width gives the
/// same bits).
#[inline(always)]
pub fn adam_loop<T: Real>(params: &mut [T], grad: &[T], m: &mut [T], v: &mut [T], k: &AdamConsts<T>) {
    for (((p, &g), m), v) in params.iter_mut().zip(grad).zip(m.iter_mut()).zip(v.iter_mut()) {
        *m = k.b1 * *m + k.c1 * g;
        *v = k.b2 * *v + k.c2 * g * g;
        *p -= k.step * *m / (v.sqrt() * k.inv_sqrt_bc2 + k.eps);
    }
}

/// Scale all gradient vectors together so their joint L2 norm is at most `max_norm`
/// (PyTorch's `clip_grad_norm_`: factor `max_norm / (norm + 1e-6)` when it is below 1).
/// Returns the norm before clipping.
pub fn clip_global_norm<T: Real>(grads: &mut [&mut [T]], max_norm: f64) -> f64 {
    let sq: f64 = grads.iter().map(|g| sum_of_squares(g).to_f64()).sum();
    let norm = sq.sqrt();
    let coef = max_norm / (norm + 1e-6);
    if coef < 1.0 {
        let c = T::from_f64(coef);
        for g in grads.iter_mut() {
            for x in g.iter_mut() {
                *x *= c;
            }
        }
    }
    norm
}

/// Partial sums kept side by side in [`sum_of_squares`]: two AVX-512 vectors of f32 (four AVX2
/// ones), enough independent chains to hide the add latency on either.
const SQ_LANES: usize = 32;

/// `Σ x²` with element `i` added into partial sum `i mod SQ_LANES`, the partial sums then
/// combined in a fixed pairwise tree. A single running sum was a 4-cycle dependency chain per
/// element (≈ 6 µs of a 160 µs minibatch step for 9 000 parameters); this order is fixed by
/// the code, not by the vector width, and forms no FMA, so it gives the same bits on every
/// instruction set.
pub fn sum_of_squares<T: Real>(g: &[T]) -> T {
    let mut acc = [T::ZERO; SQ_LANES];
    let mut chunks = g.chunks_exact(SQ_LANES);
    for c in &mut chunks {
        for (a, &x) in acc.iter_mut().zip(c) {
            *a += x * x;
        }
    }
    for (a, &x) in acc.iter_mut().zip(chunks.remainder()) {
        *a += x * x;
    }
    let mut width = SQ_LANES;
    while width > 1 {
        width /= 2;
        for i in 0..width {
            acc[i] += acc[i + width];
        }
    }
    acc[0]
}

/// The learning rate for update `k` (0-based) of `total`: CleanRL's `lr · (1 − k/total)`.
pub fn linear_anneal(lr: f64, k: usize, total: usize) -> f64 {
    lr * (1.0 - k as f64 / total as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adam_first_step_moves_each_parameter_by_lr() {
        // After one step m̂ = g and v̂ = g², so each parameter moves by lr·g/(|g| + eps).
        let mut adam = Adam::<f64>::new(3, 1e-5);
        let mut p = vec![1.0, 2.0, 3.0];
        adam.step(&mut p, &[0.5, -2.0, 1e-3], 0.1);
        let want = [
            1.0 - 0.1 * 0.5 / (0.5 + 1e-5),
            2.0 + 0.1 * 2.0 / (2.0 + 1e-5),
            3.0 - 0.1 * 1e-3 / (1e-3 + 1e-5),
        ];
        for (a, b) in p.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }

    /// The lane-parallel sum against an f64 sum of the same values (to f32 rounding), on
    /// lengths on and off the lane count, and exactly for sums that are exact in f32.
    #[test]
    fn sum_of_squares_matches_f64() {
        for n in [0usize, 1, 31, 32, 33, 4673, 4481] {
            let g: Vec<f32> = (0..n).map(|i| ((i * 7919 % 1013) as f32 - 506.0) * 1e-3).collect();
            let want: f64 = g.iter().map(|&x| (x as f64) * (x as f64)).sum();
            let got = sum_of_squares(&g) as f64;
            assert!((got - want).abs() <= 1e-6 * want.max(1e-30), "n = {n}: {got} vs {want}");
            let ones = vec![1.0f32; n];
            assert_eq!(sum_of_squares(&ones), n as f32);
        }
    }

    #[test]
    fn clipping_is_joint_over_all_vectors() {
        let mut a = vec![3.0f64];
        let mut b = vec![4.0f64];
        let n = clip_global_norm(&mut [&mut a, &mut b], 0.5);
        assert!((n - 5.0).abs() < 1e-12);
        assert!(((a[0] * a[0] + b[0] * b[0]).sqrt() - 0.5).abs() < 1e-6);
        assert!((a[0] / b[0] - 0.75).abs() < 1e-12);
        assert_eq!(linear_anneal(2e-3, 0, 146), 2e-3);
    }
}
