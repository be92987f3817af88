//! A sideways push in 3D at the thesis' aligner setting: the same walk with no foot
//! placement and with the continuous symmetry rule, side by side.
//!
//! `cargo run --release -p strider-walk --example pushed_3d`

use std::ops::ControlFlow;

use strider_walk::{run_walk, ControllerName, TorsoPush, WalkMode, WalkSpec};

fn main() -> Result<(), strider_walk::WalkError> {
    for name in [ControllerName::None, ControllerName::Symmetry] {
        let mut spec = WalkSpec::new(WalkMode::ThreeD);
        spec.placement = name.placement();
        spec.run.steps = 12;
        spec.run.disturbances.push = Some(TorsoPush::sideways(4, 0.3, 0.1));
        let r = run_walk(&spec, |_| ControlFlow::Continue(()))?;
        let y: Vec<String> = r
            .result
            .steps
            .iter()
            .map(|s| format!("{:+.3}", s.torso_y))
            .collect();
        println!(
            "{name:?}: {} steps, fell {:?}; torso y at each touchdown: {}",
            r.result.steps_taken,
            r.result.fell.as_ref().map(|f| f.reason.to_string()),
            y.join(" ")
        );
    }
    Ok(())
}
