//! A partial `polebench limit` (one axis, or the grid alone) merged into the `limit.json` already
//! there: every part it did not recompute is kept, with the settings it was computed with, so a
//! single-axis run never throws away the other brackets, the region-of-attraction grid or the
//! witnesses they name.
//!
//! Each part depends on some of the options only: θ̇₀ and θ₀ on the axis budgets, ẋ₀ on those,
//! its own deeper search and the track bound, the grid on its own options and the track bound.
//! A kept part's own knobs (the grid's, ẋ₀'s search) are carried into the merged options; a kept
//! part that depends on a shared setting the new run changed cannot be described by one set of
//! options, and the merge refuses it.

use super::refute::RefuteOptions;
use super::{parse_axis, AxisOptions, LimitOptions, LimitReport, RoaLimitOptions, TrackOptions};
use polebench_core::{Error, Result};

/// The parts of a limit report, in the order the report lists them.
const PARTS: [&str; 4] = ["theta_dot", "x_dot", "theta", "roa"];

/// The settings one part was computed with.
#[derive(Debug, PartialEq)]
enum Settings {
    /// θ̇₀ and θ₀: the axis budgets (ẋ₀'s own search left out).
    Axis(AxisOptions),
    XDot(AxisOptions, RefuteOptions, TrackOptions),
    Roa(RoaLimitOptions, TrackOptions),
}

fn settings_of(o: &LimitOptions, part: &str) -> Settings {
    let x_dot = o.axis.x_dot_refute.unwrap_or(o.axis.refute);
    let axis = AxisOptions { x_dot_refute: None, ..o.axis.clone() };
    match part {
        "roa" => Settings::Roa(o.roa_grid.clone(), o.track.clone()),
        "x_dot" => Settings::XDot(axis, x_dot, o.track.clone()),
        _ => Settings::Axis(axis),
    }
}

/// The parts a run with options `o` computes.
fn parts_of(o: &LimitOptions) -> Vec<&'static str> {
    PARTS
        .iter()
        .copied()
        .filter(|p| if *p == "roa" { o.roa } else { o.axes.iter().any(|a| a == p) })
        .collect()
}

/// The options a run with `fresh` merged into `old` is described by, and the parts kept from
/// `old`; refused (as invalid input) when a kept part was computed with settings the merged
/// options cannot state. Checked before the run, so a refusal costs nothing.
pub fn merged_options(old: &LimitReport, fresh: &LimitOptions) -> Result<(LimitOptions, Vec<&'static str>)> {
    let new_parts = parts_of(fresh);
    let kept: Vec<&str> = parts_of(&old.options).into_iter().filter(|p| !new_parts.contains(p)).collect();
    let mut o = fresh.clone();
    if kept.contains(&"roa") {
        o.roa_grid = old.options.roa_grid.clone();
        o.roa = true;
    }
    if kept.contains(&"x_dot") {
        o.axis.x_dot_refute = Some(old.options.axis.x_dot_refute.unwrap_or(old.options.axis.refute));
    }
    for part in &new_parts {
        debug_assert_eq!(
            settings_of(&o, part),
            settings_of(fresh, part),
            "{part}: only kept parts' own knobs move"
        );
    }
    for part in &kept {
        if settings_of(&o, part) != settings_of(&old.options, part) {
            return Err(Error::invalid(
                "limit settings",
                format!(
                    "limit.json's {part} was computed with other settings than this run's ({:?}); \
                     run the full `polebench limit` to recompute every part",
                    settings_of(&old.options, part)
                ),
            ));
        }
    }
    let all = parts_of(&o);
    o.axes = PARTS
        .iter()
        .filter(|p| **p != "roa" && (all.contains(p) || kept.contains(p)))
        .map(|p| p.to_string())
        .collect();
    Ok((o, kept))
}

/// `new` with every part of `old` it did not compute, and the parts kept.
pub fn merge(old: &LimitReport, mut new: LimitReport) -> Result<(LimitReport, Vec<&'static str>)> {
    let (o, kept) = merged_options(old, &new.options)?;
    if kept.is_empty() {
        return Ok((new, kept));
    }
    let mut axes = Vec::new();
    for part in PARTS.iter().filter(|p| **p != "roa") {
        let from = if kept.contains(part) { old } else { &new };
        axes.extend(from.axes.iter().filter(|a| a.axis == *part).cloned());
    }
    new.axes = axes;
    if kept.contains(&"roa") {
        new.roa = old.roa.clone();
    }
    if new.track.is_none() && (kept.contains(&"roa") || kept.contains(&"x_dot")) {
        new.track = old.track.clone();
    }
    if new.mpc_cost.is_none() {
        new.mpc_cost = old.mpc_cost.clone();
    }
    new.options = o;
    Ok((new, kept))
}

/// The witness files the kept axes of `r` name that are not in the run directory `runs`.
pub fn missing_witnesses(r: &LimitReport, runs: &std::path::Path) -> Vec<String> {
    r.axes
        .iter()
        .filter(|a| parse_axis(&a.axis).is_some())
        .map(|a| a.witness.file.clone())
        .filter(|f| !runs.join(f).is_file())
        .collect()
}
