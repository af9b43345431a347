//! The README's answer, written from a run directory's `compare.json`: the short table (LQR
//! against the median and the best PPO seed on nominal return, critical θ̇₀ and ẋ₀, and
//! region-of-attraction area) as `answer.md`, and LQR's region of attraction beside the
//! median-area seed's as `roa.svg`; with a `limit.json` beside it, the table also shows the
//! physical limit and each figure as a fraction of it. With a README given, the table also replaces the block
//! between its [`BEGIN`] and [`END`] markers, so the README shows what the program wrote.
//! `polebench report --runs RUNS --readme-figures docs --readme README.md` regenerates all three.

use crate::compare::CompareReport;
use polebench_core::rundir::{self, RunDir};
use polebench_core::{Error, Result};
use polebench_doc::{markdown, Doc};
use std::path::{Path, PathBuf};

pub const BEGIN: &str = "<!-- answer: written by `polebench report --readme-figures`; do not edit -->";
pub const END: &str = "<!-- /answer -->";
pub const TABLE: &str = "answer.md";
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
    // Check the README before writing anything, so a bad one leaves nothing half done.
    let spliced = match readme {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| Error::io(p, e))?;
            Some((p, splice(&text, &table)?))
        }
        None => None,
    };
    let (t, f) = (out.join(TABLE), out.join(FIGURE));
    polebench_core::io::write_atomic(&t, table.as_bytes())?;
    polebench_core::io::write_atomic(&f, format!("{svg}\n").as_bytes())?;
    let mut written = vec![t, f];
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
