//! # strider-research
//!
//! The research drivers behind the tables and figures in `docs/` (see `research/README.md`
//! for which binary regenerates which), and the harness they share: positional
//! arguments, the environment overrides of the 3D drivers ([`common3d`]), the gait family
//! in use, and walks that return how far they got. Not a published crate; its binaries
//! only need to build (`cargo clippy --workspace --all-targets` checks them).

pub mod common3d;

use std::ops::ControlFlow;
use std::str::FromStr;

use strider_biped::{AlignerParams, Biped, SimulationOptions};
use strider_walk::lqr::GaitFamily;
use strider_walk::{
    walk_with, GaitState, Placement, PlacementHook, RunOptions, SectionEvent, StepPolicy,
    WalkParams, WalkResult,
};

/// The `i`-th command-line argument (1 = the first), parsed, or `default`.
pub fn arg<T: FromStr>(i: usize, default: T) -> T {
    std::env::args()
        .nth(i)
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// The gait family of `FAMILY=family.json` (from `strider biped gait --mode 3d --out DIR`),
/// or the embedded default.
pub fn family() -> GaitFamily {
    match std::env::var("FAMILY") {
        Ok(path) => {
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
            GaitFamily::from_json(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
        }
        Err(_) => GaitFamily::default_3d().expect("the embedded family parses"),
    }
}

/// The aligner of stiffness `kp` with the damping the sweeps scale it by,
/// `kd = 1.3 sqrt(kp)` (the thesis' 100/13 at 100).
pub fn aligner(kp: f64) -> AlignerParams {
    AlignerParams {
        kp,
        kd: 1.3 * kp.sqrt(),
    }
}

/// Simulation options without output samples (the sweeps only count steps).
pub fn no_samples() -> SimulationOptions {
    SimulationOptions::default().with_sample_dt(f64::INFINITY)
}

/// A walk from the push start with a placement rule, without output; `None` if the walk
/// was refused (bad parameters).
pub fn walk_rule(
    biped: &Biped,
    params: &WalkParams,
    options: &RunOptions,
    rule: Placement,
) -> Option<WalkResult> {
    walk_with(
        biped,
        params,
        options,
        None,
        PlacementHook::Rule(rule),
        |_| ControlFlow::Continue(()),
    )
    .ok()
}

/// A walk under a step-to-step policy from `start` (`None`: the push start), without
/// output; `None` if the walk was refused.
pub fn walk_policy(
    biped: &Biped,
    params: &WalkParams,
    options: &RunOptions,
    start: Option<(&GaitState, SectionEvent)>,
    policy: &mut dyn StepPolicy,
) -> Option<WalkResult> {
    walk_with(
        biped,
        params,
        options,
        start,
        PlacementHook::Policy(policy),
        |_| ControlFlow::Continue(()),
    )
    .ok()
}

/// Steps a walk took (0 if it was refused).
pub fn steps_taken(r: &Option<WalkResult>) -> usize {
    r.as_ref().map_or(0, |r| r.steps_taken)
}
