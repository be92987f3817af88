//! Long jobs survive interruption: killed with SIGKILL part way, a rerun into the same
//! folder continues from the checkpoint and ends with outputs identical to an uninterrupted
//! run's.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_strider"))
}

fn scratch(name: &str) -> PathBuf {
    common::scratch("resume", name)
}

fn run(args: &[&str]) -> (i32, String) {
    let out = bin().args(args).output().expect("run strider");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn lines(p: &Path) -> usize {
    std::fs::read_to_string(p).map_or(0, |t| t.lines().count())
}

/// Starts `args`, waits until `checkpoint` has more than `records` lines after its header,
/// and kills the run with SIGKILL (it must still be running).
fn kill_after(args: &[&str], checkpoint: &Path, records: usize) {
    let mut child = bin()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start strider");
    let t0 = Instant::now();
    while lines(checkpoint) < records + 1 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before the kill: make it longer"
        );
        assert!(t0.elapsed() < Duration::from_secs(600), "no checkpoint");
        std::thread::sleep(Duration::from_millis(20));
    }
    // SIGKILL: no chance to clean up.
    child.kill().unwrap();
    child.wait().unwrap();
}

fn same_files(a: &Path, b: &Path, names: &[&str]) {
    for n in names {
        let (x, y) = (
            std::fs::read(a.join(n)).unwrap(),
            std::fs::read(b.join(n)).unwrap(),
        );
        assert!(
            x == y,
            "{n} differs between the resumed and the uninterrupted run"
        );
    }
}

/// Runs `cmd --out DIR` uninterrupted into one folder; into another, kills it with SIGKILL
/// once `records` records are checkpointed and reruns it; the `outputs` of both must be
/// identical. Returns the killed run's arguments.
fn kill_and_resume(d: &Path, cmd: &[&str], records: usize, outputs: &[&str]) -> Vec<String> {
    let (full, cut) = (d.join("full"), d.join("cut"));
    let args = |out: &Path| -> Vec<String> {
        cmd.iter()
            .map(|s| s.to_string())
            .chain(["--out".to_string(), out.to_str().unwrap().to_string()])
            .collect()
    };
    let (full_args, cut_args) = (args(&full), args(&cut));
    let run_v = |v: &[String]| run(&v.iter().map(String::as_str).collect::<Vec<_>>());
    let (code, err) = run_v(&full_args);
    assert_eq!(code, 0, "{err}");
    kill_after(
        &cut_args.iter().map(String::as_str).collect::<Vec<_>>(),
        &cut.join("checkpoint.txt"),
        records,
    );
    assert!(!cut.join(outputs[0]).exists(), "the killed run finished");
    let (code, err) = run_v(&cut_args);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("resuming from"), "{err}");
    same_files(&full, &cut, outputs);
    cut_args
}

#[test]
fn tune_killed_and_rerun_gives_the_uninterrupted_result() {
    let d = scratch("tune");
    let cmd = [
        "biped",
        "tune",
        "--generations",
        "5",
        "--population",
        "4",
        "--seeds",
        "2",
        "--steps",
        "3",
    ];
    // Killed after two generations (4 candidates each) are on disk.
    let mut other = kill_and_resume(&d, &cmd, 8, &["result.json", "history.csv", "walk.toml"]);
    // A folder holding another run's checkpoint is refused, not mixed.
    other[3] = "6".into();
    let (code, err) = run(&other.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("different run"), "{err}");
}

#[test]
fn gait_family_killed_and_rerun_gives_the_uninterrupted_family() {
    let d = scratch("gait");
    let cmd = [
        "biped", "gait", "--mode", "3d", "--levels", "100,50", "--pieces", "1", "--rtol", "1e-6",
    ];
    // Killed once the first level's gait is on disk, while the second is computed.
    kill_and_resume(
        &d,
        &cmd,
        1,
        &[
            "family.json",
            "levels.csv",
            "summary.json",
            "checkpoint.txt",
        ],
    );
}
