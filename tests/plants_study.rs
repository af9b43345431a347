//! The further plants' measurements: each plant's goal as the batch runner and the profile's
//! scheduler measure it, against one episode stepped by hand; the time to the goal against the
//! episodes' own arrival steps; the mirror check on a classical controller; and `plants` from
//! the command line, writing files it reads back and refusing bad input.

use polebench::basin::{self, EpisodeSpec, Runner};
use polebench::plants::acrobot::Acrobot;
use polebench::plants::pendulum::Pendulum;
use polebench::plants::{Goal, Plant};
use polebench::plants_study::{self, PlantsReport};
use polebench::roa::RoaOptions;
use polebench::swing_up::{acrobot::SpongPumping, pendulum::EnergyShaping};
use std::process::Command;

fn polebench(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_polebench")).args(args).output().unwrap()
}

/// One episode by hand: the plant's own step, its goal read off the states (Pendulum-v1: the
/// last step from which every state is within 0.1 of the top; Acrobot-v1: the first step past the
/// bar), independent of `GoalTracker`.
fn by_hand<P: Plant>(
    plant: &P,
    c: &dyn polebench::control::Controller<P::State>,
    s0: P::State,
) -> (bool, Option<u32>) {
    let mut s = s0;
    let mut at = Vec::new();
    for _ in 0..plant.max_steps() {
        s = plant.step(&s, plant.input(c.act(&s)));
        at.push(plant.at_goal(&s));
        if plant.terminated(&s) {
            break;
        }
    }
    match plant.goal() {
        Goal::Reach => {
            let first = at.iter().position(|&b| b).map(|i| i as u32 + 1);
            (first.is_some(), first)
        }
        Goal::Settle => {
            let stay = at.iter().rev().take_while(|&&b| b).count();
            let from = (stay > 0).then(|| (at.len() - stay) as u32 + 1);
            (from.is_some(), from)
        }
        Goal::Survive => (at.len() as u32 == plant.max_steps() && !plant.terminated(&s), None),
    }
}

fn agree<P: Plant>(
    plant: &P,
    c: &dyn polebench::control::Controller<P::State>,
    grid: &RoaOptions,
) -> (u32, u32) {
    let specs = polebench::roa::starts_on(plant, grid).unwrap();
    let batch = Runner::on(plant.clone(), plant.max_steps()).run_or_single(c, &specs);
    let mut successes = 0;
    for (spec, o) in specs.iter().zip(&batch) {
        let (ok, reached) = by_hand(plant, c, spec.s0);
        assert_eq!((o.survived, o.reached), (ok, reached), "{:?} from {:?}", plant.goal(), spec.s0);
        let single = basin::episode(c, plant, spec.s0, plant.max_steps());
        assert_eq!((single.survived, single.reached), (ok, reached));
        successes += ok as u32;
    }
    (successes, specs.len() as u32)
}

#[test]
fn the_batch_runner_and_one_episode_meet_each_goal_as_the_states_do() {
    let p = Pendulum::default();
    let shaping = EnergyShaping::nominal(&p).unwrap();
    let lqr = polebench::lqr::upright::design(&p, [0.0; 2], 0.0, [1.0; 2], 1.0).unwrap().controller(&p);
    let grid = RoaOptions { extent: std::f64::consts::PI, points: 9, row_extent: Some(8.0) };
    let (ok, n) = agree(&p, &shaping, &grid);
    assert_eq!(ok, n, "energy shaping brings every start of the plane to the top");
    let (ok, _) = agree(&p, &lqr, &grid);
    assert!(ok < n, "LQR alone does not swing up from everywhere ({ok} of {n})");

    let a = Acrobot::default();
    let (ok, n) = agree(&a, &SpongPumping::nominal(&a), &RoaOptions::square(std::f64::consts::PI, 7));
    assert!(ok > n / 2, "{ok} of {n}");
}

#[test]
fn the_time_to_goal_is_the_episodes_arrival_and_a_classical_map_is_its_own_mirror() {
    let a = Acrobot::default();
    let c = SpongPumping::nominal(&a);
    let nominal = plants_study::nominal(&c, &a, 9, 0);
    let km = nominal.time_to_goal.expect("a reached goal has a time");
    // Every episode arrives, so the Kaplan–Meier median is the sample median of the arrivals.
    let dist = a.reset_distribution();
    let mut rng = polebench::rng::stream(0, polebench::rng::Stream::EnvReset(0));
    let mut arrivals: Vec<u32> = (0..9).map(|_| by_hand(&a, &c, dist.sample(&mut rng)).1.unwrap()).collect();
    arrivals.sort();
    assert_eq!(nominal.successes, 9);
    assert_eq!(km.median.value, arrivals[4] as f64);

    let grid = RoaOptions::square(std::f64::consts::PI, 9);
    let specs: Vec<EpisodeSpec<_>> = polebench::roa::starts_on(&a, &grid).unwrap();
    let outcomes: Vec<bool> =
        Runner::on(a, a.max_steps()).run_or_single(&c, &specs).iter().map(|o| o.survived).collect();
    let map = polebench::roa::map("Spong".into(), None, &outcomes, 9, grid.cell_area(), None);
    assert_eq!(map.mirror_mismatch, 0, "Spong's law is odd, and so is the plant");
}

#[test]
fn plants_writes_a_report_it_reads_back_and_refuses_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let runs = dir.path().join("runs");
    let r = runs.to_str().unwrap();
    let small = ["--seeds", "2", "--episodes", "4", "--roa-points", "3", "--ignore-load", "--runs", r];
    let o = polebench(&[&["plants", "--plant", "pendulum"][..], &small].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: PlantsReport = polebench::rundir::require(&runs.join("plants.json")).unwrap();
    assert_eq!(report.plants.len(), 1);
    let p = &report.plants[0];
    assert_eq!((p.plant.as_str(), p.ppo.len(), p.classical.len()), ("pendulum", 2, 2));
    assert_eq!(p.seeds.runs.len(), 2);
    for k in 0..2 {
        let policy = polebench::ppo::load_checkpoint_for(
            &runs.join(format!("plants/pendulum/seed{k}.safetensors")),
            polebench::plants::PlantId::Pendulum,
        )
        .unwrap();
        // The checkpoint measured again gives its seed's row, figure for figure.
        let again =
            plants_study::measure_policy(polebench::plants::PlantId::Pendulum, &policy, &report.options)
                .unwrap();
        let row = &p.ppo[k];
        assert_eq!((&again.label, &again.nominal, &again.map), (&row.label, &row.nominal, &row.map));
        assert_eq!(again.profile.axes, row.profile.axes);
    }
    let md = std::fs::read_to_string(runs.join("plants.md")).unwrap();
    assert!(md.contains("energy shaping + LQR") && md.contains("learning"), "{md}");
    // The swing-up's limit: the bound below the witness, the witness's torques replaying to its
    // arrival, and no controller from the same start arriving before the bound.
    let limit = p.limit.as_ref().expect("Pendulum-v1 has its limit");
    let swing_up = limit.swing_up.as_ref().unwrap();
    let (lower, w) = (swing_up.lower.unwrap(), swing_up.witness.as_ref().unwrap());
    assert!(lower <= w.arrival && w.torques.len() == 200, "{lower} {}", w.arrival);
    let pendulum = Pendulum::default();
    let start = polebench::plants_study::limit::START;
    let replayed = polebench::limit::swing_up::replay(&pendulum, start, &w.torques);
    assert_eq!(replayed, Some(w.arrival));
    assert_eq!(limit.arrivals.len(), 4);
    assert!(limit.arrivals.iter().all(|a| a.arrival.is_none_or(|t| t >= lower)), "{:?}", limit.arrivals);
    assert!(md.contains("The physical limit: the minimum-time swing-up"), "{md}");

    for (args, needle) in [
        (vec!["plants", "--plant", "cartpole"], "compare"),
        (vec!["plants", "--plant", "pendulum-v1"], "possible values"),
        (vec!["plants", "--seeds", "0"], "--seeds is 0"),
    ] {
        let fresh = dir.path().join("refused");
        let o = polebench(&[&args[..], &["--runs", fresh.to_str().unwrap(), "--ignore-load"]].concat());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(needle), "{args:?}");
        assert!(!fresh.exists(), "{args:?} wrote nothing");
    }
}

#[test]
fn a_profile_measures_the_axes_asked_for_in_table_order_and_refuses_one_the_plant_lacks() {
    use polebench::profile::{self, Known};
    let p = Pendulum::default();
    let c = EnergyShaping::nominal(&p).unwrap();
    let opts = profile::Options {
        start: vec![std::f64::consts::PI, 0.0],
        roa: RoaOptions::square(1.0, 3),
        iterations: 4,
        axes: vec!["delay".into(), "theta_dot0".into()],
        ..profile::Options::default()
    };
    let (prof, _) = profile::measure_plant(&c, &p, &opts, Known::default()).unwrap();
    let ids: Vec<&str> = prof.axes.iter().map(|a| a.id.as_str()).collect();
    assert_eq!(ids, ["theta_dot0", "delay"]);
    let bad = profile::Options { axes: vec!["masscart_up".into()], ..opts };
    let e = profile::measure_plant(&c, &p, &bad, Known::default()).unwrap_err().to_string();
    assert!(e.contains("'masscart_up': Pendulum-v1 has no such axis") && e.contains("gravity_down"), "{e}");
}

#[test]
fn one_batch_on_one_thread_gives_the_parallel_rows_figures() {
    use polebench::plants::double_cartpole::DoubleCartPole;
    use polebench::plants::PlantId;
    let opts =
        plants_study::Options { episodes: 300, roa_points: 5, noisy_episodes: 8, ..Default::default() };
    let p = Pendulum::default();
    let shaping = EnergyShaping::nominal(&p).unwrap();
    let d = DoubleCartPole::default();
    let lqr = polebench::lqr::upright::design(&d, [0.0; 6], 0.0, [1.0; 6], 1.0).unwrap().controller(&d);
    let rows = [
        (
            plants_study::measure_row(&shaping, None, &p, PlantId::Pendulum, &opts).unwrap(),
            plants_study::measure_row_one_batch(&shaping, None, &p, PlantId::Pendulum, &opts).unwrap(),
        ),
        (
            plants_study::measure_row(&lqr, None, &d, PlantId::DoubleCartPole, &opts).unwrap(),
            plants_study::measure_row_one_batch(&lqr, None, &d, PlantId::DoubleCartPole, &opts).unwrap(),
        ),
    ];
    for (parallel, one) in rows {
        // 300 nominal episodes exceed a parallel group of 256, so the two runs batch differently.
        assert_eq!(
            (&one.nominal, &one.map, &one.profile.axes),
            (&parallel.nominal, &parallel.map, &parallel.profile.axes)
        );
        assert_eq!((one.profile.options.chunk, parallel.profile.options.chunk), (None, Some(256)));
    }
}
