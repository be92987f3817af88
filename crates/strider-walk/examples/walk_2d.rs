//! The thesis' 2D gait in one call: a `WalkSpec` with the 2D defaults, `run_walk`, and the
//! per-step table and summary of the report.
//!
//! `cargo run --release -p strider-walk --example walk_2d`

use std::ops::ControlFlow;

use strider_walk::{run_walk, WalkMode, WalkSpec};

fn main() -> Result<(), strider_walk::WalkError> {
    let mut spec = WalkSpec::new(WalkMode::TwoD);
    spec.run.steps = 12;
    let report = run_walk(&spec, |_sample| ControlFlow::Continue(()))?;
    println!("step  time (s)  length (m)  speed (m/s)");
    for s in &report.result.steps {
        println!(
            "{:4}  {:8.3}  {:10.3}  {:11.3}",
            s.step, s.step_time, s.step_length, s.speed
        );
    }
    let (s, g) = (&report.summary, &report.summary.gait);
    println!(
        "{} steps, fell: {:?}; after the start-up: {:.3} s, {:.3} m, {:.3} m/s",
        s.steps_taken, s.fell, g.step_time, g.step_length, g.speed
    );
    Ok(())
}
