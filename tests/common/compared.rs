//! A run directory with `compare.json` written by the real `compare`, for LQR and two untrained
//! checkpoints (seeds 3 and 5), on a coarse grid.

use std::path::Path;
use std::process::Command;

pub fn compared_runs(dir: &Path, roa_points: u32) {
    let baseline = dir.join("study/discrete/baseline");
    std::fs::create_dir_all(&baseline).unwrap();
    let config = polebench::ppo::Config::default();
    for seed in [3u64, 5] {
        let policy = polebench::ppo::Policy::init(&config, seed);
        let path = baseline.join(format!("seed{seed}.safetensors"));
        std::fs::write(path, polebench::ppo::checkpoint_bytes(&policy).unwrap()).unwrap();
    }
    let points = roa_points.to_string();
    let args = ["compare", "--runs", ".", "--seeds", "3,5", "--roa-points", &points];
    let o = Command::new(env!("CARGO_BIN_EXE_polebench")).args(args).current_dir(dir).output().unwrap();
    assert!(o.status.success(), "polebench {args:?}: {}", String::from_utf8_lossy(&o.stderr));
}
