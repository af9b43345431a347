//! Orthogonal initialisation, as PyTorch's `orthogonal_` defines it: fill a matrix with standard
//! normals, orthonormalise the columns of its tall orientation (modified Gram–Schmidt here, which
//! gives the QR factor with a positive diagonal R, the sign convention PyTorch enforces), then
//! scale by the gain. Biases start at zero. Normals come from Box–Muller on the seeded stream.

use super::{Mlp, Real};
use rand_chacha::ChaCha8Rng;

use polebench_core::rng::standard_normal as normal;

/// A `rows×cols` row-major matrix with orthonormal rows (if rows ≤ cols) or columns, × gain.
pub fn orthogonal(rows: usize, cols: usize, gain: f64, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let a: Vec<f64> = (0..rows * cols).map(|_| normal(rng)).collect();
    // Work on the tall orientation m×n (m ≥ n), stored column by column.
    let (m, n, transposed) = if rows >= cols { (rows, cols, false) } else { (cols, rows, true) };
    let mut q: Vec<Vec<f64>> = (0..n)
        .map(|j| (0..m).map(|i| if transposed { a[j * cols + i] } else { a[i * cols + j] }).collect())
        .collect();
    for j in 0..n {
        for k in 0..j {
            let (done, rest) = q.split_at_mut(j);
            let r: f64 = done[k].iter().zip(&rest[0]).map(|(a, b)| a * b).sum();
            for (x, y) in rest[0].iter_mut().zip(&done[k]) {
                *x -= r * y;
            }
        }
        let norm = q[j].iter().map(|x| x * x).sum::<f64>().sqrt();
        for x in q[j].iter_mut() {
            *x /= norm;
        }
    }
    let mut out = vec![0.0; rows * cols];
    for (j, col) in q.iter().enumerate() {
        for (i, v) in col.iter().enumerate() {
            let (r, c) = if transposed { (j, i) } else { (i, j) };
            out[r * cols + c] = gain * v;
        }
    }
    out
}

/// An MLP with orthogonal weights (`hidden_gain` on every layer but the last, `out_gain` there)
/// and zero biases, drawing from `rng` layer by layer.
pub fn orthogonal_mlp<T: Real>(
    sizes: &[usize],
    hidden_gain: f64,
    out_gain: f64,
    rng: &mut ChaCha8Rng,
) -> Mlp<T> {
    let mut net = Mlp::zeros(sizes);
    let last = net.n_layers() - 1;
    for l in 0..net.n_layers() {
        let (o, i) = net.layer_shape(l);
        let w: Vec<T> = orthogonal(o, i, if l == last { out_gain } else { hidden_gain }, rng)
            .into_iter()
            .map(T::from_f64)
            .collect();
        net.set_weight_out_in(l, &w);
    }
    net
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orthogonal_rows_or_columns_are_orthonormal() {
        let mut rng = polebench_core::rng::stream(1, polebench_core::rng::Stream::Checks(41));
        for &(r, c) in &[(64, 4), (64, 64), (2, 64), (1, 64), (5, 3)] {
            let w = orthogonal(r, c, 2.0, &mut rng);
            let mut worst: f64 = 0.0;
            // Gram matrix of the short side must be gain² · I.
            let (short, long) = (r.min(c), r.max(c));
            let get = |s: usize, l: usize| if r <= c { w[s * c + l] } else { w[l * c + s] };
            for a in 0..short {
                for b in 0..short {
                    let g: f64 = (0..long).map(|l| get(a, l) * get(b, l)).sum();
                    let want = if a == b { 4.0 } else { 0.0 };
                    worst = worst.max((g - want).abs());
                }
            }
            assert!(worst < 1e-12, "{r}x{c}: Gram error {worst:e}");
        }
    }
}
