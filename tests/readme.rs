//! The README opens with what the program wrote: its answer block is `docs/answer.md`, and
//! `polebench report --readme-figures` run on the full `reproduce`'s `compare.json` and
//! `limit.json` (kept as `tests/fixtures/answer/`) writes exactly the committed `docs/answer.md`
//! and `docs/roa.svg`, and the block, and nothing else in the README. Likewise the further
//! plants' block is `docs/plants_answer.md`, which the same command writes from `plants.json`
//! (kept beside them).

use std::path::Path;
use std::process::Command;

const BEGIN: &str = "<!-- answer: written by `polebench report --readme-figures`; do not edit -->";
const END: &str = "<!-- /answer -->";
const PLANTS_BEGIN: &str = "<!-- plants: written by `polebench report --readme-figures`; do not edit -->";
const PLANTS_END: &str = "<!-- /plants -->";

fn repo(rel: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)).unwrap()
}

fn block(readme: &str) -> &str {
    between(readme, BEGIN, END)
}

fn between<'a>(readme: &'a str, begin: &str, end: &str) -> &'a str {
    let a = readme.find(begin).expect("README has the block") + begin.len() + 1;
    &readme[a..readme.find(end).unwrap()]
}

#[test]
fn the_readme_answer_is_the_programs_output() {
    let (readme, answer) = (repo("README.md"), repo("docs/answer.md"));
    assert_eq!(block(&readme), answer);
    let plants = repo("docs/plants_answer.md");
    assert_eq!(between(&readme, PLANTS_BEGIN, PLANTS_END), plants);
    assert!(readme.find(BEGIN).unwrap() < readme.find("## Architecture").unwrap(), "the answer comes first");

    let dir = std::env::temp_dir().join(format!("polebench-readme-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("runs")).unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/answer/compare.json"),
        dir.join("runs/compare.json"),
    )
    .unwrap();
    // Both files are from one full `reproduce` (main e0634d8, 2026-12-16 14:09 UTC, 208 s at load
    // average 1.2): the answer's fractions of the limit come from its limit.json.
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/answer/limit.json"),
        dir.join("runs/limit.json"),
    )
    .unwrap();
    // The plants' measurements behind the README's second block (`polebench plants` in a full
    // `reproduce`).
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/answer/plants.json"),
        dir.join("runs/plants.json"),
    )
    .unwrap();
    let stale = readme.replace(&answer, "stale\n").replace(&plants, "stale plants\n");
    std::fs::write(dir.join("README.md"), &stale).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_polebench"))
        .args(["report", "--runs", "runs", "--readme-figures", "docs", "--readme", "README.md"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |rel: &str| std::fs::read_to_string(dir.join(rel)).unwrap();
    assert_eq!(read("docs/answer.md"), answer);
    assert_eq!(read("docs/roa.svg"), repo("docs/roa.svg"));
    assert_eq!(read("docs/plants_answer.md"), plants);
    assert_eq!(read("README.md"), readme);
    // A README without the block is refused before anything is written.
    std::fs::write(dir.join("README.md"), "# no block\n").unwrap();
    std::fs::remove_dir_all(dir.join("docs")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_polebench"))
        .args(["report", "--runs", "runs", "--readme-figures", "docs", "--readme", "README.md"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!dir.join("docs").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
