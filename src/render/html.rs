//! A stand-alone HTML page with the episode's SVG animation inline and its outcome in words.
//! No scripts, no external resources.

use super::episode::Trajectory;
use super::svg;

/// The page.
pub fn page(traj: &Trajectory) -> String {
    let summary = traj.summary().replace('&', "&amp;").replace('<', "&lt;");
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>polebench render</title>\
         <style>body{{font-family:sans-serif;margin:2em;color:#222}}svg{{border:1px solid #ccc}}</style></head>\
         <body><h1>polebench render</h1><p class=\"outcome\">{summary}</p>{}</body></html>\n",
        svg::animation(traj)
    )
}
