//! `polebench serve`'s one source of truth: an episode served for a cell of a region-of-attraction
//! map ends as the map says, for every cell of LQR's map and of a policy's (`compare.json`'s maps,
//! written by the real `compare` on a coarse grid).

#[path = "common/compared.rs"]
mod compared;

use polebench::watch::{episode, Catalogue, Request};

#[test]
fn every_cell_of_each_map_ends_as_the_map_says() {
    let dir = tempfile::tempdir().unwrap();
    compared::compared_runs(dir.path(), 11);
    let cat = Catalogue::open(dir.path()).unwrap();
    let ids: Vec<&str> = cat.entries.iter().map(|e| e.id.as_str()).collect();
    assert_eq!(ids, ["lqr", "ppo-seed-3", "ppo-seed-5"]);
    let mut mixed = 0;
    for e in &cat.entries {
        let mut survived = 0;
        for (j, &x_dot0) in cat.ys.iter().enumerate() {
            for (i, &theta_dot0) in cat.xs.iter().enumerate() {
                let t = episode(e.controller.as_ref(), &Request::nominal(theta_dot0, x_dot0)).unwrap();
                assert_eq!(t.survived, e.survive[j][i], "{} at θ̇₀ = {theta_dot0}, ẋ₀ = {x_dot0}", e.id);
                assert_eq!(t.states.len() as u32, t.failed_at.unwrap_or(500) + 1);
                survived += usize::from(t.survived);
            }
        }
        let cells = cat.xs.len() * cat.ys.len();
        assert!(survived <= cells);
        mixed += usize::from(survived > 0 && survived < cells);
    }
    // LQR's map has both outcomes on this grid (its basin ends inside [−5, 5]²).
    assert!(mixed >= 1, "no map with both outcomes: the test would not tell a wrong episode");
    let Err(e) = cat.entry("nope") else { panic!("an unknown id was found") };
    assert!(e.to_string().contains("lqr, ppo-seed-3, ppo-seed-5"), "{e}");
}
