//! Probes of the plant selector: an unknown `--plant` is refused by name with the allowed
//! values, `--plant` where a command measures only the cart-pole is refused, and an unknown
//! `verify` group lists every plant's group.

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
    ]
}
