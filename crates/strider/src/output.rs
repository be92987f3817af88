//! Printing helpers and the error-to-exit-code policy.

use std::io::Write;
use std::path::Path;

use anyhow::Context;

/// 2 for bad input or a cycle that does not exist, 1 otherwise.
pub fn exit_code(e: &anyhow::Error) -> i32 {
    for cause in e.chain() {
        if cause
            .downcast_ref::<strider_simple::SimpleError>()
            .is_some()
            || cause
                .downcast_ref::<strider_simplest::SimplestError>()
                .is_some()
            || cause.downcast_ref::<UsageError>().is_some()
            || cause.downcast_ref::<strider_biped::BipedError>().is_some()
        {
            return 2;
        }
    }
    1
}

/// A flag combination the library cannot express.
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for UsageError {}

/// Prints a value as pretty JSON on stdout.
pub fn print_json<T: serde::Serialize>(v: &T) -> anyhow::Result<()> {
    let s = serde_json::to_string_pretty(v)?;
    let mut out = std::io::stdout().lock();
    writeln!(out, "{s}").ok();
    Ok(())
}

/// Writes a value as pretty JSON to `path`.
pub fn write_json<T: serde::Serialize>(path: &Path, v: &T) -> anyhow::Result<()> {
    let s = serde_json::to_string_pretty(v)?;
    std::fs::write(path, s).with_context(|| format!("writing {}", path.display()))
}

/// `[re, im]` pairs for JSON.
pub fn complex_pairs(ev: &[(f64, f64)]) -> Vec<[f64; 2]> {
    ev.iter().map(|&(r, i)| [r, i]).collect()
}

/// Writes the program version and the arguments (without `--save-config`) to `path`.
pub fn save_config(path: &Path, argv: &[String]) -> anyhow::Result<()> {
    let mut args = Vec::new();
    let mut skip = false;
    for a in argv.iter().skip(1) {
        if skip {
            skip = false;
            continue;
        }
        if a == "--save-config" {
            skip = true;
            continue;
        }
        if a.starts_with("--save-config=") {
            continue;
        }
        args.push(a.clone());
    }
    write_json(
        path,
        &serde_json::json!({
            "program": "strider",
            "version": env!("CARGO_PKG_VERSION"),
            "args": args,
        }),
    )
}

/// Reads a configuration written by [`save_config`] back into an argument vector.
pub fn load_config(path: &Path) -> anyhow::Result<Vec<String>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    let args = v
        .get("args")
        .and_then(|a| a.as_array())
        .ok_or_else(|| UsageError(format!("{}: no \"args\" list", path.display())))?;
    let mut argv = vec!["strider".to_string()];
    for a in args {
        argv.push(
            a.as_str()
                .ok_or_else(|| {
                    UsageError(format!("{}: arguments must be strings", path.display()))
                })?
                .to_string(),
        );
    }
    Ok(argv)
}
