//! How a row of raw network outputs becomes a plant action: argmax over two scores (logits or
//! Q-values), or a continuous command mapped to a force of at most `force_mag` newtons.

use crate::ppo::{HeadConfig, Policy};
use polebench_plants::cartpole::Params;
use polebench_plants::Action;

/// How a continuous command `a` is brought into [−1, 1] before scaling to newtons.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Squash {
    /// `clip(a, −1, 1)`: a raw action, or the mean of polebench's clipped Gaussian head.
    Clip,
    /// `tanh(a)`: the pre-squash mean of a tanh-squashed Gaussian.
    Tanh,
}

/// The rule from one output row to an action.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Readout {
    /// Two action logits; the action is the argmax.
    Logits,
    /// Two Q-values (DQN); the action is the argmax.
    QValues,
    /// One continuous command; force = `force_mag` · squash(a).
    Action(Squash),
}

impl Readout {
    /// Outputs per state this rule reads.
    pub fn width(self) -> usize {
        match self {
            Readout::Logits | Readout::QValues => 2,
            Readout::Action(_) => 1,
        }
    }

    /// The name used in ONNX metadata (`polebench.output`) and JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Readout::Logits => "logits",
            Readout::QValues => "q_values",
            Readout::Action(Squash::Clip) => "action",
            Readout::Action(Squash::Tanh) => "tanh_mean",
        }
    }

    /// The rule in words, for `describe()` and command output.
    pub fn describe(self) -> String {
        let f = Params::default().force_mag;
        match self {
            Readout::Logits => {
                "output [batch, 2] action logits; action = argmax (a tie goes to action 0)".into()
            }
            Readout::QValues => "output [batch, 2] Q-values; action = argmax (a tie goes to action 0)".into(),
            Readout::Action(Squash::Clip) => {
                format!("output [batch, 1] continuous action a; force = {f}·clip(a, −1, 1) N")
            }
            Readout::Action(Squash::Tanh) => {
                format!("output [batch, 1] tanh-squashed Gaussian mean a; force = {f}·tanh(a) N")
            }
        }
    }

    /// The action for one finite output row. Argmax keeps the first maximum (a tie goes to the
    /// lower index), as polebench's categorical head does; the force is computed in f64.
    pub fn action(self, row: &[f32]) -> Action {
        match self {
            Readout::Logits | Readout::QValues => Action::Discrete(u8::from(row[1] > row[0])),
            Readout::Action(squash) => {
                let a = row[0] as f64;
                let unit = match squash {
                    Squash::Clip => a.clamp(-1.0, 1.0),
                    Squash::Tanh => a.tanh(),
                };
                Action::Force(Params::default().force_mag * unit)
            }
        }
    }

    /// What a single-state call acts when the network failed on that state (recorded and
    /// reported by [`super::PolicyFile::check`]; never a result anyone should read).
    pub fn fallback(self) -> Action {
        match self {
            Readout::Logits | Readout::QValues => Action::Discrete(0),
            Readout::Action(_) => Action::Force(0.0),
        }
    }

    /// The rule a polebench checkpoint's head implies, or why the plant cannot run it (the
    /// plant takes two discrete actions or one force of `force_mag` newtons at most).
    pub fn of_checkpoint(p: &Policy) -> Result<Readout, String> {
        match &p.config.head {
            HeadConfig::Categorical { n: 2 } => Ok(Readout::Logits),
            HeadConfig::Gaussian { dim: 1, tanh_squash, .. } => {
                Ok(Readout::Action(if *tanh_squash { Squash::Tanh } else { Squash::Clip }))
            }
            _ => Err(format!(
                "head {} does not drive the cart-pole (expected categorical(2) or a 1-D Gaussian)",
                p.head.spec()
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn argmax_ties_go_to_action_zero_and_forces_saturate() {
        assert_eq!(Readout::Logits.action(&[0.5, 0.5]), Action::Discrete(0));
        assert_eq!(Readout::QValues.action(&[0.5, 0.5000001]), Action::Discrete(1));
        assert_eq!(Readout::Logits.action(&[1.0, -1.0]), Action::Discrete(0));
        assert_eq!(Readout::Action(Squash::Clip).action(&[3.0]), Action::Force(10.0));
        assert_eq!(Readout::Action(Squash::Clip).action(&[-0.25]), Action::Force(-2.5));
        assert_eq!(Readout::Action(Squash::Tanh).action(&[0.5]), Action::Force(10.0 * 0.5f64.tanh()));
    }

    #[test]
    fn checkpoint_heads_map_to_the_readout_their_controller_uses() {
        use crate::ppo::Config;
        use polebench_control::Controller;
        for (head, want) in [
            (HeadConfig::Categorical { n: 2 }, Readout::Logits),
            (
                HeadConfig::Gaussian { dim: 1, init_log_std: 0.0, tanh_squash: false },
                Readout::Action(Squash::Clip),
            ),
            (
                HeadConfig::Gaussian { dim: 1, init_log_std: 0.0, tanh_squash: true },
                Readout::Action(Squash::Tanh),
            ),
        ] {
            let mut p = Policy::init(&Config { head, ..Config::default() }, 4);
            // Outputs of order one, so clipping and argmax both matter.
            for (i, v) in p.actor.params_mut().iter_mut().enumerate() {
                *v += (i as f32 * 0.61).sin() * 0.3;
            }
            let r = Readout::of_checkpoint(&p).unwrap();
            assert_eq!(r, want);
            let mut out = [0.0f32; 2];
            for k in 0..200 {
                let s = [
                    (k as f64 * 0.37).sin() * 2.0,
                    (k as f64).cos(),
                    (k as f64 * 0.11).sin() * 0.2,
                    (k as f64 * 0.7).cos() * 3.0,
                ];
                let obs = s.map(|v| v as f32);
                p.actor.forward_one(&obs, &mut out);
                assert_eq!(r.action(&out[..r.width()]), p.act(&s), "state {s:?}");
            }
        }
    }
}
