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
    let mut sq = 0.0f64;
    for g in grads.iter() {
        let mut part = T::ZERO;
        for &x in g.iter() {
            part += x * x;
        }
        sq += part.to_f64();
    }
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
