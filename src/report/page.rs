//! The page shell: the inline style, the navigation and one `<section>` per result. No
//! scripts, fonts or network: the page is one self-contained file.

use polebench_doc::html::esc;
use std::fmt::Write;

/// The inline stylesheet: no fonts to fetch, system-generic families only. Figures are shown at
/// their own pixel size (never scaled down), so their text stays at the size it was drawn. The
/// text tones are darker shades of the palette's bluish green and vermillion (pass, fail) and
/// orange (warnings), dark enough to read as text on white.
pub const STYLE: &str = "body{font-family:sans-serif;max-width:1400px;margin:1.5em auto;padding:0 1em;color:#222;line-height:1.4}\
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}h3{margin-top:1.4em}h4{margin:1em 0 .3em}\
nav a{margin-right:1em}table{border-collapse:collapse;margin:.5em 0;font-size:.9em;display:block;overflow-x:auto}\
th,td{border:1px solid #ddd;padding:.2em .5em;text-align:left;vertical-align:top}thead th{background:#f3f3f3}\
.pass{color:#007a55}.fail{color:#b34700;font-weight:bold}.notrun{color:#777}.warn{color:#a65f00;font-weight:bold}\
.nodata{color:#777;font-style:italic}.figerror{color:#b34700}figure{margin:1em 0}figure svg{max-width:none;display:block}\
figcaption{font-size:.9em;color:#444;max-width:640px}.figures{display:flex;flex-wrap:wrap;gap:1em}\
.figures figure.fig{max-width:500px}pre{font-size:.75em;line-height:1.05;overflow-x:auto}code{background:#f5f5f5;padding:0 .2em}";

/// The whole document: `sections` are `(id, heading, body HTML)`. The first one (the answer)
/// comes before the contents, which list the rest.
pub fn page(title: &str, intro: &str, sections: &[(String, String, String)]) -> String {
    let mut s = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title><style>{STYLE}</style></head><body><h1>{t}</h1>{intro}",
        t = esc(title)
    );
    let section = |s: &mut String, (id, heading, body): &(String, String, String)| {
        let _ = write!(s, "<section id=\"{}\"><h2>{}</h2>{body}</section>", esc(id), esc(heading));
    };
    let (lead, rest) = sections.split_first().map_or((None, sections), |(l, r)| (Some(l), r));
    if let Some(l) = lead {
        section(&mut s, l);
    }
    s.push_str("<nav><h2>Contents</h2>");
    for (id, heading, _) in rest {
        let _ = write!(s, "<a href=\"#{}\">{}</a>", esc(id), esc(heading));
    }
    s.push_str("</nav>");
    for sec in rest {
        section(&mut s, sec);
    }
    s.push_str("</body></html>\n");
    s
}
