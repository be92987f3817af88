//! Tunes the aligner-off periodic (orbit) LQR, its weights and splay range, by CMA-ES over
//! seeded disturbance runs, then compares the best with the default weights on held-out
//! seeds and finds the largest sideways push survived at several phases of the step.
//!
//! `FAMILY=family.json cargo run --release -p strider-research --bin search_lqr -- [search|eval] [GENERATIONS] [POPULATION]`
//!
//! `FAMILY` (from `strider biped gait --mode 3d --out DIR`) defaults to the embedded
//! `GaitFamily::default_3d()`. The controller is `OrbitPolicy` over the family's
//! aligner-off orbit with its gains recomputed by `OrbitLqr::redesign` (no simulation).
//! Knobs (log10, `angles` = 1: the LQR gain is invariant under scaling `Q` and `R`
//! together): `rates`, `inputs`, `stance_input`, and the splay range's half width (rad).
//! Cost = minus the mean fraction of 40 steps survived over 8 noise runs (sigma 0.03-0.05
//! m/s) and 4 sideways pushes (0.08-0.2 m/s at phases 0.2-0.8 of step 4), from the
//! aligner-off gait. `eval W_RATES W_INPUTS W_STANCE RANGE` skips the search and evaluates
//! the given values.
use std::time::Instant;
use strider_research::{noise, sweep_options};

use rayon::prelude::*;
use strider_biped::{AlignerParams, Biped, BipedConfig};
use strider_search::{search, Knob, SearchOptions};
use strider_walk::lqr::{GaitFamily, LqrWeights};
use strider_walk::lqr::{OrbitLqr, OrbitPolicy};
use strider_walk::TorsoPush;
use strider_walk::{walk_with, PlacementHook, WalkDisturbances, WalkParams};
use strider_walk::{GaitState, SectionEvent};

/// A candidate controller: weights and splay half range.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    weights: LqrWeights,
    range: f64,
}

struct Bench {
    biped: Biped,
    params: WalkParams,
    /// The aligner-off orbit.
    off: OrbitLqr,
    /// The walks' start: the aligner-off gait's state and section.
    state: GaitState,
    at: SectionEvent,
}

impl Bench {
    fn controller(&self, c: &Candidate) -> Option<OrbitPolicy> {
        let orbit = self.off.redesign(&c.weights).ok()?;
        let mut pol = OrbitPolicy::new(vec![orbit]).ok()?;
        pol.splay_range = (-c.range, c.range);
        Some(pol)
    }

    /// Steps survived (of `steps`) from the aligner-off gait under `dist`.
    fn run(&self, c: &Candidate, dist: WalkDisturbances, steps: usize) -> usize {
        let Some(mut pol) = self.controller(c) else {
            return 0;
        };
        let opts = sweep_options(steps, dist);
        walk_with(
            &self.biped,
            &self.params,
            &opts,
            Some((&self.state, self.at)),
            PlacementHook::Policy(&mut pol),
            |_| std::ops::ControlFlow::Continue(()),
        )
        .map_or(0, |r| {
            if r.fell.is_none() {
                r.steps_taken
            } else {
                r.steps_taken.min(steps - 1)
            }
        })
    }

    /// Whether the walker survives a sideways push `dv` at step 4, `phase`, for 30 steps.
    fn survives_push(&self, c: &Candidate, dv: f64, phase: f64) -> bool {
        let push = TorsoPush {
            step: 4,
            phase,
            delta_v: [0.0, dv, 0.0],
        };
        let dist = WalkDisturbances {
            noise: 0.0,
            seed: 0,
            push: Some(push),
        };
        self.run(c, dist, 30) == 30
    }

    /// The largest push (m/s, in `dir` = +-1) survived at `phase`, by bisection on
    /// [0, 0.6] m/s to 0.01 m/s (assuming survival is monotone in the push).
    fn largest_push(&self, c: &Candidate, dir: f64, phase: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, 0.6);
        for _ in 0..6 {
            let mid = 0.5 * (lo + hi);
            if self.survives_push(c, dir * mid, phase) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

fn candidate(x: &[f64]) -> Candidate {
    Candidate {
        weights: LqrWeights {
            angles: 1.0,
            rates: 10f64.powf(x[0]),
            inputs: 10f64.powf(x[1]),
            stance_input: 10f64.powf(x[2]),
        },
        range: x[3],
    }
}

fn training_set() -> Vec<(WalkDisturbances, usize)> {
    let mut set: Vec<(WalkDisturbances, usize)> = (0..8u64)
        .map(|seed| {
            let noise = [0.03, 0.04, 0.05][seed as usize % 3];
            (strider_research::noise(noise, seed), 40)
        })
        .collect();
    for (dv, phase) in [(0.08, 0.2), (-0.12, 0.4), (0.15, 0.6), (-0.2, 0.8)] {
        set.push((
            WalkDisturbances {
                noise: 0.0,
                seed: 0,
                push: Some(TorsoPush {
                    step: 4,
                    phase,
                    delta_v: [0.0, dv, 0.0],
                }),
            },
            40,
        ));
    }
    set
}

fn report(bench: &Bench, name: &str, c: &Candidate) {
    let Ok(orbit) = bench.off.redesign(&c.weights) else {
        println!("{name}: {:?}: the redesign failed", c.weights);
        return;
    };
    let cl: Vec<String> = orbit.closed_loop[..4.min(orbit.closed_loop.len())]
        .iter()
        .map(|m| format!("{:.3}{:+.3}i", m[0], m[1]))
        .collect();
    println!(
        "{name}: {:?}, splay range +-{:.3}: closed loop |m| {:.3} [{}] (open loop {:.3})",
        c.weights,
        c.range,
        orbit.closed_loop_radius(),
        cl.join(", "),
        orbit.open_loop_radius()
    );
    let t0 = Instant::now();
    for sigma in [0.02, 0.05] {
        let steps: Vec<usize> = (100..108u64)
            .into_par_iter()
            .map(|seed| bench.run(c, noise(sigma, seed), 60))
            .collect();
        let mean = steps.iter().sum::<usize>() as f64 / steps.len() as f64;
        let full = steps.iter().filter(|&&s| s == 60).count();
        println!(
            "  held-out noise {sigma} (seeds 100-107): mean {mean:.1} of 60 steps, {full}/8 full, {steps:?}"
        );
    }
    let phases = [0.1, 0.3, 0.5, 0.7, 0.9];
    let cells: Vec<(f64, f64)> = phases.iter().flat_map(|&p| [(1.0, p), (-1.0, p)]).collect();
    let res: Vec<f64> = cells
        .par_iter()
        .map(|&(dir, p)| bench.largest_push(c, dir, p))
        .collect();
    for (i, p) in phases.iter().enumerate() {
        println!(
            "  largest sideways push at step 4, phase {p}: +y {:.3} m/s, -y {:.3} m/s",
            res[2 * i],
            res[2 * i + 1]
        );
    }
    println!("  ({:.0} s)", t0.elapsed().as_secs_f64());
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let family = match std::env::var("FAMILY") {
        Ok(path) => {
            println!("family: {path}");
            GaitFamily::from_json(&std::fs::read_to_string(&path).expect("family file"))
                .expect("family JSON")
        }
        Err(_) => {
            println!("family: embedded default");
            GaitFamily::default_3d().expect("embedded family")
        }
    };
    let off = family
        .orbits
        .iter()
        .find(|o| o.aligner == AlignerParams::OFF)
        .expect("an aligner-off orbit")
        .clone();
    let gait = family
        .gait_at(AlignerParams::OFF)
        .expect("an aligner-off gait");
    let config = BipedConfig::default();
    let mut params = WalkParams::three_d();
    params.aligner = AlignerParams::OFF;
    if let Err(e) = family.check(&config, &params) {
        println!("warning: {e}");
    }
    let bench = Bench {
        biped: Biped::new(config).unwrap(),
        params,
        state: gait.state.clone(),
        at: gait.at,
        off,
    };
    let default = Candidate {
        weights: LqrWeights::default(),
        range: 0.25,
    };
    let mode = args.get(1).map_or("search", |s| s.as_str());
    if mode == "eval" {
        let x: Vec<f64> = args[2..6].iter().map(|s| s.parse().unwrap()).collect();
        let c = Candidate {
            weights: LqrWeights {
                angles: 1.0,
                rates: x[0],
                inputs: x[1],
                stance_input: x[2],
            },
            range: x[3],
        };
        report(&bench, "default", &default);
        report(&bench, "given", &c);
        return;
    }
    let generations = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(6);
    let population = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(8);
    let set = training_set();
    let cost = |x: &[f64]| {
        let c = candidate(x);
        let total: usize = set
            .par_iter()
            .map(|&(d, steps)| bench.run(&c, d, steps))
            .sum();
        let max: usize = set.iter().map(|s| s.1).sum();
        -(total as f64) / max as f64
    };
    let t0 = Instant::now();
    println!(
        "default: training cost {:.3} ({:.0} s)",
        cost(&[-1.0, 0.0, 0.0, 0.25]),
        t0.elapsed().as_secs_f64()
    );
    let knobs = vec![
        Knob {
            name: "log10 rates".into(),
            lo: -3.0,
            hi: 1.0,
            start: -1.0,
        },
        Knob {
            name: "log10 inputs".into(),
            lo: -2.0,
            hi: 2.0,
            start: 0.0,
        },
        Knob {
            name: "log10 stance_input".into(),
            lo: -2.0,
            hi: 2.0,
            start: 0.0,
        },
        Knob {
            name: "splay half range".into(),
            lo: 0.1,
            hi: 0.5,
            start: 0.25,
        },
    ];
    let opts = SearchOptions {
        population,
        generations,
        sigma: 0.2,
        seed: 1,
    };
    let r = search(&knobs, &opts, cost, |g| {
        println!(
            "gen {:2}: best cost {:.3} at {:?} ({} evals, {:.0} s)",
            g.generation,
            g.best_cost,
            g.best
                .iter()
                .map(|v| (v * 1000.0).round() / 1000.0)
                .collect::<Vec<_>>(),
            g.evaluations,
            t0.elapsed().as_secs_f64()
        );
    })
    .unwrap();
    let best = candidate(&r.best);
    println!(
        "best: {best:?} cost {:.3} (search {:.0} s)",
        r.best_cost,
        t0.elapsed().as_secs_f64()
    );
    report(&bench, "default", &default);
    report(&bench, "best", &best);
    println!("total {:.0} s", t0.elapsed().as_secs_f64());
}
