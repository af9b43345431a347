//! No import cycle between the modules of any crate. The crates themselves are layered by Cargo
//! (an upward import does not compile); inside a crate nothing stops one, so this test reads
//! every source file's paths (`crate::…`, `super::…`, `self::…`, in `use` lines and in code) and
//! fails on a cycle among sibling modules. A module using its own descendant or ancestor is
//! containment, not an edge; a use of `a::b` from `c::d` is an edge between the siblings `a` and
//! `c` under their common parent. Test modules (`#[cfg(test)] mod …`) are left out: what a test
//! borrows to check a module is not part of the module's design. Comments and strings are
//! skipped by a small lexer.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// One crate's sources: its `src` directory, and which of its files belong to it.
struct Crate {
    name: String,
    src: PathBuf,
    /// A file (relative to `src`) belongs to this crate.
    owns: fn(&str) -> bool,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn crates() -> Vec<Crate> {
    let mut out = vec![
        Crate {
            name: "polebench (lib)".into(),
            src: root().join("src"),
            owns: |f| f != "main.rs" && !f.starts_with("cli/"),
        },
        Crate {
            name: "polebench (bin)".into(),
            src: root().join("src"),
            owns: |f| f == "main.rs" || f.starts_with("cli/"),
        },
    ];
    let mut dirs: Vec<PathBuf> =
        std::fs::read_dir(root().join("crates")).unwrap().flatten().map(|e| e.path()).collect();
    dirs.sort();
    for d in dirs {
        out.push(Crate {
            name: d.file_name().unwrap().to_string_lossy().into(),
            src: d.join("src"),
            owns: |_| true,
        });
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file relative to `src` (`basin/schedule.rs` → `basin::schedule`).
fn module_of(rel: &str) -> Vec<String> {
    let mut parts: Vec<String> = rel.trim_end_matches(".rs").split('/').map(String::from).collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib" | "main")) {
        parts.pop();
    }
    parts
}

/// The code of a source file with comments removed and every string and character literal
/// emptied, so that what is left is paths and punctuation.
fn code_only(text: &str) -> String {
    let b = text.as_bytes();
    let (mut out, mut i) = (String::with_capacity(text.len()), 0);
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            i = text[i..].find('\n').map_or(b.len(), |n| i + n);
        } else if b[i..].starts_with(b"/*") {
            i = text[i + 2..].find("*/").map_or(b.len(), |n| i + 2 + n + 2);
        } else if b[i] == b'r' && (i == 0 || !ident(b[i - 1])) && matches!(b.get(i + 1), Some(b'"' | b'#')) {
            let hashes = b[i + 1..].iter().take_while(|&&c| c == b'#').count();
            if b.get(i + 1 + hashes) != Some(&b'"') {
                out.push('r');
                i += 1;
                continue;
            }
            let close = format!("\"{}", "#".repeat(hashes));
            let start = i + 2 + hashes;
            i = text[start..].find(&close).map_or(b.len(), |n| start + n + close.len());
            out.push_str("\"\"");
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if b[i] == b'\'' {
            // A character literal ('x', '\n', '\u{1F600}'), not a lifetime ('a).
            let end = if b.get(i + 1) == Some(&b'\\') {
                text[i + 2..].find('\'').map(|n| i + 2 + n)
            } else {
                text[i + 1..].char_indices().nth(1).filter(|&(_, c)| c == '\'').map(|(n, _)| i + 1 + n)
            };
            match end {
                Some(e) => {
                    out.push_str("' '");
                    i = e + 1;
                }
                None => {
                    out.push('\'');
                    i += 1;
                }
            }
        } else {
            let c = text[i..].chars().next().unwrap();
            out.push(c);
            i += c.len_utf8();
        }
    }
    out
}

/// `code` without its `#[cfg(test)]` modules.
fn without_tests(code: &str) -> String {
    let mut s = code.to_string();
    while let Some(at) = s.find("#[cfg(test)]") {
        let rest = &s[at + "#[cfg(test)]".len()..];
        let head = rest.trim_start();
        let is_mod =
            head.starts_with("mod ") || head.starts_with("pub mod ") || head.starts_with("pub(crate) mod ");
        let Some(open) = rest.find('{').filter(|_| is_mod && !rest[..rest.find('{').unwrap()].contains(';'))
        else {
            // Not a test module (a test-only item): drop the attribute and keep going.
            s.replace_range(at..at + "#[cfg(test)]".len(), "");
            continue;
        };
        let (mut depth, mut end) = (0usize, None);
        for (k, c) in rest[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = Some(at + "#[cfg(test)]".len() + open + k + 1);
                        break;
                    }
                }
                _ => {}
            }
        }
        s.replace_range(at..end.expect("balanced braces"), "");
    }
    s
}

/// Every path a use tree names, as segments (`a::{b, c::d}` → `a::b`, `a::c::d`).
fn leaves(tree: &str) -> Vec<Vec<String>> {
    fn parse(s: &[char], i: &mut usize, prefix: &[String], out: &mut Vec<Vec<String>>) {
        let skip = |i: &mut usize| {
            while *i < s.len() && s[*i].is_whitespace() {
                *i += 1;
            }
        };
        let mut prefix = prefix.to_vec();
        loop {
            skip(i);
            if *i < s.len() && s[*i] == '{' {
                *i += 1;
                loop {
                    parse(s, i, &prefix, out);
                    skip(i);
                    match s.get(*i) {
                        Some(',') => {
                            *i += 1;
                            skip(i);
                            if s.get(*i) == Some(&'}') {
                                *i += 1;
                                return;
                            }
                        }
                        Some('}') => {
                            *i += 1;
                            return;
                        }
                        _ => return,
                    }
                }
            }
            let start = *i;
            while *i < s.len() && (s[*i].is_alphanumeric() || s[*i] == '_' || s[*i] == '*') {
                *i += 1;
            }
            let word: String = s[start..*i].iter().collect();
            if word.is_empty() {
                return;
            }
            if s.get(*i) == Some(&':') && s.get(*i + 1) == Some(&':') {
                *i += 2;
                prefix.push(word);
                continue;
            }
            if word != "*" {
                prefix.push(word);
            }
            // `as name` belongs to the leaf, not the path.
            skip(i);
            if s[*i..].starts_with(&['a', 's']) && s.get(*i + 2).is_some_and(|c| c.is_whitespace()) {
                *i += 2;
                skip(i);
                while *i < s.len() && (s[*i].is_alphanumeric() || s[*i] == '_') {
                    *i += 1;
                }
            }
            out.push(prefix);
            return;
        }
    }
    let chars: Vec<char> = tree.chars().collect();
    let mut out = Vec::new();
    parse(&chars, &mut 0, &[], &mut out);
    out
}

/// The module paths (absolute in the crate) that `code`, the code of module `here`, refers to.
fn references(code: &str, here: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for base in ["crate::", "super::", "self::"] {
        let mut from = 0;
        while let Some(k) = code[from..].find(base) {
            let at = from + k;
            from = at + base.len();
            let before = code[..at].chars().next_back();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':' || c == '$') {
                continue;
            }
            let rest = &code[at + base.len()..];
            // The tree: up to the end of the path (a `use` tree runs to its `;`).
            let end = if rest.starts_with('{')
                || rest
                    .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                    .next()
                    .is_some_and(|p| p.ends_with("::"))
            {
                rest.find(';').unwrap_or(rest.len())
            } else {
                rest.find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':')).unwrap_or(rest.len())
            };
            for leaf in leaves(&rest[..end]) {
                let mut path: Vec<String> = match base {
                    "crate::" => Vec::new(),
                    "super::" => here[..here.len().saturating_sub(1)].to_vec(),
                    _ => here.to_vec(),
                };
                let mut segs = leaf.as_slice();
                while segs.first().is_some_and(|s| s == "super") {
                    path.pop();
                    segs = &segs[1..];
                }
                path.extend(segs.iter().cloned());
                out.push(path);
            }
        }
    }
    out
}

/// Edges between sibling modules, keyed by their parent: `parent → {(from, to, why)}`.
type Edges = BTreeMap<Vec<String>, BTreeSet<(String, String, String)>>;

fn sibling_edges(c: &Crate) -> Edges {
    let mut files = Vec::new();
    rust_files(&c.src, &mut files);
    let mut modules: BTreeMap<Vec<String>, String> = BTreeMap::new();
    for f in &files {
        let rel = f.strip_prefix(&c.src).unwrap().to_string_lossy().replace('\\', "/");
        if (c.owns)(&rel) {
            modules.insert(module_of(&rel), without_tests(&code_only(&std::fs::read_to_string(f).unwrap())));
        }
    }
    let mut edges = Edges::new();
    for (here, code) in &modules {
        for path in references(code, here) {
            let Some(target) =
                (1..=path.len()).rev().map(|k| path[..k].to_vec()).find(|p| modules.contains_key(p))
            else {
                continue;
            };
            let common = here.iter().zip(&target).take_while(|(a, b)| a == b).count();
            if common == here.len() || common == target.len() {
                continue;
            }
            edges.entry(here[..common].to_vec()).or_default().insert((
                here[common].clone(),
                target[common].clone(),
                format!("{} uses {}", here.join("::"), target.join("::")),
            ));
        }
    }
    edges
}

/// The cycles among one parent's children: each strongly connected set of more than one module.
fn cycles(edges: &BTreeSet<(String, String, String)>) -> Vec<BTreeSet<String>> {
    let mut next: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    for (a, b, _) in edges {
        next.entry(a).or_default().insert(b);
    }
    let reach = |from: &str| {
        let (mut seen, mut todo) = (BTreeSet::new(), vec![from]);
        while let Some(v) = todo.pop() {
            for &w in next.get(v).into_iter().flatten() {
                if seen.insert(w) {
                    todo.push(w);
                }
            }
        }
        seen
    };
    let mut out: Vec<BTreeSet<String>> = Vec::new();
    for &v in next.keys() {
        let from_v = reach(v);
        if !from_v.contains(v) || out.iter().any(|c| c.contains(v)) {
            continue;
        }
        let scc: BTreeSet<String> =
            from_v.iter().filter(|w| reach(w).contains(v)).map(|w| w.to_string()).collect();
        out.push(scc);
    }
    out
}

#[test]
fn no_module_imports_its_way_back_to_itself() {
    let mut found = Vec::new();
    let mut edge_count = 0;
    for c in crates() {
        for (parent, edges) in sibling_edges(&c) {
            edge_count += edges.len();
            for cycle in cycles(&edges) {
                let why: Vec<&str> = edges
                    .iter()
                    .filter(|(a, b, _)| cycle.contains(a) && cycle.contains(b))
                    .map(|(_, _, w)| w.as_str())
                    .collect();
                let at = if parent.is_empty() { "the crate root".into() } else { parent.join("::") };
                found.push(format!("{}, under {at}: {:?} ({})", c.name, cycle, why.join("; ")));
            }
        }
    }
    assert!(edge_count > 100, "only {edge_count} edges between sibling modules: the reader found too little");
    assert!(found.is_empty(), "import cycles between modules:\n{}", found.join("\n"));
}

#[test]
fn the_reader_sees_paths_and_not_comments_or_strings() {
    let code = code_only(
        "use crate::a::{b, c::d as e};\n// crate::x::y\nlet s = \"crate::z\"; let c = '{';\nfn f<'a>() { super::q::r(); }",
    );
    let refs = references(&code, &["m".to_string(), "n".to_string()]);
    let names: Vec<String> = refs.iter().map(|r| r.join("::")).collect();
    assert_eq!(names, ["a::b", "a::c::d", "m::q::r"]);
    let cut = without_tests("fn a() {}\n#[cfg(test)]\nmod tests { use crate::x; fn b() { {} } }\nfn c() {}");
    assert!(!cut.contains("crate::x") && cut.contains("fn c()"), "{cut}");
    // A cycle of three, and a chain that is none.
    let e = |a: &str, b: &str| (a.to_string(), b.to_string(), String::new());
    let three: BTreeSet<_> = [e("a", "b"), e("b", "c"), e("c", "a"), e("c", "d")].into();
    assert_eq!(cycles(&three), vec![BTreeSet::from(["a".to_string(), "b".into(), "c".into()])]);
    assert!(cycles(&[e("a", "b"), e("b", "c")].into()).is_empty());
}
