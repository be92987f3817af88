//! `strider`: the command-line front end. Every command parses its flags into a library
//! spec, makes one library call and renders the result (tables, JSON, CSV, figures). Only
//! this crate prints. Modules: one per command group (`simple`, `simplest`, `biped`,
//! `walk`, `region`, `demo`, `view`, and `sweeps`: shards and `merge`); the shared flag
//! parsers (`args`), file writers (`files`), figures
//! (`figures`) and output, progress and exit-code helpers (`output`).
//!
//! Exit codes: 0 success; 2 bad input, or no such limit cycle or gait (the message says
//! which value and why); 1 any other failure (I/O, ...).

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
    let cli = Cli::parse_from(&argv);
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
            let cli = Cli::try_parse_from(&argv)
                .map_err(|e| output::usage(format!("{}: {e}", file.display())))?;
            if matches!(cli.command, Command::Replay { .. }) {
                return Err(output::usage("a saved configuration cannot replay another"));
            }
            run(cli, &argv)
        }
    }
}
