//! A region of attraction as a grid of cells: each initial condition either survived the
//! episode or failed. Two colours, no interpolation, so what is drawn is what was measured.

use super::{err, Figure};
use plotters::prelude::*;

/// A measured grid: `survive[j][i]` is the outcome at `(xs[i], ys[j])`.
pub struct Grid {
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub survive: Vec<Vec<bool>>,
}

const SURVIVE: RGBColor = RGBColor(0, 158, 115);
const FAIL: RGBColor = RGBColor(230, 230, 230);

/// Draw the grid with axis labels.
pub fn region(title: &str, x_desc: &str, y_desc: &str, g: &Grid) -> Figure {
    let (nx, ny) = (g.xs.len(), g.ys.len());
    if nx < 2 || ny < 2 || g.survive.len() != ny || g.survive.iter().any(|r| r.len() != nx) {
        return Err(format!(
            "{title}: grid must be at least 2×2 with one row of outcomes per y ({nx}×{ny} given)"
        ));
    }
    // Cell edges halfway between grid points.
    let edges = |v: &[f64]| -> Vec<f64> {
        let mut e = vec![v[0] - (v[1] - v[0]) / 2.0];
        e.extend(v.windows(2).map(|w| (w[0] + w[1]) / 2.0));
        e.push(v[v.len() - 1] + (v[v.len() - 1] - v[v.len() - 2]) / 2.0);
        e
    };
    let (ex, ey) = (edges(&g.xs), edges(&g.ys));
    let mut buf = String::new();
    {
        let e = err(title);
        let root = SVGBackend::with_string(&mut buf, (480, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(&e)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(ex[0]..ex[nx], ey[0]..ey[ny])
            .map_err(&e)?;
        chart.configure_mesh().disable_mesh().x_desc(x_desc).y_desc(y_desc).draw().map_err(&e)?;
        let cells = (0..ny).flat_map(|j| (0..nx).map(move |i| (i, j))).map(|(i, j)| {
            let c = if g.survive[j][i] { SURVIVE } else { FAIL };
            Rectangle::new([(ex[i], ey[j]), (ex[i + 1], ey[j + 1])], c.filled())
        });
        chart.draw_series(cells).map_err(&e)?;
        root.present().map_err(&e)?;
    }
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::super::testutil::count;
    use super::*;

    #[test]
    fn one_cell_per_grid_point_in_the_right_colour() {
        let xs: Vec<f64> = (0..5).map(|i| i as f64 * 0.5).collect();
        let ys: Vec<f64> = (0..4).map(|i| i as f64).collect();
        let survive: Vec<Vec<bool>> = ys.iter().map(|y| xs.iter().map(|x| x + y < 2.5).collect()).collect();
        let n_survive = survive.iter().flatten().filter(|&&b| b).count();
        let svg = region("basin", "θ̇₀", "ẋ₀", &Grid { xs, ys, survive }).unwrap();
        assert_eq!(svg.matches("fill=\"#009E73\"").count(), n_survive);
        assert_eq!(svg.matches("fill=\"#E6E6E6\"").count(), 20 - n_survive);
        assert!(count(&svg, "<rect") >= 20);
        assert!(region("bad", "", "", &Grid { xs: vec![0.0], ys: vec![], survive: vec![] }).is_err());
    }
}
