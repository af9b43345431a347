//! Encode a recorded episode as an animated GIF. Palette: fixed, 32 entries — the scene's seven
//! colours and three blends of each toward white (what anti-aliased edges produce), mapped by
//! nearest colour without dithering, so flat areas stay flat and LZW compresses them well.
//! Frames after the first carry only the rectangle that changed (kept, not disposed), and
//! inside it every pixel that did not change is the transparent index, so the long unchanged
//! runs between the cart, the readouts and the trace compress to almost nothing.

use super::episode::Trajectory;
use super::raster;
use super::scene::{self, HEIGHT, WIDTH};
use polebench_core::{Error, Result};
use std::collections::HashMap;

/// Render every `STRIDE`-th step: 2 steps of 0.02 s = one 4 cs GIF frame, so it plays in real time.
pub const STRIDE: usize = 2;
/// How long the final frame is held, in centiseconds.
const HOLD_CS: u16 = 150;

/// Palette index reserved for "unchanged since the previous frame".
pub const TRANSPARENT: u8 = 31;

/// The fixed palette, RGB (entry [`TRANSPARENT`] is never drawn with).
pub fn palette() -> Vec<[u8; 3]> {
    let base = [scene::INK, scene::LIMIT, scene::CART, scene::POLE, scene::FORCE, scene::FAINT];
    let mut pal = vec![scene::BACKGROUND];
    for c in base {
        pal.push(c);
        for w in [0.25f32, 0.5, 0.75] {
            pal.push([0, 1, 2].map(|i| (c[i] as f32 * (1.0 - w) + 255.0 * w).round() as u8));
        }
    }
    while pal.len() < 32 {
        pal.push([0, 0, 0]);
    }
    pal
}

/// Map every pixel of a frame to its nearest palette index.
fn quantise(pm: &tiny_skia::Pixmap, pal: &[[u8; 3]], cache: &mut HashMap<[u8; 3], u8>) -> Vec<u8> {
    pm.pixels()
        .iter()
        .map(|px| {
            // The canvas is opaque, so premultiplied colour equals straight colour.
            let c = [px.red(), px.green(), px.blue()];
            *cache.entry(c).or_insert_with(|| {
                let d = |q: &[u8; 3]| (0..3).map(|i| (c[i] as i32 - q[i] as i32).pow(2)).sum::<i32>();
                (0..TRANSPARENT as usize).min_by_key(|&i| d(&pal[i])).unwrap_or(0) as u8
            })
        })
        .collect()
}

/// Smallest rectangle (left, top, width, height) where `a` and `b` differ, if any.
fn changed_rect(a: &[u8], b: &[u8]) -> Option<(u16, u16, u16, u16)> {
    let (w, h) = (WIDTH as usize, HEIGHT as usize);
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    for y in 0..h {
        for x in 0..w {
            if a[y * w + x] != b[y * w + x] {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    (x0 <= x1).then(|| (x0 as u16, y0 as u16, (x1 - x0 + 1) as u16, (y1 - y0 + 1) as u16))
}

/// The frame indices (steps) that are drawn: every `STRIDE`-th and always the last.
pub fn frame_steps(traj: &Trajectory) -> Vec<usize> {
    let last = traj.states.len() - 1;
    let mut ts: Vec<usize> = (0..=last).step_by(STRIDE).collect();
    if ts.last() != Some(&last) {
        ts.push(last);
    }
    ts
}

/// The whole animation as GIF bytes, looping forever.
pub fn encode(traj: &Trajectory) -> Result<Vec<u8>> {
    let pal = palette();
    let flat: Vec<u8> = pal.iter().flatten().copied().collect();
    let gif_err = |e: gif::EncodingError| Error::Numerical(format!("GIF encoding failed: {e}"));
    let mut out = Vec::new();
    {
        let mut enc = gif::Encoder::new(&mut out, WIDTH as u16, HEIGHT as u16, &flat).map_err(gif_err)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(gif_err)?;
        let mut cache = HashMap::new();
        let mut prev: Option<Vec<u8>> = None;
        let steps = frame_steps(traj);
        // Delay of each frame: real time to the next drawn step, then a hold on the last.
        for (k, &t) in steps.iter().enumerate() {
            let idx = quantise(&raster::frame(traj, t), &pal, &mut cache);
            let delay = match steps.get(k + 1) {
                Some(&next) => ((next - t) as f64 * traj.params.tau * 100.0).round() as u16,
                None => HOLD_CS,
            };
            let (left, top, w, h) = match &prev {
                None => (0, 0, WIDTH as u16, HEIGHT as u16),
                // Nothing moved: a one-pixel frame carries the delay.
                Some(p) => changed_rect(p, &idx).unwrap_or((0, 0, 1, 1)),
            };
            let mut sub = Vec::with_capacity(w as usize * h as usize);
            for y in top..top + h {
                let row = y as usize * WIDTH as usize;
                let span = row + left as usize..row + (left + w) as usize;
                match &prev {
                    None => sub.extend_from_slice(&idx[span]),
                    Some(p) => sub.extend(idx[span.clone()].iter().zip(&p[span]).map(|(&n, &o)| {
                        if n == o {
                            TRANSPARENT
                        } else {
                            n
                        }
                    })),
                }
            }
            let frame = gif::Frame {
                left,
                top,
                width: w,
                height: h,
                delay,
                dispose: gif::DisposalMethod::Keep,
                transparent: prev.as_ref().map(|_| TRANSPARENT),
                buffer: std::borrow::Cow::Owned(sub),
                ..gif::Frame::default()
            };
            enc.write_frame(&frame).map_err(gif_err)?;
            prev = Some(idx);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::episode::Outcome;

    #[test]
    fn gif_has_a_header_one_frame_per_drawn_step_and_a_trailer() {
        let p = polebench_plants::cartpole::Params::default();
        let states: Vec<_> = (0..=10).map(|i| [0.1 * i as f64, 0.0, 0.01 * i as f64, 0.0]).collect();
        let traj = Trajectory {
            controller: "test".into(),
            params: p,
            forces: vec![10.0; 10],
            states,
            outcome: Outcome::Survived(10),
        };
        let bytes = encode(&traj).unwrap();
        assert_eq!(&bytes[..6], b"GIF89a");
        assert_eq!(*bytes.last().unwrap(), 0x3b);
        // Count image descriptors by decoding.
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::Indexed);
        let mut dec = opts.read_info(&bytes[..]).unwrap();
        let mut n = 0;
        while dec.read_next_frame().unwrap().is_some() {
            n += 1;
        }
        assert_eq!(n, frame_steps(&traj).len());
        assert_eq!(frame_steps(&traj), vec![0, 2, 4, 6, 8, 10]);
    }

    #[test]
    fn decoded_frames_composite_back_to_the_drawn_frames_exactly() {
        // The delta encoding must lose nothing: composite the decoded sub-frames and compare
        // each with the frame drawn directly, pixel for pixel (after the same quantisation).
        let p = polebench_plants::cartpole::Params::default();
        let states: Vec<_> = (0..=12).map(|i| [-0.2 * i as f64, 0.1, -0.015 * i as f64, 0.0]).collect();
        let forces = (0..12).map(|i| if i % 3 == 0 { 10.0 } else { -10.0 }).collect();
        let traj =
            Trajectory { controller: "t".into(), params: p, forces, states, outcome: Outcome::Fell(12) };
        let bytes = encode(&traj).unwrap();
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::Indexed);
        let mut dec = opts.read_info(&bytes[..]).unwrap();
        let (w, h) = (WIDTH as usize, HEIGHT as usize);
        let mut canvas = vec![0u8; w * h];
        let pal = palette();
        let mut cache = HashMap::new();
        let mut delays = Vec::new();
        for &t in &frame_steps(&traj) {
            let f = dec.read_next_frame().unwrap().unwrap();
            for y in 0..f.height as usize {
                for x in 0..f.width as usize {
                    let v = f.buffer[y * f.width as usize + x];
                    if Some(v) != f.transparent {
                        canvas[(f.top as usize + y) * w + f.left as usize + x] = v;
                    }
                }
            }
            delays.push(f.delay);
            assert_eq!(canvas, quantise(&raster::frame(&traj, t), &pal, &mut cache), "frame at step {t}");
        }
        assert!(dec.read_next_frame().unwrap().is_none());
        // Real time between drawn steps (2 × 0.02 s = 4 cs), then the hold.
        assert_eq!(delays, vec![4, 4, 4, 4, 4, 4, HOLD_CS]);
    }
}
