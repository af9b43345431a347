//! The one palette every figure and animation draws with: Okabe & Ito's eight colours, chosen
//! to stay distinguishable under the common colour-vision deficiencies, plus the neutrals for
//! ink, grid and "failed" cells. Series take [`SERIES`] in order; a reference value (LQR's, a
//! budget) is drawn in [`REFERENCE`] and dashed, so it is never mistaken for a series.

/// An RGB colour.
pub type Rgb = [u8; 3];

pub const BLACK: Rgb = [0, 0, 0];
pub const ORANGE: Rgb = [230, 159, 0];
pub const SKY_BLUE: Rgb = [86, 180, 233];
pub const BLUISH_GREEN: Rgb = [0, 158, 115];
pub const YELLOW: Rgb = [240, 228, 66];
pub const BLUE: Rgb = [0, 114, 178];
pub const VERMILLION: Rgb = [213, 94, 0];
pub const REDDISH_PURPLE: Rgb = [204, 121, 167];

/// Series colours in order (yellow last: it is the faintest on white).
pub const SERIES: [Rgb; 8] =
    [BLUE, VERMILLION, BLUISH_GREEN, REDDISH_PURPLE, ORANGE, SKY_BLUE, BLACK, YELLOW];

/// The colour of series `i`.
pub fn series(i: usize) -> Rgb {
    SERIES[i % SERIES.len()]
}

/// Reference lines and limits (LQR's value, the budget, the termination angle).
pub const REFERENCE: Rgb = BLACK;
/// Text and axes.
pub const INK: Rgb = [40, 40, 40];
/// Grid lines and other structure that must not compete with data.
pub const FAINT: Rgb = [190, 190, 190];
/// A survived cell of a region-of-attraction map, and a failed one.
pub const SURVIVE: Rgb = BLUISH_GREEN;
pub const FAIL: Rgb = [230, 230, 230];
pub const BACKGROUND: Rgb = [255, 255, 255];

/// Every colour a figure may draw with (the tests check drawings against it).
pub fn all() -> Vec<Rgb> {
    let mut v = SERIES.to_vec();
    v.extend([INK, FAINT, FAIL, BACKGROUND]);
    v
}

/// `#rrggbb`.
pub fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Minimum text size, px, of any label, legend or readout at 100 % zoom.
pub const MIN_TEXT_PX: u32 = 12;
