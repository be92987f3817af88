//! The CLI's JSON contract and exit codes: other tools call these commands exactly so.

mod common;
use common::strider;

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = strider(args);
    assert_eq!(code, 0, "strider {args:?} failed: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("not JSON ({e}): {out}"))
}

const CYCLE: [&str; 6] = ["--hip", "-0.3", "--splay", "0.05", "--hip-rate", "1.2"];

#[test]
fn simple_cycle_json_has_the_documented_keys() {
    let mut args = vec!["simple", "cycle"];
    args.extend(CYCLE);
    args.push("--json");
    let v = json(&args);
    for k in [
        "x_star",
        "u_star",
        "step_time",
        "step_length",
        "step_width",
        "speed",
        "pushoff_rate",
        "energy_loss",
        "min_leg_force",
        "A",
        "B",
        "eigenvalues",
        "residual",
    ] {
        assert!(v.get(k).is_some(), "missing key {k}");
    }
    assert_eq!(
        v["x_star"][1].as_f64(),
        Some(1.2),
        "--hip-rate sets x_star[1]"
    );
    assert_eq!(v["x_star"][0].as_f64(), Some(-0.3));
    assert_eq!(v["A"].as_array().unwrap().len(), 4);
    assert_eq!(v["A"][0].as_array().unwrap().len(), 4);
    assert_eq!(v["B"].as_array().unwrap().len(), 4);
    assert_eq!(v["B"][0].as_array().unwrap().len(), 2);
    let ev = v["eigenvalues"].as_array().unwrap();
    assert_eq!(ev.len(), 4);
    assert_eq!(
        ev[0].as_array().unwrap().len(),
        2,
        "eigenvalues are [re, im]"
    );
    assert!(v["residual"].as_f64().unwrap() < 1e-11);
    // The step length is 2 l cos u2 |sin u1|.
    let sl = 2.0 * 0.05f64.cos() * 0.3f64.sin();
    assert!((v["step_length"].as_f64().unwrap() - sl).abs() < 1e-12);
}

#[test]
fn bad_input_and_missing_cycles_exit_with_2_and_name_the_value() {
    let (code, _, err) = strider(&[
        "simple",
        "cycle",
        "--hip",
        "-1.7",
        "--splay",
        "0.05",
        "--hip-rate",
        "1.2",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("-1.7"), "{err}");
    let (code, _, err) = strider(&[
        "simple",
        "cycle",
        "--hip",
        "-0.3",
        "--splay",
        "0.05",
        "--hip-rate",
        "1.2",
        "--leg-length",
        "-1",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("leg length") && err.contains("-1"), "{err}");
    let (code, _, err) = strider(&[
        "simple",
        "cycle",
        "--hip",
        "-0.3",
        "--splay",
        "0.05",
        "--hip-rate",
        "0.5",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("no limit cycle"), "{err}");
    let (code, _, err) = strider(&["simplest", "cycle", "--slope", "NaN"]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn walk_json_reports_steps_fall_and_midstance() {
    let mut args = vec!["simple", "walk"];
    args.extend(CYCLE);
    args.extend(["--steps", "40", "--perturb", "0,0.001", "--json"]);
    let v = json(&args);
    assert!(
        v["steps_taken"].as_u64().unwrap() < 40,
        "open loop is laterally unstable"
    );
    assert!(v["fell"]["reason"].is_string(), "{v}");
    assert_eq!(v["final_state"].as_array().unwrap().len(), 4);
    let mut args = vec!["simple", "walk"];
    args.extend(CYCLE);
    args.extend([
        "--steps",
        "40",
        "--perturb",
        "0,0.001",
        "--controller",
        "symmetry-linear",
        "--json",
    ]);
    let v = json(&args);
    assert_eq!(v["steps_taken"].as_u64(), Some(40));
    assert!(v["fell"].is_null());
    let mids = v["midstance_splay_rate"].as_array().unwrap();
    assert_eq!(mids.len(), 40);
    assert!(mids.last().unwrap().as_f64().unwrap().abs() < 1e-6);
}

#[test]
fn design_json_places_poles_and_reports_the_energy_mode() {
    let mut args = vec!["simple", "design"];
    args.extend(CYCLE);
    args.extend(["--poles", "0.2,0.1,-0.1", "--json"]);
    let v = json(&args);
    assert_eq!(v["K"].as_array().unwrap().len(), 2);
    assert_eq!(v["K"][0].as_array().unwrap().len(), 4);
    let cl: Vec<f64> = v["closed_loop_eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e[0].as_f64().unwrap())
        .collect();
    for p in [1.0, 0.2, 0.1, -0.1] {
        assert!(
            cl.iter().any(|&e| (e - p).abs() < 1e-8),
            "{p} not in {cl:?}"
        );
    }
    let unc = v["uncontrollable"].as_array().unwrap();
    assert_eq!(unc.len(), 1);
    assert!((unc[0]["eigenvalue"][0].as_f64().unwrap() - 1.0).abs() < 1e-9);
    // A complex pair is placed as given.
    let mut args = vec!["simple", "design"];
    args.extend(CYCLE);
    args.extend(["--poles", "0.1+0.2i,0.1-0.2i,-0.3", "--json"]);
    let v = json(&args);
    let cl: Vec<(f64, f64)> = v["closed_loop_eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e[0].as_f64().unwrap(), e[1].as_f64().unwrap()))
        .collect();
    for p in [(0.1, 0.2), (0.1, -0.2), (-0.3, 0.0), (1.0, 0.0)] {
        assert!(
            cl.iter().any(|e| (e.0 - p.0).hypot(e.1 - p.1) < 1e-8),
            "{p:?} not in {cl:?}"
        );
    }
    // An unpaired complex pole is a usage error.
    let mut args = vec!["simple", "design"];
    args.extend(CYCLE);
    args.extend(["--poles", "0.1+0.2i,0.1,-0.3", "--json"]);
    assert_eq!(strider(&args).0, 2);
}

#[test]
fn simplest_cycle_json_matches_garcia() {
    let v = json(&["simplest", "cycle", "--slope", "0.009", "--json"]);
    let x: Vec<f64> = v["x_star"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_f64().unwrap())
        .collect();
    let published = [
        0.200310900544287,
        -0.199832473004977,
        0.400621801088574,
        -0.015822999948318,
    ];
    for (a, b) in x.iter().zip(published) {
        assert!((a - b).abs() < 1e-9, "{x:?}");
    }
    assert_eq!(v["eigenvalues"].as_array().unwrap().len(), 4);
    assert!(v["step_time"].as_f64().unwrap() > 3.8);
}

#[test]
fn saved_config_replays_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("strider-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("run.json");
    let mut args = vec!["simple", "walk"];
    args.extend(CYCLE);
    args.extend([
        "--steps",
        "25",
        "--controller",
        "pole",
        "--noise",
        "0.002",
        "--seed",
        "11",
        "--json",
        "--save-config",
    ]);
    let cfg_s = cfg.to_str().unwrap().to_string();
    args.push(&cfg_s);
    let (c1, a, _) = strider(&args);
    let (c2, b, _) = strider(&["replay", &cfg_s]);
    assert_eq!((c1, c2), (0, 0));
    assert_eq!(a, b);
    let (_, c, _) = strider(&{
        let mut v: Vec<&str> = args[..args.len() - 2].to_vec();
        let n = v.len();
        v[n - 2] = "12"; // another seed gives another walk
        v
    });
    assert_ne!(a, c);
    std::fs::remove_dir_all(&dir).ok();
}

/// Every §4.2 variant answers `simple cycle --model NAME --json` with the point walker's keys
/// (A is N x N for its N states) plus the model's own; a flag for another model is a usage
/// error that names the flag.
#[test]
fn variant_cycles_share_the_json_keys() {
    for (model, n) in [
        ("massive-feet", 7),
        ("kneed", 11),
        ("arc-feet", 6),
        ("torso", 9),
        ("point", 4),
    ] {
        let mut args = vec!["simple", "cycle"];
        args.extend(CYCLE);
        args.extend(["--model", model, "--json"]);
        let v = json(&args);
        for k in [
            "x_star",
            "u_star",
            "step_time",
            "speed",
            "A",
            "B",
            "eigenvalues",
            "lambda",
            "residual",
            "model",
            "state",
            "extras",
        ] {
            assert!(v.get(k).is_some(), "{model}: missing key {k}");
        }
        assert_eq!(v["A"].as_array().unwrap().len(), n, "{model}");
        assert_eq!(v["B"][0].as_array().unwrap().len(), 2, "{model}");
        assert_eq!(v["x_star"][1].as_f64(), Some(1.2), "{model}");
        assert!(v["residual"].as_f64().unwrap() < 1e-11, "{model}");
    }
    let mut args = vec!["simple", "cycle"];
    args.extend(CYCLE);
    args.extend(["--model", "torso", "--radius-x", "0.3"]);
    let (code, _, err) = strider(&args);
    assert_eq!(code, 2);
    assert!(err.contains("--radius-x") && err.contains("torso"), "{err}");
    // The bisecting torso rule is a different cycle of the same shape; the rule is the
    // torso's flag only.
    let mut args = vec!["simple", "cycle"];
    args.extend(CYCLE);
    args.extend(["--model", "torso", "--torso-rule", "bisect", "--json"]);
    let v = json(&args);
    assert_eq!(v["A"].as_array().unwrap().len(), 9);
    assert!(v["residual"].as_f64().unwrap() < 1e-11);
    assert!(v["parameters"].as_str().unwrap().contains("Bisect"), "{v}");
    let mut args = vec!["simple", "cycle"];
    args.extend(CYCLE);
    args.extend(["--model", "arc-feet", "--torso-rule", "bisect"]);
    let (code, _, err) = strider(&args);
    assert_eq!(code, 2);
    assert!(
        err.contains("--torso-rule") && err.contains("arc-feet"),
        "{err}"
    );
}

/// `simple turn` turns the travel by the commanded angle; `simple stand` comes to rest.
#[test]
fn turn_and_stand_commands_report_their_outcomes() {
    let v = json(&[
        "simple",
        "turn",
        "--angle",
        "45",
        "--turn-steps",
        "6",
        "--json",
    ]);
    assert!(v["outcome"]["fell"].is_null(), "{v}");
    assert!(v["travel_error"].as_f64().unwrap().abs() < 1e-4);
    assert!((v["travel_after"].as_f64().unwrap() - 45f64.to_radians()).abs() < 1e-4);
    let (code, _, err) = strider(&["simple", "turn", "--turn-steps", "0"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("turn steps"), "{err}");
    let v = json(&["simple", "stand", "--hold", "4", "--json"]);
    assert!(v["slow_down"]["time_still"].as_f64().unwrap() > 2.0, "{v}");
    assert!(v["slowest_gait"]["midstance_hip_rate"].as_f64().unwrap() < 0.02);
}
