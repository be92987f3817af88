//! The example input files of `examples/` (named in the README) stay valid: each is read
//! by the command the README shows it with, and says what it claims.

mod common;

use common::strider;

fn example(name: &str) -> String {
    format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn state_json_is_a_standing_biped_in_free_fall() {
    let (code, out, err) = strider(&["biped", "aba", "--state", &example("state.json"), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let qdd: Vec<f64> = v["qdd"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(qdd.len(), 14);
    // No floor in ABA, no torques, no rotation: every body falls with g, no joint moves.
    assert!((qdd[2] + 9.81).abs() < 1e-9, "{qdd:?}");
    for (i, a) in qdd.iter().enumerate().filter(|(i, _)| *i != 2) {
        assert!(a.abs() < 1e-9, "qdd[{i}] = {a}");
    }
}

#[test]
fn model_and_walk_toml_state_the_3d_defaults() {
    // The commented files spell out defaults: the walk they give is the default walk.
    let base = ["biped", "walk", "--mode", "3d", "--steps", "6", "--json"];
    let (code, default, err) = strider(&base);
    assert_eq!(code, 0, "{err}");
    let mut args = base.to_vec();
    let (m, w) = (example("model.toml"), example("walk.toml"));
    args.extend(["--config", &m, "--walk-config", &w]);
    let (code, out, err) = strider(&args);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("warning"), "{err}");
    assert_eq!(out, default);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["steps_taken"], 6, "{v}");
}
