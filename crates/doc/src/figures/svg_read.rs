//! A drawn figure's shapes read back from its SVG text: the elements, their attributes and
//! where they are on screen, for the tests that check what a figure draws (and where).

/// Count occurrences of an SVG element, e.g. `"<circle"`.
pub fn count(svg: &str, tag: &str) -> usize {
    svg.matches(tag).count()
}

/// The value of attribute `name` in one element's text (which starts at its first attribute).
fn attr(element: &str, name: &str) -> Option<String> {
    let (e, key) = (format!(" {element}"), format!(" {name}=\""));
    let at = e.find(&key)? + key.len();
    Some(e[at..at + e[at..].find('"')?].to_string())
}

/// The elements `<tag …>` of a drawing, each as its text up to `>`.
fn elements<'a>(svg: &'a str, tag: &str) -> Vec<&'a str> {
    let open = format!("<{tag} ");
    svg.split(&open).skip(1).map(|e| &e[..e.find('>').unwrap_or(e.len())]).collect()
}

/// Every `<rect>` as `(x, y, width, height, fill)`, screen px (y grows downward).
pub fn rects(svg: &str) -> Vec<(f64, f64, f64, f64, String)> {
    let num = |e: &str, n: &str| attr(e, n).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
    elements(svg, "rect")
        .into_iter()
        .map(|e| {
            (num(e, "x"), num(e, "y"), num(e, "width"), num(e, "height"), attr(e, "fill").unwrap_or_default())
        })
        .collect()
}

/// Every `<polyline>` as its stroke colour and points, screen px.
pub fn polylines(svg: &str) -> Vec<(String, Vec<(f64, f64)>)> {
    let point = |p: &str| {
        let (x, y) = p.split_once(',').unwrap();
        (x.parse().unwrap(), y.parse().unwrap())
    };
    elements(svg, "polyline")
        .into_iter()
        .map(|e| {
            let pts = attr(e, "points").unwrap_or_default().split_whitespace().map(point).collect();
            (attr(e, "stroke").unwrap_or_default().to_ascii_lowercase(), pts)
        })
        .collect()
}

/// Every `<circle>` as `(cx, cy, fill)`, screen px.
pub fn circles(svg: &str) -> Vec<(f64, f64, String)> {
    let num = |e: &str, n: &str| attr(e, n).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
    elements(svg, "circle")
        .into_iter()
        .map(|e| (num(e, "cx"), num(e, "cy"), attr(e, "fill").unwrap_or_default().to_ascii_lowercase()))
        .collect()
}

/// `screen` is `data` under one map per axis, x to the right and y upward: screen x an
/// increasing affine function of data x, screen y a decreasing affine function of data y
/// (SVG's y grows downward), to within `tol` px of plotters' rounding to whole pixels.
/// A transposed, mirrored or axis-swapped drawing fails on at least one of them.
pub fn assert_drawn_as(data: &[(f64, f64)], screen: &[(f64, f64)], tol: f64) {
    assert_eq!(data.len(), screen.len(), "{} points drawn for {}", screen.len(), data.len());
    let affine = |d: &dyn Fn(usize) -> f64, s: &dyn Fn(usize) -> f64, rising: bool| {
        let (lo, hi) = (0..data.len()).fold((0, 0), |(lo, hi), k| {
            (if d(k) < d(lo) { k } else { lo }, if d(k) > d(hi) { k } else { hi })
        });
        let slope = (s(hi) - s(lo)) / (d(hi) - d(lo));
        assert!(
            if rising { slope > 0.0 } else { slope < 0.0 },
            "slope {slope}: {data:?} drawn as {screen:?}"
        );
        for k in 0..data.len() {
            let want = s(lo) + slope * (d(k) - d(lo));
            assert!(
                (s(k) - want).abs() <= tol,
                "point {k}: {} px, want {want}: {data:?} drawn as {screen:?}",
                s(k)
            );
        }
    };
    affine(&|k| data[k].0, &|k| screen[k].0, true);
    affine(&|k| data[k].1, &|k| screen[k].1, false);
}

/// Every `font-size` in the drawing is at least the minimum.
pub fn assert_legible(svg: &str) {
    for chunk in svg.split("font-size=\"").skip(1) {
        let size: f64 = chunk[..chunk.find('"').unwrap()].parse().unwrap();
        assert!(
            size >= crate::palette::MIN_TEXT_PX as f64,
            "text {size} px in {}",
            &chunk[..80.min(chunk.len())]
        );
    }
}

/// Every colour the drawing names is the palette's.
pub fn assert_palette(svg: &str) {
    let ok: Vec<String> = crate::palette::all().into_iter().map(crate::palette::hex).collect();
    for attr in ["fill=\"#", "stroke=\"#"] {
        for chunk in svg.split(attr).skip(1) {
            let c = format!("#{}", chunk[..6].to_ascii_lowercase());
            assert!(ok.contains(&c), "colour {c} is not in the palette");
        }
    }
}
