//! Build script: the digest of the crate's sources (`POLEBENCH_SOURCE_DIGEST`), and only with the
//! `mujoco` feature, the C accessor shim in `csrc/` compiled and the system MuJoCo linked. A
//! default build needs no MuJoCo.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    source_digest::emit();
    #[cfg(feature = "mujoco")]
    mujoco::build();
}

/// A digest of the code a result was measured by, so that a file one build wrote is reused by
/// another only when both are the same code (the leaderboard's reuse of `compare`'s profiles):
/// the crate version alone stays "0.1.0" across every change. FNV-1a over the sorted relative
/// paths and bytes of `src/`, `Cargo.toml`, `Cargo.lock` and this script — an identity, not a
/// defence against forgery, so no hashing crate is pulled into the build.
mod source_digest {
    use std::path::{Path, PathBuf};

    pub fn emit() {
        let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
        let mut files = Vec::new();
        collect(&root.join("src"), &mut files);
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
        for watched in ["src", "Cargo.toml", "Cargo.lock"] {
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

#[cfg(feature = "mujoco")]
mod mujoco {
    use std::path::PathBuf;

    pub fn build() {
        println!("cargo:rerun-if-changed=csrc/mj_shim.c");
        println!("cargo:rerun-if-env-changed=MUJOCO_INCLUDE_DIR");
        println!("cargo:rerun-if-env-changed=MUJOCO_LIB_DIR");
        // The directory that contains `mujoco/mujoco.h`; Debian's libmujoco-dev puts it in /usr/include.
        let include = std::env::var_os("MUJOCO_INCLUDE_DIR").map(PathBuf::from);
        let search = include.clone().unwrap_or_else(|| PathBuf::from("/usr/include"));
        let header = search.join("mujoco").join("mujoco.h");
        if !header.is_file() {
            panic!(
                "\n\nerror: the `mujoco` feature needs MuJoCo's C headers, and {} does not exist.\n\
                 Install them (Debian/Ubuntu: `apt-get install libmujoco-dev`) or set MUJOCO_INCLUDE_DIR to the\n\
                 directory containing `mujoco/mujoco.h` (and MUJOCO_LIB_DIR to the one containing libmujoco.so).\n\n",
                header.display()
            );
        }
        let mut cc = cc::Build::new();
        cc.file("csrc/mj_shim.c").std("c11").warnings(true);
        // MuJoCo 3 replaced mj_makeEmptyFileVFS with mj_addBufferVFS; ask the header, not the version.
        let text = std::fs::read_to_string(&header).unwrap_or_default();
        if text.contains("mj_addBufferVFS") {
            cc.define("PB_HAVE_ADD_BUFFER_VFS", None);
        }
        if let Some(dir) = &include {
            cc.include(dir);
        }
        cc.compile("polebench_mj_shim");
        if let Some(lib) = std::env::var_os("MUJOCO_LIB_DIR") {
            let lib = PathBuf::from(lib);
            println!("cargo:rustc-link-search=native={}", lib.display());
            // So binaries and tests find a non-system libmujoco.so at run time too.
            println!("cargo:rustc-link-arg=-Wl,-rpath,{}", lib.display());
        }
        println!("cargo:rustc-link-lib=dylib=mujoco");
    }
}
