//! The demo: rendered episodes (from `polebench render -o runs/demo/NAME.svg`) inline, side by
//! side. Only documents that are SVG are inlined; anything else is named and skipped.

use super::html;
use crate::report::sources::DEMO;
use serde_json::Value;

pub fn render(doc: Option<Value>) -> String {
    let Some(Value::Object(files)) = doc else { return html::no_data(DEMO.command) };
    let mut s = String::from("<div class=\"demos\">");
    for (name, text) in &files {
        let text = text.as_str().unwrap_or_default().trim();
        if text.starts_with("<svg") && text.ends_with("</svg>") {
            // `render` puts the outcome line in the SVG's <title>; repeat it as the caption.
            let outcome = text
                .split_once("<title>")
                .and_then(|(_, rest)| rest.split_once("</title>"))
                .map(|(t, _)| t.to_string())
                .unwrap_or_default();
            s += &format!(
                "<figure class=\"fig demo\" data-figure=\"demo-{n}\">{text}<figcaption><b>{n}</b> {outcome}</figcaption></figure>",
                n = html::esc(name)
            );
        } else {
            s += &html::unreadable(&format!("demo/{name}.svg is not an SVG document"));
        }
    }
    s.push_str("</div>");
    s
}
