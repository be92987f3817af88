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
            "--mode 3d",
        ),
        (
            vec!["biped", "walk", "--aligner", "100", "--steps", "2"],
            "--aligner",
        ),
        (
            vec!["biped", "walk", "--noise=-1", "--steps", "2"],
            "--noise",
        ),
        (
            vec!["biped", "walk", "--push", "1,7,0.1", "--steps", "2"],
            "--push",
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
