//! Bounded work, honest outcomes and exit codes (issue 12): every size a user sets is
//! checked against a stated limit before work starts, negative values reach their option's
//! range check, bad or unreadable input exits 2, and a numerical failure is its own
//! outcome (exit 1, `numerical_failure` in the JSON), not a fall.

mod common;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use common::strider;

fn scratch(name: &str) -> PathBuf {
    common::scratch("limits", name)
}

/// `args` exit 2 quickly, with one error line naming each of `words`, and no Rust debug
/// dump or panic.
fn refused(args: &[&str], words: &[&str]) {
    let t = Instant::now();
    let (code, _, err) = strider(args);
    assert_eq!(code, 2, "strider {args:?}: exit {code}, stderr {err}");
    assert!(
        t.elapsed() < Duration::from_secs(20),
        "strider {args:?} took {:?} before refusing",
        t.elapsed()
    );
    for w in words {
        assert!(err.contains(w), "strider {args:?}: {w:?} not in {err}");
    }
    for bad in ["panicked", "Options {", "Spec {", "unexpected argument"] {
        assert!(!err.contains(bad), "strider {args:?}: {bad:?} in {err}");
    }
}

const CYCLE: [&str; 6] = ["--hip", "-0.3", "--splay", "0.05", "--hip-rate", "1.2"];

fn with_cycle<'a>(cmd: &[&'a str], rest: &[&'a str]) -> Vec<&'a str> {
    let mut v = cmd.to_vec();
    v.extend(CYCLE);
    v.extend(rest);
    v
}

#[test]
fn sizes_are_checked_against_stated_limits_before_work_starts() {
    let d = scratch("sizes");
    let out = d.join("o");
    let o = out.to_str().unwrap();
    // Sample intervals: too fine, zero, or too many rows for the run's time bound.
    refused(
        &with_cycle(&["simple", "walk"], &["--sample-dt", "1e-12", "--out", o]),
        &["sample_dt = 1e-12", "1e-5"],
    );
    refused(
        &[
            "biped",
            "simulate",
            "--scenario",
            "stand",
            "--sample-dt",
            "1e-9",
        ],
        &["sample_dt", "1e-5", "accepted"],
    );
    refused(
        &[
            "biped",
            "walk",
            "--steps",
            "2",
            "--sample-dt",
            "1e-11",
            "--out",
            o,
        ],
        &["sample_dt", "accepted"],
    );
    refused(
        &["biped", "walk", "--sample-dt", "0"],
        &["sample_dt", "accepted"],
    );
    refused(
        &["biped", "walk", "--steps", "5000", "--sample-dt", "1e-4"],
        &["sample_dt", "trajectory rows"],
    );
    // Grids and family tables.
    refused(
        &with_cycle(&["simple", "region"], &["--out", o, "--grid", "100000"]),
        &["grid = 100000", "2 ..= 1000"],
    );
    refused(
        &[
            "simple",
            "family",
            "--hip",
            "-0.3",
            "--splay",
            "0:0.1:1000000",
            "--speed",
            "0.7:1.0:1000000",
        ],
        &["1000000000000", "at most 1000000"],
    );
    refused(
        &[
            "simple",
            "family",
            "--hip",
            "-0.3",
            "--splay",
            "0:NaN:5",
            "--hip-rate",
            "1.2",
        ],
        &["splay = NaN", "finite"],
    );
    // Steps and pushes that would walk nothing or never happen.
    refused(
        &["biped", "walk", "--steps", "0"],
        &["steps = 0", "1 ..= 100000"],
    );
    refused(
        &with_cycle(&["simple", "walk"], &["--steps", "0"]),
        &["steps = 0"],
    );
    refused(
        &["biped", "walk", "--push", "99,0.3,0.1"],
        &["push.step = 99", "0 ..= 19"],
    );
    refused(
        &["biped", "tune", "--generations", "0"],
        &["generations = 0", "1 ..= 1000"],
    );
    // A fixed integration step: its count over the run's time bound is limited too.
    refused(
        &[
            "biped",
            "simulate",
            "--scenario",
            "stand",
            "--duration",
            "10",
            "--fixed-step",
            "1e-12",
            "--out",
            o,
        ],
        &["fixed_step = 1e-12", "fixed steps", "10000000"],
    );
    refused(
        &["biped", "walk", "--steps", "20", "--fixed-step", "1e-9"],
        &["fixed_step = 1e-9", "fixed steps"],
    );
    refused(
        &["biped", "walk", "--fixed-step", "0"],
        &["fixed_step", "accepted"],
    );
    // The demo's walk, the 3D family's level count and a simple walk's push.
    refused(
        &["demo", "--steps", "100000000", "--out", o],
        &["steps = 100000000", "1 ..= 1000"],
    );
    refused(
        &["demo", "--steps", "0", "--out", o],
        &["steps = 0", "1 ..= 1000", "sampled every 0.01 s"],
    );
    let levels = vec!["100"; 201].join(",");
    refused(
        &[
            "biped", "gait", "--mode", "3d", "--levels", &levels, "--out", o,
        ],
        &["levels = 201", "1 ..= 200"],
    );
    refused(
        &[
            "biped",
            "gait",
            "--mode",
            "3d",
            "--halvings",
            "9",
            "--out",
            o,
        ],
        &["halvings = 9", "0 ..= 8"],
    );
    refused(
        &with_cycle(
            &["simple", "walk"],
            &["--steps", "10", "--push", "99,0.3,0.1"],
        ),
        &["push step = 99", "0 ..= 9"],
    );
    assert!(!out.exists(), "a refused run wrote {}", out.display());
}

#[test]
fn negative_values_reach_their_option_and_its_range() {
    refused(
        &["biped", "walk", "--steps", "-1"],
        &["--steps", "-1", ">= 0"],
    );
    refused(&["biped", "walk", "--noise", "-1"], &["noise = -1", ">= 0"]);
    refused(
        &[
            "biped",
            "simulate",
            "--scenario",
            "drop",
            "--duration",
            "-1",
        ],
        &["duration = -1", "0 < duration"],
    );
    refused(
        &["biped", "walk", "--mode", "3d", "--aligner", "-100,13"],
        &["kp = -100", ">= 0"],
    );
    // Signed values keep working without `=`.
    let (code, out, err) = strider(&with_cycle(
        &["simple", "walk"],
        &["--perturb", "-0.1,0", "--steps", "3", "--json"],
    ));
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("steps_taken"), "{out}");
}

#[test]
fn unreadable_or_corrupt_inputs_exit_2() {
    let d = scratch("inputs");
    let missing = d.join("missing.toml");
    let m = missing.to_str().unwrap();
    refused(&["biped", "walk", "--walk-config", m], &["missing.toml"]);
    refused(
        &["biped", "simulate", "--scenario", "drop", "--config", m],
        &["missing.toml"],
    );
    refused(&["replay", m], &["missing.toml"]);
    let bad_value = d.join("walk.toml");
    std::fs::write(&bad_value, "[aligner]\nkp = -5\n").unwrap();
    refused(
        &[
            "biped",
            "walk",
            "--walk-config",
            bad_value.to_str().unwrap(),
        ],
        &["kp = -5"],
    );
    let corrupt = d.join("corrupt.json");
    std::fs::write(&corrupt, "{\"program\": \"strider\", \"args\": [\"simple\"").unwrap();
    refused(&["replay", corrupt.to_str().unwrap()], &["corrupt.json"]);
    // A configuration of another version replays with a warning.
    let old = d.join("old.json");
    std::fs::write(
        &old,
        r#"{"program": "strider", "version": "0.0.1", "args": ["simplest", "cycle", "--slope", "0.004", "--json"]}"#,
    )
    .unwrap();
    let (code, _, err) = strider(&["replay", old.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning") && err.contains("0.0.1"), "{err}");
}

#[test]
fn a_hand_edited_family_is_refused_not_a_panic() {
    let d = scratch("family");
    let text = include_str!("../../strider-walk/data/family3d.json");
    let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
    // One gain row short: the walk must not zip it silently or index out of range.
    v["gaits"][0]["gain"][1].as_array_mut().unwrap().pop();
    let p = d.join("family.json");
    std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
    refused(
        &[
            "biped",
            "walk",
            "--mode",
            "3d",
            "--controller",
            "lqr",
            "--family",
            p.to_str().unwrap(),
            "--steps",
            "1",
        ],
        &["gaits[0].gain", "accepted: 2 x"],
    );
}

#[test]
fn a_numerical_failure_is_its_own_outcome_not_a_fall() {
    // A 1 km step in the floor: the integrator's step size collapses at the contact.
    let (code, out, err) = strider(&[
        "biped",
        "walk",
        "--step-down",
        "3,1e9",
        "--steps",
        "8",
        "--json",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("numerical failure"), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("JSON summary still printed");
    assert!(v["fell"].is_null(), "reported as a fall: {v}");
    let f = &v["numerical_failure"];
    assert!(f["t"].as_f64().unwrap() > 0.0, "{v}");
    assert!(f["reason"].as_str().unwrap().contains("step size"), "{v}");
    // A real fall stays an outcome with exit 0 and no numerical_failure key.
    let (code, out, err) = strider(&[
        "biped", "walk", "--push", "2,0.3,3", "--mode", "3d", "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(!v["fell"].is_null(), "{v}");
    assert!(v.get("numerical_failure").is_none(), "{v}");
    // Parameters far outside the validated range are valid but warned about.
    let d = scratch("stiff");
    let k = d.join("k.toml");
    std::fs::write(&k, "[floor]\nk = 1e12\n").unwrap();
    let (code, _, err) = strider(&[
        "biped",
        "simulate",
        "--scenario",
        "drop",
        "--duration",
        "0.05",
        "--config",
        k.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning") && err.contains("floor.k = 1e12"),
        "{err}"
    );
}
