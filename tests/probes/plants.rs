//! Probes of the plant selector: an unknown `--plant` is refused by name with the allowed
//! values, `--plant` where a command measures only the cart-pole is refused, and an unknown
//! `verify` group lists every plant's group; `plants` refuses, before any training, a profile
//! axis the plant does not have (naming the plant and its axes) and the cart-pole.

use super::{none, probe, Probe};

pub fn probes() -> Vec<Probe> {
    const ALLOWED: &str = "[possible values: cartpole, pendulum, acrobot, double-cartpole]";
    vec![
        probe("bench env --plant foo --seconds 0.01", 2, ALLOWED, none),
        probe("bench env --plant Pendulum-v1 --seconds 0.01", 2, ALLOWED, none),
        probe("bench ppo --plant acrobot", 2, "--plant acrobot applies to `bench env` only", none),
        probe(
            "bench onnx --plant double-cartpole",
            2,
            "--plant double-cartpole applies to `bench env` only",
            none,
        ),
        probe("verify pendulum-v1", 2, "pendulum, acrobot, double-cartpole", none),
        probe("verify cart-pole", 2, "pendulum, acrobot, double-cartpole", none),
        probe("plants --plant Pendulum-v1 --runs {d}/r", 2, ALLOWED, none),
        probe(
            "plants --plant pendulum --axis x_dot0 --runs {d}/r",
            2,
            "--axis 'x_dot0': pendulum has no such axis (its axes: theta_dot0, theta0,",
            none,
        ),
        probe(
            "plants --plant acrobot --axis masscart_up --runs {d}/r",
            2,
            "--axis 'masscart_up': acrobot has no such axis (its axes: theta0, theta20,",
            none,
        ),
        probe(
            "plants --plant double-cartpole --axis theta_dot0 --axis bogus --runs {d}/r",
            2,
            "--axis 'bogus': double-cartpole has no such axis",
            none,
        ),
        probe("plants --plant cartpole --runs {d}/r", 2, "the cart-pole is measured by `compare`", none),
    ]
}
