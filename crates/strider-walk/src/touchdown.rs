//! Checks of the touchdown rule on a sampled walk (issue 11 item 6): a state change only on
//! a loaded landing, never on a graze or a bounce. Fed every sample of a walk (the
//! observer of [`crate::walk_with`]), [`LoadedTouchdownCheck`] records the longest interval
//! with both normal forces zero and every switch-off of a trailing foot's floor with the
//! load the other foot carried at that sample. Shared by the 2D and 3D tests and the
//! research tracers so that every gait is checked by the same code.

use strider_biped::sim::Sample;

/// The touchdown checks over one walk's samples. The resolution is the walk's sample
/// interval (`SimulationOptions::sample_dt`): an interval shorter than a sample can go unseen.
#[derive(Clone, Debug)]
pub struct LoadedTouchdownCheck {
    /// A switch-off while the other foot carries less than this (N) counts as unloaded.
    pub min_load: f64,
    /// The longest run of consecutive samples with both normal forces zero (s).
    pub longest_unloaded: f64,
    /// Total time with both normal forces zero (s).
    pub unloaded_time: f64,
    /// Floors switched off (a foot's floor on at one sample and off at the next).
    pub switch_offs: usize,
    /// Of those, how many while the other foot carried less than `min_load`.
    pub light_switch_offs: usize,
    /// The smallest normal force on the other foot at a switch-off (N; infinite if none).
    pub lightest_at_switch_off: f64,
    run: f64,
    last: Option<(f64, [(bool, f64); 2])>,
}

impl LoadedTouchdownCheck {
    /// A check that counts a switch-off under less than `min_load` (N) as unloaded.
    pub fn new(min_load: f64) -> Self {
        LoadedTouchdownCheck {
            min_load,
            longest_unloaded: 0.0,
            unloaded_time: 0.0,
            switch_offs: 0,
            light_switch_offs: 0,
            lightest_at_switch_off: f64::INFINITY,
            run: 0.0,
            last: None,
        }
    }

    /// Half the loaded-touchdown force of a walker of `weight` (N): the touchdown's dwell
    /// drops a load below half its force, so a foot that passed it carries at least this.
    pub fn for_weight(weight: f64) -> Self {
        LoadedTouchdownCheck::new(0.5 * crate::LOADED_TOUCHDOWN * weight)
    }

    /// Records one sample.
    pub fn observe(&mut self, s: &Sample) {
        let now = [0, 1].map(|i| (s.feet[i].floor_on, s.feet[i].force.normal));
        if let Some((t, prev)) = self.last {
            if now.iter().all(|&(_, n)| n <= 0.0) {
                self.run += s.t - t;
                self.unloaded_time += s.t - t;
                self.longest_unloaded = self.longest_unloaded.max(self.run);
            } else {
                self.run = 0.0;
            }
            for i in 0..2 {
                // A floor that was on and is off now: the trailing foot's, switched off at a
                // touchdown. The other foot must carry the walker by then.
                if prev[i].0 && !now[i].0 {
                    self.switch_offs += 1;
                    let other = now[1 - i].1;
                    self.lightest_at_switch_off = self.lightest_at_switch_off.min(other);
                    if other < self.min_load {
                        self.light_switch_offs += 1;
                    }
                }
            }
        }
        self.last = Some((s.t, now));
    }

    /// Issue 11 item 6 on the walk `r` these samples came from: no sample with both normal
    /// forces zero (and no step whose [`crate::StepMetrics::unloaded_time`] is non-zero), at
    /// least `touchdowns` trailing floors switched off, and none while the other foot
    /// carried less than [`LoadedTouchdownCheck::min_load`]. The error says which failed.
    pub fn verify(&self, r: &crate::WalkResult, touchdowns: usize) -> Result<(), String> {
        if self.longest_unloaded > 0.0 {
            return Err(format!(
                "both feet unloaded for {} s ({} s in all)",
                self.longest_unloaded, self.unloaded_time
            ));
        }
        if let Some(m) = r.steps.iter().find(|m| m.unloaded_time > 0.0) {
            return Err(format!("step {}: {} s unloaded", m.step, m.unloaded_time));
        }
        if self.switch_offs < touchdowns {
            return Err(format!(
                "{} floor switch-offs, expected at least {touchdowns}",
                self.switch_offs
            ));
        }
        if self.light_switch_offs > 0 {
            return Err(format!(
                "{} trailing floors went off while the other foot carried less than {} N \
                 (lightest {} N)",
                self.light_switch_offs, self.min_load, self.lightest_at_switch_off
            ));
        }
        Ok(())
    }
}
