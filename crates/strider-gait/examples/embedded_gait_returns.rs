//! One step of the step map from the embedded family's aligner-off gait: the gait returns
//! to itself (the family is a fixed point of the current model), and the stored Floquet
//! multipliers say it is unstable without its LQR.
//!
//! `cargo run --release -p strider-gait --example embedded_gait_returns`

use strider_biped::{AlignerParams, Biped, BipedConfig};
use strider_gait::GaitOptions;
use strider_walk::{GaitFamily, SectionEvent, WalkParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let family = GaitFamily::default_3d()?;
    let off = family
        .gait_at(AlignerParams::OFF)
        .expect("an aligner-off gait");
    let biped = Biped::new(BipedConfig::default())?;
    let mut params = WalkParams::three_d();
    params.aligner = off.aligner;
    let opts = GaitOptions {
        simulation: family.simulation(),
        ..GaitOptions::default()
    };
    let (next, t) = opts
        .step_map(&biped, &params)
        .step(&off.state, SectionEvent::Touchdown)?;
    let miss = (off.section.coords(&next.y) - off.section.coords(&off.state.y)).amax();
    println!("|P(x*) - x*| = {miss:.2e} after a step of {t:.4} s");
    println!(
        "multipliers: open loop {:.2}, closed loop {:.3} (one decision a step)",
        off.open_loop_radius(),
        off.closed_loop_radius()
    );
    Ok(())
}
