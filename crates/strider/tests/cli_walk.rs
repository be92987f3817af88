//! Contract tests of `strider biped walk`.

use std::process::Command;

fn strider(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_strider"))
        .args(args)
        .output()
        .expect("runs")
}

#[test]
fn walk_json_has_the_documented_keys_and_out_writes_the_step_table() {
    let dir = std::env::temp_dir().join(format!("strider_cli_walk_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = strider(&[
        "biped",
        "walk",
        "--mode",
        "2d",
        "--steps",
        "6",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in [
        "steps_taken",
        "fell",
        "step_time",
        "step_length",
        "speed",
        "clearance",
        "mean_power",
        "peak_power",
        "specific_resistance",
    ] {
        assert!(v.get(k).is_some(), "missing {k} in {v}");
    }
    assert_eq!(v["steps_taken"], 6);
    assert!(v["fell"].is_null());
    // In a pipe the step bar stays silent: stderr is empty.
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let steps = std::fs::read_to_string(dir.join("steps.csv")).unwrap();
    let header = steps.lines().next().unwrap();
    for col in ["step", "step_time", "step_length", "speed"] {
        assert!(header.split(',').any(|c| c == col), "{header}");
    }
    assert_eq!(steps.lines().count(), 7);
    for f in [
        "trajectory.csv",
        "summary.json",
        "config.toml",
        "walk.toml",
        "joint_angles.png",
        "path_from_above.png",
        "contact_forces.png",
        "power.png",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    // The folder's configs replay the same walk.
    let o2 = strider(&[
        "biped",
        "walk",
        "--mode",
        "2d",
        "--steps",
        "6",
        "--json",
        "--config",
        dir.join("config.toml").to_str().unwrap(),
        "--walk-config",
        dir.join("walk.toml").to_str().unwrap(),
    ]);
    assert_eq!(o.stdout, o2.stdout);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_walk_flags_exit_2_naming_the_value() {
    for (args, needle) in [
        (
            vec![
                "biped",
                "walk",
                "--mode",
                "2d",
                "--controller",
                "symmetry",
                "--steps",
                "2",
            ],
            "mode = 3d",
        ),
        (
            vec!["biped", "walk", "--aligner", "100", "--steps", "2"],
            "--aligner",
        ),
        (
            vec!["biped", "walk", "--noise=-1", "--steps", "2"],
            "noise = -1",
        ),
        (
            vec!["biped", "walk", "--push", "1,7,0.1", "--steps", "2"],
            "push.phase = 7",
        ),
    ] {
        let o = strider(&args);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// The embedded 3D gait family, as stored.
fn default_family() -> serde_json::Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../strider-walk/data/family3d.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn lqr_walk_with_the_aligner_off_does_not_fall() {
    let o = strider(&[
        "biped",
        "walk",
        "--mode",
        "3d",
        "--controller",
        "lqr",
        "--aligner",
        "0,0",
        "--steps",
        "20",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["fell"].is_null(), "{v}");
    assert_eq!(v["steps_taken"], 20);
    assert_eq!(v["controller"], "lqr");
    assert_eq!(v["family"], "default");
    assert_eq!(v["start"], "gait");
    // The embedded family's controller decides nine times a step.
    assert_eq!(v["decisions"], 20 * 9);
    for k in ["step_time", "speed", "final_heading", "hip_drop"] {
        assert!(v[k].is_number(), "missing {k} in {v}");
    }
}

#[test]
fn lqr_walk_refuses_a_family_of_another_model_naming_the_mismatch() {
    let dir = std::env::temp_dir().join(format!("strider_cli_lqr_other_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut f = default_family();
    f["biped"]["torso"]["mass"] = serde_json::json!(3.5);
    f["params"]["hip_angle"] = serde_json::json!(0.31);
    let path = dir.join("family.json");
    std::fs::write(&path, serde_json::to_string(&f).unwrap()).unwrap();
    let o = strider(&[
        "biped",
        "walk",
        "--mode",
        "3d",
        "--controller",
        "lqr",
        "--aligner",
        "0,0",
        "--steps",
        "2",
        "--family",
        path.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    for needle in ["torso.mass", "3.5", "hip_angle", "another model"] {
        assert!(err.contains(needle), "{needle}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn lqr_walk_out_folder_replays_bit_for_bit_with_its_family() {
    let dir = std::env::temp_dir().join(format!("strider_cli_lqr_out_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // A family file (a copy of the embedded one): walk.toml must name it for the replay.
    let family = dir.join("family.json");
    std::fs::write(&family, serde_json::to_string(&default_family()).unwrap()).unwrap();
    let out = dir.join("walk");
    let common = [
        "biped",
        "walk",
        "--mode",
        "3d",
        "--controller",
        "lqr",
        "--aligner",
        "0,0",
        "--steps",
        "4",
        "--json",
    ];
    let mut args = common.to_vec();
    args.extend([
        "--family",
        family.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let o = strider(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "viewer.html",
        "walk.gif",
        "trajectory.csv",
        "steps.csv",
        "summary.json",
        "config.toml",
        "walk.toml",
        "decisions.csv",
        "joint_angles.png",
        "path_from_above.png",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let walk_toml = std::fs::read_to_string(out.join("walk.toml")).unwrap();
    assert!(walk_toml.contains("[step_lqr]"), "{walk_toml}");
    assert!(walk_toml.contains("family.json"), "{walk_toml}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        v["family"].as_str().unwrap().ends_with("family.json"),
        "{v}"
    );
    let mut args = common.to_vec();
    let (c, w) = (out.join("config.toml"), out.join("walk.toml"));
    args.extend([
        "--config",
        c.to_str().unwrap(),
        "--walk-config",
        w.to_str().unwrap(),
    ]);
    let o2 = strider(&args);
    assert!(
        o2.status.success(),
        "{}",
        String::from_utf8_lossy(&o2.stderr)
    );
    assert_eq!(o.stdout, o2.stdout);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn gait_3d_writes_a_family_that_walk_uses() {
    let dir = std::env::temp_dir().join(format!("strider_cli_family_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // One level at a loose tolerance keeps this to a few seconds.
    let o = strider(&[
        "biped",
        "gait",
        "--mode",
        "3d",
        "--levels",
        "100",
        "--rtol",
        "1e-6",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let level = &v["levels"][0];
    for k in [
        "kp",
        "kd",
        "step_time",
        "residual",
        "open_loop_radius",
        "closed_loop_radius",
    ] {
        assert!(level[k].is_number(), "missing {k} in {v}");
    }
    assert_eq!(level["kp"], 100.0);
    assert!(level["residual"].as_f64().unwrap() < 1e-6, "{v}");
    assert!(level["closed_loop_radius"].as_f64().unwrap() < 1.0, "{v}");
    // In a pipe the family's bar stays silent: stderr is empty.
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for f in ["family.json", "levels.csv", "summary.json"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let family = dir.join("family.json");
    let o = strider(&[
        "biped",
        "walk",
        "--mode",
        "3d",
        "--controller",
        "lqr",
        "--family",
        family.to_str().unwrap(),
        "--steps",
        "3",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let w: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(w["start"], "gait", "{w}");
    assert_eq!(w["steps_taken"], 3, "{w}");
    // 3D-only flags are refused in 2D.
    let o = strider(&["biped", "gait", "--mode", "2d", "--at", "pass"]);
    assert_eq!(o.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn gait_family_preset_must_be_a_3d_walker() {
    for (args, needle) in [
        (
            vec!["biped", "gait", "--mode", "3d", "--preset", "thesis-2d"],
            "--preset thesis-2d is a 2D walker",
        ),
        (
            vec!["biped", "gait", "--preset", "thesis-3d"],
            "--preset are for --mode 3d",
        ),
    ] {
        let o = strider(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
