//! Tunes the aligner-off step LQR (its weights and splay range) by CMA-ES over seeded
//! disturbance runs, then compares the best with the default weights on held-out seeds and
//! finds the largest sideways push survived at several phases of the step.
//!
//! `FAMILY=/work/lqr_family_td.json cargo run --release -p strider-gait --example search_lqr -- [search|eval] [GENERATIONS] [POPULATION]`
//!
//! Knobs (log10, `angles` = 1: the LQR gain is invariant under scaling `Q` and `R` together):
//! `rates`, `inputs`, `stance_input`, and the splay range's half width (rad). Cost = minus
//! the mean fraction of 40 steps survived over 9 noise runs (sigma 0.01-0.02 m/s) and 4
//! sideways pushes, from the aligner-off periodic gait. `eval W_RATES W_INPUTS W_STANCE RANGE`
//! skips the search and evaluates the given values.
use std::time::Instant;

use nalgebra::{UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_distr::Distribution;
use rayon::prelude::*;
use strider_biped::{torso_orientation, Biped, BipedConfig, NQ};
use strider_gait::gait::{mirror_state, GaitState};
use strider_gait::search::{search, Knob, SearchOptions};
use strider_gait::step_lqr::{LqrGait, LqrWeights, StepLqr};
use strider_gait::walk::Push;
use strider_gait::{walk_with, Disturbances, WalkOptions, WalkParams};

/// A candidate controller: weights and splay half range.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    weights: LqrWeights,
    range: f64,
}

struct Bench {
    biped: Biped,
    params: WalkParams,
    off: LqrGait,
    /// Walk one step at a time, turned to yaw 0 at every touchdown (see [`Bench::run_turned`]).
    turned: bool,
}

impl Bench {
    fn controller(&self, c: &Candidate) -> Option<StepLqr> {
        let g = self.off.redesign(&c.weights).ok()?;
        let mut lqr = StepLqr::new(vec![g]).ok()?;
        lqr.splay_range = (-c.range, c.range);
        Some(lqr)
    }

    /// Steps survived (of `steps`) from the aligner-off gait under `dist`.
    fn run(&self, c: &Candidate, dist: Disturbances, steps: usize) -> usize {
        if self.turned {
            return self.run_turned(c, dist, steps);
        }
        let Some(mut lqr) = self.controller(c) else {
            return 0;
        };
        let opts = WalkOptions {
            steps,
            sample_dt: f64::INFINITY,
            max_step_time: 2.0,
            disturbances: dist,
            ..Default::default()
        };
        walk_with(
            &self.biped,
            &self.params,
            &opts,
            Some((&self.off.state, self.off.at)),
            Some(&mut lqr),
            |_| std::ops::ControlFlow::Continue(()),
        )
        .map_or(0, |r| r.steps_taken)
    }

    /// [`Bench::run`] one step at a time, the state turned about the vertical at every
    /// touchdown so the torso's yaw is 0, as the family's step map assumes (its section
    /// drops the yaw). The physics is invariant under that turn; the controller is not: its
    /// speed control uses the torso's world x velocity. So this emulates a speed controller
    /// that measures along the heading at the step's touchdown. The noise is drawn as in
    /// `walk_with` (same seed, same order); a push's phase is scaled to the gait's step.
    fn run_turned(&self, c: &Candidate, dist: Disturbances, steps: usize) -> usize {
        let off = &self.off;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(dist.seed);
        let noise = rand_distr::Normal::new(0.0, dist.noise).unwrap();
        let mut state = off.state.clone();
        for n in 0..steps {
            let Some(mut lqr) = self.controller(c) else {
                return n;
            };
            // The state is mirrored at every step: a push in an odd step comes mirrored.
            let push = dist.push.filter(|p| p.step == n).map(|p| Push {
                step: 0,
                // walk_with times the first step's push by 0.65 s.
                phase: p.phase * off.step_time / 0.65,
                delta_v: [
                    p.delta_v[0],
                    if n % 2 == 0 {
                        p.delta_v[1]
                    } else {
                        -p.delta_v[1]
                    },
                    p.delta_v[2],
                ],
            });
            let opts = WalkOptions {
                steps: 1,
                sample_dt: f64::INFINITY,
                max_step_time: 2.0,
                disturbances: Disturbances {
                    noise: 0.0,
                    seed: 0,
                    push,
                },
                ..Default::default()
            };
            let Ok(r) = walk_with(
                &self.biped,
                &self.params,
                &opts,
                Some((&state, off.at)),
                Some(&mut lqr),
                |_| std::ops::ControlFlow::Continue(()),
            ) else {
                return n;
            };
            if r.steps_taken < 1 {
                return n;
            }
            let mut y = mirror_state(&r.final_state);
            let q = torso_orientation(&y);
            let yaw = q.euler_angles().2;
            let q = UnitQuaternion::from_euler_angles(0.0, 0.0, -yaw) * q;
            y[0] = 0.0;
            y[1] = 0.0;
            y[3] = q.i;
            y[4] = q.j;
            y[5] = q.k;
            y[6] = q.w;
            if dist.noise > 0.0 {
                let dv = Vector3::new(noise.sample(&mut rng), noise.sample(&mut rng), 0.0);
                let body = q.inverse() * dv;
                for k in 0..3 {
                    y[NQ + k] += body[k];
                }
            }
            // The touchdown's discrete state: the gait's, with the new stance knee's lock
            // engaged if the knee is extended.
            let mut mode = off.state.mode;
            mode.knee_locks[1].engaged = y[13] <= 1e-4;
            state = GaitState {
                y,
                mode,
                splay: off.state.splay,
            };
        }
        steps
    }

    /// Where one and two undisturbed steps from the gait's touchdown state, turned about
    /// the vertical by `yaw`, end, less the gait (in the section's coordinates).
    fn heading_check(
        &self,
        params: &WalkParams,
        yaw: f64,
    ) -> (nalgebra::DVector<f64>, nalgebra::DVector<f64>) {
        let off = &self.off;
        let mut st = off.state.clone();
        let q = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw) * torso_orientation(&st.y);
        st.y[3] = q.i;
        st.y[4] = q.j;
        st.y[5] = q.k;
        st.y[6] = q.w;
        let x_star = nalgebra::DVector::from_vec(off.x_star.clone());
        let mut out = Vec::new();
        for steps in [1usize, 2] {
            let opts = WalkOptions {
                steps,
                sample_dt: f64::INFINITY,
                max_step_time: 2.0,
                ..Default::default()
            };
            let r = walk_with(
                &self.biped,
                params,
                &opts,
                Some((&st, off.at)),
                None,
                |_| std::ops::ControlFlow::Continue(()),
            )
            .unwrap();
            let y = if steps == 1 {
                mirror_state(&r.final_state)
            } else {
                r.final_state
            };
            out.push(off.section.coords(&y) - &x_star);
        }
        (out[0].clone(), out[1].clone())
    }

    /// Whether the walker survives a sideways push `dv` at step 4, `phase`, for 30 steps.
    fn survives_push(&self, c: &Candidate, dv: f64, phase: f64) -> bool {
        let push = Push {
            step: 4,
            phase,
            delta_v: [0.0, dv, 0.0],
        };
        let dist = Disturbances {
            noise: 0.0,
            seed: 0,
            push: Some(push),
        };
        self.run(c, dist, 30) == 30
    }

    /// The largest push (m/s, in `dir` = +-1) survived at `phase`: a scan over a grid, then
    /// bisection above the last survived grid point.
    fn largest_push(&self, c: &Candidate, dir: f64, phase: f64) -> f64 {
        let grid = [0.01, 0.02, 0.03, 0.05, 0.08, 0.12, 0.2, 0.3];
        let mut lo = 0.0;
        let mut hi = None;
        for &g in &grid {
            if self.survives_push(c, dir * g, phase) {
                lo = g;
            } else {
                hi = Some(g);
                break;
            }
        }
        let Some(mut hi) = hi else { return lo };
        for _ in 0..2 {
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

fn training_set() -> Vec<(Disturbances, usize)> {
    let mut set: Vec<(Disturbances, usize)> = (0..9u64)
        .map(|seed| {
            let noise = [0.01, 0.015, 0.02][seed as usize % 3];
            (
                Disturbances {
                    noise,
                    seed,
                    push: None,
                },
                40,
            )
        })
        .collect();
    for (dv, phase) in [(0.04, 0.2), (-0.04, 0.5), (0.06, 0.8), (-0.07, 0.3)] {
        set.push((
            Disturbances {
                noise: 0.0,
                seed: 0,
                push: Some(Push {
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
    let g = bench.off.redesign(&c.weights).unwrap();
    let cl: Vec<String> = g.closed_loop[..4]
        .iter()
        .map(|m| format!("{:.3}{:+.3}i", m[0], m[1]))
        .collect();
    println!(
        "{name}: {:?}, splay range +-{:.3}: closed loop |m| {:.3} [{}]",
        c.weights,
        c.range,
        g.closed_loop_radius(),
        cl.join(", ")
    );
    let t0 = Instant::now();
    for sigma in [0.01, 0.02] {
        let steps: Vec<usize> = (100..108u64)
            .into_par_iter()
            .map(|seed| {
                bench.run(
                    c,
                    Disturbances {
                        noise: sigma,
                        seed,
                        push: None,
                    },
                    60,
                )
            })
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
    let path = std::env::var("FAMILY").unwrap_or("/work/lqr_family_td.json".into());
    let family: Vec<LqrGait> =
        serde_json::from_str(&std::fs::read_to_string(path).expect("family file"))
            .expect("family JSON");
    let off = family
        .iter()
        .find(|g| g.aligner.kp == 0.0)
        .expect("an aligner-off gait")
        .clone();
    let mut params = WalkParams::three_d();
    params.aligner = off.aligner;
    let mut bench = Bench {
        biped: Biped::new(BipedConfig::default()).unwrap(),
        params,
        off,
        turned: std::env::var("TURNED").is_ok_and(|v| v == "1"),
    };
    if bench.turned {
        println!("walks turned to yaw 0 at every touchdown (heading-invariant speed control)");
    }
    let default = Candidate {
        weights: LqrWeights::default(),
        range: 0.25,
    };
    let mode = args.get(1).map_or("search", |s| s.as_str());
    if mode == "heading" {
        // Is the aligner-off step map heading-invariant, as its section assumes?
        let mut no_speed = bench.params;
        no_speed.speed = None;
        let (a0, _) = bench.heading_check(&bench.params, 0.0);
        let (c0, _) = bench.heading_check(&no_speed, 0.0);
        for yaw in [0.0, 0.02, 0.1, -0.1, 0.5] {
            let (a, b) = bench.heading_check(&bench.params, yaw);
            let (c, _) = bench.heading_check(&no_speed, yaw);
            println!(
                "start turned by {yaw:+.2} rad: |x - x*| after 1 step {:.2e}, after 2 steps {:.2e}; 1-step change by the turn: {:.2e}, with speed control off {:.2e}",
                a.norm(),
                b.norm(),
                (&a - &a0).norm(),
                (&c - &c0).norm()
            );
        }
        // The controller with and without the turn, same seeds and pushes.
        for turned in [false, true] {
            bench.turned = turned;
            println!("turned to yaw 0 at every touchdown: {turned}");
            for sigma in [0.01, 0.02] {
                let v: Vec<usize> = (0..8u64)
                    .into_par_iter()
                    .map(|seed| {
                        bench.run(
                            &default,
                            Disturbances {
                                noise: sigma,
                                seed,
                                push: None,
                            },
                            60,
                        )
                    })
                    .collect();
                println!("  noise {sigma}, seeds 0-7: steps of 60 {v:?}");
            }
            for dv in [0.03, 0.05] {
                let v: Vec<usize> = [0.1, 0.3, 0.5, 0.7, 0.9]
                    .par_iter()
                    .map(|&phase| {
                        let push = Push {
                            step: 4,
                            phase,
                            delta_v: [0.0, dv, 0.0],
                        };
                        bench.run(
                            &default,
                            Disturbances {
                                noise: 0.0,
                                seed: 0,
                                push: Some(push),
                            },
                            30,
                        )
                    })
                    .collect();
                println!("  push +{dv} m/s at step 4, phases 0.1-0.9: steps of 30 {v:?}");
            }
        }
        return;
    }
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
    let generations = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10);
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
    println!("best: {best:?} cost {:.3}", r.best_cost);
    report(&bench, "default", &default);
    report(&bench, "best", &best);
}
