//! Contract tests of the maps' folders: `strider biped region` on the CI spec resumes
//! after SIGKILL to the bytes of an uninterrupted run, its `--shard 0/4 ... 3/4` folders
//! merged by `strider merge` equal the unsharded folder byte for byte, an incomplete set
//! is refused with exit 2; `strider simple region --shard` merges the same way.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn strider(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strider"))
        .args(args)
        .output()
        .expect("runs")
}

fn ok(o: Output) -> Output {
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("strider_cli_region_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn spec() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../specs/region-ci.toml")
        .display()
        .to_string()
}

/// Every file of a map folder but its timing record, by name.
fn results(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| !p.to_string_lossy().ends_with(".timing.json"))
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect();
    v.sort();
    v
}

/// `strider merge SHARDS... --out OUT`.
fn merge(shards: &[PathBuf], out: &Path) -> Output {
    let mut args = vec!["merge".to_string()];
    args.extend(shards.iter().map(|d| d.display().to_string()));
    args.extend(["--out".into(), out.display().to_string()]);
    strider(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

fn same_folders(a: &Path, b: &Path) {
    let (ra, rb) = (results(a), results(b));
    let names = |r: &[(String, Vec<u8>)]| r.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&ra), names(&rb));
    for ((name, x), (_, y)) in ra.iter().zip(&rb) {
        assert!(
            x == y,
            "{name} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn biped_region_resumes_after_sigkill_and_its_shards_merge_to_the_same_bytes() {
    let (whole, killed, merged) = (tmp("whole"), tmp("killed"), tmp("merged"));
    let spec = spec();
    let run = |out: &Path, extra: &[&str]| {
        let mut a = vec![
            "biped",
            "region",
            "--spec",
            &spec,
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        ok(strider(&a))
    };
    run(&whole, &[]);
    let csv = std::fs::read_to_string(whole.join("region.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2 + 12, "{csv}");

    // SIGKILL once some rows are down, then rerun: the uninterrupted run's bytes.
    let mut child = Command::new(env!("CARGO_BIN_EXE_strider"))
        .args([
            "biped",
            "region",
            "--spec",
            &spec,
            "--threads",
            "1",
            "--out",
        ])
        .arg(&killed)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let rows = || {
        std::fs::read_to_string(killed.join("region.csv"))
            .map_or(0, |s| s.lines().count().saturating_sub(2))
    };
    while rows() < 3 && t0.elapsed() < Duration::from_secs(300) {
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let left = rows();
    assert!((3..12).contains(&left), "{left} rows when killed");
    run(&killed, &[]);
    same_folders(&whole, &killed);

    // Four shards, merged: the same bytes; three of them: refused, naming the fourth.
    let shards: Vec<PathBuf> = (0..4).map(|k| tmp(&format!("shard{k}"))).collect();
    for (k, d) in shards.iter().enumerate() {
        run(d, &["--shard", &format!("{k}/4"), "--threads", "1"]);
    }
    ok(merge(&shards, &merged));
    same_folders(&whole, &merged);
    let three = [shards[0].clone(), shards[1].clone(), shards[3].clone()];
    let o = merge(&three, &tmp("refused"));
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("shard 2/4"), "{err}");

    // A rerun of a finished shard resumes (nothing to do) and leaves its bytes.
    let before = results(&shards[1]);
    run(&shards[1], &["--shard", "1/4"]);
    assert!(results(&shards[1]) == before);
    // A folder of another shard is refused.
    let o = strider(&[
        "biped",
        "region",
        "--spec",
        &spec,
        "--shard",
        "2/4",
        "--out",
        shards[1].to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for d in shards.iter().chain([&whole, &killed, &merged]) {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn simple_region_shards_merge_to_the_unsharded_folder() {
    let (whole, merged) = (tmp("simple_whole"), tmp("simple_merged"));
    let base = [
        "simple",
        "region",
        "--hip",
        "-0.3",
        "--splay",
        "0.05",
        "--hip-rate",
        "1.2",
        "--controller",
        "symmetry-linear",
        "--grid",
        "5",
        "--steps",
        "10",
    ];
    let with = |out: &Path, extra: &[&str]| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend_from_slice(&["--out", out.to_str().unwrap()]);
        a.extend_from_slice(extra);
        ok(strider(&a))
    };
    with(&whole, &[]);
    let shards: Vec<PathBuf> = (0..3).map(|k| tmp(&format!("simple{k}"))).collect();
    for (k, d) in shards.iter().enumerate() {
        with(d, &["--shard", &format!("{k}/3")]);
    }
    ok(merge(&shards, &merged));
    same_folders(&whole, &merged);
    for d in shards.iter().chain([&whole, &merged]) {
        let _ = std::fs::remove_dir_all(d);
    }
}
