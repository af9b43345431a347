//! Adam with PyTorch's bias correction and `eps` added after the square root, a linear
//! learning-rate schedule and global gradient-norm clipping. Buffers are allocated once.

use super::{aligned_zeros, Aligned, Real};

/// Adam state for one flat parameter vector.
#[derive(Clone, Debug)]
pub struct Adam<T> {
    m: Aligned<T>,
    v: Aligned<T>,
    t: i32,
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
}

impl<T: Real> Adam<T> {
    pub fn new(n: usize, eps: f64) -> Self {
        Adam { m: aligned_zeros(n), v: aligned_zeros(n), t: 0, beta1: 0.9, beta2: 0.999, eps }
    }

    /// One step at learning rate `lr`.
    pub fn step(&mut self, params: &mut [T], grad: &[T], lr: f64) {
        self.step_scaled(params, grad, T::ONE, lr)
    }

    /// One step on the gradient `grad · scale`, the product rounded as storing it would round
    /// it (so the bits are those of scaling `grad` first and then calling [`Adam::step`]): the
    /// gradient-norm clip's scaling without its own pass over the gradient.
    pub fn step_scaled(&mut self, params: &mut [T], grad: &[T], scale: T, lr: f64) {
        assert!(params.len() == self.m.len() && grad.len() == self.m.len());
        self.t += 1;
        let bc1 = 1.0 - self.beta1.powi(self.t);
        let bc2 = 1.0 - self.beta2.powi(self.t);
        let (b1, b2) = (T::from_f64(self.beta1), T::from_f64(self.beta2));
        let (c1, c2) = (T::ONE - b1, T::ONE - b2);
        let step = T::from_f64(lr / bc1);
        let inv_sqrt_bc2 = T::from_f64(1.0 / bc2.sqrt());
        let eps = T::from_f64(self.eps);
        let k = AdamConsts { b1, b2, c1, c2, step, inv_sqrt_bc2, eps, grad_scale: scale };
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
    /// What each gradient component is multiplied by first (1, or the norm clip's factor).
    pub grad_scale: T,
}

/// The elementwise Adam update (IEEE-exact operations only, so every vector width gives the
/// same bits).
#[inline(always)]
pub fn adam_loop<T: Real>(params: &mut [T], grad: &[T], m: &mut [T], v: &mut [T], k: &AdamConsts<T>) {
    for (((p, &g), m), v) in params.iter_mut().zip(grad).zip(m.iter_mut()).zip(v.iter_mut()) {
        let g = g * k.grad_scale;
        *m = k.b1 * *m + k.c1 * g;
        *v = k.b2 * *v + k.c2 * g * g;
        *p -= k.step * *m / (v.sqrt() * k.inv_sqrt_bc2 + k.eps);
    }
}

/// Scale all gradient vectors together so their joint L2 norm is at most `max_norm`
/// (PyTorch's `clip_grad_norm_`: factor `max_norm / (norm + 1e-6)` when it is below 1).
/// Returns the norm before clipping.
pub fn clip_global_norm<T: Real>(grads: &mut [&mut [T]], max_norm: f64) -> f64 {
    let (norm, scale) = global_norm_scale(grads.iter().map(|g| &**g), max_norm);
    if let Some(c) = scale {
        for g in grads.iter_mut() {
            for x in g.iter_mut() {
                *x *= c;
            }
        }
    }
    norm
}

/// The joint L2 norm of the gradient vectors and the factor [`clip_global_norm`] would scale
/// them by (none where it would leave them alone), for [`Adam::step_scaled`].
pub fn global_norm_scale<'a, T: Real>(
    grads: impl IntoIterator<Item = &'a [T]>,
    max_norm: f64,
) -> (f64, Option<T>) {
    let sq: f64 = grads.into_iter().map(|g| sum_of_squares(g).to_f64()).sum();
    let norm = sq.sqrt();
    let coef = max_norm / (norm + 1e-6);
    (norm, (coef < 1.0).then(|| T::from_f64(coef)))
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

    /// The f32 update training runs (dispatched: the AVX-512 kernel, or `adam_loop` with
    /// `POLEBENCH_NO_AVX512=1` or without AVX-512F) and the AVX-512 kernel called directly
    /// wherever the CPU has it, against f64 Adam on the same gradients over 50 steps, on a
    /// length with a masked tail and gradients spanning six decades (zeros included).
    #[test]
    fn f32_adam_paths_match_f64_adam() {
        let n = 4673;
        let grad_at = |t: usize, i: usize| -> f64 {
            let u = ((i * 7919 + t * 104_729) % 2003) as f64 / 2003.0 - 0.5;
            if i.is_multiple_of(97) {
                0.0
            } else {
                u * 10f64.powi(-((i % 6) as i32))
            }
        };
        let p0: Vec<f64> = (0..n).map(|i| ((i * 31 % 101) as f64 - 50.0) * 0.01).collect();
        let mut want = p0.clone();
        let mut a64 = Adam::<f64>::new(n, 1e-5);
        let mut p32: Vec<f32> = p0.iter().map(|&x| x as f32).collect();
        let mut a32 = Adam::<f32>::new(n, 1e-5);
        #[cfg(target_arch = "x86_64")]
        let direct = crate::nn::isa::avx512_detected();
        #[cfg(not(target_arch = "x86_64"))]
        let direct = false;
        let (mut d32, mut m, mut v) = (p32.clone(), vec![0f32; n], vec![0f32; n]);
        // `adam_loop` in f32 beside the kernel: the kernel's own deviation, below f32's.
        let (mut l32, mut lm, mut lv) = (p32.clone(), vec![0f32; n], vec![0f32; n]);
        for t in 0..50 {
            let g64: Vec<f64> = (0..n).map(|i| grad_at(t, i)).collect();
            let g32: Vec<f32> = g64.iter().map(|&g| g as f32).collect();
            let lr = 2.5e-4 * (1.0 - t as f64 / 60.0);
            a64.step(&mut want, &g64, lr);
            a32.step(&mut p32, &g32, lr);
            #[cfg(target_arch = "x86_64")]
            if direct {
                // The constants `Adam::step` forms for f32 at step t + 1.
                let (bc1, bc2) = (1.0 - 0.9f64.powi(t as i32 + 1), 1.0 - 0.999f64.powi(t as i32 + 1));
                let (b1, b2) = (0.9f32, 0.999f32);
                let k = AdamConsts {
                    b1,
                    b2,
                    c1: 1.0 - b1,
                    c2: 1.0 - b2,
                    step: (lr / bc1) as f32,
                    inv_sqrt_bc2: (1.0 / bc2.sqrt()) as f32,
                    eps: 1e-5,
                    grad_scale: 1.0,
                };
                // SAFETY: the CPU has AVX-512F (checked above).
                unsafe { crate::nn::real::adam_avx512(&mut d32, &g32, &mut m, &mut v, &k) };
                adam_loop(&mut l32, &g32, &mut lm, &mut lv, &k);
            }
        }
        // Deviation in units of the distance the parameters travelled (≈ 50 steps of lr).
        let err = |got: &[f32]| {
            got.iter()
                .zip(&want)
                .zip(&p0)
                .fold(0.0f64, |w, ((&g, &x), &x0)| w.max((g as f64 - x).abs() / (x - x0).abs().max(1e-3)))
        };
        let (e_disp, e_direct) = (err(&p32), if direct { err(&d32) } else { f64::NAN });
        // Kernel against the f32 loop, per unit of travel (the loop's own f64 deviation is
        // e_disp's size; a wrong reciprocal or moment would show at 1e-3 and above).
        let kernel_vs_loop = d32.iter().zip(&l32).zip(&p0).fold(0.0f64, |w, ((&a, &b), &x0)| {
            w.max((a as f64 - b as f64).abs() / (b as f64 - x0).abs().max(1e-3))
        });
        println!(
            "Adam f32 vs f64 over 50 steps, max |diff| / max(|travel|, 1e-3): dispatched {e_disp:.2e}, AVX-512 kernel {} (vs the f32 loop {})",
            if direct { format!("{e_direct:.2e}") } else { "not run (no AVX-512F)".into() },
            if direct { format!("{kernel_vs_loop:.2e}") } else { "-".into() }
        );
        assert!(e_disp < 1e-3, "dispatched Adam: {e_disp:e}");
        assert!(
            !direct || (e_direct < 1e-3 && kernel_vs_loop < 1e-3),
            "AVX-512 Adam: {e_direct:e} {kernel_vs_loop:e}"
        );
    }

    /// Scaling inside the step gives the bits of clipping first and stepping after, through the
    /// dispatched f32 path (the AVX-512 kernel where available), for a clip that scales and one
    /// that does not.
    #[test]
    fn scaled_step_is_clip_then_step_bit_for_bit() {
        let n = 1000;
        let g: Vec<f32> = (0..n).map(|i| ((i * 7919 % 2003) as f32 / 2003.0 - 0.5) * 0.3).collect();
        let p0: Vec<f32> = (0..n).map(|i| ((i * 31 % 101) as f32 - 50.0) * 0.01).collect();
        for max_norm in [0.5, 1e9] {
            let (mut a, mut b) = (Adam::<f32>::new(n, 1e-5), Adam::<f32>::new(n, 1e-5));
            let (mut pa, mut pb) = (p0.clone(), p0.clone());
            for t in 0..3 {
                let gt: Vec<f32> = g.iter().map(|&x| x * (t + 1) as f32).collect();
                let mut clipped = gt.clone();
                let na = clip_global_norm(&mut [&mut clipped[..]], max_norm);
                a.step(&mut pa, &clipped, 1e-3);
                let (nb, scale) = global_norm_scale([&gt[..]], max_norm);
                assert_eq!(scale.is_some(), max_norm < 1.0);
                b.step_scaled(&mut pb, &gt, scale.unwrap_or(1.0), 1e-3);
                assert_eq!(na, nb);
                assert!(pa.iter().zip(&pb).all(|(x, y)| x.to_bits() == y.to_bits()), "max norm {max_norm}");
            }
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
