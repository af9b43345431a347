//! Policy heads: what turns the actor network's outputs into a distribution over actions. The
//! rest of PPO sees only this trait — log-probabilities, entropy, sampling, the greedy action,
//! the gradients of `c_logp·log π(a) + c_ent·H` with respect to the network outputs and to any
//! parameters the head owns (a Gaussian's state-independent log σ), and how an action becomes a
//! plant force. Actions are stored as `action_dim()` floats (a categorical index is one float),
//! so buffers and checkpoints do not depend on the head.

use super::config::HeadConfig;
use crate::control::Action;
use crate::nn::Real;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A distribution over actions parameterised by the actor's outputs (and its own parameters).
pub trait PolicyHead<T: Real>: Send + Sync {
    /// Actor outputs per sample.
    fn n_outputs(&self) -> usize;
    /// Floats per stored action.
    fn action_dim(&self) -> usize;
    /// Parameters owned by the head (trained with the actor; empty for a categorical).
    fn params(&self) -> &[T];
    fn params_mut(&mut self) -> &mut [T];
    /// Draw an action into `action`; return its log-probability.
    fn sample(&self, out: &[T], rng: &mut ChaCha8Rng, action: &mut [T]) -> T;
    /// The most probable action (what an evaluated or deployed policy does).
    fn greedy(&self, out: &[T], action: &mut [T]);
    fn log_prob(&self, out: &[T], action: &[T]) -> T;
    fn entropy(&self, out: &[T]) -> T;
    /// For `f = c_logp·log π(action | out) + c_ent·H(out)`: write ∂f/∂out into `d_out` and add
    /// ∂f/∂(head params) into `d_params`. Returns `(log π, H)` so callers need not recompute.
    fn backward(
        &self,
        out: &[T],
        action: &[T],
        c_logp: T,
        c_ent: T,
        d_out: &mut [T],
        d_params: &mut [T],
    ) -> (T, T);
    /// The plant-facing action.
    fn to_control(&self, action: &[T]) -> Action;
    /// A description of the action space, stored in and checked against checkpoints.
    fn spec(&self) -> String;
}

/// Softmax over `n` logits; action `i` is stored as the float `i`.
#[derive(Clone, Debug, PartialEq)]
pub struct Categorical {
    pub n: usize,
}

impl Categorical {
    /// Log-softmax of the logits into `lp` (at most 64 actions; see config validation).
    #[inline]
    fn log_softmax<T: Real>(&self, out: &[T], lp: &mut [T; 64]) {
        let mut max = out[0];
        for &l in &out[1..self.n] {
            if l > max {
                max = l;
            }
        }
        let mut sum = T::ZERO;
        for &l in &out[..self.n] {
            sum += (l - max).exp();
        }
        let lse = max + sum.ln();
        for i in 0..self.n {
            lp[i] = out[i] - lse;
        }
    }
}

fn action_index<T: Real>(action: &[T], n: usize) -> usize {
    let a = action[0].to_f64();
    (if a > 0.0 { a as usize } else { 0 }).min(n - 1)
}

impl<T: Real> PolicyHead<T> for Categorical {
    fn n_outputs(&self) -> usize {
        self.n
    }
    fn action_dim(&self) -> usize {
        1
    }
    fn params(&self) -> &[T] {
        &[]
    }
    fn params_mut(&mut self) -> &mut [T] {
        &mut []
    }

    fn sample(&self, out: &[T], rng: &mut ChaCha8Rng, action: &mut [T]) -> T {
        let mut lp = [T::ZERO; 64];
        self.log_softmax(out, &mut lp);
        // Inverse-CDF draw with one uniform per action, compared in f64.
        let u: f64 = rng.random();
        let mut acc = 0.0;
        let mut pick = self.n - 1;
        for (i, l) in lp[..self.n].iter().enumerate() {
            acc += l.to_f64().exp();
            if u < acc {
                pick = i;
                break;
            }
        }
        action[0] = T::from_f64(pick as f64);
        lp[pick]
    }

    fn greedy(&self, out: &[T], action: &mut [T]) {
        let mut best = 0;
        for i in 1..self.n {
            if out[i] > out[best] {
                best = i;
            }
        }
        action[0] = T::from_f64(best as f64);
    }

    fn log_prob(&self, out: &[T], action: &[T]) -> T {
        let mut lp = [T::ZERO; 64];
        self.log_softmax(out, &mut lp);
        lp[action_index(action, self.n)]
    }

    fn entropy(&self, out: &[T]) -> T {
        let mut lp = [T::ZERO; 64];
        self.log_softmax(out, &mut lp);
        let mut h = T::ZERO;
        for &l in &lp[..self.n] {
            h -= l.exp() * l;
        }
        h
    }

    fn backward(
        &self,
        out: &[T],
        action: &[T],
        c_logp: T,
        c_ent: T,
        d_out: &mut [T],
        _d: &mut [T],
    ) -> (T, T) {
        let mut lp = [T::ZERO; 64];
        self.log_softmax(out, &mut lp);
        let a = action_index(action, self.n);
        // Each probability exponentiated once and used for both H and the gradient.
        let mut p = [T::ZERO; 64];
        let mut h = T::ZERO;
        for j in 0..self.n {
            p[j] = lp[j].exp();
            h -= p[j] * lp[j];
        }
        // ∂logπ_a/∂l_j = [j = a] − p_j ;  ∂H/∂l_j = −p_j (log p_j + H).
        for j in 0..self.n {
            let ind = if j == a { T::ONE } else { T::ZERO };
            d_out[j] = c_logp * (ind - p[j]) - c_ent * p[j] * (lp[j] + h);
        }
        (lp[a], h)
    }

    fn to_control(&self, action: &[T]) -> Action {
        Action::Discrete(action_index(action, self.n) as u8)
    }

    fn spec(&self) -> String {
        format!("categorical({})", self.n)
    }
}

/// The head a configuration asks for, as the trait object training and checkpoints use.
pub fn from_config(h: &HeadConfig) -> Box<dyn PolicyHead<f32>> {
    match h {
        HeadConfig::Categorical { n } => Box::new(Categorical { n: *n }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn categorical_gradients_match_finite_differences() {
        let head = Categorical { n: 3 };
        let out = [0.3f64, -1.2, 0.7];
        let (c_lp, c_ent) = (0.8, -0.3);
        let f = |o: &[f64]| c_lp * head.log_prob(o, &[2.0]) + c_ent * PolicyHead::<f64>::entropy(&head, o);
        let mut d = [0.0; 3];
        head.backward(&out, &[2.0], c_lp, c_ent, &mut d, &mut []);
        for j in 0..3 {
            let (mut up, mut dn) = (out, out);
            up[j] += 1e-6;
            dn[j] -= 1e-6;
            let fd = (f(&up) - f(&dn)) / 2e-6;
            assert!((fd - d[j]).abs() < 1e-8, "{j}: {fd} vs {}", d[j]);
        }
        // Sampling frequencies follow the softmax.
        let mut rng = crate::rng::stream(3, crate::rng::Stream::Checks(42));
        let mut counts = [0usize; 3];
        let mut a = [0.0f64];
        for _ in 0..30_000 {
            head.sample(&out, &mut rng, &mut a);
            counts[a[0] as usize] += 1;
        }
        let p2 = head.log_prob(&out, &[2.0]).exp();
        assert!((counts[2] as f64 / 30_000.0 - p2).abs() < 0.015);
        let mut g = [0.0f64];
        head.greedy(&out, &mut g);
        assert_eq!(g[0], 2.0);
        assert_eq!(PolicyHead::<f64>::to_control(&head, &[1.0]), Action::Discrete(1));
    }
}
