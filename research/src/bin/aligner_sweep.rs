//! Steps to fall vs aligner stiffness for each sideways controller (3D, seeded noise).
//! `cargo run --release -p strider-research --bin aligner_sweep -- [steps] [seeds] [splay]`
//! prints CSV: controller,aligner_kp,aligner_kd,seed,steps_taken,fell_reason.
use strider_research::{aligner_sweep, arg};
use strider_walk::Placement;

fn main() {
    let controllers = [
        ("none", Placement::Fixed),
        ("predictor", Placement::predictor()),
        ("symmetry", Placement::symmetry()),
        ("capture", Placement::capture()),
    ];
    let kps = [1500.0, 500.0, 200.0, 100.0, 50.0, 20.0, 0.0];
    aligner_sweep(
        &controllers,
        &kps,
        arg(2, 3),
        arg(1, 40),
        arg(3, -0.1),
        0.005,
    );
}
