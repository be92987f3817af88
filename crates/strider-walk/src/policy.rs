//! The hook of a step-to-step controller on top of the walking controller, and the one
//! foot-placement hook of a walk ([`PlacementHook`]).

use strider_biped::sim::Simulation;

use crate::controller::WalkingController;
use crate::placement::Placement;

/// A step-to-step controller on top of the walking controller: called at the start of
/// every step (the push start or a touchdown, after the aligner ramp and any noise kick),
/// it may change the controller's setpoints for that step; the submodel mode is then
/// re-applied.
pub trait StepPolicy {
    /// Decides the coming step's setpoints in `ctrl` from the state in `sim`.
    fn at_touchdown(&mut self, sim: &Simulation, ctrl: &mut WalkingController);

    /// Whether [`StepPolicy::at_pass`] is to be called too.
    fn decides_at_pass(&self) -> bool {
        false
    }

    /// Decides the rest of the step's setpoints at the mid-stance pass (1→2, 3→4).
    fn at_pass(&mut self, _sim: &Simulation, _ctrl: &mut WalkingController) {}

    /// Further decision times within a step (s after its touchdown, increasing).
    fn decision_times(&self) -> &[f64] {
        &[]
    }

    /// Decides at the `k`-th of [`StepPolicy::decision_times`].
    fn at_time(&mut self, _k: usize, _sim: &Simulation, _ctrl: &mut WalkingController) {}
}

/// Who places the feet sideways in a walk: one hook, either a rule the walking controller
/// evaluates itself (at mid-swing or continuously; [`Placement::Fixed`] for none) or a
/// step-to-step controller called from the walk loop.
pub enum PlacementHook<'a> {
    /// A placement rule of the walking controller.
    Rule(Placement),
    /// A step-to-step controller (it sets the splay setpoints; the rule is `Fixed`).
    Policy(&'a mut dyn StepPolicy),
}

impl PlacementHook<'_> {
    /// No placement: the splays stay at their setpoint.
    pub fn none() -> Self {
        PlacementHook::Rule(Placement::Fixed)
    }
}
