//! The MuJoCo plant, asserted: V1/V2 against the closed form, the energy table on MuJoCo, and
//! every error path (bad model, NaN control, NaN state, wrong model shape).
#![cfg(feature = "mujoco")]

use polebench::cartpole::engine::Dynamics;
use polebench::cartpole::{semi_implicit_euler, Params};
use polebench::checks::mujoco as mj_checks;
use polebench::mujoco::cartpole::MjCartPole;
use polebench::mujoco::{Data, Model};
use polebench::Error;

fn assert_pass(id: &str) {
    let checks = mj_checks::run_all(0.05);
    let c = checks.iter().find(|c| c.id == id).unwrap_or_else(|| panic!("no check {id}"));
    assert!(c.pass, "check {id} failed: {} measured {} (bound {})", c.what, c.measured, c.bound);
}

#[test]
fn every_mujoco_check_runs_and_passes() {
    let checks = mj_checks::run_all(0.05);
    for c in &checks {
        assert!(c.not_run.is_none(), "check {} did not run with the feature on: {}", c.id, c.measured);
        assert!(c.pass, "check {} failed: {} measured {} (bound {})", c.id, c.what, c.measured, c.bound);
    }
    for id in ["V1", "V2", "E5", "E6", "G2", "T2"] {
        assert_pass(id);
    }
}

#[test]
fn v1_and_v2_are_within_1e13() {
    let checks = mj_checks::run_all(0.05);
    for id in ["V1", "V2"] {
        let c = checks.iter().find(|c| c.id == id).unwrap();
        let v = c.value.expect("V1/V2 carry their measured value");
        assert!(v.is_finite() && v <= 1e-13, "{id}: {v:e}");
    }
}

#[test]
fn one_step_matches_the_closed_form_from_a_fixed_state() {
    let m = Model::cartpole().unwrap();
    assert_eq!((m.nq(), m.nv(), m.nu()), (2, 2, 1));
    assert_eq!(m.timestep(), 0.02);
    let mut cp = MjCartPole::new(&m).unwrap();
    let s = [0.3, -1.2, 0.15, 2.0];
    let a = cp.step(&s, 7.5).unwrap();
    let b = semi_implicit_euler(&Params::default(), &s, 7.5);
    for i in 0..4 {
        assert!((a[i] - b[i]).abs() <= 1e-14, "component {i}: {} vs {}", a[i], b[i]);
    }
}

#[test]
fn nan_control_is_an_error_not_a_reset() {
    let m = Model::cartpole().unwrap();
    let mut cp = MjCartPole::new(&m).unwrap();
    let err = cp.step(&[0.0, 0.0, 0.05, 0.0], f64::NAN).unwrap_err();
    assert!(matches!(err, Error::Numerical(_)), "{err}");
    let msg = err.to_string();
    assert!(msg.contains("ctrl"), "the error names the control: {msg}");
    // A later good step works again: the error did not poison the data.
    assert!(cp.step(&[0.0, 0.0, 0.05, 0.0], 1.0).is_ok());
}

#[test]
fn nan_state_is_an_error_not_a_reset() {
    let m = Model::cartpole().unwrap();
    let mut cp = MjCartPole::new(&m).unwrap();
    let err = cp.step(&[0.0, f64::NAN, 0.05, 0.0], 0.0).unwrap_err();
    assert!(matches!(err, Error::Numerical(_)), "{err}");
    assert!(err.to_string().contains("qvel"), "{err}");
    let err = cp.step(&[f64::INFINITY, 0.0, 0.05, 0.0], 0.0).unwrap_err();
    assert!(err.to_string().contains("qpos"), "{err}");
}

#[test]
fn forward_reports_a_bad_state_too() {
    let m = Model::cartpole().unwrap();
    let mut d = Data::new(&m).unwrap();
    d.qpos_mut()[1] = f64::NAN;
    assert!(d.forward().is_err());
}

#[test]
fn a_broken_model_is_an_invalid_input_error_naming_the_model() {
    let err = Model::from_xml_str("<mujoco><worldbody><body></mujoco>", "broken.xml").err().unwrap();
    assert!(matches!(err, Error::InvalidInput { .. }), "{err}");
    assert!(err.to_string().contains("broken.xml"), "{err}");
    let err = Model::from_xml_file(std::path::Path::new("/nonexistent/model.xml")).err().unwrap();
    assert!(err.to_string().contains("/nonexistent/model.xml"), "{err}");
}

#[test]
fn a_model_of_the_wrong_shape_is_refused() {
    let xml =
        r#"<mujoco><worldbody><body><joint type="hinge"/><geom size="0.1"/></body></worldbody></mujoco>"#;
    let m = Model::from_xml_str(xml, "pendulum").unwrap();
    let err = MjCartPole::new(&m).err().unwrap();
    assert!(err.to_string().contains("nq = 2"), "{err}");
}

#[test]
fn the_model_loads_from_a_file_as_well_as_from_the_built_in_string() {
    let dir = std::env::temp_dir().join(format!("polebench-mj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cartpole.xml");
    std::fs::write(&path, polebench::mujoco::CARTPOLE_XML).unwrap();
    let m = Model::from_xml_file(&path).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let mut a = MjCartPole::new(&m).unwrap();
    let m2 = Model::cartpole().unwrap();
    let mut b = MjCartPole::new(&m2).unwrap();
    let s = [0.1, 0.2, -0.1, 0.4];
    assert_eq!(a.step(&s, 3.0).unwrap(), b.step(&s, 3.0).unwrap());
}
