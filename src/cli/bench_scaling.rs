//! `polebench bench scaling [--quick] [--out FILE.md] [--json]`: the scaling table, printed as
//! Markdown (or JSON) with the machine, load and date, and optionally written to a file so the
//! README's table is this program's output.

use super::{CliError, CliResult};
use polebench::bench::scaling::{self, Plan};
use std::path::Path;

pub fn run(quick: bool, out: Option<&Path>, json: bool) -> CliResult {
    if let Some(p) = out {
        if p.is_dir() {
            return Err(CliError::Usage(format!("--out {}: is a directory (give a file name)", p.display())));
        }
    }
    let plan = if quick { Plan::quick() } else { Plan::full() };
    eprintln!(
        "bench scaling: training runs, studies and compares on this machine (about a minute at full size)…"
    );
    let s = scaling::measure(plan)?;
    let md = polebench::doc::markdown::render(&s.doc());
    if json {
        println!("{}", serde_json::to_string(&s).expect("serialisable"));
    } else {
        print!("{md}");
    }
    if let Some(p) = out {
        polebench::io::write_atomic(p, md.as_bytes())?;
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}
