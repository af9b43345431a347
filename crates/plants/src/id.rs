//! The plants by name: what `--plant` and Python's `plant=` accept, and each plant's gymnasium
//! counterpart where it has one.

use polebench_core::{Error, Result};
use std::fmt;
use std::str::FromStr;

/// One of the plants polebench measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PlantId {
    CartPole,
    Pendulum,
    Acrobot,
    DoubleCartPole,
}

impl PlantId {
    /// Every plant, in table order.
    pub const ALL: [PlantId; 4] =
        [PlantId::CartPole, PlantId::Pendulum, PlantId::Acrobot, PlantId::DoubleCartPole];

    /// The name a command line or a Python call gives (`double-cartpole`).
    pub fn name(self) -> &'static str {
        match self {
            PlantId::CartPole => "cartpole",
            PlantId::Pendulum => "pendulum",
            PlantId::Acrobot => "acrobot",
            PlantId::DoubleCartPole => "double-cartpole",
        }
    }

    /// Every name, in [`PlantId::ALL`]'s order.
    pub fn names() -> [&'static str; 4] {
        PlantId::ALL.map(PlantId::name)
    }

    /// The gymnasium environment this plant reproduces bit for bit, if there is one.
    pub fn gymnasium_id(self) -> Option<&'static str> {
        match self {
            PlantId::CartPole => Some("CartPole-v1"),
            PlantId::Pendulum => Some("Pendulum-v1"),
            PlantId::Acrobot => Some("Acrobot-v1"),
            PlantId::DoubleCartPole => None,
        }
    }

    /// The id polebench's Python module registers with gymnasium.
    pub fn registered_id(self) -> &'static str {
        match self {
            PlantId::CartPole => "polebench/CartPole-v1",
            PlantId::Pendulum => "polebench/Pendulum-v1",
            PlantId::Acrobot => "polebench/Acrobot-v1",
            PlantId::DoubleCartPole => "polebench/DoubleCartPole-v0",
        }
    }
}

impl fmt::Display for PlantId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PlantId {
    type Err = Error;

    /// A plant by its name; anything else is refused naming the allowed values.
    fn from_str(s: &str) -> Result<Self> {
        PlantId::ALL.into_iter().find(|p| p.name() == s).ok_or_else(|| {
            let shown: String = s.chars().take(40).collect();
            Error::invalid("plant", format!("'{shown}' (expected one of {})", PlantId::names().join(", ")))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::PlantId;

    #[test]
    fn every_name_reads_back_and_others_are_refused_with_the_list() {
        for p in PlantId::ALL {
            assert_eq!(p.name().parse::<PlantId>().unwrap(), p);
        }
        let e = "pendulum-v1".parse::<PlantId>().unwrap_err().to_string();
        assert!(
            e.contains("'pendulum-v1'") && e.contains("cartpole, pendulum, acrobot, double-cartpole"),
            "{e}"
        );
    }
}
