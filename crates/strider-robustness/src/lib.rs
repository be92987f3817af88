//! # strider-robustness
//!
//! Robustness maps of the 8-DOF biped: how large a push, at which phase of the step and
//! from which side, how much noise and how high a step down a controller survives. A map
//! is a grid declared in TOML ([`MapSpec`]: preset, controller, aligner, steps and the
//! axes push magnitude, phase, direction, noise, step-down height, seeds; any subset),
//! each cell one walk from one [`strider_walk::WalkSpec`], one [`Row`] per walk (inputs,
//! steps taken, outcome, fall reason and direction, numerical failures apart). The cells
//! run on the sweep engine ([`strider_sweep`]): in parallel, deterministic, resumable
//! after a kill, as shards `K/N` merged back byte for byte ([`BipedMap::run_in`],
//! [`merge`]). [`Summary`] holds the survival tables the CLI draws.
//!
//! The library never prints.
#![warn(missing_docs)]

mod error;
mod map;
mod row;
mod spec;
mod summary;

pub use error::RobustnessError;
pub use map::{merge, BipedMap, ENGINE, ROWS};
pub use row::{FallDirection, Outcome, Row};
pub use spec::{
    Axis, Grid, MapSpec, Point, ResolvedMap, MAX_AXIS, MAX_MAP_CELLS, MAX_NOISE, MAX_PUSH,
    MAX_STEPS, MAX_STEP_DOWN,
};
pub use summary::{DirectionSurvival, Summary};
