//! A region of attraction as a grid of cells: each initial condition either survived the
//! episode or failed. Two colours, no interpolation, so what is drawn is what was measured.

use super::{err, font, rgb, Drawn, TITLE_PX};
use crate::doc::palette;
use plotters::prelude::*;

/// The size of every map, px.
pub const SIZE: (u32, u32) = (480, 420);

/// A measured grid: `survive[j][i]` is the outcome at `(xs[i], ys[j])`.
pub struct Grid {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub survive: Vec<Vec<bool>>,
}

/// Cell edges halfway between grid points.
fn edges(v: &[f64]) -> Vec<f64> {
    let mut e = vec![v[0] - (v[1] - v[0]) / 2.0];
    e.extend(v.windows(2).map(|w| (w[0] + w[1]) / 2.0));
    e.push(v[v.len() - 1] + (v[v.len() - 1] - v[v.len() - 2]) / 2.0);
    e
}

/// Runs of equal outcomes in one row: `(first, one past the last, outcome)`.
pub fn runs(row: &[bool]) -> Vec<(usize, usize, bool)> {
    let mut out: Vec<(usize, usize, bool)> = Vec::new();
    for (i, &ok) in row.iter().enumerate() {
        match out.last_mut() {
            Some(last) if last.2 == ok => last.1 = i + 1,
            _ => out.push((i, i + 1, ok)),
        }
    }
    out
}

impl Grid {
    /// Surviving points, and all points.
    pub fn counts(&self) -> (usize, usize) {
        let all = self.survive.iter().flatten();
        (all.clone().filter(|&&b| b).count(), all.count())
    }
}

impl crate::doc::Plot for Grid {
    fn kind(&self) -> &'static str {
        "grid"
    }

    fn svg(&self) -> Drawn {
        let (title, nx, ny) = (self.title.as_str(), self.xs.len(), self.ys.len());
        if nx < 2 || ny < 2 || self.survive.len() != ny || self.survive.iter().any(|r| r.len() != nx) {
            return Err(format!(
                "{title}: grid must be at least 2×2 with one row of outcomes per y ({nx}×{ny} given)"
            ));
        }
        let (ex, ey) = (edges(&self.xs), edges(&self.ys));
        super::svg_of(SIZE, title, |root| {
            let e = err(title);
            root.fill(&WHITE).map_err(&e)?;
            let mut chart = ChartBuilder::on(root)
                .caption(title, font(TITLE_PX))
                .margin(12)
                .x_label_area_size(44)
                .y_label_area_size(60)
                .build_cartesian_2d(ex[0]..ex[nx], ey[0]..ey[ny])
                .map_err(&e)?;
            super::mesh(&mut chart, &self.x_desc, &self.y_desc).disable_mesh().draw().map_err(&e)?;
            // One rectangle per run of equal outcomes along a row: the same picture, far fewer shapes.
            let cells = (0..ny).flat_map(|j| runs(&self.survive[j]).into_iter().map(move |r| (j, r))).map(
                |(j, (a, b, ok))| {
                    let c = if ok { palette::SURVIVE } else { palette::FAIL };
                    Rectangle::new([(ex[a], ey[j]), (ex[b], ey[j + 1])], rgb(c).filled())
                },
            );
            chart.draw_series(cells).map_err(&e)?;
            Ok(())
        })
    }
}

/// Maps side by side in one drawing (the README's LQR beside the median seed).
pub struct Panels {
    pub grids: Vec<Grid>,
}

impl crate::doc::Plot for Panels {
    fn kind(&self) -> &'static str {
        "grids"
    }
    fn svg(&self) -> Drawn {
        let (w, h) = SIZE;
        let n = self.grids.len() as u32;
        let mut out = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{h}\" viewBox=\"0 0 {0} {h}\">",
            w * n
        );
        for (i, g) in self.grids.iter().enumerate() {
            let inner = crate::doc::Plot::svg(g)?;
            // Each panel is its own SVG document, moved into place.
            out.push_str(&inner.replacen("<svg ", &format!("<svg x=\"{}\" y=\"0\" ", w * i as u32), 1));
        }
        out.push_str("</svg>");
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::*;
    use crate::doc::Plot;

    fn grid(xs: Vec<f64>, ys: Vec<f64>, survive: Vec<Vec<bool>>) -> Grid {
        Grid { title: "basin".into(), x_desc: "θ̇₀".into(), y_desc: "ẋ₀".into(), xs, ys, survive }
    }

    /// Issue 15: chart titles on the region-of-attraction maps were escaped twice
    /// (`&amp;lt;`). A title is escaped once, where the SVG is written.
    #[test]
    fn a_title_is_escaped_once() {
        let mut g = grid(vec![0.0, 1.0], vec![0.0, 1.0], vec![vec![true, false], vec![false, true]]);
        g.title = "LQR < PPO & \"seed 3\"".into();
        let svg = g.svg().unwrap();
        assert!(svg.contains("LQR &lt; PPO &amp;"), "{svg}");
        assert!(!svg.contains("&amp;lt;") && !svg.contains("&amp;amp;"), "escaped twice");
        let page = crate::doc::html::figure(&crate::doc::Figure::new("roa", "map", g));
        assert!(page.contains("LQR &lt; PPO &amp;") && !page.contains("&amp;lt;"));
    }

    #[test]
    fn one_cell_per_grid_point_in_the_right_colour() {
        let xs: Vec<f64> = (0..5).map(|i| i as f64 * 0.5).collect();
        let ys: Vec<f64> = (0..4).map(|i| i as f64).collect();
        let survive: Vec<Vec<bool>> = ys.iter().map(|y| xs.iter().map(|x| x + y < 2.5).collect()).collect();
        let g = grid(xs, ys, survive);
        let (n_survive, n) = g.counts();
        let svg = g.svg().unwrap();
        // Row by row, one rectangle per run of equal outcomes, covering every grid point once.
        let rows: Vec<Vec<(usize, usize, bool)>> = g.survive.iter().map(|r| runs(r)).collect();
        let green: usize = rows.iter().flatten().filter(|r| r.2).count();
        let grey: usize = rows.iter().flatten().filter(|r| !r.2).count();
        assert_eq!(svg.matches("fill=\"#009E73\"").count(), green);
        assert_eq!(svg.matches("fill=\"#E6E6E6\"").count(), grey);
        let covered: usize = rows.iter().flatten().filter(|r| r.2).map(|r| r.1 - r.0).sum();
        assert_eq!(covered, n_survive);
        assert_eq!(rows.iter().flatten().map(|r| r.1 - r.0).sum::<usize>(), n);
        assert_eq!(runs(&[true, true, false, true]), [(0, 2, true), (2, 3, false), (3, 4, true)]);
        assert_legible(&svg);
        assert_palette(&svg);
        assert!(grid(vec![0.0], vec![], vec![]).svg().is_err());
    }

    #[test]
    fn panels_put_each_map_beside_the_last() {
        let g = || grid(vec![0.0, 1.0], vec![0.0, 1.0], vec![vec![true, false], vec![true, true]]);
        let svg = Panels { grids: vec![g(), g()] }.svg().unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("width=\"960\"") && svg.contains("<svg x=\"480\""));
        assert_eq!(svg.matches("fill=\"#009E73\"").count(), 4, "two runs per map");
    }
}
