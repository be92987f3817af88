//! 3D walking without the aligner: the step-to-step LQR over the embedded gait family,
//! starting from the family's aligner-off periodic gait, with seeded noise. The spec is
//! serialisable: it prints the TOML that `run_walk` reads back.
//!
//! `cargo run --release -p strider-walk --example aligner_off_lqr`

use std::ops::ControlFlow;

use strider_biped::AlignerParams;
use strider_walk::{run_walk, ControllerName, Start, WalkMode, WalkSpec};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut spec = WalkSpec::new(WalkMode::ThreeD);
    spec.params.aligner = AlignerParams::OFF;
    spec.placement = ControllerName::Lqr.placement();
    spec.start = Start::FamilyGait;
    spec.run.steps = 20;
    spec.run.disturbances.noise = 0.01;
    spec.run.disturbances.seed = 3;
    let text = toml::to_string(&spec.run.disturbances)?;
    println!("disturbances:\n{text}");
    let report = run_walk(&spec, |_| ControlFlow::Continue(()))?;
    let lqr = report.lqr.as_ref().expect("an LQR walk");
    println!(
        "{} steps (fell: {:?}), {} decisions, final heading {:.3} rad",
        report.result.steps_taken,
        report.result.fell.as_ref().map(|f| f.reason.to_string()),
        lqr.decisions.len(),
        report.result.final_heading()
    );
    Ok(())
}
