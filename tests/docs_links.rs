//! The documentation holds together: every relative Markdown link in README.md, CHANGELOG.md and
//! `docs/*.md` points at a file or directory that exists in the repository (and, for a link into
//! a Markdown page with `#fragment`, at a heading of that page); the README stays a front door
//! of at most 250 lines; and dated measurements stay in docs/performance.md and CHANGELOG.md.

use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// README.md, CHANGELOG.md and every `docs/*.md`, relative to the repository.
fn pages() -> Vec<PathBuf> {
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .map(|p| p.strip_prefix(root()).unwrap().to_path_buf())
        .collect();
    docs.sort();
    let mut all = vec![PathBuf::from("README.md"), PathBuf::from("CHANGELOG.md")];
    all.extend(docs);
    all
}

/// The prose of a Markdown text: fenced code blocks dropped and inline code spans blanked, so
/// that `[x](y)` inside code is not taken for a link.
fn prose(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut fenced = false;
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        let kept: String = line.split('`').step_by(2).collect::<Vec<_>>().join(" ");
        out.push((i + 1, kept));
    }
    out
}

/// The targets of the inline links and images of `text`, with their line numbers.
fn links(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (at, line) in prose(text) {
        let mut rest = line.as_str();
        while let Some(i) = rest.find("](") {
            let after = &rest[i + 2..];
            let Some(end) = after.find(')') else { break };
            let target = after[..end].split_whitespace().next().unwrap_or("").to_string();
            out.push((at, target));
            rest = &after[end..];
        }
    }
    out
}

/// GitHub's anchor for a heading: lower case, code marks and punctuation dropped, spaces as
/// hyphens; a repeated heading gets `-1`, `-2`, ….
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced || !line.starts_with('#') {
            continue;
        }
        let title = line.trim_start_matches('#').trim();
        let slug: String = title
            .to_lowercase()
            .chars()
            .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
            .map(|c| if c == ' ' { '-' } else { c })
            .collect();
        let mut name = slug.clone();
        let mut k = 1;
        while seen.contains(&name) {
            name = format!("{slug}-{k}");
            k += 1;
        }
        seen.insert(name);
    }
    seen
}

/// `base/rel` with `.` and `..` resolved, or `None` when it climbs out of the repository.
fn resolve(base: &Path, rel: &str) -> Option<PathBuf> {
    let mut out = PathBuf::new();
    for c in base.join(rel).components() {
        match c {
            Component::Normal(n) => out.push(n),
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    return None;
                }
            }
            _ => return None,
        }
    }
    Some(out)
}

#[test]
fn every_relative_link_resolves() {
    let mut checked = 0;
    let mut bad = Vec::new();
    for page in pages() {
        let text = std::fs::read_to_string(root().join(&page)).unwrap();
        let dir = page.parent().unwrap_or(Path::new(""));
        for (at, target) in links(&text) {
            if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (path, fragment) = match target.split_once('#') {
                Some((p, f)) => (p, Some(f)),
                None => (target.as_str(), None),
            };
            checked += 1;
            let file = if path.is_empty() { Some(page.clone()) } else { resolve(dir, path) };
            let Some(file) = file.filter(|f| root().join(f).exists()) else {
                bad.push(format!("{}:{at}: {target} does not exist", page.display()));
                continue;
            };
            if let Some(f) = fragment {
                if file.extension().is_some_and(|e| e == "md") {
                    let linked = std::fs::read_to_string(root().join(&file)).unwrap();
                    if !anchors(&linked).contains(f) {
                        bad.push(format!(
                            "{}:{at}: {target}: no heading #{f} in {}",
                            page.display(),
                            file.display()
                        ));
                    }
                }
            }
        }
    }
    println!("{checked} relative links checked");
    assert!(checked >= 50, "only {checked} relative links found: the extraction is broken");
    assert!(bad.is_empty(), "{} broken links:\n{}", bad.len(), bad.join("\n"));
}

#[test]
fn the_extraction_finds_links_outside_code_only() {
    let text = "see [a](docs/a.md) and ![f](docs/roa.svg#x)\n`[no](code.md)` [b](b.md#h) [w](https://x.y)\n\
                ```sh\n[no](block.md)\n```\n";
    let got: Vec<String> = links(text).into_iter().map(|(_, t)| t).collect();
    assert_eq!(got, ["docs/a.md", "docs/roa.svg#x", "b.md#h", "https://x.y"]);
    let a = anchors("# The plant\n## `bench env`: speed\n## The plant\n```sh\n# not a heading\n```\n");
    assert_eq!(a, ["bench-env-speed", "the-plant", "the-plant-1"].map(String::from).into_iter().collect());
}

#[test]
fn the_readme_is_a_front_door() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let n = readme.lines().count();
    assert!(n <= 250, "README.md has {n} lines; move the detail into docs/ (at most 250)");
}

/// A date (`2026-12-17`) or a `UTC` stamp in `line`.
fn dated(line: &str) -> bool {
    let b = line.as_bytes();
    let iso = b.windows(10).any(|w| {
        let d = |i: usize| w[i].is_ascii_digit();
        d(0) && d(1) && d(2) && d(3) && w[4] == b'-' && d(5) && d(6) && w[7] == b'-' && d(8) && d(9)
    });
    iso || line.contains("UTC")
}

#[test]
fn dated_measurements_stay_in_performance_and_the_changelog() {
    let mut found = Vec::new();
    for page in pages() {
        let name = page.to_string_lossy();
        if name == "CHANGELOG.md" || name == "docs/performance.md" {
            continue;
        }
        let text = std::fs::read_to_string(root().join(&page)).unwrap();
        for (i, line) in text.lines().enumerate() {
            if dated(line) {
                found.push(format!("{name}:{}: {line}", i + 1));
            }
        }
    }
    assert!(
        found.is_empty(),
        "dated lines outside docs/performance.md and CHANGELOG.md:\n{}",
        found.join("\n")
    );
}
