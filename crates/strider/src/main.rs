//! `strider`: the command-line front end. Every command parses its flags into a library
//! spec, makes one library call and renders the result (tables, JSON, CSV, figures). Only
//! this crate prints. Modules: one per command group (`simple`, `simplest`, `biped`,
//! `walk`, `region`, `demo`, `view`, and `sweeps`: shards and `merge`); the shared flag
//! parsers (`args`), file writers (`files`), figures
//! (`figures`) and output, progress and exit-code helpers (`output`).
//!
//! Exit codes (mapped in one place, `output::exit_code`): 0 success; 2 bad input (a value
//! out of its stated range, an unreadable or corrupt input file), or no such limit cycle or
//! gait (the message says which value and why); 1 a run that ended in a numerical failure
//! (its results are still written, with `numerical_failure` in the JSON), or any other
//! failure (I/O, ...). A fall is an outcome: exit 0.

mod args;
mod biped;
mod demo;
mod figures;
mod files;
mod output;
mod region;
mod simple;
mod simplest;
mod sweeps;
mod variants;
mod view;
mod walk;

use clap::{Parser, Subcommand};

/// Strider: simulate dynamic bipedal walkers and test the controllers that keep them upright.
#[derive(Parser, Debug)]
#[command(name = "strider", version, about, long_about = None)]
struct Cli {
    /// Write the run's configuration (program version and arguments) as JSON to this file;
    /// `strider replay FILE` runs it again, bit for bit.
    #[arg(long, global = true, value_name = "FILE")]
    save_config: Option<std::path::PathBuf>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run the main job on built-in defaults and write its results to out/demo/.
    Demo(demo::DemoArgs),
    /// The very simple 3D walker (thesis ch. 3).
    #[command(subcommand)]
    Simple(Box<simple::SimpleCommand>),
    /// Garcia et al.'s simplest walking model (1998), the hybrid layer's published check.
    #[command(subcommand)]
    Simplest(simplest::SimplestCommand),
    /// The 8-DOF biped (thesis ch. 2): model, exports, dynamics, simulation.
    #[command(subcommand)]
    Biped(Box<biped::BipedCommand>),
    /// Merge the shard folders of one map (`--shard K/N` of `simple region` or `biped
    /// region`) into the folder a single machine's run would have written, byte for byte.
    Merge(sweeps::MergeArgs),
    /// Print where a run's viewer.html is, or serve its folder on 127.0.0.1 (--serve).
    View(view::ViewArgs),
    /// Run again the command saved with --save-config.
    Replay {
        /// The configuration file.
        file: std::path::PathBuf,
    },
}

fn main() {
    let argv: Vec<String> = std::env::args().collect();
    let cli = parse(&argv).unwrap_or_else(|e| e.exit());
    if let Err(e) = run(cli, &argv) {
        eprintln!("error: {e:#}");
        std::process::exit(output::exit_code(&e));
    }
}

fn run(cli: Cli, argv: &[String]) -> anyhow::Result<()> {
    if let Some(path) = &cli.save_config {
        output::save_config(path, argv)?;
    }
    match cli.command {
        Command::Demo(a) => demo::run(&a),
        Command::Simple(c) => simple::run(*c),
        Command::Simplest(c) => simplest::run(c),
        Command::Biped(c) => biped::run(*c),
        Command::Merge(a) => sweeps::merge_cmd(
            &a,
            &[
                (strider_control::study::REGION_ENGINE, simple::merge_region),
                (strider_robustness::ENGINE, region::merge_map),
            ],
        ),
        Command::View(a) => view::run(&a),
        Command::Replay { file } => {
            let argv = output::load_config(&file)?;
            let cli = parse(&argv)
                .map_err(|e| output::InputError(format!("{}: {}", file.display(), e.render())))?;
            if matches!(cli.command, Command::Replay { .. }) {
                return Err(output::usage("a saved configuration cannot replay another"));
            }
            run(cli, &argv)
        }
    }
}

/// Parses `argv`, letting a value that starts with `-` and a digit or `.` (`--aligner
/// -100,13`, `--noise -1`) reach its option, which then checks its range: clap alone takes
/// `-1` for an unknown short flag. Such values are joined to their option (`--noise=-1`)
/// when the option takes a value in some subcommand and is a flag in none.
fn parse(argv: &[String]) -> Result<Cli, clap::Error> {
    use clap::CommandFactory;
    let mut valued = std::collections::BTreeSet::new();
    let mut flags = std::collections::BTreeSet::new();
    fn walk(
        c: &clap::Command,
        valued: &mut std::collections::BTreeSet<String>,
        flags: &mut std::collections::BTreeSet<String>,
    ) {
        for a in c.get_arguments() {
            if let Some(l) = a.get_long() {
                if a.get_action().takes_values() {
                    valued.insert(format!("--{l}"));
                } else {
                    flags.insert(format!("--{l}"));
                }
            }
        }
        for s in c.get_subcommands() {
            walk(s, valued, flags);
        }
    }
    walk(&Cli::command(), &mut valued, &mut flags);
    let negative = |s: &str| {
        s.strip_prefix('-')
            .and_then(|r| r.chars().next())
            .is_some_and(|c| c.is_ascii_digit() || c == '.')
    };
    let mut joined = Vec::with_capacity(argv.len());
    let mut i = 0;
    while i < argv.len() {
        let a = &argv[i];
        match argv.get(i + 1) {
            Some(next) if valued.contains(a) && !flags.contains(a) && negative(next) => {
                joined.push(format!("{a}={next}"));
                i += 2;
            }
            _ => {
                joined.push(a.clone());
                i += 1;
            }
        }
    }
    Cli::try_parse_from(&joined).map_err(|e| {
        // A negative count reaches an unsigned option: name the option and its range.
        use clap::error::{ContextKind, ContextValue, ErrorKind};
        if e.kind() == ErrorKind::ValueValidation && e.to_string().contains("invalid digit") {
            if let (Some(ContextValue::String(arg)), Some(ContextValue::String(v))) = (
                e.get(ContextKind::InvalidArg),
                e.get(ContextKind::InvalidValue),
            ) {
                if v.starts_with('-') {
                    return clap::Error::raw(
                        ErrorKind::ValueValidation,
                        format!("{arg} = {v}; accepted: a whole number >= 0\n"),
                    )
                    .with_cmd(&Cli::command());
                }
            }
        }
        e
    })
}
