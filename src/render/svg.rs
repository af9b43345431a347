//! The episode as one animated SVG (SMIL), using the same layout as the GIF frames. Every moving
//! part is a group with a discrete `animateTransform` holding one value per recorded state, so
//! the animation shows exactly the recorded states at the plant's own 0.02 s step. Readouts are
//! "odometers": each character position is a clipped column of the characters it ever shows,
//! slid to the right one. The SVG uses no ids, so several can sit inline in one HTML page.

use super::episode::Trajectory;
use super::scene::*;
use std::fmt::Write;

/// Extra copies of the final state, so the end is held for a second before the loop restarts.
const HOLD_STATES: usize = 50;

fn rgb(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// One value per displayed state (recorded states plus the hold), joined for a `values` list.
fn values<F: Fn(usize) -> String>(n_states: usize, f: F) -> String {
    (0..n_states + HOLD_STATES).map(|i| f(i.min(n_states - 1))).collect::<Vec<_>>().join(";")
}

fn animate(kind: &str, vals: &str, dur: f64) -> String {
    format!(
        r#"<animateTransform attributeName="transform" type="{kind}" calcMode="discrete" dur="{dur:.2}s" repeatCount="indefinite" values="{vals}"/>"#
    )
}

/// A text readout whose characters change over time: `labels[i]` is shown at state `i`.
/// Labels must all have the same number of characters.
fn odometer(out: &mut String, x: f32, y: f32, labels: &[String], colour: [u8; 3], dur: f64) {
    const CW: f32 = 10.0;
    const CH: f32 = 20.0;
    let chars: Vec<Vec<char>> = labels.iter().map(|l| l.chars().collect()).collect();
    let width = chars.iter().map(Vec::len).max().unwrap_or(0);
    for pos in 0..width {
        let at = |i: usize| chars[i].get(pos).copied().unwrap_or(' ');
        let mut alphabet: Vec<char> = (0..chars.len()).map(at).collect();
        alphabet.sort_unstable();
        alphabet.dedup();
        let cx = x + pos as f32 * CW;
        let style =
            format!(r#"font-family="monospace" font-size="16" fill="{}" text-anchor="middle""#, rgb(colour));
        if alphabet.len() == 1 {
            let _ = write!(
                out,
                r#"<text x="{:.1}" y="{:.1}" {style}>{}</text>"#,
                cx + CW / 2.0,
                y + 15.0,
                escape(&alphabet[0].to_string())
            );
            continue;
        }
        let _ =
            write!(out, r#"<svg x="{cx:.1}" y="{y:.1}" width="{CW}" height="{CH}" overflow="hidden"><g>"#);
        let row = |c: char| alphabet.iter().position(|&a| a == c).unwrap_or(0);
        let vals = values(chars.len(), |i| format!("0 {}", -(row(at(i)) as f32) * CH));
        out.push_str(&animate("translate", &vals, dur));
        for (k, c) in alphabet.iter().enumerate() {
            let _ = write!(
                out,
                r#"<text x="{:.1}" y="{:.1}" {style}>{}</text>"#,
                CW / 2.0,
                k as f32 * CH + 15.0,
                escape(&c.to_string())
            );
        }
        out.push_str("</g></svg>");
    }
}

/// The whole animation as an SVG document (also valid inline in HTML).
pub fn animation(traj: &Trajectory) -> String {
    let p = &traj.params;
    let n = traj.states.len();
    let dur = (n + HOLD_STATES) as f64 * p.tau;
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" class="episode" viewBox="0 0 {WIDTH} {HEIGHT}" width="{WIDTH}" height="{HEIGHT}" role="img"><title>{}</title>"#,
        escape(&traj.summary())
    );
    let _ = write!(s, r#"<rect width="{WIDTH}" height="{HEIGHT}" fill="{}"/>"#, rgb(BACKGROUND));
    track(&mut s, traj);
    cart(&mut s, traj, dur);
    // Readouts.
    let times: Vec<String> = (0..n).map(|i| format!("t={:5.2}s", i as f64 * p.tau)).collect();
    odometer(&mut s, 10.0, 8.0, &times, INK, dur);
    let forces: Vec<String> = (0..n).map(|i| format!("F={:+6.1}N", force_at(traj, i))).collect();
    odometer(&mut s, WIDTH as f32 - 10.0 - 10.0 * 9.0, 8.0, &forces, FORCE, dur);
    inset(&mut s, traj, dur);
    s.push_str("</svg>");
    s
}

/// The force applied at state `i` (the last one held after the end).
fn force_at(traj: &Trajectory, i: usize) -> f64 {
    traj.forces.get(i).or(traj.forces.last()).copied().unwrap_or(0.0)
}

/// The track, the track limits and the controller's name.
fn track(s: &mut String, traj: &Trajectory) {
    let p = &traj.params;
    let _ = write!(
        s,
        r#"<line x1="{:.1}" y1="{TRACK_Y}" x2="{:.1}" y2="{TRACK_Y}" stroke="{}" stroke-width="2"/>"#,
        px(-2.8),
        px(2.8),
        rgb(INK)
    );
    for side in [-1.0, 1.0] {
        let x = px(side * p.x_threshold);
        let _ = write!(
            s,
            r#"<line class="limit" x1="{x:.1}" y1="40" x2="{x:.1}" y2="{}" stroke="{}" stroke-width="2" stroke-dasharray="5 4"/>"#,
            TRACK_Y + 8.0,
            rgb(LIMIT)
        );
    }
    let _ = write!(
        s,
        r#"<text x="{}" y="54" font-family="sans-serif" font-size="12" fill="{}" text-anchor="middle">{}</text>"#,
        WIDTH / 2,
        rgb(INK),
        escape(&traj.controller)
    );
}

/// The cart group slides; the pole rotates about the hinge inside it; the arrow scales.
fn cart(s: &mut String, traj: &Trajectory, dur: f64) {
    let (p, n) = (&traj.params, traj.states.len());
    s.push_str(r#"<g class="cart">"#);
    s.push_str(&animate("translate", &values(n, |i| format!("{:.1} 0", px(traj.states[i][0]))), dur));
    let hy = TRACK_Y - CART_H;
    let _ = write!(
        s,
        r#"<rect x="{}" y="{hy}" width="{CART_W}" height="{CART_H}" fill="{}"/>"#,
        -CART_W / 2.0,
        rgb(CART)
    );
    s.push_str(r#"<g class="pole">"#);
    s.push_str(&animate(
        "rotate",
        &values(n, |i| format!("{:.2} 0 {hy}", traj.states[i][2].to_degrees())),
        dur,
    ));
    let _ = write!(
        s,
        r#"<line x1="0" y1="{hy}" x2="0" y2="{:.1}" stroke="{}" stroke-width="6" stroke-linecap="round"/></g>"#,
        hy - pole_len(p),
        rgb(POLE)
    );
    let _ = write!(s, r#"<rect x="-2" y="{}" width="4" height="4" fill="{}"/>"#, hy - 2.0, rgb(INK));
    let _ = write!(s, r#"<g transform="translate(0 {})"><g class="force">"#, TRACK_Y + 18.0);
    s.push_str(&animate(
        "scale",
        &values(n, |i| format!("{:.3} 1", arrow_len(p, force_at(traj, i)) / ARROW_MAX)),
        dur,
    ));
    let _ = write!(
        s,
        r#"<line x1="0" y1="0" x2="{}" y2="0" stroke="{c}" stroke-width="4"/><polygon points="{},0 {},-6 {},6" fill="{c}"/></g></g></g>"#,
        ARROW_MAX - 8.0,
        ARROW_MAX + 2.0,
        ARROW_MAX - 9.0,
        ARROW_MAX - 9.0,
        c = rgb(FORCE)
    );
}

/// The inset: the whole θ trace against ±12°, with a cursor at the current step.
fn inset(s: &mut String, traj: &Trajectory, dur: f64) {
    let (p, n) = (&traj.params, traj.states.len());
    let max_steps = (n - 1).max(polebench_plants::cartpole::env::MAX_EPISODE_STEPS as usize);
    let _ = write!(
        s,
        r#"<g class="inset"><rect x="{INSET_X0}" y="{INSET_Y0}" width="{}" height="{}" fill="none" stroke="{f}"/><line x1="{INSET_X0}" y1="{z:.1}" x2="{INSET_X1}" y2="{z:.1}" stroke="{f}"/>"#,
        INSET_X1 - INSET_X0,
        INSET_Y1 - INSET_Y0,
        z = inset_y(p, 0.0),
        f = rgb(FAINT)
    );
    for (side, label) in [(1.0, "+12°"), (-1.0, "−12°")] {
        let y = inset_y(p, side * p.theta_threshold);
        let _ = write!(
            s,
            r#"<line class="limit" x1="{INSET_X0}" y1="{y:.1}" x2="{INSET_X1}" y2="{y:.1}" stroke="{c}" stroke-dasharray="5 4"/><text x="{}" y="{:.1}" font-family="sans-serif" font-size="12" fill="{c}" text-anchor="end">{label}</text>"#,
            INSET_X0 - 3.0,
            y + 4.0,
            c = rgb(LIMIT)
        );
    }
    let pts: Vec<String> = traj
        .states
        .iter()
        .enumerate()
        .map(|(i, st)| format!("{:.1},{:.1}", inset_x(i, max_steps), inset_y(p, st[2])))
        .collect();
    let _ = write!(
        s,
        r#"<polyline class="theta" points="{}" fill="none" stroke="{}" stroke-width="1.5"/>"#,
        pts.join(" "),
        rgb(POLE)
    );
    s.push_str(r#"<g class="cursor">"#);
    s.push_str(&animate("translate", &values(n, |i| format!("{:.1} 0", inset_x(i, max_steps))), dur));
    let _ =
        write!(s, r#"<line x1="0" y1="{INSET_Y0}" x2="0" y2="{INSET_Y1}" stroke="{}"/></g></g>"#, rgb(INK));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::episode::Outcome;

    #[test]
    fn svg_animates_every_moving_part_with_one_value_per_state() {
        let p = polebench_plants::cartpole::Params::default();
        let states: Vec<_> = (0..=20).map(|i| [0.05 * i as f64, 0.0, 0.01 * i as f64, 0.0]).collect();
        let traj = Trajectory {
            controller: "a <b>".into(),
            params: p,
            forces: (0..20).map(|i| if i % 2 == 0 { 10.0 } else { -10.0 }).collect(),
            states,
            outcome: Outcome::Survived(20),
        };
        let svg = animation(&traj);
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>"));
        assert!(svg.contains("a &lt;b&gt;"));
        assert!(!svg.contains(" id="));
        for class in ["cart", "pole", "force", "inset", "theta", "cursor"] {
            assert!(svg.contains(&format!("class=\"{class}\"")), "{class}");
        }
        // Every animation has 21 states + the hold.
        for chunk in svg.split("values=\"").skip(1) {
            let vals = &chunk[..chunk.find('"').unwrap()];
            assert_eq!(vals.split(';').count(), 21 + HOLD_STATES);
        }
        // The pole's final angle is in the rotate list, in degrees.
        assert!(svg.contains(&format!("{:.2} 0 {}", 0.2f64.to_degrees(), TRACK_Y - CART_H)));
        // Balanced tags (crudely): as many <g as </g>.
        assert_eq!(svg.matches("<g").count(), svg.matches("</g>").count());
    }
}
