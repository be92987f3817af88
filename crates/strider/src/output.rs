//! Printing helpers, progress bars, the error-to-exit-code policy and `--save-config`.

use std::io::Write;
use std::path::Path;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

/// The one place errors become exit codes: 2 for bad input (a value out of range, an
/// unreadable or corrupt input file) or a cycle or gait that does not exist; 1 otherwise,
/// including a run that ended in a numerical failure ([`NumericalFailureExit`]).
pub fn exit_code(e: &anyhow::Error) -> i32 {
    for cause in e.chain() {
        if cause.downcast_ref::<NumericalFailureExit>().is_some() {
            return 1;
        }
        let bad_input = cause
            .downcast_ref::<strider_simple::SimpleError>()
            .is_some()
            || cause
                .downcast_ref::<strider_numerics::limits::LimitError>()
                .is_some()
            || cause.downcast_ref::<InputError>().is_some()
            || cause
                .downcast_ref::<strider_simplest::SimplestError>()
                .is_some()
            || cause.downcast_ref::<UsageError>().is_some()
            || cause.downcast_ref::<strider_biped::BipedError>().is_some()
            || cause
                .downcast_ref::<strider_control::ControlError>()
                .is_some_and(|e| e.is_bad_input())
            || cause
                .downcast_ref::<strider_walk::WalkError>()
                .is_some_and(|e| e.is_bad_input())
            || cause
                .downcast_ref::<strider_sweep::SweepError>()
                .is_some_and(|e| e.is_bad_input())
            || cause
                .downcast_ref::<strider_robustness::RobustnessError>()
                .is_some_and(|e| e.is_bad_input())
            || cause
                .downcast_ref::<strider_gait::GaitError>()
                .is_some_and(|e| e.is_bad_input());
        if bad_input {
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

/// An input file that cannot be read or parsed (exit 2).
#[derive(Debug)]
pub struct InputError(pub String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for InputError {}

/// The text of input file `path`; an unreadable file is bad input.
pub fn read_input(path: &Path) -> anyhow::Result<String> {
    std::fs::read_to_string(path)
        .map_err(|e| InputError(format!("reading {}: {e}", path.display())).into())
}

/// A run whose integration failed (its results are written and printed first): exit 1.
#[derive(Debug)]
pub struct NumericalFailureExit(pub String);

impl std::fmt::Display for NumericalFailureExit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for NumericalFailureExit {}

/// `Err(NumericalFailureExit)` if the run ended in `failure`.
pub fn check_numerical(failure: Option<&strider_biped::NumericalFailure>) -> anyhow::Result<()> {
    match failure {
        Some(f) => Err(NumericalFailureExit(f.to_string()).into()),
        None => Ok(()),
    }
}

/// Prints a library warning on stderr.
pub fn warn(message: &str) {
    eprintln!("warning: {message}");
}

/// A [`UsageError`] as an `anyhow` error.
pub fn usage(message: impl Into<String>) -> anyhow::Error {
    UsageError(message.into()).into()
}

/// Prints a value as pretty JSON on stdout.
pub fn print_json<T: serde::Serialize>(v: &T) -> anyhow::Result<()> {
    let s = serde_json::to_string_pretty(v)?;
    let mut out = std::io::stdout().lock();
    writeln!(out, "{s}").ok();
    Ok(())
}

/// A value as a JSON value (objects with their keys in alphabetical order).
pub fn sorted<T: serde::Serialize>(v: &T) -> anyhow::Result<serde_json::Value> {
    Ok(serde_json::to_value(v)?)
}

/// Writes a value as pretty JSON to `path`.
pub fn write_json<T: serde::Serialize>(path: &Path, v: &T) -> anyhow::Result<()> {
    let s = serde_json::to_string_pretty(v)?;
    std::fs::write(path, s).with_context(|| format!("writing {}", path.display()))
}

/// Writes `text` to `path`.
pub fn write_text(path: &Path, text: impl AsRef<[u8]>) -> anyhow::Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

/// Creates folder `dir` (and its parents).
pub fn create_dir(dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))
}

/// A progress bar over `total` items (hidden when stderr is not a terminal, as
/// indicatif does).
pub fn bar(total: usize, msg: &str) -> ProgressBar {
    let pb = ProgressBar::new(total as u64);
    pb.set_style(
        ProgressStyle::with_template(
            "{msg:>24} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    pb.set_message(msg.to_string());
    pb
}

/// A bar over `total` items of which `resumed` a checkpoint already held: it starts there,
/// its rate and ETA count only this run's work, and stderr says the run resumed.
pub fn resumed_bar(total: usize, resumed: usize, msg: &str, checkpoint: &Path) -> ProgressBar {
    let pb = bar(total, msg);
    if resumed > 0 {
        eprintln!(
            "resuming from {}: {resumed} of {total} {msg} already done",
            checkpoint.display()
        );
        pb.set_position(resumed as u64);
        pb.reset_eta();
        pb.reset_elapsed();
    }
    pb
}

/// A sweep progress callback that moves `pb` and never asks to stop.
pub fn follow(pb: &ProgressBar) -> impl Fn(usize, usize) -> bool + Sync + '_ {
    move |done, _| {
        pb.set_position(done as u64);
        true
    }
}

/// One progress bar over the labelled stages of a long job: each new stage adds its items
/// to the bar's length and names itself in the message, so a terminal shows a single line.
pub struct Stages {
    current: std::sync::Mutex<Option<(String, u64, ProgressBar)>>,
}

impl Stages {
    /// No stage yet.
    pub fn new() -> Self {
        Stages {
            current: std::sync::Mutex::new(None),
        }
    }

    /// `done` of `total` of stage `label`.
    pub fn update(&self, label: &str, done: usize, total: usize) {
        let mut cur = self.current.lock().unwrap_or_else(|e| e.into_inner());
        let (l, base, pb) = cur.get_or_insert_with(|| {
            let pb = bar(0, label);
            // Items can take tens of seconds: keep the elapsed time moving between them.
            pb.enable_steady_tick(std::time::Duration::from_millis(500));
            (String::new(), 0, pb)
        });
        if l != label {
            // The previous stage is complete: its items count as done.
            *base = pb.length().unwrap_or(0);
            pb.inc_length(total as u64);
            *l = label.to_string();
            pb.set_message(label.to_string());
        }
        pb.set_position(*base + done as u64);
    }

    /// Clears the bar.
    pub fn finish(&self) {
        let mut cur = self.current.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, _, pb)) = cur.take() {
            pb.finish_and_clear();
        }
    }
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
    let text = read_input(path)?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| InputError(format!("parsing {}: {e}", path.display())))?;
    if v.get("program").and_then(|p| p.as_str()) != Some("strider") {
        return Err(InputError(format!(
            "{}: not a strider configuration (no \"program\": \"strider\")",
            path.display()
        ))
        .into());
    }
    match v.get("version").and_then(|p| p.as_str()) {
        Some(env!("CARGO_PKG_VERSION")) => {}
        other => warn(&format!(
            "{} was written by strider {}, this is {}: the replay may differ",
            path.display(),
            other.unwrap_or("(unknown version)"),
            env!("CARGO_PKG_VERSION")
        )),
    }
    let args = v
        .get("args")
        .and_then(|a| a.as_array())
        .ok_or_else(|| usage(format!("{}: no \"args\" list", path.display())))?;
    let mut argv = vec!["strider".to_string()];
    for a in args {
        argv.push(
            a.as_str()
                .ok_or_else(|| usage(format!("{}: arguments must be strings", path.display())))?
                .to_string(),
        );
    }
    Ok(argv)
}

/// The cycle as the JSON object other tools read (any variant's: `A` is N x N): the
/// library's own serialisation, so the CLI and the Python binding print the same object.
pub fn cycle_json<const N: usize, const M: usize>(
    c: &strider_simple::LimitCycle<N, M>,
) -> serde_json::Value {
    serde_json::to_value(c).expect("a limit cycle serialises")
}

/// The JSON of a design (any variant's: `K` is 2 x N), the library's serialisation.
pub fn design_json<const N: usize>(d: &strider_control::Design<N>) -> serde_json::Value {
    serde_json::to_value(d).expect("a design serialises")
}
