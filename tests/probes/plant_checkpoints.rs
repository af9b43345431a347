//! Probes of checkpoints and configurations of one plant given where another is needed: every
//! command that loads a checkpoint for the cart-pole (`export`, `act`, `render`, `compare` with
//! `--policy` or a run directory) refuses one trained on another plant, naming both, and `train`
//! refuses a configuration file for another plant than `--plant`, and a family the plant has no
//! actions for, or one that sets the cart-pole's own starts or integrator.

use super::{probe, write, Probe};
use polebench::plants::PlantId;
use polebench::ppo::{checkpoint_bytes, plant, Policy};
use std::path::Path;

/// An untrained policy's checkpoint for `plant`, in its default family, at `d/name`.
fn checkpoint(d: &Path, name: &str, plant_id: PlantId) {
    let cfg = plant::defaults(plant_id, plant::default_family(plant_id)).unwrap();
    write(d, name, &checkpoint_bytes(&Policy::init(&cfg, 0)).unwrap());
}

fn pendulum(d: &Path) {
    checkpoint(d, "pendulum.safetensors", PlantId::Pendulum);
}

fn acrobot(d: &Path) {
    checkpoint(d, "acrobot.safetensors", PlantId::Acrobot);
    write(d, "states.json", b"[[0.0, 0.0, 0.05, 0.0]]");
}

/// A double cart-pole checkpoint where a study's baseline seed 0 lies.
fn double_cartpole_run(d: &Path) {
    checkpoint(d, "study/discrete/baseline/seed0.safetensors", PlantId::DoubleCartPole);
}

fn semi_implicit(d: &Path) {
    write(d, "c.toml", b"integrator = \"semi-implicit\"\n");
}

fn cartpole_starts(d: &Path) {
    write(d, "c.toml", b"[init.uniform]\nlow = [-0.1, -0.1, -0.1, -0.1]\nhigh = [0.1, 0.1, 0.1, 0.1]\n");
}

fn acrobot_config(d: &Path) {
    write(d, "acrobot.toml", b"plant = \"acrobot\"\nbudget = 2048\n");
}

pub fn probes() -> Vec<Probe> {
    const ON_CARTPOLE: &str = "but this runs on cartpole";
    vec![
        probe(
            "export --ckpt {d}/pendulum.safetensors --out {d}/p.onnx",
            1,
            "pendulum.safetensors: a checkpoint trained on pendulum, but this runs on cartpole",
            pendulum,
        ),
        probe(
            "act --policy {d}/acrobot.safetensors --states {d}/states.json",
            1,
            "trained on acrobot",
            acrobot,
        ),
        probe(
            "render --controller ppo --ckpt {d}/pendulum.safetensors --out {d}/r.svg",
            1,
            ON_CARTPOLE,
            pendulum,
        ),
        probe("compare --runs {d} --policy {d}/acrobot.safetensors", 1, ON_CARTPOLE, acrobot),
        probe(
            "compare --runs {d} --seeds 0",
            1,
            "trained on double-cartpole, but this runs on cartpole",
            double_cartpole_run,
        ),
        probe(
            "train --plant pendulum --config {d}/acrobot.toml --out {d}/t",
            2,
            "acrobot.toml is a configuration for acrobot, but --plant is pendulum",
            acrobot_config,
        ),
        probe(
            "train --config {d}/acrobot.toml --out {d}/t",
            2,
            "a configuration for acrobot, but --plant is cartpole",
            acrobot_config,
        ),
        probe(
            "train --plant pendulum --family discrete --out {d}/t",
            2,
            "discrete is not a family pendulum has actions for",
            super::none,
        ),
        probe(
            "train --plant acrobot --family continuous --out {d}/t",
            2,
            "continuous is not a family acrobot has actions for",
            super::none,
        ),
        // The cart-pole's own settings are refused on another plant rather than ignored.
        probe(
            "train --plant pendulum --config {d}/c.toml --budget 4096 --ignore-load --out {d}/t",
            2,
            "integrator, engine or robust sections, which Pendulum-v1",
            semi_implicit,
        ),
        probe(
            "train --plant acrobot --config {d}/c.toml --budget 4096 --ignore-load --out {d}/t",
            2,
            "integrator, engine or robust sections, which Acrobot-v1",
            cartpole_starts,
        ),
    ]
}
