//! Generalised advantage estimation, `Â_t = Σ_l (γλ)^l δ_{t+l}` with
//! `δ_t = r_t + γ·V(s_{t+1})·[not done_t] − V(s_t)`, computed backwards per environment in
//! f64. Every episode end is a boundary; a truncated step already carries its γ·V(s_final) in
//! `r_t` (see `rollout`). Returns (the critic's targets) are `Â + V`.

use super::rollout::Buffer;

/// Advantages and returns for `buf`, written into `adv` and `ret` (both `buf.len()`).
pub fn compute(buf: &Buffer, gamma: f64, lambda: f64, adv: &mut [f32], ret: &mut [f32]) {
    let n = buf.num_envs;
    for k in 0..n {
        let mut next_adv = 0.0f64;
        let mut next_val = buf.last_val[k] as f64;
        for t in (0..buf.num_steps).rev() {
            let i = t * n + k;
            let v = buf.val[i] as f64;
            let cont = if buf.done[i] { 0.0 } else { 1.0 };
            let delta = buf.rew[i] as f64 + gamma * next_val * cont - v;
            next_adv = delta + gamma * lambda * cont * next_adv;
            adv[i] = next_adv as f32;
            ret[i] = (next_adv + v) as f32;
            next_val = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn buffer(rew: &[f32], val: &[f32], done: &[bool], last: f32) -> Buffer {
        let mut b = Buffer::new(1, rew.len(), 4, 1);
        b.rew.copy_from_slice(rew);
        b.val.copy_from_slice(val);
        b.done.copy_from_slice(done);
        b.last_val[0] = last;
        b
    }

    #[test]
    fn lambda_one_is_the_discounted_return_and_zero_is_td() {
        // Two episodes: ends at t = 2, then runs past the rollout end (bootstrapped by last).
        let rew = [1.0, 1.0, 1.0, 1.0, 1.0];
        let val = [0.5, 0.25, 2.0, 1.5, 0.75];
        let done = [false, false, true, false, false];
        let b = buffer(&rew, &val, &done, 3.0);
        let (mut adv, mut ret) = ([0.0; 5], [0.0; 5]);
        let g = 0.9f64;
        compute(&b, g, 1.0, &mut adv, &mut ret);
        // Direct sums, written independently of the recursion.
        let want_ret = [1.0 + g + g * g, 1.0 + g, 1.0, 1.0 + g + g * g * 3.0, 1.0 + g * 3.0];
        for t in 0..5 {
            assert!((ret[t] as f64 - want_ret[t]).abs() < 1e-6, "λ=1 t={t}: {} vs {}", ret[t], want_ret[t]);
        }
        compute(&b, g, 0.0, &mut adv, &mut ret);
        let next = [0.25, 2.0, 0.0, 0.75, 3.0];
        for t in 0..5 {
            let want = 1.0 + g * next[t] - val[t] as f64;
            assert!((adv[t] as f64 - want).abs() < 1e-6, "λ=0 t={t}");
        }
    }
}
