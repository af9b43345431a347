//! The report: one self-contained HTML page (inline CSS and SVG; no scripts, fonts or network)
//! built from a run directory. [`sections`] reads each producer's typed result through
//! [`polebench_core::rundir`] and takes the document that result lays itself out as; the page shell is
//! [`page`], the figure kinds are [`figures`], and [`readme`] writes the README's answer. The
//! report never trains, bisects or runs an episode: a section whose file is missing, unreadable
//! or of a format this build does not read says which command fills it.

pub use polebench_doc::figures;
pub mod page;
pub mod readme;
pub mod sections;

use polebench_core::rundir::RunDir;
use polebench_doc as doc;
use std::path::Path;

/// The report's HTML for run directory `runs`.
pub fn build(runs: &Path) -> String {
    build_page(runs).html
}

/// A built report page, the headings of its sections that have no data, and one line for each
/// input the page could not use (a file unreadable or of another format, a witness that does not
/// replay): the page's error notes, which a caller prints as warnings so they are not seen only
/// inside the page.
pub struct Page {
    pub html: String,
    pub sections: usize,
    pub empty_sections: Vec<&'static str>,
    pub problems: Vec<String>,
}

impl Page {
    /// The figures drawn on the page.
    pub fn figures(&self) -> usize {
        self.html.matches("data-figure=").count()
    }
}

/// The report page for run directory `runs`, with the sections that still say what to run.
pub fn build_page(runs: &Path) -> Page {
    let rd = RunDir::new(runs);
    let all = sections::all(&rd);
    let empty_sections: Vec<&'static str> =
        all.iter().filter(|s| s.body.lacks_data()).map(|s| s.heading).collect();
    let mut problems: Vec<String> = Vec::new();
    for s in &all {
        for b in &s.body.blocks {
            if let doc::Block::Note(doc::Tone::Error, text) = b {
                if !problems.contains(text) {
                    problems.push(text.clone());
                }
            }
        }
    }
    let sections: Vec<(String, String, String)> = all
        .into_iter()
        .map(|s| (s.id.to_string(), s.heading.to_string(), doc::html::render(&s.body)))
        .collect();
    let intro = format!(
        "<p>Built from <code>{}</code>. Every figure and table below is read from that run directory; a section \
         with nothing there says which command fills it. There are no reward curves: return saturates at 500 and \
         cannot rank competent controllers.</p><p>{}</p>",
        doc::html::esc(&runs.display().to_string()),
        doc::html::esc(&empty_summary(&empty_sections, sections.len()))
    );
    let html = page::page("polebench report", &intro, &sections);
    Page { html, sections: sections.len(), empty_sections, problems }
}

/// "0 sections with no data", or how many of how many and which.
pub fn empty_summary(empty: &[&str], of: usize) -> String {
    match empty {
        [] => format!("0 sections with no data (of {of})."),
        [one] => format!("1 section with no data (of {of}): {one}."),
        many => format!("{} sections with no data (of {of}): {}.", many.len(), many.join(", ")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_run_directory_gives_a_report_that_says_what_to_run() {
        let dir = std::env::temp_dir().join(format!("polebench-report-empty-{}", std::process::id()));
        let built = build_page(&dir);
        let page = &built.html;
        assert_eq!(page.matches("class=\"nodata\"").count(), 13);
        assert_eq!(built.empty_sections.len(), 13);
        assert!(page.contains("13 sections with no data (of 13): The answer, Checks, LQR,"), "{page}");
        assert!(page.contains("polebench plants --runs"));
        assert!(page.contains("polebench study --mode seeds --runs"));
        // Self-contained: nothing to fetch.
        assert!(!page.contains("<script") && !page.contains(" src=") && !page.contains("href=\"http"));
    }

    #[test]
    fn corrupt_and_outdated_files_are_reported_in_their_section_and_the_rest_still_renders() {
        let dir = std::env::temp_dir().join(format!("polebench-report-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("compare.json"), "{oops").unwrap();
        std::fs::write(dir.join("robust.json"), r#"{"format": "polebench-robust-0"}"#).unwrap();
        let page = build(&dir);
        assert!(page.contains("compare.json") && page.contains("not valid JSON"), "{page}");
        assert!(page.contains("format polebench-robust-0 is not one this build reads"));
        assert_eq!(page.matches("class=\"nodata\"").count(), 13);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
