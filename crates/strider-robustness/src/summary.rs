//! What a map's rows say: counts by outcome, fall reason and direction, and the survival
//! tables its figures draw. Survival at a point is the fraction of its walks that took
//! every step, among those that walked or fell: numerical failures and refused walks are
//! counted apart, never as falls (NaN where a point has none of either).

use std::collections::BTreeMap;

use serde::Serialize;

use crate::row::{FallDirection, Outcome, Row};
use crate::spec::ResolvedMap;

/// Survival over phase x magnitude at one push direction.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DirectionSurvival {
    /// The push direction (degrees).
    pub direction: f64,
    /// `survival[phase][magnitude]`, over the seeds, noise levels and step-downs.
    pub survival: Vec<Vec<f64>>,
    /// `mean_steps[phase][magnitude]`: steps taken, mean over the same walks (all of
    /// them, numerical failures included).
    pub mean_steps: Vec<Vec<f64>>,
    /// Per phase, the largest push magnitude (m/s) such that every walk at it and at
    /// every smaller magnitude survived; `None` if the smallest already fell.
    pub largest_survived: Vec<Option<f64>>,
}

/// A map's summary (deterministic: a function of the rows alone).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Rows summarised.
    pub cells: usize,
    /// Walks that took every step.
    pub walked: usize,
    /// Walks that fell (or stalled).
    pub fell: usize,
    /// Walks the integrator gave up on.
    pub numerical: usize,
    /// Walks the walk layer refused while walking.
    pub errors: usize,
    /// Falls by reason.
    pub fall_reasons: BTreeMap<String, usize>,
    /// Falls by direction.
    pub fall_directions: BTreeMap<String, usize>,
    /// The push magnitudes (m/s).
    pub magnitudes: Vec<f64>,
    /// The push phases.
    pub phases: Vec<f64>,
    /// Survival per push direction.
    pub directions: Vec<DirectionSurvival>,
    /// Survival per noise level `(noise m/s, survival)`, over every other axis.
    pub noise: Vec<(f64, f64)>,
    /// Survival per step-down height `(m, survival)`, over every other axis.
    pub step_down: Vec<(f64, f64)>,
}

#[derive(Clone, Copy, Default)]
struct Tally {
    walked: usize,
    fell: usize,
    walks: usize,
    steps: usize,
}

impl Tally {
    fn add(&mut self, r: &Row) {
        self.walks += 1;
        self.steps += r.steps_taken;
        match r.outcome {
            Outcome::Walked => self.walked += 1,
            Outcome::Fell => self.fell += 1,
            Outcome::Numerical | Outcome::Error => {}
        }
    }
    fn mean_steps(self) -> f64 {
        match self.walks {
            0 => f64::NAN,
            n => self.steps as f64 / n as f64,
        }
    }
    fn survival(self) -> f64 {
        match self.walked + self.fell {
            0 => f64::NAN,
            n => self.walked as f64 / n as f64,
        }
    }
}

impl Summary {
    /// The summary of `rows` (cells of `map`, any subset, any order).
    pub fn of(map: &ResolvedMap, rows: &[Row]) -> Summary {
        let (nm, np, nd) = (map.magnitude.len(), map.phase.len(), map.direction.len());
        let mut grid = vec![vec![vec![Tally::default(); nm]; np]; nd];
        let mut noise = vec![Tally::default(); map.noise.len()];
        let mut step = vec![Tally::default(); map.step_down.len()];
        let mut s = Summary {
            cells: rows.len(),
            walked: 0,
            fell: 0,
            numerical: 0,
            errors: 0,
            fall_reasons: BTreeMap::new(),
            fall_directions: BTreeMap::new(),
            magnitudes: map.magnitude.clone(),
            phases: map.phase.clone(),
            directions: Vec::new(),
            noise: Vec::new(),
            step_down: Vec::new(),
        };
        for r in rows {
            match r.outcome {
                Outcome::Walked => s.walked += 1,
                Outcome::Fell => s.fell += 1,
                Outcome::Numerical => s.numerical += 1,
                Outcome::Error => s.errors += 1,
            }
            if r.outcome == Outcome::Fell {
                *s.fall_reasons.entry(r.fall_reason.clone()).or_default() += 1;
                if r.fall_direction != FallDirection::None {
                    let d = r.fall_direction.as_str().to_string();
                    *s.fall_directions.entry(d).or_default() += 1;
                }
            }
            let p = map.point(r.index);
            grid[p.direction][p.phase][p.magnitude].add(r);
            noise[p.noise].add(r);
            step[p.step_down].add(r);
        }
        s.directions = grid
            .iter()
            .zip(&map.direction)
            .map(|(by_phase, &direction)| {
                let survival: Vec<Vec<f64>> = by_phase
                    .iter()
                    .map(|m| m.iter().map(|t| t.survival()).collect())
                    .collect();
                let largest_survived = survival
                    .iter()
                    .map(|row| {
                        let mut order: Vec<usize> = (0..nm).collect();
                        order.sort_by(|&a, &b| map.magnitude[a].total_cmp(&map.magnitude[b]));
                        order
                            .iter()
                            .take_while(|&&i| row[i] == 1.0)
                            .last()
                            .map(|&i| map.magnitude[i])
                    })
                    .collect();
                DirectionSurvival {
                    direction,
                    survival,
                    mean_steps: by_phase
                        .iter()
                        .map(|m| m.iter().map(|t| t.mean_steps()).collect())
                        .collect(),
                    largest_survived,
                }
            })
            .collect();
        s.noise = map
            .noise
            .iter()
            .zip(&noise)
            .map(|(&v, t)| (v, t.survival()))
            .collect();
        s.step_down = map
            .step_down
            .iter()
            .zip(&step)
            .map(|(&v, t)| (v, t.survival()))
            .collect();
        s
    }
}
