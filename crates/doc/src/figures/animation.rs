//! A recorded episode as an animated SVG (drawn by `polebench::render::svg` from the trajectory
//! the demo stage recorded), read from a file and so inlined only after [`super::svg_clean`]
//! has kept what a drawing needs: a file that is not one SVG document is reported rather than
//! inlined, and a script, handler or link in one is removed (and said so in the caption).

use super::Drawn;

/// An animation already drawn; `name` says which file it came from.
pub struct Animation {
    pub name: String,
    pub svg: String,
}

impl Animation {
    /// The outcome line `render` puts in the SVG's `<title>` (as text, entities decoded), if any.
    pub fn outcome(&self) -> Option<String> {
        super::svg_clean::clean(&self.svg).ok()?.title
    }

    /// What cleaning removes from the file (`<script>`, `onload=`, …); empty for a clean file.
    pub fn removed(&self) -> Vec<String> {
        super::svg_clean::clean(&self.svg).map(|c| c.removed).unwrap_or_default()
    }
}

impl crate::Plot for Animation {
    fn kind(&self) -> &'static str {
        "animation"
    }
    fn svg(&self) -> Drawn {
        super::svg_clean::clean(&self.svg).map(|c| c.svg).map_err(|e| format!("{} is {e}", self.name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Plot;

    #[test]
    fn only_svg_documents_are_shown() {
        let a = Animation {
            name: "lqr.svg".into(),
            svg: "<svg xmlns=\"http://www.w3.org/2000/svg\"><title>survives 500 steps</title></svg>\n".into(),
        };
        assert_eq!(a.outcome().as_deref(), Some("survives 500 steps"));
        assert!(a.svg().unwrap().ends_with("</svg>") && a.removed().is_empty());
        let b = Animation { name: "x.svg".into(), svg: "GIF89a".into() };
        assert!(b.svg().unwrap_err().starts_with("x.svg is not an SVG document"));
    }
}
