//! Pictures of one episode. [`episode`] runs a controller on the Rust plant and records what
//! happened; everything else only draws that record and never integrates anything itself, so a
//! picture can never show a different plant from the one that was measured.
//!
//! [`scene`] owns the layout (where the track, cart, pole, arrow and inset trace go, in pixels),
//! shared by the raster path ([`raster`] + [`gif`]) and the vector path ([`svg`], [`html`]).

pub mod episode;
pub mod font;
pub mod gif;
pub mod html;
pub mod raster;
pub mod scene;
pub mod svg;

pub use episode::{record, Outcome, Trajectory};

/// What to write, chosen from the output file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Gif,
    Svg,
    Html,
}

impl Format {
    /// The format for `path`'s extension (case-insensitive), or an error naming the extension.
    pub fn from_path(path: &std::path::Path) -> polebench_core::Result<Format> {
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        match ext.as_str() {
            "gif" => Ok(Format::Gif),
            "svg" => Ok(Format::Svg),
            "html" | "htm" => Ok(Format::Html),
            other => Err(polebench_core::Error::invalid(
                "output file",
                format!("{}: extension '{other}' is not one of gif, svg, html", path.display()),
            )),
        }
    }
}

/// Encode `traj` in `format`.
pub fn encode(traj: &Trajectory, format: Format) -> polebench_core::Result<Vec<u8>> {
    match format {
        Format::Gif => gif::encode(traj),
        Format::Svg => Ok(svg::animation(traj).into_bytes()),
        Format::Html => Ok(html::page(traj).into_bytes()),
    }
}
