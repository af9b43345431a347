//! Measurement of any controller on the plant: episodes from exact states, bisection and grids
//! ([`basin`]), the region of attraction ([`roa`]), the robustness profile ([`profile`]), the
//! LQR baseline ([`baseline`]) and the physical limit with its certificates ([`limit`]).

pub mod baseline;
pub mod basin;
pub mod limit;
pub mod profile;
pub mod roa;
