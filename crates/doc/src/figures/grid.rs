//! A region of attraction as a grid of cells: each initial condition either survived the
//! episode or failed ([`Grid`], two colours), or — drawn over the physical limit — one of the
//! four classes of [`Reach`] ([`Region`]). No interpolation, so what is drawn is what was
//! measured; both kinds draw through one function, so both put cell `(i, j)` at `(xs[i], ys[j])`.

use super::{err, font, rgb, Drawn, TITLE_PX};
use crate::palette::{self, Rgb};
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

/// Runs of equal values in one row: `(first, one past the last, value)`.
pub fn runs<T: Copy + PartialEq>(row: &[T]) -> Vec<(usize, usize, T)> {
    let mut out: Vec<(usize, usize, T)> = Vec::new();
    for (i, &v) in row.iter().enumerate() {
        match out.last_mut() {
            Some(last) if last.2 == v => last.1 = i + 1,
            _ => out.push((i, i + 1, v)),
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

/// Draw `colours[j][i]` as the cell at `(xs[i], ys[j])`: x to the right, y upward, one
/// rectangle per run of equal colours along a row (the same picture, far fewer shapes).
fn cells(title: &str, x_desc: &str, y_desc: &str, xs: &[f64], ys: &[f64], colours: &[Vec<Rgb>]) -> Drawn {
    let (nx, ny) = (xs.len(), ys.len());
    if nx < 2 || ny < 2 || colours.len() != ny || colours.iter().any(|r| r.len() != nx) {
        return Err(format!(
            "{title}: grid must be at least 2×2 with one row of outcomes per y ({nx}×{ny} given)"
        ));
    }
    let (ex, ey) = (edges(xs), edges(ys));
    super::svg_of(SIZE, title, |root| {
        let e = err(title);
        root.fill(&WHITE).map_err(&e)?;
        let mut chart = ChartBuilder::on(root)
            .caption(title, font(TITLE_PX))
            .margin(super::MARGIN)
            .x_label_area_size(44)
            .y_label_area_size(60)
            .build_cartesian_2d(ex[0]..ex[nx], ey[0]..ey[ny])
            .map_err(&e)?;
        super::mesh(&mut chart, x_desc, y_desc).disable_mesh().draw().map_err(&e)?;
        let rects = (0..ny)
            .flat_map(|j| runs(&colours[j]).into_iter().map(move |r| (j, r)))
            .map(|(j, (a, b, c))| Rectangle::new([(ex[a], ey[j]), (ex[b], ey[j + 1])], rgb(c).filled()));
        chart.draw_series(rects).map_err(&e)?;
        Ok(())
    })
}

impl crate::Plot for Grid {
    fn kind(&self) -> &'static str {
        "grid"
    }

    fn svg(&self) -> Drawn {
        let colour = |ok: bool| if ok { palette::SURVIVE } else { palette::FAIL };
        let colours: Vec<Vec<Rgb>> =
            self.survive.iter().map(|r| r.iter().map(|&ok| colour(ok)).collect()).collect();
        cells(&self.title, &self.x_desc, &self.y_desc, &self.xs, &self.ys, &colours)
    }
}

/// What is known of one start of the achievable region, and whether a controller survives it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reach {
    /// The controller survives 500 steps (so the start is achievable).
    Survives,
    /// Achievable (a witness), but the controller falls.
    Achievable,
    /// Neither a witness nor a refutation within the budget.
    Undecided,
    /// Every action sequence terminates.
    Refuted,
}

impl Reach {
    /// The colour of each class, shared by every region map so that one caption explains them.
    pub fn colour(self) -> Rgb {
        match self {
            Reach::Survives => palette::SURVIVE,
            Reach::Achievable => palette::SKY_BLUE,
            Reach::Undecided => palette::ORANGE,
            Reach::Refuted => palette::FAIL,
        }
    }
}

/// A controller's region of attraction drawn over the achievable region: `cells[j][i]` at
/// `(xs[i], ys[j])`.
pub struct Region {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub cells: Vec<Vec<Reach>>,
}

impl crate::Plot for Region {
    fn kind(&self) -> &'static str {
        "region"
    }

    fn svg(&self) -> Drawn {
        let colours: Vec<Vec<Rgb>> =
            self.cells.iter().map(|r| r.iter().map(|c| c.colour()).collect()).collect();
        cells(&self.title, &self.x_desc, &self.y_desc, &self.xs, &self.ys, &colours)
    }
}

/// Maps side by side in one drawing (the README's LQR beside the median seed).
pub struct Panels {
    pub grids: Vec<Grid>,
}

impl crate::Plot for Panels {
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
            let inner = crate::Plot::svg(g)?;
            // Each panel is its own SVG document, moved into place.
            out.push_str(&inner.replacen("<svg ", &format!("<svg x=\"{}\" y=\"0\" ", w * i as u32), 1));
        }
        out.push_str("</svg>");
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::super::svg_read::*;
    use super::*;
    use crate::Plot;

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
        let page = crate::html::figure(&crate::Figure::new("roa", "map", g));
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

    /// The cells of a drawing with their colour, as `(left, top, right, bottom, fill)` px.
    fn cells_of(svg: &str) -> Vec<(f64, f64, f64, f64, String)> {
        rects(svg).into_iter().map(|r| (r.0, r.1, r.0 + r.2, r.1 + r.3, r.4)).collect()
    }

    #[test]
    fn a_surviving_cell_is_drawn_at_its_own_coordinates() {
        // 3 columns (x) by 4 rows (y), not square, so a transposed drawing cannot pass; one
        // surviving cell at a time, in opposite corners, so a mirrored one cannot either.
        let xs = vec![-1.0, 0.0, 1.0];
        let ys = vec![10.0, 20.0, 30.0, 40.0];
        for (i, j) in [(2usize, 0usize), (0, 3), (1, 2)] {
            let survive = (0..4).map(|r| (0..3).map(|c| (c, r) == (i, j)).collect()).collect();
            let svg = grid(xs.clone(), ys.clone(), survive).svg().unwrap();
            // The cells only: the drawing's white background is a rectangle too.
            let all: Vec<_> =
                cells_of(&svg).into_iter().filter(|c| c.4 == "#009E73" || c.4 == "#E6E6E6").collect();
            let green: Vec<_> = all.iter().filter(|c| c.4 == "#009E73").collect();
            assert_eq!(green.len(), 1, "{all:?}");
            let (l, t, r, b) = (green[0].0, green[0].1, green[0].2, green[0].3);
            // The plot area is the union of the cells; x grows to the right, y upward.
            let left = all.iter().map(|c| c.0).fold(f64::INFINITY, f64::min);
            let right = all.iter().map(|c| c.2).fold(f64::NEG_INFINITY, f64::max);
            let top = all.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
            let bottom = all.iter().map(|c| c.3).fold(f64::NEG_INFINITY, f64::max);
            let (w, h) = ((right - left) / 3.0, (bottom - top) / 4.0);
            let want = (left + i as f64 * w, bottom - (j + 1) as f64 * h);
            assert!(
                (l - want.0).abs() <= 1.5 && (r - l - w).abs() <= 1.5,
                "cell ({i}, {j}) at x {l}..{r}, want {want:?}"
            );
            assert!(
                (t - want.1).abs() <= 1.5 && (b - t - h).abs() <= 1.5,
                "cell ({i}, {j}) at y {t}..{b}, want {want:?}"
            );
        }
    }

    #[test]
    fn each_class_of_the_region_is_drawn_where_it_was_measured_in_its_colour() {
        use Reach::*;
        let cells = vec![vec![Survives, Achievable, Refuted], vec![Undecided, Refuted, Refuted]];
        let r = Region {
            title: "limit".into(),
            x_desc: "θ̇₀".into(),
            y_desc: "ẋ₀".into(),
            xs: vec![0.0, 1.0, 2.0],
            ys: vec![0.0, 1.0],
            cells,
        };
        let svg = r.svg().unwrap();
        let all = cells_of(&svg);
        let hex = |c: Reach| crate::palette::hex(c.colour()).to_ascii_uppercase();
        let find = |c: Reach| all.iter().find(|r| r.4.to_ascii_uppercase() == hex(c)).unwrap().clone();
        let (s, a, u) = (find(Survives), find(Achievable), find(Undecided));
        // bottom row: survives left of achievable; the undecided cell above the surviving one.
        assert!(s.2 <= a.0 + 1.0 && (s.1 - a.1).abs() < 1.0, "{s:?} {a:?}");
        assert!(u.3 <= s.1 + 1.0 && (u.0 - s.0).abs() < 1.0, "{u:?} {s:?}");
        assert_palette(&svg);
        assert_legible(&svg);
    }

    #[test]
    fn panels_put_each_map_beside_the_last() {
        let g = || grid(vec![0.0, 1.0], vec![0.0, 1.0], vec![vec![true, false], vec![true, true]]);
        let svg = Panels { grids: vec![g(), g()] }.svg().unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("width=\"960\"") && svg.contains("<svg x=\"480\""));
        assert_eq!(svg.matches("fill=\"#009E73\"").count(), 4, "two runs per map");
    }
}
