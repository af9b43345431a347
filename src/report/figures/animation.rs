//! A recorded episode as an animated SVG (drawn by [`crate::render::svg`] from the trajectory
//! the demo stage recorded), shown as it was written. The figure only checks that it holds one
//! SVG document, so a file that is something else is reported rather than inlined.

use super::Drawn;

/// An animation already drawn; `name` says which file it came from.
pub struct Animation {
    pub name: String,
    pub svg: String,
}

impl Animation {
    /// The outcome line `render` puts in the SVG's `<title>`, if any.
    pub fn outcome(&self) -> Option<&str> {
        let (_, rest) = self.svg.split_once("<title>")?;
        Some(rest.split_once("</title>")?.0)
    }
}

impl crate::doc::Plot for Animation {
    fn kind(&self) -> &'static str {
        "animation"
    }
    fn svg(&self) -> Drawn {
        let text = self.svg.trim();
        if text.starts_with("<svg") && text.ends_with("</svg>") {
            Ok(text.to_string())
        } else {
            Err(format!("{} is not an SVG document", self.name))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::doc::Plot;

    #[test]
    fn only_svg_documents_are_shown() {
        let a = Animation {
            name: "lqr.svg".into(),
            svg: "<svg><title>survives 500 steps</title></svg>\n".into(),
        };
        assert_eq!(a.outcome(), Some("survives 500 steps"));
        assert!(a.svg().unwrap().ends_with("</svg>"));
        let b = Animation { name: "x.svg".into(), svg: "GIF89a".into() };
        assert_eq!(b.svg().unwrap_err(), "x.svg is not an SVG document");
    }
}
