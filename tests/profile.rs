//! The robustness profile and the batched evaluation under it: lockstep bisection against the
//! sequential one (bit for bit), batched episodes against one-at-a-time episodes, the profile's
//! figures re-simulated at both ends of their brackets by plain loops written here, and a NaN
//! policy reported as an error naming its file.

use polebench::basin::{self, Axis, EpisodeSpec, Knob, Runner, Search, Verdict};
use polebench::cartpole::CartPole;
use polebench::cartpole::{explicit_euler, Params, State};
use polebench::control::{Action, Controller};
use polebench::lqr::BangBang;
use polebench::policy::PolicyFile;
use polebench::ppo::{load_checkpoint, Config, Policy};
use polebench::profile::{self, Options};
use std::collections::VecDeque;
use std::path::PathBuf;

fn lqr() -> BangBang {
    polebench::lqr::reference_bang_bang()
}

/// Seed 3 of a quick baseline study (`reproduce --quick`, main ca28507): a trained policy whose
/// basin is smaller than LQR's, as the study's policies are.
fn trained() -> Policy {
    let f = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/quick_baseline_seed3.safetensors");
    load_checkpoint(&f).unwrap()
}

const AXES: [Axis; 3] = [Axis::ThetaDot, Axis::XDot, Axis::Theta];

/// Every axis bisected in lockstep gives the sequential `bisect_study` record to the bit, for
/// LQR (whose θ̇₀ is the write-up's 2.169320…) and for a trained checkpoint.
#[test]
fn lockstep_bisection_equals_sequential_bits() {
    fn check<C: Controller>(c: &C) -> Vec<basin::Bisection> {
        let searches: Vec<Search> = AXES
            .iter()
            .map(|&a| Search::single(Knob::Start(a), basin::STUDY_BRACKET, basin::STUDY_ITERATIONS, [0.0; 4]))
            .collect();
        let found = basin::lockstep::bisect(c, &Runner::cartpole_v1(), &searches).unwrap();
        let mut out = Vec::new();
        for (a, f) in AXES.iter().zip(&found) {
            let lock = f.bisection(*a, basin::STUDY_BRACKET);
            let seq = basin::bisect_study(
                c,
                &CartPole::new(Params::default(), polebench::cartpole::Integrator::Explicit),
                *a,
            );
            assert_eq!(lock.critical.map(f64::to_bits), seq.critical.map(f64::to_bits), "{} {a:?}", c.name());
            assert_eq!((lock.lo.to_bits(), lock.hi.to_bits()), (seq.lo.to_bits(), seq.hi.to_bits()));
            assert_eq!(lock, seq);
            out.push(lock);
        }
        out
    }
    let l = check(&lqr());
    assert_eq!(l[0].critical, Some(2.169320341729921));
    let p = check(&trained());
    assert!(p[0].critical.is_some(), "{p:?}");
}

/// A batch of episodes (starts spread over the basin, so they end at many different steps and
/// the batch is compacted many times) gives each episode's outcome as `basin::episode` does.
#[test]
fn batched_episodes_equal_single_episodes() {
    let pol = trained();
    let starts: Vec<State> = (0..97)
        .map(|i| {
            let t = i as f64;
            [0.3 * (t * 0.7).sin(), 2.0 * (t * 0.31).cos(), 0.1 * (t * 1.3).sin(), 3.0 * (t * 0.53).sin()]
        })
        .collect();
    let specs: Vec<EpisodeSpec> = starts.iter().map(|&s| EpisodeSpec::nominal(s)).collect();
    for chunk in [None, Some(8)] {
        let runner = Runner { chunk, ..Runner::cartpole_v1() };
        let out = runner.run(&pol, &specs).unwrap();
        let mut steps = Vec::new();
        for (s, o) in starts.iter().zip(&out) {
            let one = basin::episode(
                &pol,
                &CartPole::new(Params::default(), polebench::cartpole::Integrator::Explicit),
                *s,
                500,
            );
            assert_eq!(*o, one, "start {s:?}");
            steps.push(o.steps);
        }
        steps.sort();
        steps.dedup();
        assert!(steps.len() > 10, "the starts should end at many different steps: {steps:?}");
    }
}

/// One episode from `start` on `p`, with a delay of `k` (the first choice held for the first
/// k steps), written out here without the crate's perturbed plant.
fn plain_survives<C: Controller>(c: &C, p: &Params, k: usize, start: State) -> bool {
    let mut s: State = start;
    let mut queue: VecDeque<Action> = VecDeque::new();
    for _ in 0..500 {
        let a = c.act(&s);
        if queue.is_empty() {
            queue.extend(std::iter::repeat_n(a, k));
        }
        queue.push_back(a);
        let applied = queue.pop_front().unwrap();
        let f = match applied {
            Action::Discrete(1) => p.force_mag,
            Action::Discrete(_) => -p.force_mag,
            Action::Force(f) => f,
        };
        s = explicit_euler(p, &s, f);
        if s[0].abs() > p.x_threshold || s[2].abs() > p.theta_threshold {
            return false;
        }
    }
    true
}

/// LQR's profile: every single-episode parametric figure whose bracket was valid survives at its
/// last-survived value and fails at its last-failed value when re-simulated by the plain loop
/// above on constants built here (not through `Perturbation`); the θ̇₀ figure is compare's.
#[test]
fn lqr_profile_brackets_resimulate() {
    let c = lqr();
    let opts = Options { noisy_episodes: 20, noisy_iterations: 5, ..Options::default() };
    let prof = profile::measure(&c, &opts).unwrap();
    assert_eq!(prof.format, "polebench-profile-1");
    assert_eq!(prof.value("theta_dot0"), Some(2.169320341729921));
    let plant = |id: &str, v: f64| -> (Params, usize) {
        let mut p = Params::default();
        let mut k = 0;
        match id.split('_').next().unwrap() {
            "length" => {
                p.length = 0.5 * v;
                p.polemass_length = p.masspole * p.length;
            }
            "masspole" => {
                p.masspole = 0.1 * v;
                p.total_mass = p.masspole + p.masscart;
                p.polemass_length = p.masspole * p.length;
            }
            "masscart" => {
                p.masscart = 1.0 * v;
                p.total_mass = p.masspole + p.masscart;
            }
            "gravity" => p.gravity = 9.8 * v,
            "force" => p.force_mag = 10.0 * v,
            "delay" => k = v as usize,
            other => panic!("{other}"),
        }
        (p, k)
    };
    let mut checked = 0;
    for a in &prof.axes {
        assert!(!a.protocol.is_empty());
        if a.episodes != 1 || matches!(a.knob, Knob::Start(_)) {
            continue;
        }
        let (p, k) = plant(&a.id, a.bracket.0);
        assert!(plain_survives(&c, &p, k, opts.start.clone().try_into().unwrap()), "{}: nominal end", a.id);
        if a.verdict == Verdict::Found {
            let (p, k) = plant(&a.id, a.survived);
            assert!(
                plain_survives(&c, &p, k, opts.start.clone().try_into().unwrap()),
                "{} survives at {}",
                a.id,
                a.survived
            );
            let (p, k) = plant(&a.id, a.failed);
            assert!(
                !plain_survives(&c, &p, k, opts.start.clone().try_into().unwrap()),
                "{} fails at {}",
                a.id,
                a.failed
            );
            checked += 1;
        }
    }
    assert!(checked >= 1, "{:#?}", prof.axes);
    let delay = prof.axis("delay").unwrap();
    assert_eq!(delay.failed - delay.survived, 1.0, "{delay:?}");
    // The noise figure: half of the episodes survive at it (and fewer just above).
    let noise = prof.axis("noise_sigma").unwrap();
    if noise.verdict == Verdict::Found {
        assert!(noise.survivors >= noise.need);
    }
    assert!(prof.cost.batch_calls > 0 && prof.cost.steps >= prof.cost.batch_calls);
    let json = serde_json::to_string(&prof).unwrap();
    let back: profile::Profile = serde_json::from_str(&json).unwrap();
    assert_eq!(back, prof);
    let md = polebench::doc::markdown::render(&prof.doc());
    println!("{md}");
    assert!(md.contains("Robustness profile") && md.contains("action delay"), "{md}");
}

/// A policy whose network returns NaN: the profile is an error naming the file, not a panic.
#[test]
fn nan_policy_is_an_error_naming_the_file() {
    let mut p = Policy::init(&Config::default(), 1);
    p.actor.params_mut()[0] = f32::NAN;
    let file = PolicyFile::from_checkpoint(p, std::path::Path::new("broken-policy.safetensors")).unwrap();
    let Err(e) = profile::measure(&file, &Options::default()) else { panic!("refused") };
    let msg = e.to_string();
    assert!(msg.contains("broken-policy.safetensors") && msg.contains("NaN"), "{msg}");
}

/// Counts the states a controller is asked about.
struct Steps<'a, C: ?Sized>(&'a C, std::sync::atomic::AtomicU64);

impl<C: Controller + ?Sized> Controller for Steps<'_, C> {
    fn name(&self) -> String {
        self.0.name()
    }
    fn act(&self, s: &State) -> Action {
        self.0.act(s)
    }
    fn act_batch(&self, states: &[State], out: &mut [Action]) -> polebench::Result<()> {
        self.1.fetch_add(states.len() as u64, std::sync::atomic::Ordering::Relaxed);
        self.0.act_batch(states, out)
    }
}

/// The scheduler under the profile (opening episodes shared between searches, a midpoint's
/// remaining episodes dropped once it has lost, every search on its own clock, the noisy axes in
/// parallel groups) returns every search's record exactly as the round-by-round reference
/// `bisect_rounds` does — verdicts, both ends' survivor counts, the last survived and failed
/// values to the bit, the survivors at the figure — on every profile axis, for LQR and for a
/// trained checkpoint, and through the single-state `act` too; while stepping fewer states.
#[test]
fn scheduled_profile_equals_round_by_round_reference() {
    // Few noisy episodes make a midpoint with exactly `need` survivors likely (the edge of the
    // settled-failure rule); more make a partial survival at the figure likely.
    let (l, p) = (lqr(), trained());
    for (c, noisy_episodes) in [(&l as &dyn Controller, 24), (&p, 24), (&l, 5), (&p, 5)] {
        let opts = Options { noisy_episodes, noisy_iterations: 6, iterations: 10, ..Options::default() };
        let searches: Vec<Search> =
            profile::axes::all(&CartPole::default(), &opts).unwrap().iter().map(|d| d.search).collect();
        let counted = |c: &dyn Controller, run: &dyn Fn(&dyn Controller) -> Vec<basin::Found>| {
            let s = Steps(c, Default::default());
            let found = run(&s);
            (found, s.1.into_inner())
        };
        let one = Runner { chunk: None, ..opts.runner() };
        let (reference, ref_steps) =
            counted(c, &|c| basin::lockstep::bisect_rounds(c, &one, &searches).unwrap());
        let single = basin::batch::Single(c);
        for (what, ctl, chunk) in [
            ("batched", c, None),
            ("grouped", c, Some(256)),
            ("single-state", &single as &dyn Controller, None),
        ] {
            let r = Runner { chunk, ..opts.runner() };
            let (found, steps) = counted(ctl, &|c| basin::lockstep::bisect(c, &r, &searches).unwrap());
            assert_eq!(format!("{found:?}"), format!("{reference:?}"), "{} {what}", c.name());
            assert!(steps < ref_steps, "{} {what}: {steps} states, the reference {ref_steps}", c.name());
        }
        // A grid stepped in the same batch (as the profile's region of attraction is) changes
        // no search and gets each start's own outcome.
        let grid = polebench::compare::roa::starts(&polebench::compare::RoaOptions::square(5.0, 9).values());
        let (found, plain) = basin::schedule::run_with(c, &opts.runner(), &searches, &grid).unwrap();
        assert_eq!(format!("{found:?}"), format!("{reference:?}"), "{} with a grid", c.name());
        assert_eq!(plain, one.survives(c, &grid).unwrap(), "{}", c.name());
        let noisy: Vec<&basin::Found> = reference.iter().filter(|f| f.ends_survivors.0 > 1).collect();
        assert!(
            noisy.iter().any(|f| f.verdict == Verdict::Found && f.survivors < noisy_episodes),
            "the noisy axes should reach a partial survival: {noisy:?}"
        );
    }
}

/// Always the same discrete action: from the reset corner it fails within a few dozen steps,
/// before most pushes land.
struct Constant(u8);

impl Controller for Constant {
    fn name(&self) -> String {
        format!("always {}", self.0)
    }
    fn act(&self, _: &State) -> Action {
        Action::Discrete(self.0)
    }
}

/// Counts the states a controller is asked about and keeps their bit patterns.
struct Seen<'a>(&'a dyn Controller, std::sync::Mutex<(u64, std::collections::HashSet<[u64; 4]>)>);

impl<'a> Seen<'a> {
    fn new(c: &'a dyn Controller) -> Self {
        Seen(c, Default::default())
    }
    fn count(&self) -> u64 {
        self.1.lock().unwrap().0
    }
    fn states(&self) -> std::collections::HashSet<[u64; 4]> {
        self.1.lock().unwrap().1.clone()
    }
}

impl Controller for Seen<'_> {
    fn name(&self) -> String {
        self.0.name()
    }
    fn act(&self, s: &State) -> Action {
        self.0.act(s)
    }
    fn act_batch(&self, states: &[State], out: &mut [Action]) -> polebench::Result<()> {
        let mut seen = self.1.lock().unwrap();
        seen.0 += states.len() as u64;
        seen.1.extend(states.iter().map(|s| s.map(f64::to_bits)));
        self.0.act_batch(states, out)
    }
}

/// Pushed episodes that the scheduler starts from their unpushed twin's recorded prefix at the
/// step before their push — waiting for the twin when queued beside it, resumed at once when
/// queued after it has passed that step (a push bisection's later midpoints), and resumed at the
/// twin's last step where the twin failed first (a constant action) — each survive exactly when
/// the same episode stepped alone from the start does, through the same states (the set of
/// states the controller is asked about is the same), with and without a delay, beside pushed
/// episodes with noise (which share nothing) and the unpushed twins themselves (so that both
/// ways step every state of the twins' whole episodes). The push bisection's record is the
/// round-by-round reference's, and the scheduler steps fewer states than stepping every prefix.
#[test]
fn pushed_episodes_resumed_from_their_twins_prefix_end_as_alone() {
    use polebench::cartpole::Perturbation;
    let (l, p, always) = (lqr(), trained(), Constant(1));
    let start = [profile::RESET_CORNER; 4];
    let runner = Options::default().runner();
    let mut plain = Vec::new();
    for stream in 0..60 {
        for (push, delay, noise_sigma) in
            [(2.2, 0, 0.0), (1.0, 0, 0.0), (0.8, 2, 0.0), (2.2, 0, 0.02), (0.0, 0, 0.0), (0.0, 2, 0.0)]
        {
            let perturbation = Perturbation { push, delay, noise_sigma, ..Perturbation::default() };
            plain.push(EpisodeSpec { s0: start, perturbation, stream });
        }
    }
    let search =
        Search { knob: Knob::Push, bracket: (0.0, 3.0), iterations: 6, start, episodes: 30, need: 15 };
    let one = Runner { chunk: None, ..runner };
    for c in [&l as &dyn Controller, &p, &always] {
        let (found, survived) = basin::schedule::run_with(c, &runner, &[search], &plain).unwrap();
        let alone = Seen::new(c);
        let want = one.survives(&alone, &plain).unwrap();
        assert_eq!(survived, want, "{}", c.name());
        let reference = basin::lockstep::bisect_rounds(c, &one, &[search]).unwrap();
        assert_eq!(format!("{found:?}"), format!("{reference:?}"), "{}", c.name());
        // Every state the controller is asked about, and how many: the same set of states both
        // ways (the prefixes' states are asked once, not once per episode), so that every
        // resumed episode went through exactly the states it goes through alone.
        let scheduled = Seen::new(c);
        basin::schedule::run_with(&scheduled, &runner, &[], &plain).unwrap();
        let (fewer, all) = (scheduled.count(), alone.count());
        assert!(scheduled.states() == alone.states(), "{}: the states asked about differ", c.name());
        let survivors = want.iter().filter(|&&s| s).count();
        println!(
            "{}: {survivors} of {} survive; {fewer} states scheduled, {all} alone",
            c.name(),
            want.len()
        );
        if c.name() != always.name() {
            assert!(
                survivors > 0 && survivors < want.len(),
                "{}: every episode had the same outcome",
                c.name()
            );
            assert!(fewer < all, "{}: {fewer} states scheduled, {all} alone", c.name());
        }
    }
}

/// The scheduler returns every record exactly as the round-by-round reference does — verdicts,
/// ends' survivor counts, survived and failed values to the bit, halvings, survivors at the
/// figure — and the grid's outcomes alike, for LQR, a checkpoint and its ONNX export (tract).
#[test]
#[cfg(feature = "onnx")]
fn the_scheduler_gives_the_reference_records_for_native_and_onnx_controllers() {
    let (l, p) = (lqr(), trained());
    let name = std::path::Path::new("(exported seed 3)");
    let bytes = polebench::policy::onnx::export::export(&p, name).unwrap().bytes;
    let onnx = PolicyFile::from_onnx_bytes(&bytes, name).unwrap();
    let opts = Options { noisy_episodes: 8, noisy_iterations: 6, iterations: 10, ..Options::default() };
    let searches: Vec<Search> =
        profile::axes::all(&CartPole::default(), &opts).unwrap().iter().map(|d| d.search).collect();
    let one = Runner { chunk: None, ..opts.runner() };
    let grid = polebench::compare::roa::starts(&polebench::compare::RoaOptions::square(5.0, 7).values());
    for c in [&l as &dyn Controller, &p, &onnx] {
        let reference = basin::lockstep::bisect_rounds(c, &one, &searches).unwrap();
        let plain = one.survives(c, &grid).unwrap();
        let (found, survived) = basin::schedule::run_with(c, &opts.runner(), &searches, &grid).unwrap();
        assert_eq!(format!("{found:?}"), format!("{reference:?}"), "{}", c.name());
        assert_eq!(survived, plain, "{}", c.name());
    }
}

/// `compare` reads its critical bisections and its region of attraction from the profiles, so
/// they must be the episodes `compare` ran itself before: the profile's θ̇₀ and ẋ₀ axes as
/// `basin::bisect_study` records, and its grid as `compare::roa::outcomes` (for LQR and a trained
/// checkpoint, bit for bit).
#[test]
fn profile_origin_axes_and_grid_equal_the_comparisons_own() {
    let (l, p) = (lqr(), trained());
    let grid = polebench::compare::RoaOptions::square(5.0, 11);
    let opts =
        Options { noisy_episodes: 6, noisy_iterations: 3, iterations: 6, roa: grid, ..Options::default() };
    for c in [&l as &dyn Controller, &p] {
        let (prof, survived) = profile::measure_or_single(c, &opts);
        for (id, axis) in [("theta_dot0", Axis::ThetaDot), ("x_dot0", Axis::XDot)] {
            let own = basin::bisect_study(
                c,
                &CartPole::new(Params::default(), polebench::cartpole::Integrator::Explicit),
                axis,
            );
            assert_eq!(prof.axis(id).unwrap().bisection(axis), own, "{} {id}", c.name());
        }
        let own = polebench::compare::roa::outcomes(
            c,
            &Params::default(),
            polebench::cartpole::Integrator::Explicit,
            &grid.values(),
        );
        assert_eq!(survived, own.concat(), "{} grid", c.name());
        assert!(
            survived.contains(&true) && survived.contains(&false),
            "{}: a grid with both outcomes",
            c.name()
        );
    }
}

/// A region of attraction the caller already measured (the Python module's
/// `roa_surviving_points`) is taken as given: the profile equals a full measurement outside its
/// cost, and its grid's episodes are not run again.
#[test]
fn a_known_region_of_attraction_is_reused_not_remeasured() {
    let c = lqr();
    let opts = Options {
        noisy_episodes: 8,
        noisy_iterations: 4,
        iterations: 10,
        roa: polebench::compare::RoaOptions::square(5.0, 11),
        ..Options::default()
    };
    let full = profile::measure(&c, &opts).unwrap();
    let known = profile::Known { roa_surviving_points: Some(full.roa.surviving_points) };
    let reused = profile::measure_with(&c, &opts, known).unwrap();
    assert!(full.roa.surviving_points > 0, "the grid must have survivors for the check to mean anything");
    assert_eq!(serde_json::to_value(&full.axes).unwrap(), serde_json::to_value(&reused.axes).unwrap());
    assert_eq!(serde_json::to_value(&full.roa).unwrap(), serde_json::to_value(&reused.roa).unwrap());
    assert!(reused.cost.steps < full.cost.steps, "{} vs {} steps", reused.cost.steps, full.cost.steps);
    let other = profile::Known { roa_surviving_points: Some(full.roa.surviving_points + 1) };
    assert_eq!(
        profile::measure_with(&c, &opts, other).unwrap().roa.surviving_points,
        full.roa.surviving_points + 1
    );
}

/// The argmax screen (`nn::screen`: greedy actions from a fused forward where its error bound
/// decides them) changes no figure: a trained checkpoint's whole profile, grid included, through
/// `PolicyFile` with the screen equals the one through the exact forward alone, record for
/// record; and the screen did decide the states (where the CPU has AVX-512; elsewhere both
/// sides take the exact forward).
#[test]
fn screened_profile_equals_the_exact_forwards() {
    let path = std::path::Path::new("tests/fixtures/quick_baseline_seed3.safetensors");
    let screened = PolicyFile::from_checkpoint(trained(), path).unwrap();
    let exact = PolicyFile::from_checkpoint(trained(), path).unwrap().screened(false);
    assert!(exact.screen_counts().is_none());
    let opts = Options { noisy_episodes: 24, noisy_iterations: 6, iterations: 12, ..Options::default() };
    let (a, grid_a) = profile::measure_with_grid(&screened, &opts).unwrap();
    let (b, grid_b) = profile::measure_with_grid(&exact, &opts).unwrap();
    assert_eq!(format!("{:?}", a.axes), format!("{:?}", b.axes));
    assert_eq!(format!("{:?}", a.roa), format!("{:?}", b.roa));
    assert_eq!(grid_a, grid_b);
    assert_eq!((a.cost.batch_calls, a.cost.steps), (b.cost.batch_calls, b.cost.steps));
    match screened.screen_counts() {
        Some((bound, decided, undecided)) => {
            println!("screened profile: B = {bound:.3e}, {decided} states decided, {undecided} left to the exact forward");
            assert!(decided > 100 * undecided, "{decided} decided, {undecided} not");
        }
        None => println!("screened profile: no screen on this CPU (no AVX-512F, or POLEBENCH_NO_AVX512 set)"),
    }
}

/// A zoo member's whole profile is the same through the argmax screen as through tract alone,
/// for a tanh member (PPO) and a ReLU one (DQN, Q-values): every axis, the region of
/// attraction, the grid and the calls; and the screen decided most states. Where the CPU has no
/// AVX-512 both sides run tract.
#[cfg(feature = "onnx")]
#[test]
fn a_zoo_members_screened_profile_equals_tracts() {
    // How many states the screen must decide per state it leaves to tract: the ReLU bound scales
    // with the activations of 256-wide layers and leaves about a quarter of DQN's states.
    for (member, ratio) in [("sb3_ppo_seed0", 100), ("sb3_dqn_seed0", 2)] {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("zoo/policies/{member}.onnx"));
        // DQN's ReLU screen is not used by default (slower than tract there): forced on.
        let screened = polebench::policy::load(&path).unwrap().screened_everywhere();
        let exact = polebench::policy::load(&path).unwrap().screened(false);
        assert!(exact.screen_counts().is_none());
        let opts = Options { noisy_episodes: 16, noisy_iterations: 5, iterations: 10, ..Options::default() };
        let (a, grid_a) = profile::measure_with_grid(&screened, &opts).unwrap();
        let (b, grid_b) = profile::measure_with_grid(&exact, &opts).unwrap();
        assert_eq!(format!("{:?}", a.axes), format!("{:?}", b.axes), "{member}");
        assert_eq!(format!("{:?}", a.roa), format!("{:?}", b.roa), "{member}");
        assert_eq!(grid_a, grid_b, "{member}");
        assert_eq!((a.cost.batch_calls, a.cost.steps), (b.cost.batch_calls, b.cost.steps), "{member}");
        match screened.screen_counts() {
            Some((bound, decided, undecided)) => {
                println!("{member}: B ≥ {bound:.3e}, {decided} states decided, {undecided} left to tract");
                assert!(decided > ratio * undecided, "{member}: {decided} decided, {undecided} not");
            }
            None => println!("{member}: no screen on this CPU (no AVX-512F, or POLEBENCH_NO_AVX512 set)"),
        }
    }
}
