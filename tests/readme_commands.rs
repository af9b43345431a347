//! Every command line the README and the documentation show parses with this build (issue 18:
//! "a renamed flag or subcommand fails the suite instead of the reader"). Each `polebench …` or
//! `cargo run … -- …` line of README.md, of every `docs/*.md` page and of python/README.md, in a
//! code block (with `\` continuations joined, comments and shell variables resolved) or in an
//! inline code span, is run as this binary with its own subcommand and flags and `--help`
//! appended: clap checks every subcommand, flag and value before it reaches `--help`, so an
//! unknown one exits 2, while a line that parses prints help and does no work. A command moved
//! from the README into a page is checked there.

use std::path::Path;
use std::process::Command;

/// The arguments of every command line in `readme`, with where each came from.
fn command_lines(readme: &str) -> Vec<(usize, Vec<String>)> {
    lines_of(readme).into_iter().map(|(at, args, _)| (at, args)).collect()
}

/// [`command_lines`], each marked `true` when it came from an inline span in prose (which may
/// name a flag without its value: `polebench report --readme-figures`).
fn lines_of(readme: &str) -> Vec<(usize, Vec<String>, bool)> {
    let mut out = Vec::new();
    let mut in_block = false;
    let mut shell = true;
    let mut pending: Option<(usize, String)> = None;
    for (i, line) in readme.lines().enumerate() {
        if let Some(info) = line.trim_start().strip_prefix("```") {
            // Shell blocks (and unlabelled ones) hold command lines; a Python block does not.
            shell = in_block || matches!(info.trim(), "" | "sh" | "bash" | "console");
            in_block = !in_block;
            continue;
        }
        if in_block && !shell {
            continue;
        }
        if in_block {
            let text = match pending.take() {
                Some((at, head)) => (at, format!("{head} {}", line.trim())),
                None => (i + 1, line.trim().to_string()),
            };
            if let Some(head) = text.1.strip_suffix('\\') {
                pending = Some((text.0, head.to_string()));
                continue;
            }
            let code = text.1.split(" #").next().unwrap_or_default();
            out.extend(arguments(code).map(|a| (text.0, a, false)));
        } else {
            for span in line.split('`').skip(1).step_by(2) {
                out.extend(arguments(span).map(|a| (i + 1, a, true)));
            }
        }
    }
    out
}

/// The polebench arguments of one shell line, if it runs polebench.
fn arguments(code: &str) -> Option<Vec<String>> {
    let words: Vec<&str> = code.split_whitespace().collect();
    let start = if let Some(p) = words.iter().position(|w| *w == "polebench") {
        p + 1
    } else if words.contains(&"cargo") && words.contains(&"run") {
        words.iter().position(|w| *w == "--")? + 1
    } else {
        return None;
    };
    // GNU parallel's argument list (`::: 0 1 2 3`) is parallel's, not polebench's.
    let end = words.iter().position(|w| *w == ":::").unwrap_or(words.len()).max(start);
    let args: Vec<String> = words[start..end]
        .iter()
        .map(|w| match *w {
            // Shell variables and GNU parallel's placeholder stand for a shard number.
            w if w.contains('$') || w.contains("{}") => w
                .replace("$SLURM_ARRAY_TASK_ID", "0")
                .replace("$SLURM_ARRAY_TASK_COUNT", "8")
                .replace("{}", "0"),
            w => w.to_string(),
        })
        .collect();
    // A span that names a command in prose (`polebench`, `polebench study`) is still a line to
    // parse; one ending in a placeholder (`DIR…`) is the reference syntax, not an example.
    (!args.iter().any(|a| a.contains('…'))).then_some(args)
}

/// The files whose command lines are checked, relative to the repository: README.md, every
/// `docs/*.md` page (sorted) and python/README.md.
fn documents() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut pages: Vec<String> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("docs/{n}"))
        .collect();
    pages.sort();
    let mut all = vec!["README.md".to_string()];
    all.extend(pages);
    all.push("python/README.md".to_string());
    all
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)).unwrap()
}

/// Every command line of `rel` through this binary with `--help`; the failures, each with its
/// file and line, and how many lines were run.
fn check(rel: &str) -> (usize, Vec<String>) {
    let lines = lines_of(&read(rel));
    let mut failures = Vec::new();
    for (at, args, prose) in &lines {
        let o = Command::new(env!("CARGO_BIN_EXE_polebench")).args(args).arg("--help").output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        // Prose naming a flag without its value still names a flag that exists.
        let named_only = *prose && err.starts_with("error: a value is required for");
        if !o.status.success() && !named_only {
            failures.push(format!(
                "{rel}:{at}: polebench {}: {}",
                args.join(" "),
                err.lines().next().unwrap_or("")
            ));
        }
    }
    (lines.len(), failures)
}

#[test]
fn every_command_line_in_the_readme_parses() {
    let readme = lines_of(&read("README.md"));
    assert!(
        readme.iter().any(|(_, a, _)| a == &["reproduce"]),
        "the README's main command is not among them"
    );
    assert!(
        readme.iter().any(|(_, a, _)| a == &["reproduce", "--quick"]),
        "the README no longer shows reproduce --quick"
    );
    let (n, failures) = check("README.md");
    println!("{n} README command lines parsed");
    assert!(
        failures.is_empty(),
        "{} of {n} README command lines do not parse:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn every_command_line_in_the_docs_parses() {
    let mut total = 0;
    let mut failures = Vec::new();
    for rel in documents() {
        let (n, f) = check(&rel);
        println!("{rel}: {n} command lines parsed");
        total += n;
        failures.extend(f);
    }
    // The README alone showed 56 before its commands moved into docs/ (87 over every page when
    // they moved): fewer than 50 means the extraction, or the list of pages, is broken.
    assert!(total >= 50, "only {total} command lines found in {:?}: the extraction is broken", documents());
    // Each topic page that shows a shell block shows polebench in it.
    for page in [
        "docs/plant.md",
        "docs/lqr.md",
        "docs/ppo.md",
        "docs/study.md",
        "docs/distributed.md",
        "docs/compare.md",
    ] {
        assert!(
            !lines_of(&read(page)).is_empty(),
            "{page} shows no command line: moved or extraction broken"
        );
    }
    assert!(
        failures.is_empty(),
        "{} of {total} documented command lines do not parse:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The extraction itself, on lines of each kind (so a test that finds nothing cannot pass).
#[test]
fn the_extraction_finds_each_kind_of_line() {
    let text = "x `polebench study --mode robust` y\n```sh\ncargo run --release -- lqr --q 1,1,1,1   # c\n\
                polebench study --mode all \\\n    --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT\n\
                parallel -j4 polebench study --shard {}/4 ::: 0 1\ncargo run --release --example e\n```\n\
                `polebench study merge DIR…`\n```python\nimport polebench\n```\n";
    let got: Vec<Vec<String>> = command_lines(text).into_iter().map(|(_, a)| a).collect();
    let want: Vec<Vec<&str>> = vec![
        vec!["study", "--mode", "robust"],
        vec!["lqr", "--q", "1,1,1,1"],
        vec!["study", "--mode", "all", "--shard", "0/8"],
        vec!["study", "--shard", "0/4"],
    ];
    assert_eq!(got, want);
}
