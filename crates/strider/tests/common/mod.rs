//! Helpers shared by the CLI tests that run the built binary.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// Runs `strider args`: (exit code, stdout, stderr).
pub fn strider(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_strider"))
        .args(args)
        .output()
        .expect("run strider");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A fresh scratch folder for test `name` of test file `file`.
pub fn scratch(file: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("strider-{file}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
