//! The clipped surrogate's data, shared by the heads that compute it and the update that calls
//! them: one minibatch, what the surrogate terms are computed from and where they go, the actor
//! loss's diagnostics, and the Gaussian log-density's constant.

/// ½·ln(2π).
pub const HALF_LN_2PI: f64 = 0.918_938_533_204_672_8;

/// One minibatch, contiguous.
pub struct MiniBatch<'a, T> {
    pub n: usize,
    pub obs: &'a [T],
    pub act: &'a [T],
    pub logp_old: &'a [T],
    /// Advantages as the loss should see them (already normalised if that is on).
    pub adv: &'a [T],
    pub ret: &'a [T],
}

/// What one minibatch's clipped-surrogate terms are computed from: the actor's outputs, the
/// minibatch, the clip range, the entropy coefficient (already weighted 1/n) and whether H is
/// needed ([`super::head::PolicyHead::backward_with`]'s `entropy`).
#[derive(Clone, Copy)]
pub struct SurrogateInputs<'a, T> {
    pub out: &'a [T],
    pub mb: &'a MiniBatch<'a, T>,
    pub clip: Option<f64>,
    pub c_ent: T,
    pub entropy: bool,
}

/// Where those terms go: ∂loss/∂out, ∂loss/∂(head params) (added) and the per-sample sums.
pub struct SurrogateGrads<'a, T> {
    pub d_out: &'a mut [T],
    pub d_params: &'a mut [T],
    pub s: &'a mut ActorStats,
}

/// Diagnostics of the actor loss on one minibatch.
#[derive(Clone, Copy, Debug, Default)]
pub struct ActorStats {
    /// The clipped surrogate alone (no entropy term).
    pub policy_loss: f64,
    pub entropy: f64,
    pub approx_kl: f64,
    pub clip_frac: f64,
    /// `policy_loss − ent_coef · entropy`: what the gradient is of.
    pub total: f64,
}
