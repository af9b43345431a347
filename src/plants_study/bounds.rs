//! The ranges of `plants`' settings and the check of its profile axes, one declaration for the
//! command line (`polebench plants`) and the Python module (`profile(policy, plant=…)`), so
//! both refuse the same values with the same words.

use super::{axis_ids, Options};
use polebench_core::Result;
use polebench_measure::profile::Bound;
use polebench_plants::PlantId;

/// PPO seeds per plant.
pub const SEEDS: Bound = Bound { key: "seeds", min: 1, max: 64 };
/// Reset episodes of each controller's nominal return.
pub const EPISODES: Bound = Bound { key: "episodes", min: 1, max: 10_000 };
/// Points per axis of each region-of-attraction grid.
pub const ROA_POINTS: Bound = Bound { key: "roa_points", min: 3, max: 201 };
/// Episodes per test of the profile's noisy axes (the profile's own range).
pub const NOISY_EPISODES: Bound = polebench_measure::profile::bounds::NOISY_EPISODES;

impl Options {
    /// Every bounded setting checked; the first out of range is the error, naming its key and
    /// range.
    pub fn validate(&self) -> Result<()> {
        SEEDS.check(self.seeds)?;
        EPISODES.check(self.episodes)?;
        ROA_POINTS.check(self.roa_points)?;
        NOISY_EPISODES.check(self.noisy_episodes)?;
        Ok(())
    }
}

/// The first axis of `opts.axes` plant `id` does not have, in words
/// (`"'x': pendulum has no such axis (its axes: …)"`), or `None` when it has them all.
pub fn unknown_axis(id: PlantId, opts: &Options) -> Result<Option<String>> {
    let have = axis_ids(id, opts)?;
    let ids: Vec<&str> = have.iter().map(String::as_str).collect();
    Ok(polebench_measure::profile::axes::missing(&opts.axes, &ids, id.name()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_in_range_and_each_end_is_refused_by_name() {
        Options::default().validate().unwrap();
        let at = |o: Options| o.validate().map_err(|e| e.to_string());
        let e = at(Options { episodes: 0, ..Options::default() }).unwrap_err();
        assert!(e.contains("episodes") && e.contains("1..=10000"), "{e}");
        let e = at(Options { roa_points: 202, ..Options::default() }).unwrap_err();
        assert!(e.contains("roa_points") && e.contains("3..=201"), "{e}");
        assert_eq!(EPISODES.check_flag(0).unwrap_err(), "--episodes is 0 (need 1..=10000)");
    }

    #[test]
    fn an_axis_the_plant_lacks_is_named_with_the_plant_and_its_axes() {
        let opts = Options { axes: vec!["delay".into(), "x_dot0".into()], ..Options::default() };
        let e = unknown_axis(PlantId::Pendulum, &opts).unwrap().unwrap();
        assert!(
            e.starts_with("'x_dot0': pendulum has no such axis (its axes: ") && e.contains("delay"),
            "{e}"
        );
        let e = unknown_axis(PlantId::Acrobot, &Options { axes: vec!["x_dot0".into()], ..opts.clone() });
        assert!(e.unwrap().unwrap().contains("acrobot has no such axis"));
        let ok = Options { axes: vec!["delay".into()], ..Options::default() };
        assert_eq!(unknown_axis(PlantId::DoubleCartPole, &ok).unwrap(), None);
    }
}
