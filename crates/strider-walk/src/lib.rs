//! # strider-walk
//!
//! Walking the 8-DOF biped ([`strider_biped`]): the thesis' four-state controller (§2.5),
//! ankle speed control (§2.5.2), sideways foot placement for 3D walking (§2.6 and beyond),
//! the step-to-step LQR controllers that walk 3D without the aligner, and walk runs with
//! disturbances and per-step metrics.
//!
//! - [`params`]: the controller's parameters ([`WalkParams`], every one a TOML field);
//! - [`controller`]: the state machine as a [`strider_biped::sim::Supervisor`]; a run
//!   returns what ended it as a [`WalkEvent`] ([`events`]);
//! - [`placement`]: foot-placement rules (predictor, symmetry, capture point, XCoM);
//! - [`policy`]: the one foot-placement hook of a walk ([`PlacementHook`]: a rule, or a
//!   [`StepPolicy`] deciding from the walk loop);
//! - [`lqr`]: the step-to-step and periodic LQR policies over a [`GaitFamily`];
//! - [`section`]: where a step is cut ([`SectionEvent`]), the state there ([`GaitState`])
//!   and its coordinates ([`Section`]);
//! - [`spec`]: one walk from one serialisable [`WalkSpec`] by [`run_walk`], the walk
//!   configuration file;
//! - [`runner`]: the walk engine [`walk_with`] and its result ([`WalkResult`]);
//! - [`preset`]: the thesis' own experiments as named setups ([`Preset`]);
//! - [`energy`]: where a walk's energy goes, per step and per joint ([`energy::EnergyLedger`]);
//! - [`tune`]: what the CMA-ES search of the controller's unstated parameters tunes.
//!
//! The library never prints.
#![warn(missing_docs)]

pub mod controller;
pub mod energy;
mod error;
pub mod events;
pub mod lqr;
pub mod params;
pub mod placement;
pub mod policy;
pub mod preset;
pub mod runner;
pub mod section;
pub mod spec;
pub mod touchdown;
pub mod tune;

pub use controller::{Phase, WalkingController};
pub use error::WalkError;
pub use events::{Footfall, PlacementDecision, Transition, WalkEvent};
pub use lqr::{GaitFamily, LqrPolicy};
pub use params::{SpeedControl, WalkMode, WalkParams};
pub use placement::Placement;
pub use policy::{PlacementHook, StepPolicy};
pub use preset::{Preset, HEEL_SWING_ANKLE, LOADED_TOUCHDOWN, TOUCHDOWN_DWELL};
pub use runner::{
    walk_with, walk_with_progress, AlignerRamp, FallDirection, FallDrive, GaitSummary, RunOptions,
    StepMetrics, TorsoPush, WalkDisturbances, WalkResult, TABLE_2_3,
};
pub use section::{GaitState, Section, SectionEvent};
pub use spec::{
    demo_walks, read_walk_config, read_walk_config_over, run_walk, run_walk_with_policy,
    run_walk_with_progress, walk_config_toml, ControllerName, FamilySource, FootPlacement, LqrRun,
    Start, StartKind, StepLqrTable, WalkOverview, WalkReport, WalkSpec,
};
pub use touchdown::LoadedTouchdownCheck;
