//! `polebench train --plant`: a run on Pendulum-v1 and on Acrobot-v1 writes the three files of
//! a cart-pole run, with the plant recorded in the checkpoint and the run record, networks as
//! wide as the plant's observation and a head that fits its actions; the checkpoint loads for its
//! own plant only. Small budgets: this checks the files, not what is learnt.

use polebench::plants::PlantId;
use polebench::ppo::load_checkpoint_for;
use std::path::{Path, PathBuf};
use std::process::Command;

fn out_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("polebench-train-plants-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `train --plant <plant> --budget 2048 --json` into `dir`; the `--json` line.
fn train(plant: &str, dir: &Path) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_polebench"))
        .args(["train", "--plant", plant, "--budget", "2048", "--ignore-load", "--json", "--out"])
        .arg(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "train --plant {plant}: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn record(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("seed0.json")).unwrap()).unwrap()
}

#[test]
fn pendulum_and_acrobot_runs_record_their_plant() {
    for (id, width, head, steps) in [
        (PlantId::Pendulum, 3, "gaussian(1, clip to [-1, 1], x2 N)", 200),
        (PlantId::Acrobot, 6, "categorical(3)", 500),
    ] {
        let dir = out_dir(id.name());
        let line = train(id.name(), &dir);
        assert_eq!(line["plant"], id.name());
        let rec = record(&dir);
        assert_eq!(rec["config"]["plant"], id.name(), "{id}: the run record names the plant");
        assert_eq!(rec["config"]["max_episode_steps"], steps, "{id}: the plant's own episode length");
        let ckpt = dir.join("seed0.safetensors");
        let policy = load_checkpoint_for(&ckpt, id).unwrap();
        assert_eq!(policy.config.plant, id);
        assert_eq!(policy.actor.sizes()[0], width, "{id}: input width is the observation's");
        assert_eq!(policy.head.spec(), head, "{id}");
        // A cart-pole loader refuses it, naming both plants.
        let e = polebench::ppo::load_checkpoint(&ckpt).unwrap_err().to_string();
        assert!(e.contains(&format!("trained on {id}")) && e.contains("cartpole"), "{e}");
        // Same seed, same bytes.
        let again = out_dir(&format!("{}-again", id.name()));
        train(id.name(), &again);
        assert_eq!(std::fs::read(&ckpt).unwrap(), std::fs::read(again.join("seed0.safetensors")).unwrap());
        let _ = std::fs::remove_dir_all(&dir);
        let _ = std::fs::remove_dir_all(&again);
    }
}

#[test]
fn a_cartpole_run_names_no_plant() {
    let dir = out_dir("cartpole");
    let line = train("cartpole", &dir);
    assert!(line.get("plant").is_none(), "{line}");
    let rec = record(&dir);
    assert!(rec["config"].get("plant").is_none(), "the cart-pole's record is as it was: {}", rec["config"]);
    let p = polebench::ppo::load_checkpoint(&dir.join("seed0.safetensors")).unwrap();
    assert_eq!((p.config.plant, p.actor.sizes()[0]), (PlantId::CartPole, 4));
    let _ = std::fs::remove_dir_all(&dir);
}

/// RL Zoo's settings in configs/, read as `train --config` reads them: for their own plant only,
/// with Stable-Baselines3's rollouts (4 × 1024 and 16 × 256 steps, minibatches of 64) and whole
/// rollouts up to the Zoo's step count.
#[test]
fn the_zoo_configs_read_for_their_plant_only() {
    let request = |file: &str| polebench::ppo::Request {
        family: None,
        engine: None,
        switches: Default::default(),
        init_log_std: None,
        config: Some(Path::new(env!("CARGO_MANIFEST_DIR")).join("configs").join(file)),
        budget: None,
    };
    for (file, id, rollout, zoo_steps) in [
        ("pendulum_ppo.toml", PlantId::Pendulum, (4, 1024), 100_000u64),
        ("acrobot_ppo.toml", PlantId::Acrobot, (16, 256), 1_000_000),
    ] {
        let c = request(file).config_for(id).unwrap();
        assert_eq!(c.plant, id);
        assert_eq!((c.num_envs, c.num_steps), rollout, "{file}");
        assert_eq!(c.batch_size() / c.minibatches, 64, "{file}: SB3's batch_size");
        let batch = c.batch_size() as u64;
        assert_eq!(c.budget, zoo_steps.div_ceil(batch) * batch, "{file}: whole rollouts to the Zoo's count");
        assert!(!c.anneal_lr, "{file}: SB3's learning rate is constant");
        let e = request(file).config_for(PlantId::CartPole).unwrap_err().to_string();
        assert!(e.contains(&format!("configuration for {id}, but --plant is cartpole")), "{e}");
    }
}

/// The double cart-pole's settings from its own search (configs/double_cartpole_ppo.toml): read
/// as `train --config` reads them, for that plant only, with its discrete head, 500-step episodes
/// and threshold 475; the budget is the adopted candidate's of the header's table, and
/// `polebench plants` trains with this file rather than the plant's defaults.
#[test]
fn the_double_cartpole_config_is_its_searchs_winner_and_plants_trains_it() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/double_cartpole_ppo.toml");
    let request = polebench::ppo::Request {
        family: None,
        engine: None,
        switches: Default::default(),
        init_log_std: None,
        config: Some(path.clone()),
        budget: None,
    };
    let id = PlantId::DoubleCartPole;
    let c = request.config_for(id).unwrap();
    c.validate().unwrap();
    assert_eq!(c.plant, id);
    assert_eq!(c.head, polebench::ppo::HeadConfig::Categorical { n: 2 });
    assert_eq!((c.max_episode_steps, c.threshold, c.window), (500, 475.0, 100));
    assert_eq!(c.budget % c.batch_size() as u64, 0, "whole rollouts");
    let text = std::fs::read_to_string(&path).unwrap();
    let adopted: Vec<&str> = text.lines().filter(|l| l.starts_with('#') && l.contains("(adopted)")).collect();
    assert_eq!(adopted.len(), 1, "one adopted row in the header's table");
    let digits = c.budget.to_string();
    let groups: Vec<&str> =
        digits.as_bytes().rchunks(3).rev().map(|g| std::str::from_utf8(g).unwrap()).collect();
    let spaced = groups.join(" ");
    assert!(adopted[0].contains(&format!("{spaced} steps")), "{}: budget {spaced}", adopted[0]);
    let e = request.config_for(PlantId::CartPole).unwrap_err().to_string();
    assert!(e.contains("configuration for double-cartpole, but --plant is cartpole"), "{e}");

    let plan = polebench::plants_study::plan_for(id, &Default::default()).unwrap();
    assert_eq!(plan.config, c, "plants trains the file's settings");
    let defaults = polebench::ppo::plant::defaults(id, polebench::ppo::Family::Discrete).unwrap();
    assert_ne!(plan.config, defaults);
    assert!(plan.settings.contains("configs/double_cartpole_ppo.toml"), "{}", plan.settings);
}
