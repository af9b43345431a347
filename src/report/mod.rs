//! The report: one self-contained HTML file (inline CSS and SVG; no scripts, fonts or network)
//! built from a run directory. [`sources`] says which file feeds which section, [`load`] reads
//! them without ever failing, [`sections`] turns each into HTML, [`figures`] draws the plots and
//! [`html`] holds the building blocks. Sections with no data say what to run.

pub mod demo;
pub mod figures;
pub mod html;
pub mod load;
pub mod sections;
pub mod sources;

use load::Loaded;
use sections::{absent, checks, compare, lqr, robust, study};
use sources::*;
use std::path::Path;

/// The report's HTML for run directory `runs`.
pub fn build(runs: &Path) -> String {
    let section = |src: &Source, loaded: Loaded, f: &dyn Fn(Option<serde_json::Value>) -> String| {
        let body = match loaded.value() {
            (None, Some(problem)) => absent(src.command, Some(problem)),
            (v, _) => f(v),
        };
        (src.id.to_string(), src.heading.to_string(), body)
    };
    let compare_present = runs.join(COMPARE.file).exists();
    let sections = vec![
        section(&CHECKS, load::json(runs, CHECKS.file), &checks::render),
        section(&LQR, load::json(runs, LQR.file), &|d| lqr::render(d, compare_present)),
        section(&SEARCH, load::study(runs, SEARCH.file), &|d| study::search(d, SEARCH.command)),
        section(&SEEDS, load::study(runs, SEEDS.file), &|d| study::seeds(d, SEEDS.command)),
        section(&ABLATIONS, load::study(runs, ABLATIONS.file), &|d| {
            study::configs(d, ABLATIONS.command, "ablations", "Steps to threshold, ablations")
        }),
        section(&CONTINUOUS, load::study(runs, CONTINUOUS.file), &|d| {
            study::continuous(d, load::study(runs, SEEDS.file).value().0, CONTINUOUS.command)
        }),
        section(&COMPARE, load::json(runs, COMPARE.file), &|d| compare::render(d, COMPARE.command)),
        section(&ROBUST, load::json(runs, ROBUST.file), &|d| robust::render(d, ROBUST.command)),
        section(&DEMO, load::svgs(runs, DEMO.file), &|d| {
            sections::demo::render(d, load::json(runs, "demo/picks.json").value().0)
        }),
    ];
    let intro = format!(
        "<p>Built from <code>{}</code>. Every figure and table below is read from that run directory; \
         a section with nothing there says which command fills it. There are no reward curves: return \
         saturates at 500 and cannot rank competent controllers.</p>",
        html::esc(&runs.display().to_string())
    );
    html::page("polebench report", &intro, &sections)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_run_directory_gives_a_report_that_says_what_to_run() {
        let dir = std::env::temp_dir().join(format!("polebench-report-empty-{}", std::process::id()));
        let page = build(&dir);
        assert_eq!(page.matches("class=\"nodata\"").count(), 9);
        assert!(page.contains("polebench study --mode seeds"));
        // Self-contained: nothing to fetch.
        assert!(!page.contains("<script") && !page.contains(" src=") && !page.contains("href=\"http"));
    }

    #[test]
    fn a_corrupt_file_is_reported_in_its_section_and_the_rest_still_renders() {
        let dir = std::env::temp_dir().join(format!("polebench-report-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("compare.json"), "{oops").unwrap();
        let page = build(&dir);
        assert!(page.contains("could not read"));
        assert_eq!(page.matches("class=\"nodata\"").count(), 9);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
