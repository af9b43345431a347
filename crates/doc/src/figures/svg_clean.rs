//! SVG from a file, made safe to inline in the report. The report is promised script-free and
//! offline, but a demo file on disk can hold anything: a `<script>`, an `onload=`, an external
//! `href`, a `<style>` with an `@import`, a `<foreignObject>` of HTML. The file is parsed as
//! XML (`roxmltree`, which refuses a DTD and so any entity expansion) and written out again
//! keeping only what an animated drawing needs: an allow-list of SVG elements and presentation
//! attributes, every text and value escaped anew. What was dropped is listed so the report can
//! say so. Anything else (not XML, not an `<svg>` root) is an error, shown in the figure's place.

use crate::html::esc;
use std::fmt::Write;

const SVG_NS: &str = "http://www.w3.org/2000/svg";

/// Elements kept: shapes, groups, text and declarative animation. No `a`, `use`, `image`,
/// `foreignObject`, `script`, `style`, `iframe`.
const ELEMENTS: &[&str] = &[
    "svg",
    "g",
    "rect",
    "line",
    "polyline",
    "polygon",
    "circle",
    "ellipse",
    "path",
    "text",
    "tspan",
    "title",
    "desc",
    "animate",
    "animateTransform",
    "set",
];

/// Attributes kept (none in a namespace, so no `xlink:href`; no `href`, `style` or `on…`).
const ATTRIBUTES: &[&str] = &[
    "class",
    "id",
    "viewBox",
    "width",
    "height",
    "role",
    "x",
    "y",
    "x1",
    "y1",
    "x2",
    "y2",
    "cx",
    "cy",
    "r",
    "rx",
    "ry",
    "points",
    "d",
    "fill",
    "stroke",
    "stroke-width",
    "stroke-dasharray",
    "stroke-linecap",
    "stroke-linejoin",
    "opacity",
    "fill-opacity",
    "stroke-opacity",
    "transform",
    "text-anchor",
    "dominant-baseline",
    "font-family",
    "font-size",
    "font-weight",
    "overflow",
    "preserveAspectRatio",
    "attributeName",
    "type",
    "calcMode",
    "dur",
    "repeatCount",
    "values",
    "keyTimes",
    "begin",
    "from",
    "to",
    "by",
];

/// What an animation element may change (not `href`, so no link is made by animating one).
const ANIMATED: &[&str] =
    &["transform", "opacity", "visibility", "x", "y", "fill", "stroke", "points", "width", "height"];

/// A cleaned SVG document and what was left out of it.
#[derive(Debug)]
pub struct Clean {
    pub svg: String,
    /// `<script>`, `onload=`, … in document order, each once.
    pub removed: Vec<String>,
    /// The text of the root's `<title>`, unescaped.
    pub title: Option<String>,
}

/// Clean `text`, which must be one SVG document.
pub fn clean(text: &str) -> Result<Clean, String> {
    let doc = roxmltree::Document::parse(text).map_err(|e| format!("not an SVG document ({e})"))?;
    let root = doc.root_element();
    if root.tag_name().name() != "svg" || root.tag_name().namespace() != Some(SVG_NS) {
        return Err("not an SVG document (its root is not an <svg> element)".into());
    }
    let mut out = Clean { svg: String::new(), removed: Vec::new(), title: None };
    out.title = root
        .children()
        .find(|n| n.is_element() && n.tag_name().name() == "title")
        .map(|t| t.text().unwrap_or_default().to_string());
    element(root, &mut out);
    Ok(out)
}

fn note(out: &mut Clean, what: String) {
    if !out.removed.contains(&what) {
        out.removed.push(what);
    }
}

fn element(node: roxmltree::Node, out: &mut Clean) {
    let name = node.tag_name().name();
    if node.tag_name().namespace() != Some(SVG_NS) || !ELEMENTS.contains(&name) {
        note(out, format!("<{name}>"));
        return;
    }
    let _ = write!(out.svg, "<{name}");
    if name == "svg" && node.parent().is_some_and(|p| p.is_root()) {
        let _ = write!(out.svg, " xmlns=\"{SVG_NS}\"");
    }
    for a in node.attributes() {
        if let Some(why) = refused(a.name(), a.namespace(), a.value()) {
            note(out, why);
            continue;
        }
        let _ = write!(out.svg, " {}=\"{}\"", a.name(), esc(a.value()));
    }
    if !node.has_children() {
        out.svg.push_str("/>");
        return;
    }
    out.svg.push('>');
    for child in node.children() {
        if child.is_element() {
            element(child, out);
        } else if child.is_text() {
            out.svg.push_str(&esc(child.text().unwrap_or_default()));
        }
    }
    let _ = write!(out.svg, "</{name}>");
}

/// Why an attribute is dropped, if it is.
fn refused(name: &str, namespace: Option<&str>, value: &str) -> Option<String> {
    if namespace.is_some() || !ATTRIBUTES.contains(&name) {
        return Some(format!("{name}="));
    }
    let v = value.to_ascii_lowercase();
    // A paint or value that points somewhere (`url(http…)`, `javascript:`) is not kept either.
    // (Named without the value: the report shows the list and must not show the link.)
    if v.contains("url(") || v.contains("javascript:") || v.contains("data:") {
        return Some(format!("{name}= (a link)"));
    }
    if name == "attributeName" && !ANIMATED.contains(&value) {
        return Some("attributeName= (not a drawing attribute)".into());
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clean_drawing_keeps_its_shapes_text_and_animation() {
        let svg = r##"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10" width="10" height="10" role="img"><title>falls at step 12 &amp; more</title><g class="pole"><line x1="0" y1="0" x2="1" y2="1" stroke="#000"/><animateTransform attributeName="transform" type="rotate" calcMode="discrete" dur="1.00s" repeatCount="indefinite" values="0;1"/></g><text x="1" y="2">θ &lt; 12°</text></svg>"##;
        let c = clean(svg).unwrap();
        assert!(c.removed.is_empty(), "{:?}", c.removed);
        assert_eq!(c.svg, svg);
        assert_eq!(c.title.as_deref(), Some("falls at step 12 & more"));
    }

    #[test]
    fn scripts_handlers_links_styles_and_foreign_content_are_removed() {
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" onload="alert(1)"><script>alert(2)</script><style>@import url(http://x.test/a.css);</style><a href="http://x.test"><rect/></a><image xlink:href="http://x.test/i.png"/><rect fill="url(http://x.test/p)" style="x" onclick="y"/><set attributeName="href" to="javascript:alert(3)"/><foreignObject><div xmlns="http://www.w3.org/1999/xhtml">hi</div></foreignObject><text>ok</text></svg>"#;
        let c = clean(svg).unwrap();
        for bad in [
            "script",
            "alert",
            "onload",
            "onclick",
            "href",
            "x.test",
            "style",
            "@import",
            "foreignObject",
            "<a",
            "image",
        ] {
            assert!(!c.svg.contains(bad), "{bad} survived: {}", c.svg);
        }
        assert!(c.svg.contains("<text>ok</text>"), "{}", c.svg);
        for r in ["onload=", "<script>", "<style>", "<a>", "<image>", "style=", "onclick=", "<foreignObject>"]
        {
            assert!(c.removed.iter().any(|x| x == r), "{r} not listed in {:?}", c.removed);
        }
    }

    #[test]
    fn what_is_not_one_svg_document_is_an_error() {
        assert!(clean("GIF89a").is_err());
        assert!(clean("<html><body/></html>").is_err());
        assert!(clean("<svg>no namespace</svg>").is_err());
        // A DTD (and so any entity expansion) is refused by the parser.
        let bomb = r#"<!DOCTYPE svg [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;">]><svg xmlns="http://www.w3.org/2000/svg"><text>&b;</text></svg>"#;
        assert!(clean(bomb).is_err());
    }
}
