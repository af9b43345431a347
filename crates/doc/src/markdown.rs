//! Any [`Doc`] as Markdown: what the CLI prints and the `.md` files hold. Headings, paragraphs,
//! lists, pipe tables (a `|` inside a cell is escaped), fenced preformatted text and notes as
//! block quotes. Figures are pictures and are left out; their numbers are in the tables.

use super::{Block, Doc, Table};
use std::fmt::Write;

/// A cell safe inside a pipe table.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

fn table(out: &mut String, t: &Table) {
    let _ = writeln!(out, "| {} |", t.head.iter().map(|h| cell(h)).collect::<Vec<_>>().join(" | "));
    let _ = writeln!(out, "|{}", "---|".repeat(t.head.len()));
    for r in &t.rows {
        let _ = writeln!(out, "| {} |", r.iter().map(|c| cell(&c.text)).collect::<Vec<_>>().join(" | "));
    }
}

/// Render `doc`; the text ends with exactly one newline.
pub fn render(doc: &Doc) -> String {
    let mut out = String::new();
    for b in &doc.blocks {
        match b {
            Block::Heading(level, text) => {
                let _ = writeln!(out, "{} {text}", "#".repeat((*level).clamp(1, 6) as usize));
            }
            Block::Para(text) => {
                let _ = writeln!(out, "{text}");
            }
            Block::List(items) => {
                for i in items {
                    let _ = writeln!(out, "- {i}");
                }
            }
            Block::Table(t) => table(&mut out, t),
            Block::Pre(text) => {
                let _ = write!(out, "```\n{}\n```\n", text.trim_end_matches('\n'));
            }
            Block::TextMap(lead, map) => {
                let _ = write!(out, "{lead}\n\n```\n{}\n```\n", map.trim_end_matches('\n'));
            }
            Block::Note(_, text) => {
                let _ = writeln!(out, "> {text}");
            }
            Block::Figures(_) => continue,
        }
        out.push('\n');
    }
    let trimmed = out.trim_end_matches('\n').len();
    out.truncate(trimmed);
    out.push('\n');
    out
}

#[cfg(test)]
mod tests {
    use super::super::{Cell, Figure, Plot, Tone};
    use super::*;

    struct Nothing;
    impl Plot for Nothing {
        fn kind(&self) -> &'static str {
            "nothing"
        }
        fn svg(&self) -> Result<String, String> {
            Ok("<svg/>".into())
        }
    }

    #[test]
    fn every_block_kind_renders_and_figures_are_left_out() {
        let mut d = Doc::new();
        d.heading(1, "Title").para("Some `code` and **bold**.");
        let mut t = Table::new(["a", "b|c"]);
        t.row(["1", "|Δθ̇|"]);
        t.rows.push(vec![Cell::toned("pass", Tone::Pass), Cell::from("x")]);
        d.table(t).list(["one", "two"]).pre("#.\n.#\n").note(Tone::Warn, "careful");
        d.text_map("As text:", "#.\n");
        d.figure(Figure::new("f", "caption", Nothing));
        let md = render(&d);
        assert_eq!(
            md,
            "# Title\n\nSome `code` and **bold**.\n\n| a | b\\|c |\n|---|---|\n| 1 | \\|Δθ̇\\| |\n| pass | x |\n\n\
             - one\n- two\n\n```\n#.\n.#\n```\n\n> careful\n\nAs text:\n\n```\n#.\n```\n"
        );
        // HTML leaves the text map out: the figure draws it.
        let html = crate::html::render(&d);
        assert!(!html.contains("As text:") && html.contains("<pre>#."), "{html}");
    }
}
