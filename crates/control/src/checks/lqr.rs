//! The LQR baseline's eight checks: the write-up's seven (L1–L7) and L8, agreement with a second,
//! independent DARE solution. Each compares the design with something it was not computed from:
//! finite differences of the plant code, the equation itself, a simulation, a rescaled problem,
//! the real environment, another algorithm.

use crate::lqr::mat::{self, Mat4, Vec4};
use crate::lqr::{design, doubling, linearise, Weights};
use crate::Controller;
use polebench_core::rng::{stream, Stream};
use polebench_plants::cartpole::{derivative, explicit_euler, Env, Params, State};
use polebench_plants::checks::Check;
use polebench_plants::Action;
use rand::Rng;

/// Seed of the checks' private random streams.
const CHECK_SEED: u64 = 1984;
/// Central-difference step: near the optimum of truncation (h²) against rounding (ε/h) error.
const FD_STEP: f64 = 1e-6;

/// Run all eight checks for `Q = I₄`, `R = 1`.
pub fn run_all() -> Vec<Check> {
    run_all_on(&Params::default())
}

/// The eight checks on the plant `p` (another plant than CartPole-v1's is how a test sees a
/// check fail for real: L7 measures whether the bang-bang law still balances it).
pub fn run_all_on(p: &Params) -> Vec<Check> {
    let p = *p;
    let w = Weights::identity();
    vec![
        check_l1(&p),
        check_l2(&p),
        check_l3(&p, &w),
        check_l4(&p, &w),
        check_l5(&p, &w),
        check_l6(&p, &w),
        check_l7(&p, &w, 100),
        check_l8(&p, &w),
    ]
}

/// Central-difference Jacobian of `f` at the origin with `F = 0`: four state columns and the
/// force column.
fn jacobian(f: impl Fn(&State, f64) -> State) -> (Mat4, Vec4) {
    let mut a = [[0.0; 4]; 4];
    for j in 0..4 {
        let mut plus = [0.0; 4];
        let mut minus = [0.0; 4];
        plus[j] = FD_STEP;
        minus[j] = -FD_STEP;
        let (fp, fm) = (f(&plus, 0.0), f(&minus, 0.0));
        for i in 0..4 {
            a[i][j] = (fp[i] - fm[i]) / (2.0 * FD_STEP);
        }
    }
    let (fp, fm) = (f(&[0.0; 4], FD_STEP), f(&[0.0; 4], -FD_STEP));
    let b = std::array::from_fn(|i| (fp[i] - fm[i]) / (2.0 * FD_STEP));
    (a, b)
}

fn max_diff(a: &Mat4, b: &Vec4, a2: &Mat4, b2: &Vec4) -> f64 {
    let db: Vec4 = std::array::from_fn(|i| b[i] - b2[i]);
    mat::max_abs_diff(a, a2).max(mat::max_abs_vec(&db))
}

/// L1: the hand-derived `Ac, Bc` against a central-difference Jacobian of the plant's derivative.
pub fn check_l1(p: &Params) -> Check {
    let (ac, bc) = linearise::continuous(p);
    let (ja, jb) = jacobian(|s, f| derivative(p, s, f));
    Check::at_most(
        "L1",
        "analytic Ac, Bc vs central-difference Jacobian of the derivative (max abs diff)",
        max_diff(&ac, &bc, &ja, &jb),
        1e-8,
    )
}

/// L2: `Ad = I + τAc`, `Bd = τBc` against a finite-difference Jacobian of the actual step.
pub fn check_l2(p: &Params) -> Check {
    let (ad, bd) = linearise::discrete(p);
    let (ja, jb) = jacobian(|s, f| explicit_euler(p, s, f));
    Check::at_most(
        "L2",
        "Ad = I + τAc, Bd = τBc vs finite-difference Jacobian of explicit_euler (max abs diff)",
        max_diff(&ad, &bd, &ja, &jb),
        1e-9,
    )
}

/// L3: the converged `P` satisfies the DARE.
pub fn check_l3(p: &Params, w: &Weights) -> Check {
    let l = design(p, w);
    let res = crate::lqr::riccati::residual(&l.ad, &l.bd, &w.q_matrix(), w.r, &l.p);
    let rel = res / mat::max_abs(&l.p);
    Check::new(
        "L3",
        "converged P in the DARE: max|Q + AᵀPA − AᵀPB(R+BᵀPB)⁻¹BᵀPA − P| (relative to max|P|)",
        format!("residual {res:.2e} (rel {rel:.2e}) after {} sweeps", l.sweeps),
        "rel ≤ 1e-12, converged",
        l.converged && rel <= 1e-12,
    )
    .with_value(res)
}

/// L4: the closed loop is stable.
pub fn check_l4(p: &Params, w: &Weights) -> Check {
    let l = design(p, w);
    Check::new(
        "L4",
        "closed-loop spectral radius ρ(Ad − Bd·K) from the eigenvalues",
        format!("{:.6}", l.rho),
        "< 1",
        l.rho < 1.0,
    )
    .with_value(l.rho)
}

/// L5: `x₀ᵀPx₀` against the cost accumulated by simulating the linear closed loop.
pub fn check_l5(p: &Params, w: &Weights) -> Check {
    let l = design(p, w);
    let q = w.q_matrix();
    let mut rng = stream(CHECK_SEED, Stream::Checks(5));
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        let x0: Vec4 = std::array::from_fn(|_| rng.random_range(-0.1..0.1));
        let mut x = x0;
        let mut cost = 0.0;
        // ρ^k falls below 1e-20 well before 4000 steps at ρ = 0.984; the tail is negligible.
        for _ in 0..4000 {
            let u = -mat::dot(&l.k, &x);
            cost += mat::quad(&q, &x) + w.r * u * u;
            x = mat::mul_vec(&l.closed_loop, &x);
        }
        let predicted = mat::quad(&l.p, &x0);
        worst = worst.max((predicted - cost).abs() / cost);
    }
    Check::at_most(
        "L5",
        "x₀ᵀPx₀ vs simulated linear closed-loop cost Σ xᵀQx + uᵀRu, 20 random x₀ (max rel diff)",
        worst,
        1e-9,
    )
}

/// L6: scaling both weights by `c ∈ [1e−3, 1e3]` leaves `K` unchanged.
pub fn check_l6(p: &Params, w: &Weights) -> Check {
    let k = design(p, w).k;
    let mut worst: f64 = 0.0;
    for c in [1e-3, 1e-2, 1e-1, 3.7, 1e1, 1e2, 1e3] {
        let kc = design(p, &w.scaled(c)).k;
        let d: Vec4 = std::array::from_fn(|i| kc[i] - k[i]);
        worst = worst.max(mat::max_abs_vec(&d) / mat::max_abs_vec(&k));
    }
    Check::at_most("L6", "K for (cQ, cR) vs K for (Q, R), c ∈ {1e-3 … 1e3} (max rel diff)", worst, 1e-10)
}

/// L7: the bang-bang law's mean return over `episodes` episodes of the real environment.
pub fn check_l7(p: &Params, w: &Weights, episodes: u32) -> Check {
    let bb = design(p, w).bang_bang();
    // Through Env itself, not the basin code, so the environment's own bookkeeping is what counts.
    let mut env = Env::seeded(CHECK_SEED);
    env.plant.params = *p;
    let (mut total, mut lo, mut hi) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
    for _ in 0..episodes {
        let mut s = env.reset();
        let mut ret = 0.0;
        loop {
            let Action::Discrete(a) = bb.act(&s) else { unreachable!("bang-bang acts discretely") };
            let st = env.step(a).expect("a fresh episode accepts steps");
            ret += st.reward;
            s = st.obs;
            if st.episode_over() {
                break;
            }
        }
        total += ret;
        lo = lo.min(ret);
        hi = hi.max(ret);
    }
    let mean = total / f64::from(episodes);
    Check::new(
        "L7",
        &format!("bang-bang mean return over {episodes} episodes of the real plant"),
        format!("{mean:.1} (min {lo}, max {hi})"),
        "≥ 475",
        mean >= 475.0,
    )
    .with_value(mean)
}

/// L8: the recursion's `P` against structured doubling's, an independent solution of the DARE.
pub fn check_l8(p: &Params, w: &Weights) -> Check {
    let l = design(p, w);
    let d = doubling::solve(&l.ad, &l.bd, &w.q_matrix(), w.r);
    let rel = mat::max_abs_diff(&l.p, &d.p) / mat::max_abs(&d.p);
    Check::new(
        "L8",
        "P from the Riccati recursion vs P from structured doubling (max rel diff)",
        format!("{rel:.2e} ({} doubling iterations)", d.iterations),
        "≤ 1.0e-9, both converged",
        d.converged && l.converged && rel <= 1e-9,
    )
    .with_value(rel)
}
