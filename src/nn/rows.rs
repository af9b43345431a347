//! Many observations through one network with exactly the arithmetic of [`Mlp::forward_one`]:
//! every output element is its bias plus the products `x[k]·W[k][o]` added in the order
//! `k = 0, 1, …` with no fused multiply-add, then the same tanh. Only the loop order across rows
//! changes (four rows share each weight row while it is in registers), so a batched evaluation
//! gives, row for row, the bits one-state-at-a-time evaluation gives — which is what lets the
//! basin's batched episodes reproduce every sequential figure exactly.

use super::{Mlp, Real};

/// Rows processed together: four rows share each weight vector while it is in registers.
const BLOCK: usize = 4;

/// Reusable activation buffers for [`Mlp::forward_rows`].
#[derive(Clone, Debug, Default)]
pub struct RowScratch<T> {
    a: Vec<T>,
    b: Vec<T>,
}

impl<T: Real> Mlp<T> {
    /// Forward `n` rows of `x` (`n × sizes[0]`, row-major) and return the `n × out` outputs,
    /// each row bit-identical to [`Mlp::forward_one`] on that row.
    pub fn forward_rows<'s>(&self, x: &[T], n: usize, scratch: &'s mut RowScratch<T>) -> &'s [T] {
        #[cfg(target_arch = "x86_64")]
        if super::kernels::avx512_available() {
            // SAFETY: the CPU has AVX-512F (checked above).
            return unsafe { self.forward_rows_avx512(x, n, scratch) };
        }
        self.forward_rows_loop(x, n, scratch)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn forward_rows_avx512<'s>(&self, x: &[T], n: usize, scratch: &'s mut RowScratch<T>) -> &'s [T] {
        self.forward_rows_loop(x, n, scratch)
    }

    #[inline(always)]
    fn forward_rows_loop<'s>(&self, x: &[T], n: usize, scratch: &'s mut RowScratch<T>) -> &'s [T] {
        let sizes = self.sizes();
        let n_in0 = sizes[0];
        let RowScratch { a, b } = scratch;
        a.clear();
        a.extend_from_slice(&x[..n * n_in0]);
        let (mut cur, mut next) = (a, b);
        let layers = sizes.len() - 1;
        for l in 0..layers {
            let (n_in, n_out) = (sizes[l], sizes[l + 1]);
            next.clear();
            next.resize(n * n_out, T::ZERO);
            layer(self.weight_t(l), self.bias(l), n_in, n_out, &cur[..n * n_in], &mut next[..]);
            if l + 1 < layers {
                // Element by element, as `forward_one` does: the slice version's AVX-512 kernel
                // rounds differently (FMA, rcp14).
                for v in next.iter_mut() {
                    *v = v.act_tanh();
                }
            }
            std::mem::swap(&mut cur, &mut next);
        }
        &cur[..n * sizes[layers]]
    }
}

/// Output lanes accumulated in registers at once (one AVX-512 vector of f32).
const LANES: usize = 16;

/// `y[r][o] = b[o] + Σ_k x[r][k]·wt[k][o]`, the sum taken in order of `k`; `wt` is `n_in × n_out`.
/// Blocks of [`BLOCK`] rows × [`LANES`] outputs are accumulated in local arrays (registers), so
/// each weight vector is loaded once per block of rows; the remainders take the plain loop.
#[inline(always)]
fn layer<T: Real>(wt: &[T], bias: &[T], n_in: usize, n_out: usize, x: &[T], y: &mut [T]) {
    if n_out < LANES {
        return narrow(wt, bias, n_in, n_out, x, y);
    }
    let full = n_out - n_out % LANES;
    let mut xs = x.chunks_exact(BLOCK * n_in);
    let mut ys = y.chunks_exact_mut(BLOCK * n_out);
    for (xb, yb) in (&mut xs).zip(&mut ys) {
        for o0 in (0..full).step_by(LANES) {
            let mut acc = [[T::ZERO; LANES]; BLOCK];
            for a in acc.iter_mut() {
                a.copy_from_slice(&bias[o0..o0 + LANES]);
            }
            for k in 0..n_in {
                let w: &[T; LANES] = wt[k * n_out + o0..k * n_out + o0 + LANES].try_into().expect("lanes");
                for (r, a) in acc.iter_mut().enumerate() {
                    let xr = xb[r * n_in + k];
                    for l in 0..LANES {
                        a[l] += xr * w[l];
                    }
                }
            }
            for (r, a) in acc.iter().enumerate() {
                yb[r * n_out + o0..r * n_out + o0 + LANES].copy_from_slice(a);
            }
        }
        for r in 0..BLOCK {
            plain(
                wt,
                bias,
                n_in,
                n_out,
                full,
                &xb[r * n_in..(r + 1) * n_in],
                &mut yb[r * n_out..(r + 1) * n_out],
            );
        }
    }
    for (xr, yr) in xs.remainder().chunks_exact(n_in).zip(ys.into_remainder().chunks_exact_mut(n_out)) {
        plain(wt, bias, n_in, n_out, 0, xr, yr);
    }
}

/// A layer narrower than [`LANES`] (the two logits): [`LANES`] rows at a time with the rows in
/// the lanes — the block's inputs transposed once, then each output of all rows accumulated
/// together, still in order of `k`.
#[inline(always)]
fn narrow<T: Real>(wt: &[T], bias: &[T], n_in: usize, n_out: usize, x: &[T], y: &mut [T]) {
    let mut xt = vec![T::ZERO; n_in * LANES];
    let mut xs = x.chunks_exact(LANES * n_in);
    let mut ys = y.chunks_exact_mut(LANES * n_out);
    for (xb, yb) in (&mut xs).zip(&mut ys) {
        for (r, row) in xb.chunks_exact(n_in).enumerate() {
            for (k, &v) in row.iter().enumerate() {
                xt[k * LANES + r] = v;
            }
        }
        for o in 0..n_out {
            let mut acc = [bias[o]; LANES];
            for k in 0..n_in {
                let w = wt[k * n_out + o];
                let col: &[T; LANES] = xt[k * LANES..(k + 1) * LANES].try_into().expect("lanes");
                for l in 0..LANES {
                    acc[l] += col[l] * w;
                }
            }
            for (r, v) in acc.iter().enumerate() {
                yb[r * n_out + o] = *v;
            }
        }
    }
    for (xr, yr) in xs.remainder().chunks_exact(n_in).zip(ys.into_remainder().chunks_exact_mut(n_out)) {
        plain(wt, bias, n_in, n_out, 0, xr, yr);
    }
}

/// Outputs `from..n_out` of one row, [`Mlp::forward_one`]'s loop.
#[inline(always)]
fn plain<T: Real>(wt: &[T], bias: &[T], n_in: usize, n_out: usize, from: usize, x: &[T], y: &mut [T]) {
    let y = &mut y[from..];
    y.copy_from_slice(&bias[from..]);
    for (k, &xk) in x[..n_in].iter().enumerate() {
        for (yo, &w) in y.iter_mut().zip(&wt[k * n_out + from..(k + 1) * n_out]) {
            *yo += xk * w;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every row of a batched forward equals `forward_one` on that row, bit for bit, for batch
    /// sizes on and off the block of four and for f32 and f64 networks.
    #[test]
    fn rows_match_forward_one_bit_for_bit() {
        fn check<T: Real>(net: &Mlp<T>) {
            let mut scratch = RowScratch::default();
            for n in [0usize, 1, 3, 4, 5, 17, 64, 67] {
                let x: Vec<T> = (0..n * 4).map(|i| T::from_f64(((i as f64) * 0.731).sin() * 2.5)).collect();
                let out = net.forward_rows(&x, n, &mut scratch).to_vec();
                let w = *net.sizes().last().unwrap();
                assert_eq!(out.len(), n * w);
                for r in 0..n {
                    let mut one = vec![T::ZERO; w];
                    net.forward_one(&x[r * 4..r * 4 + 4], &mut one);
                    let same = one
                        .iter()
                        .zip(&out[r * w..(r + 1) * w])
                        .all(|(a, b)| a.to_f64().to_bits() == b.to_f64().to_bits());
                    assert!(same, "row {r} of {n}: {one:?} vs {:?}", &out[r * w..(r + 1) * w]);
                }
            }
        }
        let mut rng = crate::rng::stream(5, crate::rng::Stream::Checks(40));
        let net: Mlp<f32> = crate::nn::init::orthogonal_mlp(&[4, 64, 64, 2], 1.4, 1.0, &mut rng);
        check(&net);
        check(&net.cast::<f64>());
        let odd: Mlp<f32> = crate::nn::init::orthogonal_mlp(&[4, 7, 19, 1], 1.4, 1.0, &mut rng);
        check(&odd);
    }
}
