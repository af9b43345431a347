//! Every command line the README shows parses with this build (issue 18: "a renamed flag or
//! subcommand fails the suite instead of the reader"). Each `polebench …` or `cargo run … --
//! …` line, in a code block (with `\` continuations joined, comments and shell variables
//! resolved) or in an inline code span, is run as this binary with its own subcommand and flags
//! and `--help` appended: clap checks every subcommand, flag and value before it reaches
//! `--help`, so an unknown one exits 2, while a line that parses prints help and does no work.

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

#[test]
fn every_command_line_in_the_readme_parses() {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let lines = lines_of(&readme);
    assert!(lines.len() >= 30, "only {} command lines found: the extraction is broken", lines.len());
    assert!(lines.iter().any(|(_, a, _)| a == &["reproduce"]), "the README's main command is not among them");
    let mut failures = Vec::new();
    for (at, args, prose) in &lines {
        let o = Command::new(env!("CARGO_BIN_EXE_polebench")).args(args).arg("--help").output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        // Prose naming a flag without its value still names a flag that exists.
        let named_only = *prose && err.starts_with("error: a value is required for");
        if !o.status.success() && !named_only {
            failures.push(format!(
                "README.md:{at}: polebench {}: {}",
                args.join(" "),
                err.lines().next().unwrap_or("")
            ));
        }
    }
    println!("{} README command lines parsed", lines.len());
    assert!(
        failures.is_empty(),
        "{} of {} README command lines do not parse:\n{}",
        failures.len(),
        lines.len(),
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
