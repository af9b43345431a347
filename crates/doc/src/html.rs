//! Any [`Doc`] as an HTML fragment, for the report to place in a section. Headings move one
//! level down (a document's `##` is the page's `<h3>`: the page owns `<h1>` and `<h2>`), cells
//! and notes carry their tone as a class, and each figure is drawn by its own [`super::Plot`]
//! into a `<figure data-figure="id" data-kind="kind">`; one that cannot be drawn says why in
//! its place. Everything is escaped; the only markup in text is `` `code` `` and `**bold**`.

use super::{Block, Cell, Doc, Figure, Table, Tone};
use std::fmt::Write;

/// Escape text for HTML content and attribute values.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Inline text: escaped, `` `code` `` → `<code>`, `**bold**` → `<b>`.
pub fn inline(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in s.split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{}</code>", esc(part));
            continue;
        }
        for (j, piece) in esc(part).split("**").enumerate() {
            if j % 2 == 1 {
                let _ = write!(out, "<b>{piece}</b>");
            } else {
                out.push_str(piece);
            }
        }
    }
    out
}

/// The class a tone is shown with.
pub fn class(t: Tone) -> Option<&'static str> {
    match t {
        Tone::Plain => None,
        Tone::Pass => Some("pass"),
        Tone::Fail => Some("fail"),
        Tone::NotRun => Some("notrun"),
        Tone::Warn => Some("warn"),
        Tone::NoData => Some("nodata"),
        Tone::Error => Some("figerror"),
    }
}

fn cell(c: &Cell) -> String {
    let text = inline(&c.text);
    let title = c.title.as_deref().map(|t| format!(" title=\"{}\"", esc(t))).unwrap_or_default();
    match class(c.tone) {
        Some(k) => format!("<span class=\"{k}\"{title}>{text}</span>"),
        None if !title.is_empty() => format!("<span{title}>{text}</span>"),
        None => text,
    }
}

fn table(out: &mut String, t: &Table) {
    out.push_str("<table><thead><tr>");
    for h in &t.head {
        let _ = write!(out, "<th>{}</th>", inline(h));
    }
    out.push_str("</tr></thead><tbody>");
    for r in &t.rows {
        out.push_str("<tr>");
        for c in r {
            let _ = write!(out, "<td>{}</td>", cell(c));
        }
        out.push_str("</tr>");
    }
    out.push_str("</tbody></table>");
}

/// One figure, drawn now.
pub fn figure(f: &Figure) -> String {
    match f.plot.svg() {
        Ok(svg) => format!(
            "<figure class=\"fig\" data-figure=\"{}\" data-kind=\"{}\">{svg}<figcaption>{}</figcaption></figure>",
            esc(&f.id),
            f.plot.kind(),
            inline(&f.caption)
        ),
        Err(e) => format!("<p class=\"figerror\" data-figure-error=\"{}\">{}</p>", esc(&f.id), esc(&e)),
    }
}

/// Render `doc` as a fragment.
pub fn render(doc: &Doc) -> String {
    let mut out = String::new();
    for b in &doc.blocks {
        match b {
            Block::Heading(level, text) => {
                let h = (level + 1).clamp(2, 6);
                let _ = write!(out, "<h{h}>{}</h{h}>", inline(text));
            }
            Block::Para(text) => {
                let _ = write!(out, "<p>{}</p>", inline(text));
            }
            Block::List(items) => {
                out.push_str("<ul>");
                for i in items {
                    let _ = write!(out, "<li>{}</li>", inline(i));
                }
                out.push_str("</ul>");
            }
            Block::Table(t) => table(&mut out, t),
            Block::Pre(text) => {
                let _ = write!(out, "<pre>{}</pre>", esc(text));
            }
            Block::TextMap(..) => {}
            Block::Note(tone, text) => {
                let k = class(*tone).unwrap_or("note");
                let _ = write!(out, "<p class=\"{k}\">{}</p>", inline(text));
            }
            Block::Figures(figs) if figs.len() == 1 => out.push_str(&figure(&figs[0])),
            Block::Figures(figs) => {
                out.push_str("<div class=\"figures\">");
                for f in figs {
                    out.push_str(&figure(f));
                }
                out.push_str("</div>");
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::Plot;
    use super::*;

    struct Fixed(Result<String, String>);
    impl Plot for Fixed {
        fn kind(&self) -> &'static str {
            "fixed"
        }
        fn svg(&self) -> Result<String, String> {
            self.0.clone()
        }
    }

    #[test]
    fn text_is_escaped_marks_become_tags_and_figures_are_drawn_or_explained() {
        assert_eq!(inline("a <b> `x<y` **k**"), "a &lt;b&gt; <code>x&lt;y</code> <b>k</b>");
        let mut d = Doc::new();
        d.heading(2, "part").note(Tone::NoData, "no data yet: run `polebench lqr`");
        let mut t = Table::new(["id", "result"]);
        t.rows.push(vec![
            Cell::from("1"),
            Cell { text: "not run".into(), tone: Tone::NotRun, title: Some("why".into()) },
        ]);
        d.table(t);
        d.figure(Figure::new("ok", "c", Fixed(Ok("<svg></svg>".into()))));
        d.figures(vec![
            Figure::new("a", "c", Fixed(Ok("<svg></svg>".into()))),
            Figure::new("bad", "c", Fixed(Err("no points".into()))),
        ]);
        let h = render(&d);
        assert!(
            h.starts_with("<h3>part</h3><p class=\"nodata\">no data yet: run <code>polebench lqr</code></p>")
        );
        assert!(h.contains("<td><span class=\"notrun\" title=\"why\">not run</span></td>"));
        assert!(h.contains("<figure class=\"fig\" data-figure=\"ok\" data-kind=\"fixed\"><svg></svg>"));
        assert!(
            h.contains("<div class=\"figures\"><figure")
                && h.contains("data-figure-error=\"bad\">no points</p>")
        );
    }
}
