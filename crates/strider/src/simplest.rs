//! `strider simplest ...`: Garcia et al.'s simplest walking model.

use clap::Subcommand;

use crate::output::{print_json, sorted};

/// Subcommands for the simplest walking model.
#[derive(Subcommand, Debug)]
pub enum SimplestCommand {
    /// Find the stable period-one gait at a slope and its eigenvalues.
    Cycle {
        /// Slope gamma (rad).
        #[arg(long, allow_hyphen_values = true)]
        slope: f64,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
}

/// Runs a `simplest` subcommand.
pub fn run(cmd: SimplestCommand) -> anyhow::Result<()> {
    match cmd {
        SimplestCommand::Cycle { slope, json } => {
            let w = strider_simplest::SimplestWalker::new(slope)?;
            let g = strider_simplest::find_gait(&w, None, &strider_simplest::gait_options())?;
            if json {
                print_json(&sorted(&g.report(slope))?)?;
            } else {
                println!("simplest walker, slope gamma = {slope}");
                println!(
                    "x* (theta, theta_dot, phi, phi_dot) = [{:.15}, {:.15}, {:.15}, {:.15}]",
                    g.x_star[0], g.x_star[1], g.x_star[2], g.x_star[3]
                );
                println!("step time (dimensionless) = {:.12}", g.step_time);
                for (re, im) in &g.eigenvalues {
                    println!("eigenvalue {re:+.9} {im:+.9}i  |.| = {:.9}", re.hypot(*im));
                }
                println!("residual = {:.2e}", g.residual);
            }
            Ok(())
        }
    }
}
