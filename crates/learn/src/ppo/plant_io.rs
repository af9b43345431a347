//! What the networks of a policy for each named plant ([`PlantId`]) read and drive: the width
//! and meaning of the observation, and the actuator range a Gaussian head scales to. A
//! configuration names its plant (`Config::plant`, serialised by [`serde_name`]), so a
//! checkpoint or run file says which plant it was trained on.

use polebench_plants::acrobot::Acrobot;
use polebench_plants::double_cartpole::DoubleCartPole;
use polebench_plants::pendulum::Pendulum;
use polebench_plants::{Plant, PlantId, StateVector};

/// The cart-pole's observation spec, as every checkpoint before plants were named holds it.
const CARTPOLE_OBS: &str = "f32[4] = [x, x_dot, theta, theta_dot] (state cast to f32, no normalisation)";

/// The width of the observation a policy for `plant` reads ([`Plant::observation_dim`]).
pub fn obs_dim(plant: PlantId) -> usize {
    match plant {
        PlantId::CartPole => <polebench_plants::cartpole::State as StateVector>::DIM,
        PlantId::Pendulum => Pendulum::default().observation_dim(),
        PlantId::Acrobot => Acrobot::default().observation_dim(),
        PlantId::DoubleCartPole => DoubleCartPole::default().observation_dim(),
    }
}

/// The observation in words, as a checkpoint records it.
pub fn obs_spec(plant: PlantId) -> &'static str {
    match plant {
        PlantId::CartPole => CARTPOLE_OBS,
        PlantId::Pendulum => "f32[3] = [cos theta, sin theta, theta_dot] (Pendulum-v1's observation)",
        PlantId::Acrobot => {
            "f32[6] = [cos t1, sin t1, cos t2, sin t2, t1_dot, t2_dot] (Acrobot-v1's observation)"
        }
        PlantId::DoubleCartPole => {
            "f32[6] = [x, x_dot, theta1, theta1_dot, theta2, theta2_dot] (state cast to f32, no normalisation)"
        }
    }
}

/// The largest input a Gaussian head for `plant` applies (its draw acts as this times
/// clip(u, −1, 1) or tanh u): the plant's actuator limit, so the head spans exactly the range
/// the plant accepts.
pub fn force_scale(plant: PlantId) -> f64 {
    match plant {
        PlantId::CartPole => polebench_plants::cartpole::Params::default().force_mag,
        PlantId::Pendulum => Pendulum::default().params().max_torque,
        PlantId::Acrobot => polebench_plants::acrobot::Params::default().torque,
        PlantId::DoubleCartPole => polebench_plants::double_cartpole::Params::default().force_mag,
    }
}

/// `Config::plant`'s serialised form: the plant's command-line name (`"double-cartpole"`).
pub mod serde_name {
    use polebench_plants::PlantId;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(p: &PlantId, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(p.name())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<PlantId, D::Error> {
        let name = String::deserialize(d)?;
        name.parse().map_err(serde::de::Error::custom)
    }

    /// The cart-pole is left out of the serialised form, so configurations (and the checkpoints
    /// and run files holding them) written before plants were named read as the cart-pole's and
    /// a cart-pole run's files stay byte for byte what they were.
    pub fn is_cartpole(p: &PlantId) -> bool {
        *p == PlantId::CartPole
    }
}
