//! # strider-simple
//!
//! The very simple 3D walker of van Oort (2005), ch. 3: a point-mass hip on two massless
//! rigid legs with point feet, foot placement as the only input, and a push-off at heel
//! strike that replaces the impact loss. Built on [`strider_hybrid`]:
//!
//! - [`SimpleWalker`]: the model (flow, swing-foot guard, impact with push-off, falls);
//!   conventions are stated once in [`walker`];
//! - [`find_cycle`], [`family`]: limit cycles `x* = S(x*, u*)` and their one-parameter families;
//! - [`walk`]: many steps, streamed to a callback (memory stays flat), with world-frame
//!   footprints and optional mid-stance measurement.
#![warn(missing_docs)]

pub mod arc_feet;
pub mod cycle;
pub mod error;
mod kin;
pub mod knee;
pub mod massive_feet;
pub mod model;
pub mod slow;
pub mod torso;
pub mod turning;
pub mod variant;
pub mod walk;
pub mod walker;

pub use arc_feet::ArcFeet;
pub use cycle::{family, find_cycle, find_cycle_from, CycleOptions, LimitCycle, SpeedSpec};
pub use error::SimpleError;
pub use knee::{KneeMode, KneeSwing, KneedWalker};
pub use massive_feet::MassiveFeet;
pub use model::{
    advance_disarmed, energy_gradient_of, invariant_gradient, midstance_of, ImpactEnergy, Walker,
};
pub use slow::{capture_step, slowest_gait, Capture, SlowestGait};
pub use torso::{Torso, TorsoRule, BISECT_REACH};
pub use turning::{circle_gait, CircleGait, TurningWalker};
pub use variant::{
    cycle_summary, vary, AnyWalker, CycleSummary, ModelKind, ModelParam, ModelSpec, VaryRow,
    VarySpec, MAX_VARY_VALUES,
};
pub use walk::{
    midstance, walk, HipObserver, StepRecord, WalkEnd, WalkOptions, WalkSummary, World,
};
pub use walker::{ImpactDetail, PushOff, SimpleFall, SimpleWalker};

use strider_hybrid::{Fall, FallCause};

/// A stride failure of the simple walker (state dimension `N`, 4 for the point walker).
pub type SimpleFallInfo<const N: usize = 4> = Fall<N, SimpleFall>;

/// A short description of a fall cause.
pub fn describe_fall(cause: &FallCause<SimpleFall>) -> String {
    match cause {
        FallCause::Model(r) => r.describe().to_string(),
        FallCause::NoImpact => "no impact before the time limit".to_string(),
        FallCause::Numerical(f) => format!("numerical breakdown of the integrator ({f:?})"),
    }
}

/// The fall cause as a stable snake_case tag (for JSON and CSV).
pub fn fall_tag(cause: &FallCause<SimpleFall>) -> &'static str {
    match cause {
        FallCause::Model(SimpleFall::HipAtGround) => "hip_at_ground",
        FallCause::Model(SimpleFall::SplayLimit) => "splay_limit",
        FallCause::Model(SimpleFall::LegPull) => "leg_pull",
        FallCause::Model(SimpleFall::WalkingBackward) => "walking_backward",
        FallCause::Model(SimpleFall::Slip) => "slip",
        FallCause::Model(SimpleFall::ImpactPull) => "impact_pull",
        FallCause::Model(SimpleFall::TorsoDown) => "torso_down",
        FallCause::Model(SimpleFall::EarlyLanding) => "early_landing",
        FallCause::NoImpact => "no_impact",
        FallCause::Numerical(_) => "numerical",
    }
}

/// Checks a state: finite, `|phi_hip| < pi/2`, `|phi_splay| < pi/2`.
pub fn check_state(x: &[f64; 4]) -> Result<(), SimpleError> {
    let half = std::f64::consts::FRAC_PI_2;
    error::check("phi_hip", x[0], |v| v.abs() < half, "|phi_hip| < pi/2 rad")?;
    error::check("phi_hip_dot", x[1], |_| true, "a finite rate (rad/s)")?;
    error::check(
        "phi_splay",
        x[2],
        |v| v.abs() < half,
        "|phi_splay| < pi/2 rad",
    )?;
    error::check("phi_splay_dot", x[3], |_| true, "a finite rate (rad/s)")?;
    Ok(())
}

/// Checks a foot placement: finite, `|u1| < pi/2`, `|u2| < pi/2`.
pub fn check_input(u: &[f64; 2]) -> Result<(), SimpleError> {
    let half = std::f64::consts::FRAC_PI_2;
    error::check(
        "u1 (swing phi_hip)",
        u[0],
        |v| v.abs() < half,
        "|u1| < pi/2 rad",
    )?;
    error::check(
        "u2 (swing phi_splay)",
        u[1],
        |v| v.abs() < half,
        "|u2| < pi/2 rad",
    )?;
    Ok(())
}
