//! Draw one frame of a recorded episode into a `tiny-skia` pixmap: track and limits, cart,
//! pole, force arrow, time and force readouts, and the θ trace up to the current step.

use super::episode::Trajectory;
use super::font;
use super::scene::*;
use tiny_skia::{Color, FillRule, LineCap, Paint, PathBuilder, Pixmap, Rect, Stroke, StrokeDash, Transform};

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(rgb[0], rgb[1], rgb[2], 255);
    p.anti_alias = true;
    p
}

fn line(pm: &mut Pixmap, pts: &[(f32, f32)], rgb: [u8; 3], width: f32, dash: bool) {
    let mut pb = PathBuilder::new();
    let Some(&(x0, y0)) = pts.first() else { return };
    pb.move_to(x0, y0);
    for &(x, y) in &pts[1..] {
        pb.line_to(x, y);
    }
    let Some(path) = pb.finish() else { return };
    let stroke = Stroke {
        width,
        line_cap: LineCap::Round,
        dash: if dash { StrokeDash::new(vec![5.0, 4.0], 0.0) } else { None },
        ..Stroke::default()
    };
    pm.stroke_path(&path, &paint(rgb), &stroke, Transform::identity(), None);
}

fn rect(pm: &mut Pixmap, x: f32, y: f32, w: f32, h: f32, rgb: [u8; 3]) {
    if let Some(r) = Rect::from_xywh(x, y, w, h) {
        let mut p = paint(rgb);
        p.anti_alias = false;
        pm.fill_rect(r, &p, Transform::identity(), None);
    }
}

/// Print `text` with the bitmap font, each font pixel `scale`×`scale` screen pixels.
fn text(pm: &mut Pixmap, x: f32, y: f32, scale: f32, s: &str, rgb: [u8; 3]) {
    for (c, r) in font::pixels(s) {
        rect(pm, x + c as f32 * scale, y + r as f32 * scale, scale, scale, rgb);
    }
}

/// Width in pixels of `s` printed at `scale`.
fn text_width(s: &str, scale: f32) -> f32 {
    (s.chars().count() as u32 * font::ADVANCE) as f32 * scale - scale
}

/// Frame `t` (0 ≤ t ≤ steps): the state after `t` steps and the force about to be applied.
pub fn frame(traj: &Trajectory, t: usize) -> Pixmap {
    let p = &traj.params;
    let t = t.min(traj.states.len() - 1);
    let s = traj.states[t];
    // The force acting from this state on; the final state has none, so it keeps the last one.
    let f = traj.forces.get(t).or(traj.forces.last()).copied().unwrap_or(0.0);
    let mut pm = Pixmap::new(WIDTH, HEIGHT).expect("canvas size is non-zero");
    pm.fill(Color::from_rgba8(BACKGROUND[0], BACKGROUND[1], BACKGROUND[2], 255));

    // Track and its limits.
    line(&mut pm, &[(px(-2.8), TRACK_Y), (px(2.8), TRACK_Y)], INK, 2.0, false);
    for side in [-1.0, 1.0] {
        let x = px(side * p.x_threshold);
        line(&mut pm, &[(x, 40.0), (x, TRACK_Y + 8.0)], LIMIT, 2.0, true);
    }
    // Cart, pole, hinge.
    let (hx, hy) = hinge(&s);
    rect(&mut pm, hx - CART_W / 2.0, TRACK_Y - CART_H, CART_W, CART_H, CART);
    line(&mut pm, &[(hx, hy), pole_tip(p, &s)], POLE, 6.0, false);
    rect(&mut pm, hx - 2.0, hy - 2.0, 4.0, 4.0, INK);
    // Force arrow below the track, from under the cart's centre.
    let len = arrow_len(p, f);
    if len.abs() > 1.0 {
        let y = TRACK_Y + 18.0;
        let tip = hx + len;
        line(&mut pm, &[(hx, y), (tip, y)], FORCE, 4.0, false);
        let back = tip - 9.0 * len.signum();
        let mut pb = PathBuilder::new();
        pb.move_to(tip + 2.0 * len.signum(), y);
        pb.line_to(back, y - 6.0);
        pb.line_to(back, y + 6.0);
        pb.close();
        if let Some(path) = pb.finish() {
            pm.fill_path(&path, &paint(FORCE), FillRule::Winding, Transform::identity(), None);
        }
    }
    // Readouts.
    text(&mut pm, 10.0, 10.0, 3.0, &time_label(p, t), INK);
    let fl = force_label(f);
    text(&mut pm, WIDTH as f32 - 10.0 - text_width(&fl, 3.0), 10.0, 3.0, &fl, FORCE);

    // Inset: θ against ±12°.
    let max_steps = (traj.steps()).max(polebench_plants::cartpole::env::MAX_EPISODE_STEPS as usize);
    line(
        &mut pm,
        &[
            (INSET_X0, INSET_Y0),
            (INSET_X1, INSET_Y0),
            (INSET_X1, INSET_Y1),
            (INSET_X0, INSET_Y1),
            (INSET_X0, INSET_Y0),
        ],
        FAINT,
        1.0,
        false,
    );
    let zero = inset_y(p, 0.0);
    line(&mut pm, &[(INSET_X0, zero), (INSET_X1, zero)], FAINT, 1.0, false);
    for side in [-1.0, 1.0] {
        let y = inset_y(p, side * p.theta_threshold);
        line(&mut pm, &[(INSET_X0, y), (INSET_X1, y)], LIMIT, 1.0, true);
    }
    text(&mut pm, 8.0, inset_y(p, p.theta_threshold) - 2.0, 1.0, "+12", LIMIT);
    text(&mut pm, 8.0, inset_y(p, -p.theta_threshold) - 2.0, 1.0, "-12", LIMIT);
    let trace: Vec<(f32, f32)> = traj.states[..=t]
        .iter()
        .enumerate()
        .map(|(i, s)| (inset_x(i, max_steps), inset_y(p, s[2])))
        .collect();
    if trace.len() >= 2 {
        line(&mut pm, &trace, POLE, 1.5, false);
    }
    pm
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::episode::Outcome;
    use polebench_plants::cartpole::Params;

    fn pixel(pm: &Pixmap, x: f32, y: f32) -> [u8; 3] {
        let c = pm.pixel(x as u32, y as u32).unwrap();
        [c.red(), c.green(), c.blue()]
    }

    #[test]
    fn frame_puts_cart_pole_and_limits_where_the_state_says() {
        let p = Params::default();
        let traj = Trajectory {
            controller: "test".into(),
            params: p,
            states: vec![[1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.1, 0.0]],
            forces: vec![-10.0],
            outcome: Outcome::Survived(1),
        };
        let pm = frame(&traj, 0);
        assert_eq!(pixel(&pm, px(1.0) - CART_W / 2.0 + 3.0, TRACK_Y - 5.0), CART);
        assert_eq!(pixel(&pm, px(0.0), TRACK_Y - 5.0), BACKGROUND);
        // Upright pole, 40 px above the hinge.
        assert_eq!(pixel(&pm, px(1.0), TRACK_Y - CART_H - 40.0), POLE);
        // Arrow to the left of the cart for a negative force.
        assert_eq!(pixel(&pm, px(1.0) - 20.0, TRACK_Y + 18.0), FORCE);
        assert_eq!(pixel(&pm, px(1.0) + 20.0, TRACK_Y + 18.0), BACKGROUND);
        // Limit line at +2.4 m (dashed: at least one lit pixel in its column).
        let x = px(p.x_threshold);
        assert!((40..160).any(|y| pixel(&pm, x, y as f32) == LIMIT));
    }
}
