//! What the gain search tunes: named knobs mapped onto [`WalkParams`] and [`RunOptions`],
//! and the costs it minimises.

use std::ops::ControlFlow;

use strider_biped::Biped;

use strider_search::Knob;

use crate::params::{SpeedControl, WalkParams};
use crate::policy::PlacementHook;
use crate::runner::{walk_with, RunOptions, WalkResult};

/// A knob named `name` searched over `[lo, hi]` from `start`.
pub fn knob(name: &str, lo: f64, hi: f64, start: f64) -> Knob {
    Knob {
        name: name.into(),
        lo,
        hi,
        start,
    }
}

/// The 2D gait's knobs that the thesis leaves unstated (ankle gains, stance ankle, speed
/// controller, touchdown detection, start-up), starting from the current defaults;
/// Table 2.2's hip and swing-ankle values stay.
pub fn knobs_2d() -> Vec<Knob> {
    let p = WalkParams::two_d();
    let o = RunOptions::default();
    let s = p.speed.unwrap_or(SpeedControl::tuned(0.656));
    vec![
        knob("ankle.kp", 20.0, 500.0, p.ankle.kp),
        knob("ankle.kd", 0.5, 20.0, p.ankle.kd),
        knob("stance_ankle", -0.3, 0.3, p.stance_ankle),
        knob("speed.k", 0.0, 3.0, s.k),
        knob("speed.v_ref", 0.3, 1.2, s.v_ref),
        knob("speed.max_angle", 0.05, 0.8, s.max_angle),
        knob("touchdown_force", 1.0, 30.0, p.touchdown_force),
        knob("min_swing_time", 0.0, 0.3, p.min_swing_time),
        knob("v0", 0.3, 1.2, o.v0),
        knob("start_angle", 0.1, 0.3, o.start_angle),
    ]
}

/// Applies knob values (in [`knobs_2d`] order, or any subset by name) to copies of
/// `params` and `options`. Unknown names are ignored.
pub fn apply(
    knobs: &[Knob],
    values: &[f64],
    params: &WalkParams,
    options: &RunOptions,
) -> (WalkParams, RunOptions) {
    let mut p = *params;
    let mut o = *options;
    for (k, &x) in knobs.iter().zip(values) {
        match k.name.as_str() {
            "hip_angle" => p.hip_angle = x,
            "hip.kp" => p.hip.kp = x,
            "hip.kd" => p.hip.kd = x,
            "ankle.kp" => p.ankle.kp = x,
            "ankle.kd" => p.ankle.kd = x,
            "swing_ankle" => p.swing_ankle = x,
            "stance_ankle" => p.stance_ankle = x,
            "splay" => p.splay = x,
            "splay.kp" => p.splay_gains.kp = x,
            "splay.kd" => p.splay_gains.kd = x,
            "touchdown_force" => p.touchdown_force = x,
            "roll.kp" | "roll.kd" => {
                let g = p.roll.get_or_insert(strider_biped::Gains {
                    kp: 300.0,
                    kd: 30.0,
                });
                if k.name == "roll.kp" {
                    g.kp = x
                } else {
                    g.kd = x
                }
            }
            "min_swing_time" => p.min_swing_time = x,
            "speed.k" | "speed.v_ref" | "speed.max_angle" => {
                let s = p.speed.get_or_insert(SpeedControl {
                    k: 0.0,
                    v_ref: 0.66,
                    max_angle: 0.4,
                    profile: None,
                });
                match k.name.as_str() {
                    "speed.k" => s.k = x,
                    "speed.v_ref" => s.v_ref = x,
                    _ => s.max_angle = x,
                }
            }
            "v0" => o.v0 = x,
            "start_angle" => o.start_angle = x,
            _ => {}
        }
    }
    (p, o)
}

/// Cost of a walk for the 2D search: minus the steps walked (out of `options.steps`),
/// then, for a walker that does not fall, how far its last half's mean step time and speed
/// are from the thesis' 0.68 s and 0.66 m/s (relative, weighted 0.5 together).
pub fn cost_2d(result: &WalkResult, steps: usize) -> f64 {
    let mut c = -(result.steps_taken as f64);
    if result.fell.is_none() && result.steps_taken == steps {
        let s = result.summary(steps / 2);
        c += 0.25 * ((s.step_time - 0.68).abs() / 0.68 + (s.speed - 0.66).abs() / 0.66);
    }
    c
}

/// Runs one candidate walk without output.
pub fn try_walk(biped: &Biped, params: &WalkParams, options: &RunOptions) -> Option<WalkResult> {
    walk_with(biped, params, options, None, PlacementHook::none(), |_| {
        ControlFlow::Continue(())
    })
    .ok()
}
