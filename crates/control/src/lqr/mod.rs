//! The LQR baseline: the controller that costs zero environment samples and that every learned
//! policy is compared against.
//!
//! [`linearise`] gives `Ac, Bc` about upright and the exact discretisation `Ad = I + τAc`,
//! `Bd = τBc`; [`riccati`] iterates the Riccati recursion by hand to the cost-to-go `P` and the
//! gain `K`; [`doubling`] solves the same equation a second, independent way, used only as a
//! cross-check; [`eigen`] gives the closed-loop eigenvalues and spectral radius; [`controllers`]
//! turns `K` into a [`crate::Controller`]; [`sensitivity`] holds the weightings the study
//! sweeps and how far the gain's direction turns; [`mat`] is the 4×4 arithmetic all of them share.
//! [`open_loop`] measures the uncontrolled plant's divergence rate against √(g/D).
//! [`design`] strings the pieces together. Nothing here runs an episode: the baseline measured on
//! the plant is [`polebench_measure::baseline`].

pub mod controllers;
pub mod doubling;
pub mod eigen;
pub mod linearise;
pub mod mat;
pub mod open_loop;
pub mod riccati;
pub mod sensitivity;
pub mod upright;

pub use controllers::{BangBang, Clipped};
pub use eigen::Complex;
use mat::{Mat4, Vec4};

use polebench_core::{Error, Result};
use polebench_plants::cartpole::Params;

/// Diagonal state weight `Q` and scalar input weight `R`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Weights {
    /// The diagonal of `Q`, for `[x, ẋ, θ, θ̇]`.
    #[serde(with = "polebench_core::io::float")]
    pub q: Vec4,
    #[serde(with = "polebench_core::io::float")]
    pub r: f64,
}

impl Weights {
    /// Checked weights: every `q` finite and ≥ 0, `r` finite and > 0.
    pub fn new(q: Vec4, r: f64) -> Result<Self> {
        for (i, v) in q.iter().enumerate() {
            if !v.is_finite() || *v < 0.0 {
                return Err(Error::invalid(
                    "Q weight",
                    format!("entry {i} is {} (need a finite value ≥ 0)", polebench_doc::fmt::num(*v)),
                ));
            }
        }
        if !r.is_finite() || r <= 0.0 {
            return Err(Error::invalid(
                "R weight",
                format!("{} (need a finite value > 0)", polebench_doc::fmt::num(r)),
            ));
        }
        Ok(Weights { q, r })
    }

    /// The study's baseline, `Q = I₄`, `R = 1`.
    pub fn identity() -> Self {
        Weights { q: [1.0; 4], r: 1.0 }
    }

    /// `Q` as a matrix.
    pub fn q_matrix(&self) -> Mat4 {
        mat::diag(&self.q)
    }

    /// Both weights multiplied by `c` (which leaves the optimal gain unchanged).
    pub fn scaled(&self, c: f64) -> Self {
        Weights { q: self.q.map(|v| v * c), r: self.r * c }
    }
}

/// A designed LQR: the model, the Riccati solution, the gain and its closed loop.
#[derive(Clone, Debug, PartialEq)]
pub struct Lqr {
    pub weights: Weights,
    pub ad: Mat4,
    pub bd: Vec4,
    /// The cost-to-go matrix from the recursion.
    pub p: Mat4,
    /// The gain, `u = −K·x`.
    pub k: Vec4,
    pub sweeps: u32,
    pub converged: bool,
    pub last_rel_change: f64,
    /// `Ad − Bd·K`.
    pub closed_loop: Mat4,
    /// Eigenvalues of the closed loop, largest modulus first.
    pub eigenvalues: [Complex; 4],
    /// Closed-loop spectral radius.
    pub rho: f64,
    /// `ln(tol)/ln(ρ²)`, the sweeps a ρ²-per-sweep contraction needs; `None` when ρ ≥ 1.
    pub predicted_sweeps: Option<f64>,
}

impl Lqr {
    /// The bang-bang controller with this gain.
    pub fn bang_bang(&self) -> BangBang {
        BangBang { k: self.k }
    }
    /// The ±10 N clipped continuous controller with this gain.
    pub fn clipped(&self) -> Clipped {
        Clipped::new(self.k)
    }

    /// Refuse a design whose closed loop is not a contraction (ρ ≥ 1, or not a number): the
    /// recursion can "converge" on such a design (with Q = 0 the zero matrix is its own fixed
    /// point, and K = 0 leaves the upright pole unstable), so convergence alone proves nothing.
    pub fn check_stabilises(&self) -> Result<()> {
        if self.rho < 1.0 {
            return Ok(());
        }
        let [a, b, c, d] = self.weights.q.map(polebench_doc::fmt::num);
        Err(Error::Numerical(format!(
            "the LQR design with Q = diag({a}, {b}, {c}, {d}), R = {} does not stabilise the plant: \
             closed-loop spectral radius ρ = {:.10} ≥ 1 (weight θ and θ̇ by more)",
            polebench_doc::fmt::num(self.weights.r),
            self.rho
        )))
    }
}

/// [`design`], refused unless the closed loop stabilises ([`Lqr::check_stabilises`]): what every
/// entry point that designs from user-given weights calls.
pub fn design_stabilising(p: &Params, w: &Weights) -> Result<Lqr> {
    let l = design(p, w);
    l.check_stabilises()?;
    Ok(l)
}

/// `Ad − Bd·K`.
pub fn closed_loop(ad: &Mat4, bd: &Vec4, k: &Vec4) -> Mat4 {
    mat::sub(ad, &mat::outer(bd, k))
}

/// Design the LQR for plant `p` and weights `w` with the default recursion options.
pub fn design(p: &Params, w: &Weights) -> Lqr {
    design_with(p, w, &riccati::RiccatiOptions::default())
}

/// The reference every comparison runs: the bang-bang LQR with Q = I, R = 1 on CartPole-v1's
/// constants.
pub fn reference_bang_bang() -> BangBang {
    design(&Params::default(), &Weights::identity()).bang_bang()
}

/// Design the LQR with explicit recursion options.
pub fn design_with(p: &Params, w: &Weights, opts: &riccati::RiccatiOptions) -> Lqr {
    let (ad, bd) = linearise::discrete(p);
    let res = riccati::iterate(&ad, &bd, &w.q_matrix(), w.r, opts);
    let k = riccati::gain(&ad, &bd, w.r, &res.p);
    let cl = closed_loop(&ad, &bd, &k);
    let eigenvalues = eigen::eigenvalues(&cl);
    let rho = eigenvalues[0].abs();
    Lqr {
        weights: *w,
        ad,
        bd,
        p: res.p,
        k,
        sweeps: res.sweeps,
        converged: res.converged,
        last_rel_change: res.last_rel_change,
        closed_loop: cl,
        eigenvalues,
        rho,
        predicted_sweeps: riccati::predicted_sweeps(rho, opts.tol),
    }
}
