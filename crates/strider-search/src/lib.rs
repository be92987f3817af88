//! # strider-search
//!
//! Parameter search by CMA-ES (the `cmaes` crate) over box-bounded knobs, evaluated in
//! parallel (rayon, inside `cmaes`), seeded so a search reproduces. Generic: the cost is any
//! `Fn(&[f64]) -> f64`; what the knobs mean is the caller's (e.g. `strider_walk::tune`).
//!
//! The search works in normalised coordinates `u` in `[0, 1]^d` mapped to each knob's range
//! `lo + u (hi - lo)`; a sample outside the box is clamped and pays a penalty of its squared
//! distance to the box, so CMA-ES is pulled back without a discontinuity.
//!
//! [`checkpoint`] keeps a long job's completed work on disk (a fingerprinted record file)
//! so a rerun after a kill continues where it stopped.

#![warn(missing_docs)]

pub mod checkpoint;

use cmaes::{CMAESOptions, ParallelObjectiveFunction};
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// A search that cannot run: a bad knob or option, named with its accepted range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SearchError {
    /// A knob's range or start is invalid, or there are none.
    #[error("search knobs: {0}")]
    Knob(String),
    /// The search options are out of range.
    #[error("search options: {0}")]
    Options(String),
}

/// A tunable parameter with its search range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Knob {
    /// Name (as in the config file).
    pub name: String,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// Starting value.
    pub start: f64,
}

/// Options of a search.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchOptions {
    /// Candidates per generation.
    pub population: usize,
    /// Generations.
    pub generations: usize,
    /// Initial step size in normalised units (fraction of each range).
    pub sigma: f64,
    /// Seed of the sampler.
    pub seed: u64,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            population: 12,
            generations: 20,
            sigma: 0.2,
            seed: 1,
        }
    }
}

/// One generation's outcome.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Generation {
    /// Generation number (1-based).
    pub generation: usize,
    /// Best cost so far.
    pub best_cost: f64,
    /// Best knob values so far.
    pub best: Vec<f64>,
    /// Objective evaluations so far.
    pub evaluations: usize,
}

/// The result of a search.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SearchResult {
    /// The knobs searched.
    pub knobs: Vec<Knob>,
    /// Best knob values found.
    pub best: Vec<f64>,
    /// Their cost.
    pub best_cost: f64,
    /// Per-generation history.
    pub history: Vec<Generation>,
}

fn to_values(knobs: &[Knob], u: &DVector<f64>) -> (Vec<f64>, f64) {
    let mut penalty = 0.0;
    let x = knobs
        .iter()
        .zip(u.iter())
        .map(|(k, &ui)| {
            let c = ui.clamp(0.0, 1.0);
            penalty += (ui - c) * (ui - c);
            k.lo + c * (k.hi - k.lo)
        })
        .collect();
    (x, penalty)
}

struct Objective<'a, F> {
    knobs: &'a [Knob],
    cost: &'a F,
}

impl<F: Fn(&[f64]) -> f64 + Sync> ParallelObjectiveFunction for Objective<'_, F> {
    fn evaluate_parallel(&self, u: &DVector<f64>) -> f64 {
        let (x, penalty) = to_values(self.knobs, u);
        let c = (self.cost)(&x);
        // CMA-ES needs finite values; a failed candidate is just very bad.
        if c.is_finite() {
            c + 10.0 * penalty
        } else {
            1e9
        }
    }
}

/// Minimises `cost(values)` over the knobs' box with CMA-ES, calling `progress` after each
/// generation (the CLI draws a progress bar from it).
pub fn search<F, P>(
    knobs: &[Knob],
    options: &SearchOptions,
    cost: F,
    mut progress: P,
) -> Result<SearchResult, SearchError>
where
    F: Fn(&[f64]) -> f64 + Sync,
    P: FnMut(&Generation),
{
    if knobs.is_empty() {
        return Err(SearchError::Knob("none; accepted: at least one".into()));
    }
    for k in knobs {
        if !(k.lo.is_finite()
            && k.hi.is_finite()
            && k.lo < k.hi
            && k.start >= k.lo
            && k.start <= k.hi)
        {
            return Err(SearchError::Knob(format!(
                "{}: range [{}, {}] with start {}; accepted: finite, lo < hi, start inside",
                k.name, k.lo, k.hi, k.start
            )));
        }
    }
    if options.population < 4
        || options.generations == 0
        || !(options.sigma > 0.0 && options.sigma < 1.0)
    {
        return Err(SearchError::Options(format!(
            "population = {}, generations = {}, sigma = {}; accepted: population >= 4, \
             generations >= 1, 0 < sigma < 1",
            options.population, options.generations, options.sigma
        )));
    }
    let u0: Vec<f64> = knobs
        .iter()
        .map(|k| (k.start - k.lo) / (k.hi - k.lo))
        .collect();
    let objective = Objective { knobs, cost: &cost };
    let mut cma = CMAESOptions::new(u0, options.sigma)
        .population_size(options.population)
        .max_generations(options.generations)
        .seed(options.seed)
        .build(objective)
        .map_err(|e| SearchError::Options(format!("CMA-ES: {e:?}")))?;
    let mut history = Vec::new();
    loop {
        let done = cma.next_parallel();
        let (best_u, best_cost) = match cma.overall_best_individual() {
            Some(b) => (b.point.clone(), b.value),
            None => (cma.mean().clone(), f64::INFINITY),
        };
        let g = Generation {
            generation: cma.generation(),
            best_cost,
            best: to_values(knobs, &best_u).0,
            evaluations: cma.function_evals(),
        };
        progress(&g);
        history.push(g);
        if done.is_some() {
            break;
        }
    }
    let last = history
        .last()
        .cloned()
        .ok_or_else(|| SearchError::Options("the search ran no generation".into()))?;
    Ok(SearchResult {
        knobs: knobs.to_vec(),
        best: last.best,
        best_cost: last.best_cost,
        history,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_a_shifted_quadratic_inside_the_box() {
        let knobs = vec![
            Knob {
                name: "a".into(),
                lo: -2.0,
                hi: 2.0,
                start: 1.5,
            },
            Knob {
                name: "b".into(),
                lo: 0.0,
                hi: 10.0,
                start: 1.0,
            },
        ];
        let opts = SearchOptions {
            population: 8,
            generations: 60,
            sigma: 0.3,
            seed: 3,
        };
        let r = search(
            &knobs,
            &opts,
            |x| (x[0] + 0.7).powi(2) + (x[1] - 6.0).powi(2),
            |_| {},
        )
        .unwrap();
        assert!(
            (r.best[0] + 0.7).abs() < 1e-3 && (r.best[1] - 6.0).abs() < 1e-3,
            "{:?}",
            r.best
        );
        // Same seed, same search.
        let r2 = search(
            &knobs,
            &opts,
            |x| (x[0] + 0.7).powi(2) + (x[1] - 6.0).powi(2),
            |_| {},
        )
        .unwrap();
        assert_eq!(r.best, r2.best);
    }
}
