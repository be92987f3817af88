//! The CLI contract of `strider biped model | aba | simulate`: JSON keys, files written,
//! exit codes (2 = bad input, with a message naming the value).

use std::path::{Path, PathBuf};

use nalgebra::{UnitQuaternion, Vector3};
use strider_biped::export::Format;
use strider_biped::{Biped, BipedConfig, Workspace, BODY_NAMES, JOINT_NAMES};

mod common;
use common::strider;

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = strider(args);
    assert_eq!(code, 0, "strider {args:?} failed: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("not JSON ({e}): {out}"))
}

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli_biped_{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn f64s(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("not a number: {x}")))
        .collect()
}

/// Minimal XML well-formedness check (no external parser in this crate): declarations and
/// comments skipped, every start tag closed in order, attribute values quoted. Returns the
/// root element's name and the names of all elements in document order.
fn xml_elements(text: &str) -> Result<(String, Vec<String>), String> {
    let mut stack: Vec<String> = Vec::new();
    let mut all = Vec::new();
    let mut root = None;
    let mut rest = text;
    while let Some(i) = rest.find('<') {
        if !rest[..i].trim().is_empty() && stack.is_empty() {
            return Err(format!("text outside the root: {:?}", &rest[..i]));
        }
        rest = &rest[i..];
        if let Some(r) = rest.strip_prefix("<!--") {
            let e = r.find("-->").ok_or("unclosed comment")?;
            rest = &r[e + 3..];
            continue;
        }
        if let Some(r) = rest.strip_prefix("<?") {
            let e = r.find("?>").ok_or("unclosed declaration")?;
            rest = &r[e + 2..];
            continue;
        }
        let e = rest.find('>').ok_or("unclosed tag")?;
        let tag = &rest[1..e];
        rest = &rest[e + 1..];
        if let Some(name) = tag.strip_prefix('/') {
            match stack.pop() {
                Some(open) if open == name.trim() => {}
                other => return Err(format!("</{name}> closes {other:?}")),
            }
            continue;
        }
        let self_closing = tag.ends_with('/');
        let body = tag.trim_end_matches('/');
        let name = body
            .split_whitespace()
            .next()
            .ok_or("empty tag")?
            .to_string();
        // Attributes: name="value" pairs.
        let mut attrs = body[name.len()..].trim();
        while !attrs.is_empty() {
            let eq = attrs
                .find('=')
                .ok_or(format!("<{name}>: attribute without ="))?;
            let after = attrs[eq + 1..].trim_start();
            if !after.starts_with('"') {
                return Err(format!("<{name}>: unquoted attribute {}", &attrs[..eq]));
            }
            let close = after[1..]
                .find('"')
                .ok_or(format!("<{name}>: unclosed quote"))?;
            attrs = after[close + 2..].trim_start();
        }
        if stack.is_empty() {
            if root.is_some() {
                return Err(format!("second root <{name}>"));
            }
            root = Some(name.clone());
        }
        all.push(name.clone());
        if !self_closing {
            stack.push(name);
        }
    }
    if !stack.is_empty() {
        return Err(format!("unclosed {stack:?}"));
    }
    if !rest.trim().is_empty() {
        return Err(format!("trailing text {rest:?}"));
    }
    Ok((root.ok_or("no root element")?, all))
}

// ---------------------------------------------------------------------------------------
// model

#[test]
fn model_json_has_the_documented_keys() {
    let v = json(&["biped", "model", "--json"]);
    assert_eq!(v["nq"].as_u64(), Some(15));
    assert_eq!(v["nv"].as_u64(), Some(14));
    assert!((v["total_mass"].as_f64().unwrap() - 6.8).abs() < 1e-12);
    assert!((v["standing_hip_height"].as_f64().unwrap() - 1.05).abs() < 1e-12);
    let bodies = v["bodies"].as_array().unwrap();
    assert_eq!(bodies.len(), 9);
    let mut mass = 0.0;
    for (i, b) in bodies.iter().enumerate() {
        assert_eq!(b["name"].as_str(), Some(BODY_NAMES[i]));
        for k in ["parent", "joint", "mass", "com"] {
            assert!(b.get(k).is_some(), "body {i} lacks {k}");
        }
        assert_eq!(f64s(&b["com"]).len(), 3);
        mass += b["mass"].as_f64().unwrap();
        if i == 0 {
            assert!(b["parent"].is_null());
            assert_eq!(b["joint"].as_str(), Some("free_flyer"));
        } else {
            assert_eq!(b["joint"].as_str(), Some(JOINT_NAMES[i - 1]));
        }
    }
    assert!((mass - 6.8).abs() < 1e-12);
    // Each leg is a chain torso -> hip -> upper -> lower -> foot.
    for side in ["left", "right"] {
        let parent = |n: &str| {
            bodies
                .iter()
                .find(|b| b["name"] == format!("{side}_{n}"))
                .unwrap()["parent"]
                .as_str()
                .unwrap()
                .to_string()
        };
        assert_eq!(parent("hip"), "torso");
        assert_eq!(parent("upper_leg"), format!("{side}_hip"));
        assert_eq!(parent("lower_leg"), format!("{side}_upper_leg"));
        assert_eq!(parent("foot"), format!("{side}_lower_leg"));
    }
    let joints: Vec<&str> = v["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j.as_str().unwrap())
        .collect();
    assert_eq!(joints, JOINT_NAMES);
}

#[test]
fn model_export_writes_parseable_files() {
    let dir = scratch("export");
    let lib = Biped::new(BipedConfig::default()).unwrap();
    for (fmt, lib_fmt, root, counts) in [
        ("urdf", Format::Urdf, "robot", [("link", 9), ("joint", 8)]),
        ("mjcf", Format::Mjcf, "mujoco", [("body", 9), ("joint", 8)]),
    ] {
        let path = dir.join(format!("biped.{fmt}"));
        let (code, _, err) = strider(&["biped", "model", "--export", fmt, "--out", s(&path)]);
        assert_eq!(code, 0, "{err}");
        let text = std::fs::read_to_string(&path).unwrap();
        let (r, elements) =
            xml_elements(&text).unwrap_or_else(|e| panic!("{fmt} is not well-formed: {e}"));
        assert_eq!(r, root);
        for (tag, n) in counts {
            let got = elements.iter().filter(|e| *e == tag).count();
            assert_eq!(got, n, "{fmt}: {got} <{tag}>");
        }
        // The file is the library's export (whose round trip tests/export.rs checks).
        assert_eq!(text, lib.export(lib_fmt), "{fmt}");
        for name in BODY_NAMES.iter().chain(JOINT_NAMES.iter()) {
            assert!(
                text.contains(&format!("name=\"{name}\"")),
                "{fmt}: no {name}"
            );
        }
        // Without --out it goes to stdout, identically.
        let (code, out, err) = strider(&["biped", "model", "--export", fmt]);
        assert_eq!(code, 0, "{err}");
        assert_eq!(out, text);
    }
    assert!(
        xml_elements("<a><b></a></b>").is_err(),
        "the checker can fail"
    );
    assert!(xml_elements("<a x=1/>").is_err());
}

// ---------------------------------------------------------------------------------------
// aba

fn write_state(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn state_json(q: &[f64], v: &[f64], tau: &[f64]) -> String {
    serde_json::json!({ "q": q, "v": v, "tau": tau }).to_string()
}

fn generic_state() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let c = UnitQuaternion::from_euler_angles(0.2, -0.3, 0.5).coords;
    let mut q = vec![0.3, -0.1, 0.9, c.x, c.y, c.z, c.w];
    q.extend([0.4, 0.1, 0.7, -0.3, -0.2, 0.05, 0.9, 0.25]);
    let v = vec![
        0.5, -0.2, 0.1, 0.4, -0.7, 0.2, 1.3, -0.4, 0.8, 0.1, -0.9, 0.6, -0.3, 1.1,
    ];
    let tau = vec![2.0, -1.0, 0.5, 0.25, -3.0, 1.5, -0.75, 0.1];
    (q, v, tau)
}

#[test]
fn aba_json_on_a_generic_state() {
    let dir = scratch("aba_generic");
    let (q, v, tau) = generic_state();
    let p = write_state(&dir, "state.json", &state_json(&q, &v, &tau));
    let out = json(&["biped", "aba", "--state", s(&p), "--json"]);
    let qdd = f64s(&out["qdd"]);
    assert_eq!(qdd.len(), 14);
    assert!(qdd.iter().all(|x| x.is_finite()), "{qdd:?}");
    assert!(
        qdd.iter().any(|x| x.abs() > 1e-3),
        "a generic state accelerates"
    );
    // The same numbers as the library with the documented coordinate order. Not bit for
    // bit: serde_json without its `float_roundtrip` feature may parse a number 1 ulp off
    // (it does for this state's quaternion w, 0.9495554075012557), on the way in and out.
    let b = Biped::new(BipedConfig::default()).unwrap();
    let mut ws = Workspace::new(&b);
    let want = b.free_dynamics(&mut ws, &q, &v, &tau).unwrap();
    let scale = want.amax();
    for k in 0..14 {
        assert!(
            (qdd[k] - want[k]).abs() <= 1e-12 * scale,
            "qdd[{k}] = {} vs library {}",
            qdd[k],
            want[k]
        );
    }
    // The TOML state file gives the same.
    let toml_text = format!(
        "q = {:?}\nv = {:?}\ntau = {:?}\n",
        q.as_slice(),
        v.as_slice(),
        tau.as_slice()
    );
    let p = write_state(&dir, "state.toml", &toml_text);
    let out = json(&["biped", "aba", "--state", s(&p), "--json"]);
    for (k, (a, b)) in f64s(&out["qdd"]).iter().zip(&qdd).enumerate() {
        assert!(
            (a - b).abs() <= 1e-12 * scale,
            "TOML state: qdd[{k}] = {a} vs {b}"
        );
    }
}

#[test]
fn aba_upright_at_rest_is_free_fall_in_the_torso_frame() {
    let dir = scratch("aba_free_fall");
    let v = [0.0; 14];
    let tau = [0.0; 8];
    // Upright, and then the torso turned by 90 degrees about x and by a generic rotation:
    // with every joint at zero, at rest and without torques, the whole biped falls freely,
    // so the torso's body-frame linear acceleration is R^T g and nothing turns.
    for rot in [
        UnitQuaternion::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
        UnitQuaternion::from_euler_angles(0.3, -0.8, 1.9),
    ] {
        let c = rot.coords;
        let mut q = vec![0.0, 0.0, 1.0, c.x, c.y, c.z, c.w];
        q.extend([0.0; 8]);
        let p = write_state(&dir, "state.json", &state_json(&q, &v, &tau));
        let out = json(&["biped", "aba", "--state", s(&p), "--json"]);
        let qdd = f64s(&out["qdd"]);
        assert_eq!(qdd.len(), 14);
        let g = rot.inverse() * Vector3::new(0.0, 0.0, -9.81);
        for k in 0..3 {
            assert!((qdd[k] - g[k]).abs() < 1e-12, "{rot:?}: qdd = {qdd:?}");
        }
        for (k, x) in qdd.iter().enumerate().skip(3) {
            assert!(x.abs() < 1e-12, "{rot:?}: qdd[{k}] = {x}");
        }
    }
}

#[test]
fn aba_bad_states_exit_2_naming_the_value() {
    let dir = scratch("aba_bad");
    let (q, v, tau) = generic_state();
    let mut bad_quat = q.clone();
    bad_quat[3..7].copy_from_slice(&[0.0, 0.0, 0.0, 2.0]);
    // q with q[7] (left hip) = NaN, as a TOML and a JSON array.
    let q_nan = |nan: &str| {
        let mut parts: Vec<String> = q.iter().map(|x| format!("{x:?}")).collect();
        parts[7] = nan.into();
        format!("[{}]", parts.join(", "))
    };
    let nan_toml = format!(
        "q = {}\nv = {:?}\ntau = {:?}\n",
        q_nan("nan"),
        v.as_slice(),
        tau.as_slice()
    );
    let nan_json = format!(
        "{{\"q\": {}, \"v\": {:?}, \"tau\": {:?}}}",
        q_nan("NaN"),
        v.as_slice(),
        tau.as_slice()
    );
    let cases: Vec<(&str, String, &[&str])> = vec![
        (
            "q14.json",
            state_json(&q[..14], &v, &tau),
            &["q has 14 entries", "15"],
        ),
        ("nan.toml", nan_toml, &["q[7] = NaN", "finite"]),
        (
            "quat.json",
            state_json(&bad_quat, &v, &tau),
            &["quaternion", "norm 2"],
        ),
        (
            "tau7.json",
            state_json(&q, &v, &tau[..7]),
            &["tau has 7 entries", "8"],
        ),
        (
            "v_nan.toml",
            format!(
                "q = {:?}\nv = [nan, {}]\ntau = {:?}\n",
                q.as_slice(),
                vec!["0.0"; 13].join(", "),
                tau.as_slice()
            ),
            &["v[0] = NaN"],
        ),
        // JSON has no NaN: the file does not parse, and the message names the file.
        ("nan.json", nan_json, &["nan.json"]),
        ("missing_tau.json", r#"{"q":[],"v":[]}"#.into(), &["tau"]),
    ];
    for (name, text, needles) in cases {
        let p = write_state(&dir, name, &text);
        let (code, out, err) = strider(&["biped", "aba", "--state", s(&p), "--json"]);
        assert_eq!(code, 2, "{name}: exit {code}, stderr {err}");
        assert!(out.is_empty(), "{name}: printed {out}");
        for n in needles {
            assert!(err.contains(n), "{name}: {n:?} not in {err:?}");
        }
    }
    let (code, _, _) = strider(&["biped", "aba", "--state", s(&dir.join("absent.json"))]);
    assert_ne!(code, 0);
}

// ---------------------------------------------------------------------------------------
// simulate

const SUMMARY_KEYS: [&str; 21] = [
    "scenario",
    "duration",
    "penetration",
    "normal_force",
    "max_slip_speed",
    "energy_start",
    "energy_end",
    "steps_taken",
    "steps_rejected",
    "rhs_evaluations",
    "jacobians",
    "segments",
    "floor",
    "constraint_solves",
    "impacts",
    "max_penetration",
    "max_drift",
    "foot_travel",
    "slip_distance",
    "fell",
    "events",
];

fn check_summary_keys(v: &serde_json::Value) {
    let obj = v.as_object().expect("summary is an object");
    for k in SUMMARY_KEYS {
        assert!(obj.contains_key(k), "missing key {k}");
    }
    assert_eq!(obj.len(), SUMMARY_KEYS.len(), "keys {:?}", obj.keys());
    assert_eq!(f64s(&v["penetration"]).len(), 2);
    assert_eq!(f64s(&v["normal_force"]).len(), 2);
    for k in [
        "steps_taken",
        "steps_rejected",
        "rhs_evaluations",
        "jacobians",
        "segments",
    ] {
        assert!(v[k].as_u64().is_some(), "{k} is a count: {}", v[k]);
    }
    assert!(v["events"].is_array());
}

#[test]
fn simulate_drop_on_the_rigid_floor_rests_on_it_with_half_the_weight_per_foot() {
    let v = json(&[
        "biped",
        "simulate",
        "--scenario",
        "drop",
        "--floor",
        "rigid",
        "--json",
    ]);
    check_summary_keys(&v);
    assert_eq!(v["floor"].as_str(), Some("rigid"));
    assert!(v["fell"].is_null(), "{}", v["fell"]);
    let half = 6.8 * 9.81 / 2.0;
    for d in f64s(&v["penetration"]) {
        assert!(d.abs() < 1e-9, "{d}");
    }
    for f in f64s(&v["normal_force"]) {
        assert!((f - half).abs() < 1e-6 * half, "{f}");
    }
    assert!(v["impacts"].as_u64().unwrap() >= 1);
    // A bad model name is a usage error naming the value and the accepted ones.
    let (code, _, err) = strider(&["biped", "simulate", "--scenario", "drop", "--floor", "soft"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("soft") && err.contains("rigid"), "{err}");
}

#[test]
fn simulate_drop_json_rests_at_the_static_penetration() {
    let v = json(&["biped", "simulate", "--scenario", "drop", "--json"]);
    check_summary_keys(&v);
    assert_eq!(v["scenario"].as_str(), Some("drop"));
    assert_eq!(v["duration"].as_f64(), Some(1.5));
    assert!(v["fell"].is_null(), "{}", v["fell"]);
    let weight = 6.8 * 9.81;
    let expected = weight / 2.0 / 1e4;
    for (k, d) in f64s(&v["penetration"]).into_iter().enumerate() {
        assert!(
            (d - expected).abs() < 0.05 * expected,
            "foot {k}: penetration {d} vs {expected}"
        );
    }
    for (k, f) in f64s(&v["normal_force"]).into_iter().enumerate() {
        assert!(
            (f - weight / 2.0).abs() < 0.05 * weight / 2.0,
            "foot {k}: {f} N"
        );
    }
    let touchdowns: Vec<_> = v["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["kind"] == "contact")
        .collect();
    assert_eq!(touchdowns.len(), 2, "{}", v["events"]);
    for e in touchdowns {
        assert!(e["side"] == "left" || e["side"] == "right");
        let t = e["t"].as_f64().unwrap();
        assert!(
            (t - (2.0 * 0.05 / 9.81f64).sqrt()).abs() < 1e-3,
            "touchdown at {t}"
        );
    }
    assert!(v["energy_end"].as_f64().unwrap() < v["energy_start"].as_f64().unwrap());
    assert!(v["steps_taken"].as_u64().unwrap() > 0);
    // The integration flags reach the simulation: Radau5 at rtol 1e-8, velocities weighed
    // by one longest step, rests at the same penetration (3 mm) to 1e-7 m.
    let tight = json(&[
        "biped",
        "simulate",
        "--scenario",
        "drop",
        "--method",
        "radau5",
        "--rtol",
        "1e-8",
        "--velocity-atol-scale",
        "100",
        "--json",
    ]);
    for (a, b) in f64s(&v["penetration"])
        .iter()
        .zip(f64s(&tight["penetration"]))
    {
        assert!((a - b).abs() < 1e-7, "penetration {a} vs {b}");
    }
    assert_ne!(v["steps_taken"], tight["steps_taken"]);
}

/// The trajectory's columns, as `strider_biped::output` documents them.
fn expected_header() -> Vec<String> {
    let mut c: Vec<String> = [
        "t", "base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw",
    ]
    .map(String::from)
    .to_vec();
    c.extend(JOINT_NAMES.map(String::from));
    c.extend(
        [
            "base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz",
        ]
        .map(String::from),
    );
    c.extend(JOINT_NAMES.map(|j| format!("{j}_rate")));
    c.extend(JOINT_NAMES.map(|j| format!("{j}_torque")));
    for side in ["left", "right"] {
        for q in [
            "penetration",
            "normal_force",
            "friction_x",
            "friction_y",
            "torsion",
        ] {
            c.push(format!("{side}_{q}"));
        }
    }
    c
}

#[test]
fn simulate_stand_writes_its_folder_and_replays_from_its_config() {
    let dir = scratch("stand");
    let (a, b) = (dir.join("a"), dir.join("b"));
    let duration = "1.0";
    let out_a = json(&[
        "biped",
        "simulate",
        "--scenario",
        "stand",
        "--duration",
        duration,
        "--out",
        s(&a),
        "--json",
    ]);
    check_summary_keys(&out_a);
    assert!(out_a["fell"].is_null(), "{}", out_a["fell"]);
    assert_eq!(out_a["duration"].as_f64(), Some(1.0));

    // trajectory.csv: the documented header, one row per ms, every field a finite number.
    let csv = std::fs::read_to_string(a.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, expected_header());
    for j in JOINT_NAMES {
        assert!(header.contains(&j), "no column {j}");
    }
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 1001, "samples at t = 0, 1 ms, ..., 1 s");
    for (r, line) in rows.iter().enumerate() {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), header.len(), "row {r}");
        for (c, f) in fields.iter().enumerate() {
            let x: f64 = f
                .parse()
                .unwrap_or_else(|e| panic!("row {r} {}: {f:?} ({e})", header[c]));
            assert!(x.is_finite(), "row {r} {}: {x}", header[c]);
        }
    }
    let t_last: f64 = rows
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((t_last - 1.0).abs() < 1e-9, "last row at {t_last}");
    let col = |name: &str, line: &str| -> f64 {
        let k = header.iter().position(|h| *h == name).unwrap();
        line.split(',').nth(k).unwrap().parse().unwrap()
    };
    // Standing: both feet carry about half the weight at the end.
    for side in ["left", "right"] {
        let f = col(&format!("{side}_normal_force"), rows.last().unwrap());
        assert!((f - 33.354).abs() < 3.0, "{side}: {f} N");
    }

    // summary.json is what --json printed; config.toml is the full configuration.
    let summary_a = std::fs::read(a.join("summary.json")).unwrap();
    let parsed: serde_json::Value = serde_json::from_slice(&summary_a).unwrap();
    assert_eq!(parsed, out_a);
    let config_text = std::fs::read_to_string(a.join("config.toml")).unwrap();
    assert_eq!(
        BipedConfig::from_toml(&config_text).unwrap(),
        BipedConfig::default()
    );

    // Replaying from the written config reproduces the run bit for bit.
    let out_b = json(&[
        "biped",
        "simulate",
        "--scenario",
        "stand",
        "--duration",
        duration,
        "--config",
        s(&a.join("config.toml")),
        "--out",
        s(&b),
        "--json",
    ]);
    assert_eq!(out_b, out_a);
    for f in ["summary.json", "trajectory.csv", "config.toml"] {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{f} differs on replay"
        );
    }
}

#[test]
fn simulate_bad_config_and_flags_exit_2_naming_the_value() {
    let dir = scratch("bad_config");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "[torso]\nmass = -1\nsize = [0.1, 0.3, 0.1]\ninertia = [0.025, 0.005, 0.025]\n",
    )
    .unwrap();
    for args in [
        vec![
            "biped",
            "simulate",
            "--scenario",
            "drop",
            "--config",
            s(&bad),
            "--json",
        ],
        vec!["biped", "model", "--config", s(&bad), "--json"],
    ] {
        let (code, out, err) = strider(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{out}");
        assert!(err.contains("torso.mass"), "{err}");
        assert!(err.contains("-1"), "{err}");
    }
    let typo = dir.join("typo.toml");
    std::fs::write(&typo, "gravty = 9.81\n").unwrap();
    let (code, _, err) = strider(&[
        "biped",
        "simulate",
        "--scenario",
        "drop",
        "--config",
        s(&typo),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("gravty"), "{err}");
    for (flag, value) in [
        ("--duration", "-1"),
        ("--sample-dt", "0"),
        ("--velocity-atol-scale", "0.5"),
    ] {
        let (code, _, err) = strider(&[
            "biped",
            "simulate",
            "--scenario",
            "drop",
            flag,
            value,
            "--json",
        ]);
        assert_eq!(code, 2, "{flag} {value}: {err}");
        assert!(err.contains(value), "{flag}: {err}");
    }
}

#[test]
fn aba_non_finite_torque_exits_2_naming_the_value() {
    let dir = scratch("aba_tau_nan");
    let (q, v, _) = generic_state();
    let text = format!(
        "q = {:?}\nv = {:?}\ntau = [0.0, 0.0, nan, 0.0, 0.0, 0.0, 0.0, 0.0]\n",
        q.as_slice(),
        v.as_slice()
    );
    let p = write_state(&dir, "tau_nan.toml", &text);
    let (code, out, err) = strider(&["biped", "aba", "--state", s(&p), "--json"]);
    assert_eq!(code, 2, "exit {code}, stdout {out}");
    assert!(err.contains("tau[2] = NaN"), "{err}");
}
