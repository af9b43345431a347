//! Build script: only with the `mujoco` feature, the C accessor shim in `csrc/` compiled and the
//! system MuJoCo linked. A default build needs no MuJoCo.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    #[cfg(feature = "mujoco")]
    mujoco::build();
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
