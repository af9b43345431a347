//! The picture's layout, in pixels, shared by the raster and vector paths so that a GIF frame
//! and the SVG animation show the same thing in the same place. World metres map to pixels
//! with one scale on both axes, so the pole's 1 m (2l) and the track's ±2.4 m keep their real
//! proportions.

use polebench_doc::palette;
use polebench_plants::cartpole::{Params, State};

/// Canvas size.
pub const WIDTH: u32 = 480;
pub const HEIGHT: u32 = 280;

/// Pixels per metre, chosen so ±2.8 m fits the width with a margin.
pub const SCALE: f32 = 80.0;
/// Screen y of the track (the cart's wheels sit on it).
pub const TRACK_Y: f32 = 160.0;
pub const CART_W: f32 = 40.0;
pub const CART_H: f32 = 20.0;
/// Longest force arrow (for |F| = force_mag), px.
pub const ARROW_MAX: f32 = 44.0;

/// The inset trace of θ: a strip along the bottom.
pub const INSET_X0: f32 = 40.0;
pub const INSET_X1: f32 = 460.0;
pub const INSET_Y0: f32 = 196.0;
pub const INSET_Y1: f32 = 268.0;
/// The inset's vertical range is ±1.5 × the θ limit, so a fall is visibly past the limit lines.
pub const INSET_RANGE: f64 = 1.5;

/// Colours, RGB: the report's one palette ([`polebench_doc::palette`]).
pub const BACKGROUND: [u8; 3] = palette::BACKGROUND;
pub const INK: [u8; 3] = palette::INK;
pub const LIMIT: [u8; 3] = palette::VERMILLION;
pub const CART: [u8; 3] = palette::BLUE;
pub const POLE: [u8; 3] = palette::ORANGE;
pub const FORCE: [u8; 3] = palette::BLUISH_GREEN;
pub const FAINT: [u8; 3] = palette::FAINT;

/// Screen x of track position `x` metres.
#[inline]
pub fn px(x: f64) -> f32 {
    WIDTH as f32 / 2.0 + SCALE * x as f32
}

/// The pole's hinge: top centre of the cart.
#[inline]
pub fn hinge(s: &State) -> (f32, f32) {
    (px(s[0]), TRACK_Y - CART_H)
}

/// The pole's tip. θ is from upright and positive toward +x (screen right).
#[inline]
pub fn pole_tip(p: &Params, s: &State) -> (f32, f32) {
    let (hx, hy) = hinge(s);
    let len = SCALE * (2.0 * p.length) as f32;
    (hx + len * s[2].sin() as f32, hy - len * s[2].cos() as f32)
}

/// Pole length in pixels.
#[inline]
pub fn pole_len(p: &Params) -> f32 {
    SCALE * (2.0 * p.length) as f32
}

/// Signed arrow length for force `f`: positive points toward +x.
#[inline]
pub fn arrow_len(p: &Params, f: f64) -> f32 {
    (ARROW_MAX as f64 * (f / p.force_mag).clamp(-1.5, 1.5)) as f32
}

/// Screen y at which the force arrow is drawn (mid-cart).
pub const ARROW_Y: f32 = TRACK_Y - CART_H / 2.0;

/// Inset x for step `t` of an episode capped at `max_steps`.
#[inline]
pub fn inset_x(t: usize, max_steps: usize) -> f32 {
    INSET_X0 + (INSET_X1 - INSET_X0) * t as f32 / max_steps.max(1) as f32
}

/// Inset y for angle `theta`, clamped to the strip.
#[inline]
pub fn inset_y(p: &Params, theta: f64) -> f32 {
    let r = (theta / (INSET_RANGE * p.theta_threshold)).clamp(-1.0, 1.0) as f32;
    let mid = (INSET_Y0 + INSET_Y1) / 2.0;
    mid - r * (INSET_Y1 - INSET_Y0) / 2.0
}

/// Text for the time counter at step `t`.
pub fn time_label(p: &Params, t: usize) -> String {
    format!("t={:.2}s", t as f64 * p.tau)
}

/// Text for the force readout.
pub fn force_label(f: f64) -> String {
    format!("F={f:+.1}N")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_matches_the_plant_conventions() {
        let p = Params::default();
        // Limits are inside the canvas.
        assert!(px(-p.x_threshold) > 0.0 && px(p.x_threshold) < WIDTH as f32);
        // Upright pole: tip straight above the hinge, 1 m = SCALE px long.
        let (hx, hy) = hinge(&[0.0; 4]);
        let (tx, ty) = pole_tip(&p, &[0.0; 4]);
        assert_eq!(tx, hx);
        assert!((hy - ty - SCALE).abs() < 1e-4);
        // Positive θ leans right.
        assert!(pole_tip(&p, &[0.0, 0.0, 0.2, 0.0]).0 > hx);
        // The limit lines of the inset are inside its strip; positive θ is drawn upward.
        assert!(inset_y(&p, p.theta_threshold) > INSET_Y0);
        assert!(inset_y(&p, p.theta_threshold) < inset_y(&p, 0.0));
        assert_eq!(arrow_len(&p, -10.0), -ARROW_MAX);
    }
}
