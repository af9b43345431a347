//! The plant seam: a plant defined here, in the test suite, runs through the basin bisection,
//! the robustness profile and a short PPO training with no change above the plant crate. The
//! plant is a double integrator (a unit mass on a frictionless track under ±1 N, explicit Euler),
//! chosen because what any controller can do on it is known in closed form: from the origin
//! with speed v₀, the shortest stop under full braking covers about v₀²/2 m, so no start beyond
//! v₀ ≈ √2 m/s stays inside |x| ≤ 1.

use polebench::basin::{self, Axis, EpisodeSpec, Runner};
use polebench::control::Controller;
use polebench::plants::{Action, ActionSpace, Factor, InitDist, Perturbation, PerturbedPlant, Plant};
use polebench::ppo::agent::Greedy;
use polebench::ppo::{train_on, Config, HeadConfig};
use polebench::profile::{self, Known};

/// x'' = u / m on |x| ≤ 1, τ = 0.02 s, 200 steps.
#[derive(Clone, Copy, Debug, PartialEq)]
struct DoubleIntegrator {
    mass: f64,
    force: f64,
}

impl Default for DoubleIntegrator {
    fn default() -> Self {
        DoubleIntegrator { mass: 1.0, force: 1.0 }
    }
}

const TAU: f64 = 0.02;

impl Plant for DoubleIntegrator {
    type State = [f64; 2];
    type Prepared = ();

    fn describe(&self) -> String {
        "the double integrator".into()
    }
    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete(2)
    }
    fn input(&self, a: Action) -> f64 {
        match a {
            Action::Discrete(1) => self.force,
            Action::Discrete(_) => -self.force,
            Action::Force(f) => f,
        }
    }
    fn actuator(&self) -> String {
        format!("{} N", self.force)
    }
    fn prepare(&self, _s: &[f64; 2]) {}
    fn step_prepared(&self, s: &[f64; 2], input: f64, (): ()) -> [f64; 2] {
        [s[0] + TAU * s[1], s[1] + TAU * input / self.mass]
    }
    fn terminated(&self, s: &[f64; 2]) -> bool {
        s[0].abs() > 1.0
    }
    fn max_steps(&self) -> u32 {
        200
    }
    fn reward(&self, _prev: &[f64; 2], _next: &[f64; 2], _input: f64, _terminated: bool) -> f64 {
        1.0
    }
    fn reset_distribution(&self) -> InitDist<[f64; 2]> {
        InitDist::Uniform { low: [-0.05; 2], high: [0.05; 2] }
    }
    fn peaks(&self, s: &[f64; 2]) -> [f64; 2] {
        [0.0, s[0].abs()]
    }
    fn component(&self, axis: Axis) -> Option<usize> {
        match axis {
            Axis::X => Some(0),
            Axis::XDot => Some(1),
            _ => None,
        }
    }
    fn start_axes(&self) -> &'static [Axis] {
        &[Axis::X, Axis::XDot]
    }
    fn roa_axes(&self) -> (Axis, Axis) {
        (Axis::XDot, Axis::X)
    }
    fn push_axis(&self) -> Option<Axis> {
        Some(Axis::XDot)
    }
    fn parameters(&self) -> Vec<(&'static str, f64)> {
        vec![("mass (kg)", self.mass), ("force (N)", self.force)]
    }
    fn factors(&self) -> &'static [(Factor, &'static str)] {
        &[(Factor::MassCart, "mass")]
    }
    fn scaled(&self, f: &Perturbation) -> Self {
        DoubleIntegrator { mass: self.mass * f.masscart, force: self.force * f.force }
    }
}

/// Bang-bang on a stabilising linear law: push toward the origin, braking early.
struct Law;

impl Controller<[f64; 2]> for Law {
    fn name(&self) -> String {
        "bang-bang PD".into()
    }
    fn act(&self, s: &[f64; 2]) -> Action {
        Action::Discrete((-(4.0 * s[0] + 3.0 * s[1]) > 0.0) as u8)
    }
}

/// The start speed past which full braking cannot stop the mass before |x| = 1, on this plant's
/// own discrete steps: the distance is τ·(v₀ + (v₀ − τ) + …) while the speed stays positive.
fn braking_limit() -> f64 {
    let stops = |v0: f64| {
        let (mut x, mut v) = (0.0, v0);
        while v > 0.0 {
            x += TAU * v;
            v -= TAU;
            if x > 1.0 {
                return false;
            }
        }
        true
    };
    let (mut lo, mut hi) = (0.0, 4.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if stops(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// A profile small enough for a test, started from the corner (0.05, 0.05): `n` episodes per noisy
/// test and as many single-episode halvings, a `points × points` grid over [−2, 2]².
fn small_profile(n: u32, points: u32) -> profile::Options {
    profile::Options {
        start: vec![0.05, 0.05],
        noisy_episodes: n,
        noisy_iterations: (n / 3).max(4),
        iterations: n,
        roa: polebench::roa::RoaOptions::square(2.0, points),
        ..Default::default()
    }
}

#[test]
fn a_plant_defined_outside_the_crates_is_bisected_on_its_own_axes() {
    let plant = DoubleIntegrator::default();
    let b = basin::bisect_study(&Law, &plant, Axis::XDot);
    let critical = b.critical.expect("the bracket [0, 4] holds the edge");
    // The bisection's ends, replayed one episode at a time.
    let episode = |v: f64| basin::episode(&Law, &plant, [0.0, v], plant.max_steps());
    assert!(episode(b.lo).survived && !episode(b.hi).survived, "{b:?}");
    assert!(b.hi - b.lo < 1e-9);
    // No controller survives past full braking. From (0, v₀ > 0) this law brakes fully until
    // the mass stops, so its critical speed is full braking's: the same predicate, bisected on
    // the same bracket by the same halvings, gives the same bits.
    let limit = braking_limit();
    assert!((1.35..1.42).contains(&limit), "braking limit {limit}");
    assert_eq!(critical, limit, "critical ẋ₀ against full braking's");
    // The cart-pole's axis the plant does not have gives no bracket.
    assert_eq!(basin::bisect_study(&Law, &plant, Axis::ThetaDot).critical, None);
    // The batched runner gives the one-at-a-time outcomes.
    let specs: Vec<EpisodeSpec<[f64; 2]>> =
        (0..40).map(|i| EpisodeSpec::nominal([0.0, i as f64 * 0.05])).collect();
    let batched = Runner::on(plant, plant.max_steps()).run(&Law, &specs).unwrap();
    for (s, o) in specs.iter().zip(&batched) {
        assert_eq!(*o, basin::episode(&Law, &plant, s.s0, plant.max_steps()), "{:?}", s.s0);
    }
}

#[test]
fn the_profile_runs_on_the_axes_the_plant_declares() {
    let plant = DoubleIntegrator::default();
    let opts = small_profile(20, 11);
    let (prof, grid) = profile::measure_plant(&Law, &plant, &opts, Known::default()).unwrap();
    let ids: Vec<&str> = prof.axes.iter().map(|a| a.id.as_str()).collect();
    assert_eq!(
        ids,
        ["x0", "x_dot0", "masscart_up", "masscart_down", "force_fraction", "delay", "noise_sigma", "push"]
    );
    assert!(prof.axes.iter().all(|a| a.protocol.contains("200 steps on the double integrator")));
    assert_eq!(grid.len(), 121);
    // Each single-episode figure replayed on the perturbed plant directly: its survived end
    // survives and its failed end fails.
    let survives = |knob: &profile::AxisFigure, v: f64| {
        let spec = knob.knob.episode(v, [0.05, 0.05], 0, &plant);
        let start = if knob.id.ends_with('0') { spec.s0 } else { [0.05, 0.05] };
        let mut p = PerturbedPlant::new(&spec.perturbation, &plant, start, opts.seed, 0, plant.max_steps());
        (0..plant.max_steps()).all(|_| {
            let o = p.observe();
            !p.step(Law.act(&o))
        })
    };
    let mut replayed = 0;
    for a in prof.axes.iter().filter(|a| a.episodes == 1) {
        let start = |v: f64| {
            let mut s = if a.id.ends_with('0') { [0.0, 0.0] } else { [0.05, 0.05] };
            match a.id.as_str() {
                "x0" => s[0] = v,
                "x_dot0" => s[1] = v,
                _ => {}
            }
            s
        };
        let at = |v: f64| {
            if a.id.ends_with('0') {
                basin::episode(&Law, &plant, start(v), plant.max_steps()).survived
            } else {
                survives(a, v)
            }
        };
        assert!(at(a.survived), "{} survives at {}", a.id, a.survived);
        match a.verdict {
            basin::Verdict::Found => assert!(!at(a.failed), "{} fails at {}", a.id, a.failed),
            basin::Verdict::SurvivesBracket => assert!(at(a.failed), "{} survives its bracket", a.id),
            basin::Verdict::FailsEasyEnd => unreachable!("{} fails at its nominal end", a.id),
        }
        replayed += 1;
    }
    assert_eq!(replayed, 6);
    let x_dot = prof.value("x_dot0").unwrap();
    assert_eq!(x_dot, basin::bisect_study(&Law, &plant, Axis::XDot).critical.unwrap());
    // From the corner (0.05, 0.05) the start is mild: a delay of some steps is survived, not
    // every one; so is a push up to about full braking's speed.
    assert!(prof.value("delay").is_some_and(|d| d >= 1.0 && d < opts.max_delay as f64));
    assert!(prof.value("push").is_some_and(|p| p > 0.5 && p < 2.0 * braking_limit()));
    // A start of the wrong width is refused, naming both.
    let bad = profile::Options { start: vec![0.05; 4], ..opts };
    let e = profile::measure_plant(&Law, &plant, &bad, Known::default()).unwrap_err().to_string();
    assert!(e.contains("4 components") && e.contains("double integrator has 2"), "{e}");
}

#[test]
fn ppo_trains_on_it_deterministically_and_its_policy_is_measured_like_any_controller() {
    let plant = DoubleIntegrator::default();
    let config = Config {
        num_envs: 4,
        num_steps: 64,
        budget: 4096,
        minibatches: 4,
        epochs: 4,
        max_episode_steps: plant.max_steps(),
        eval_episodes: 5,
        window: 10,
        ..Config::default()
    };
    let run = train_on(&plant, &config, 3).unwrap();
    assert_eq!(run.env_steps, 4096);
    assert_eq!(run.updates, 16);
    assert_eq!(run.greedy_eval_returns.len(), 5);
    assert!(run.greedy_eval_returns.iter().all(|r| (1.0..=200.0).contains(r)));
    assert!(run.metrics.iter().all(|m| m.policy_loss.is_finite() && m.value_loss.is_finite()));
    let again = train_on(&plant, &config, 3).unwrap();
    assert_eq!(run.deterministic_json(), again.deterministic_json(), "same seed, same run");
    assert_ne!(run.deterministic_json(), train_on(&plant, &config, 4).unwrap().deterministic_json());
    let policy = run.policy.as_ref().unwrap();
    assert_eq!(policy.obs_dim(), 2);
    // The trained policy through the basin and the profile, as any controller of this plant.
    let greedy = Greedy(policy);
    let b = basin::bisect_study(&greedy, &plant, Axis::XDot);
    assert!(b.iterations == 0 || b.critical.is_some());
    let opts = small_profile(10, 5);
    let (prof, _) = profile::measure_plant(&greedy, &plant, &opts, Known::default()).unwrap();
    assert_eq!(prof.axes.len(), 8);
    // A head that does not fit the plant's actions is refused, naming the plant.
    let three = Config { head: HeadConfig::Categorical { n: 3 }, ..config.clone() };
    let e = train_on(&plant, &three, 0).unwrap_err().to_string();
    assert!(e.contains("double integrator"), "{e}");
}
