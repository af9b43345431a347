//! The README's answer, written from a run directory's `compare.json`: the short table (LQR
//! against the median and the best PPO seed on nominal return, critical θ̇₀ and ẋ₀, and
//! region-of-attraction area) as `answer.md`, and LQR's region of attraction beside the
//! median-area seed's as `roa.svg`; with a `limit.json` beside it, the table also shows the
//! physical limit and each figure as a fraction of it. With a README given, the table also replaces the block
//! between its [`BEGIN`] and [`END`] markers, so the README shows what the program wrote.
//! With a `plants.json` beside it, the further plants' table (one row per plant, and a sentence
//! each) also goes to `plants_answer.md` and between the README's [`PLANTS_BEGIN`] and
//! [`PLANTS_END`] markers.
//! `polebench report --runs RUNS --readme-figures docs --readme README.md` regenerates them all.

use crate::compare::CompareReport;
use polebench_core::rundir::{self, RunDir};
use polebench_core::{Error, Result};
use polebench_doc::{markdown, Doc};
use std::path::{Path, PathBuf};

pub const BEGIN: &str = "<!-- answer: written by `polebench report --readme-figures`; do not edit -->";
pub const END: &str = "<!-- /answer -->";
pub const TABLE: &str = "answer.md";
/// The further plants' block, filled from `plants.json` when the run directory has one.
pub const PLANTS_BEGIN: &str = "<!-- plants: written by `polebench report --readme-figures`; do not edit -->";
pub const PLANTS_END: &str = "<!-- /plants -->";
pub const PLANTS_TABLE: &str = "plants_answer.md";
pub const FIGURE: &str = "roa.svg";

/// The table's Markdown, with a line saying where it came from.
pub fn table_markdown(r: &CompareReport, runs: &Path) -> String {
    let mut d = Doc::new();
    d.table(r.answer());
    d.para(format!(
        "{} against {} PPO seeds (`{}`, {} plant, written by polebench {}).",
        r.controllers[0],
        r.nominal.ppo.len(),
        runs.join(rundir::COMPARE.file).display(),
        r.integrator,
        r.crate_version
    ));
    if let Some(l) = &r.limit {
        d.para(l.note());
    }
    markdown::render(&d)
}

/// The further plants' table and one sentence per plant, with where they came from.
pub fn plants_markdown(p: &crate::plants_study::PlantsReport, runs: &Path) -> String {
    let mut d = Doc::new();
    d.table(p.answer());
    d.list(p.sentences());
    d.para(format!(
        "From `{}` ({} PPO seeds per plant, {} reset episodes per controller).",
        runs.join(rundir::PLANTS.file).display(),
        p.options.seeds,
        p.options.episodes
    ));
    markdown::render(&d)
}

/// `text` with the block between the markers replaced by `block`.
pub fn splice(text: &str, block: &str) -> Result<String> {
    splice_between(text, BEGIN, END, block)
}

/// `text` with the block between markers `begin` and `end` replaced by `block`.
pub fn splice_between(text: &str, begin: &str, end: &str, block: &str) -> Result<String> {
    let (Some(a), Some(b)) = (text.find(begin), text.find(end)) else {
        return Err(Error::invalid("README", format!("it has no `{begin}` … `{end}` block to fill")));
    };
    if b < a {
        return Err(Error::invalid("README", "its markers are in the wrong order"));
    }
    Ok(format!("{}{begin}\n{block}{end}{}", &text[..a], &text[b + end.len()..]))
}

/// Write `answer.md` and `roa.svg` into `out` (and the table into `readme`, if given).
pub fn write(runs: &Path, out: &Path, readme: Option<&Path>) -> Result<Vec<PathBuf>> {
    let rd = RunDir::new(runs);
    let mut r: CompareReport = rundir::require(&rd.file(&rundir::COMPARE))?;
    // The physical limit's columns, when `polebench limit` wrote one beside the comparison.
    if let Some(problem) = crate::compare::of_limit::attach(&mut r, &rd) {
        return Err(Error::invalid("fraction of the physical limit", problem));
    }
    let table = table_markdown(&r, runs);
    let svg = r.answer_figure().plot.svg().map_err(Error::Numerical)?;
    // The further plants' rows, when `polebench plants` has measured them (a file there that
    // this build cannot read is refused, naming it).
    let plants_path = rd.file(&rundir::PLANTS);
    let plants = match plants_path.exists() {
        true => Some(plants_markdown(&rundir::require(&plants_path)?, runs)),
        false => None,
    };
    // Check the README before writing anything, so a bad one leaves nothing half done.
    let spliced = match readme {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| Error::io(p, e))?;
            let text = splice(&text, &table)?;
            let text = match &plants {
                Some(block) => splice_between(&text, PLANTS_BEGIN, PLANTS_END, block)?,
                None => text,
            };
            Some((p, text))
        }
        None => None,
    };
    let (t, f) = (out.join(TABLE), out.join(FIGURE));
    polebench_core::io::write_atomic(&t, table.as_bytes())?;
    polebench_core::io::write_atomic(&f, format!("{svg}\n").as_bytes())?;
    let mut written = vec![t, f];
    if let Some(block) = &plants {
        let pt = out.join(PLANTS_TABLE);
        polebench_core::io::write_atomic(&pt, block.as_bytes())?;
        written.push(pt);
    }
    if let Some((p, text)) = spliced {
        polebench_core::io::write_atomic(p, text.as_bytes())?;
        written.push(p.to_path_buf());
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splice_replaces_only_the_block_and_refuses_a_readme_without_one() {
        let text = format!("# x\n\n{BEGIN}\nold\n{END}\n\nrest\n");
        assert_eq!(splice(&text, "new\n").unwrap(), format!("# x\n\n{BEGIN}\nnew\n{END}\n\nrest\n"));
        assert!(splice("# x\n", "new\n").is_err());
    }
}
