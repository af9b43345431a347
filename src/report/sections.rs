//! The report's sections, in reading order, each from one producer's typed result: the checks
//! (`Checks`), the LQR baseline (`Baseline`), the discrete study's search, seed study and
//! ablations and the continuous study (`Summary` with its run files for the figures), the
//! comparison (`CompareReport`), the physical limit (`LimitReport` and its witnesses, with
//! `compare`'s figures as fractions of it), the robust study (`RobustReport`), the leaderboard
//! (`Leaderboard`) and the demo animations
//! (`demo/*.svg`, `demo/picks.json`). A file that is missing, unreadable or of another format
//! gives that section the note of the command that writes it; nothing else changes.

use crate::compare::animations::Picks;
use crate::compare::CompareReport;
use crate::robust::RobustReport;
use polebench_core::rundir::{self, Read, RunDir, Spec, Tagged};
use polebench_doc::figures::animation::Animation;
use polebench_doc::{self as doc, Block, Doc, Figure, Table, Tone};
use polebench_measure::baseline::Baseline;
use polebench_measure::limit::{LimitReport, Witness};
use polebench_plants::checks::Checks;
use polebench_study::plan::Family;
use polebench_study::summary::layout::Part;
use polebench_study::summary::{load_runs, Runs, Summary};

/// One section of the page.
pub struct Section {
    pub id: &'static str,
    pub heading: &'static str,
    pub body: Doc,
}

/// The command that writes `spec`'s file into `rd`.
fn command(rd: &RunDir, spec: &Spec) -> String {
    spec.producer.replace("RUNS", &rd.root().display().to_string())
}

/// Read `spec`'s file at `path`: the value, or what is wrong with it (`None`: it is missing).
fn read<T: Tagged>(path: &std::path::Path) -> Result<T, Option<String>> {
    let spec = &T::SPEC;
    match rundir::read::<T>(path) {
        Read::Found(v) => Ok(v),
        Read::Missing => Err(None),
        Read::Outdated(tag) => Err(Some(format!(
            "{}: format {tag} is not one this build reads ({}); rerun to refresh it",
            path.display(),
            spec.format
        ))),
        Read::Unreadable(e) => Err(Some(format!("could not read: {e}"))),
    }
}

/// [`read`], with the section's note in place of a value it could not get.
fn load<T: Tagged>(rd: &RunDir, path: &std::path::Path) -> Result<T, Doc> {
    read(path).map_err(|problem| doc::run_to_fill(&command(rd, &T::SPEC), problem.as_deref()))
}

/// A producer's document without its title (the page's section heading stands for it).
fn body(mut d: Doc) -> Doc {
    if matches!(d.blocks.first(), Some(Block::Heading(1, _))) {
        d.blocks.remove(0);
    }
    d
}

fn or_note(r: Result<Doc, Doc>) -> Doc {
    r.unwrap_or_else(|note| note)
}

/// One study family: its summary and run files.
struct Study {
    summary: Result<Summary, Option<String>>,
    runs: Result<Runs, String>,
}

fn study(rd: &RunDir, family: Family) -> Study {
    let summary = read::<Summary>(&rd.summary(family.as_str()));
    let runs = load_runs(&rd.family(family.as_str()), family).map_err(|e| e.to_string());
    Study { summary, runs }
}

/// A part of a study; `discrete` for the continuous part's comparison.
fn study_part(rd: &RunDir, s: &Study, part: Part, discrete: Option<&Summary>) -> Doc {
    let sum = match &s.summary {
        Ok(sum) => sum,
        Err(problem) => return doc::run_to_fill(&part_command(rd, part), problem.as_deref()),
    };
    let empty = Runs::new();
    let runs = s.runs.as_ref().unwrap_or(&empty);
    let mut d = match sum.section(part, runs, discrete) {
        Some(d) => d,
        None => return doc::run_to_fill(&part_command(rd, part), None),
    };
    if let Err(e) = &s.runs {
        d.blocks.insert(0, Block::Note(doc::Tone::Error, format!("figures left out: {e}")));
    }
    d
}

/// The command that fills one study part.
fn part_command(rd: &RunDir, part: Part) -> String {
    let runs = rd.root().display();
    match part {
        Part::Search => format!("polebench study --mode search --runs {runs}"),
        Part::Seeds => format!("polebench study --mode seeds --runs {runs}"),
        Part::Ablations => format!("polebench study --mode ablations --runs {runs}"),
        Part::Continuous => format!("polebench study --family continuous --mode all --runs {runs}"),
    }
}

/// The demo animations (LQR first, then the worst and the best seed, then any other) and the
/// seeds they were chosen by.
fn demo(rd: &RunDir) -> Doc {
    let Ok(entries) = std::fs::read_dir(rd.demo_dir()) else {
        return doc::run_to_fill(&command(rd, &rundir::DEMO_PICKS), None);
    };
    let mut names: Vec<String> = entries
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.strip_suffix(".svg").map(String::from))
        .collect();
    let rank =
        |n: &String| rundir::DEMO_NAMES.iter().position(|o| o == n).unwrap_or(rundir::DEMO_NAMES.len());
    names.sort_by_key(|n| (rank(n), n.clone()));
    if names.is_empty() {
        return doc::run_to_fill(&command(rd, &rundir::DEMO_PICKS), None);
    }
    let mut d = Doc::new();
    let figures = names.iter().filter_map(|n| {
        let svg = std::fs::read_to_string(rd.demo_svg(n)).ok()?;
        let a = Animation { name: format!("demo/{n}.svg"), svg };
        let removed = a.removed();
        let cleaned = if removed.is_empty() {
            String::new()
        } else {
            format!(" (removed from the file, not shown: {})", removed.join(", "))
        };
        let caption = format!("**{n}** {}{cleaned}", a.outcome().unwrap_or_default());
        Some(Figure::new(format!("demo-{n}"), caption, a))
    });
    d.figures(figures.collect());
    match load::<Picks>(rd, &rd.demo_picks()) {
        Ok(p) => {
            d.append(picks(&p));
        }
        Err(note) => {
            d.append(note);
        }
    }
    d
}

fn picks(p: &Picks) -> Doc {
    let mut d = Doc::new();
    d.para(format!(
        "PPO seeds chosen by critical θ̇₀ (from {}). All three start at the exact origin with θ̇₀ = {} rad/s on \
         CartPole-v1's plant.",
        p.source,
        doc::fmt::num(p.theta_dot0)
    ));
    let mut t = Table::new(["seed", "critical θ̇₀ (rad/s)", ""]);
    for s in &p.seeds {
        let role = if s.seed == p.worst {
            "worst"
        } else if s.seed == p.best {
            "best"
        } else {
            ""
        };
        t.row([s.seed.to_string(), doc::fmt::sig(s.critical_theta_dot, 6), role.to_string()]);
    }
    d.table(t);
    d
}

/// The witnesses `l` names that read back and replay bit for bit; a note for each that does not.
fn witnesses(rd: &RunDir, l: &LimitReport) -> (Vec<(String, Witness)>, Vec<String>) {
    let (mut ok, mut bad) = (Vec::new(), Vec::new());
    for a in &l.axes {
        let path = rd.limit_witness(&a.axis);
        match polebench_core::io::read_json::<Witness>(&path).and_then(|w| w.verify().map(|()| w)) {
            Ok(w) => ok.push((a.axis.clone(), w)),
            Err(e) => bad.push(format!("witness of {} left out: {e}", a.axis)),
        }
    }
    (ok, bad)
}

/// The answer first: the README's table (LQR against the median and the best PPO seed, with the
/// physical limit when there is one) and LQR's region of attraction beside the median-area
/// seed's, both from `compare.json`.
fn answer(rd: &RunDir) -> Doc {
    let mut c = match load::<CompareReport>(rd, &rd.file(&rundir::COMPARE)) {
        Ok(c) => c,
        Err(note) => return note,
    };
    let problem = crate::compare::of_limit::attach(&mut c, rd);
    let mut d = Doc::new();
    d.para(
        "What does a learned controller buy over one you can solve for with pen and paper? At the same nominal \
         return, the basin of attraction tells them apart:",
    );
    d.table(c.answer());
    if let Some(l) = &c.limit {
        d.para(l.note());
    }
    if let Some(p) = problem {
        d.note(doc::Tone::Error, format!("fraction of the physical limit left out: {p}"));
    }
    d.figure(c.answer_figure());
    d
}

/// The further plants' rows of the answer, when `plants` has measured them.
fn plants_answer(plants: Option<&crate::plants_study::PlantsReport>) -> Doc {
    let mut d = Doc::new();
    if let Some(p) = plants {
        d.para("Where pen and paper stop working: the same question on three further plants.");
        d.table(p.answer());
        d.list(p.sentences());
    }
    d
}

/// The limit's section.
fn limit(rd: &RunDir, l: &LimitReport, compare: Option<&CompareReport>) -> Doc {
    let (ws, bad) = witnesses(rd, l);
    let compared = compare.map(crate::compare::of_limit::compared);
    let mut d = body(l.doc(&ws, compared.as_ref()));
    for (i, b) in bad.into_iter().enumerate() {
        d.blocks.insert(i, Block::Note(Tone::Error, b));
    }
    d
}

/// `c` with its figures as fractions of the limit, when `compare` did not already have them.
fn with_limit(mut c: CompareReport, rd: &RunDir) -> Doc {
    let problem = crate::compare::of_limit::attach(&mut c, rd);
    let mut d = body(c.doc());
    if let Some(p) = problem {
        d.blocks.insert(0, Block::Note(Tone::Error, format!("fraction of the physical limit left out: {p}")));
    }
    d
}

/// Every section, in reading order.
pub fn all(rd: &RunDir) -> Vec<Section> {
    let compare = load::<CompareReport>(rd, &rd.file(&rundir::COMPARE));
    let limit_doc = or_note(
        load::<LimitReport>(rd, &rd.file(&rundir::LIMIT)).map(|l| limit(rd, &l, compare.as_ref().ok())),
    );
    let compare = compare.map(|c| with_limit(c, rd));
    let plants = load::<crate::plants_study::PlantsReport>(rd, &rd.file(&rundir::PLANTS));
    let mut answer = answer(rd);
    answer.append(plants_answer(plants.as_ref().ok()));
    let checks = load::<Checks>(rd, &rd.file(&rundir::CHECKS)).map(|c| body(c.doc()));
    let lqr = load::<Baseline>(rd, &rd.file(&rundir::LQR_BASELINE))
        .map(|b| body(b.doc(&polebench_plants::cartpole::Params::default(), compare.is_err())));
    let robust = load::<RobustReport>(rd, &rd.file(&rundir::ROBUST)).map(|r| {
        let mut d = body(r.doc());
        let limit = polebench_measure::limit::read_for_fractions(rd);
        d.append(crate::robust::layout::of_limit_doc(&r, limit.as_ref().map_err(String::as_str)));
        d
    });
    let leaderboard =
        load::<crate::leaderboard::Leaderboard>(rd, &rd.file(&rundir::LEADERBOARD)).map(|l| body(l.doc()));
    let (disc, cont) = (study(rd, Family::Discrete), study(rd, Family::Continuous));
    let disc_summary = disc.summary.as_ref().ok();
    vec![
        Section { id: "answer", heading: "The answer", body: answer },
        Section { id: "checks", heading: "Checks", body: or_note(checks) },
        Section { id: "lqr", heading: "LQR", body: or_note(lqr) },
        Section { id: "search", heading: "PPO search", body: study_part(rd, &disc, Part::Search, None) },
        Section { id: "seeds", heading: "Seed study", body: study_part(rd, &disc, Part::Seeds, None) },
        Section { id: "ablations", heading: "Ablations", body: study_part(rd, &disc, Part::Ablations, None) },
        Section {
            id: "continuous",
            heading: "Continuous",
            body: study_part(rd, &cont, Part::Continuous, disc_summary),
        },
        Section { id: "compare", heading: "LQR against PPO", body: or_note(compare) },
        Section { id: "limit", heading: "The physical limit", body: limit_doc },
        Section { id: "robust", heading: "Robustness", body: or_note(robust) },
        Section { id: "leaderboard", heading: "Leaderboard", body: or_note(leaderboard) },
        Section { id: "plants", heading: "Further plants", body: or_note(plants.map(|p| body(p.doc()))) },
        Section { id: "demo", heading: "Three controllers, one disturbance", body: demo(rd) },
    ]
}
