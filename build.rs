//! Build script: the digest of the workspace's sources (`POLEBENCH_SOURCE_DIGEST`). The MuJoCo
//! shim is the plants crate's build script's.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    source_digest::emit();
}

/// A digest of the code a result was measured by, so that a file one build wrote is reused by
/// another only when both are the same code (the leaderboard's reuse of `compare`'s profiles):
/// the crate version alone stays "0.1.0" across every change. FNV-1a over the sorted relative
/// paths and bytes of `src/`, every crate under `crates/`, `Cargo.toml`, `Cargo.lock` and this
/// script — an identity, not a
/// defence against forgery, so no hashing crate is pulled into the build.
mod source_digest {
    use std::path::{Path, PathBuf};

    pub fn emit() {
        let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
        let mut files = Vec::new();
        collect(&root.join("src"), &mut files);
        collect(&root.join("crates"), &mut files);
        files.extend(["Cargo.toml", "Cargo.lock", "build.rs"].map(|f| root.join(f)));
        files.sort();
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for f in &files {
            let Ok(bytes) = std::fs::read(f) else { continue };
            let rel = f.strip_prefix(&root).unwrap_or(f).to_string_lossy().into_owned();
            for b in rel.bytes().chain([0]).chain(bytes).chain([0]) {
                h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
            }
        }
        for watched in ["src", "crates", "Cargo.toml", "Cargo.lock"] {
            println!("cargo:rerun-if-changed={watched}");
        }
        println!("cargo:rustc-env=POLEBENCH_SOURCE_DIGEST={h:016x}");
    }

    fn collect(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                collect(&p, out);
            } else {
                out.push(p);
            }
        }
    }
}
