//! What the gain search tunes: named knobs mapped onto [`WalkParams`] and [`RunOptions`],
//! the costs it minimises, and the 2D search as one call ([`TuneSpec`], [`tune_2d`]).

use std::ops::ControlFlow;

use strider_biped::Biped;

use strider_search::Knob;

use crate::params::{SpeedControl, WalkParams};
use crate::policy::PlacementHook;
use crate::preset::Preset;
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

/// The knobs of a preset's search: what the thesis leaves unstated, nothing Table 2.2
/// states. For `thesis-2d`: ankle gains, the speed controller's gains (§2.5.2, Table 2.2's
/// starred setpoints), touchdown detection (from [`crate::LOADED_TOUCHDOWN`] of the body
/// weight up to the whole weight, so a graze never counts), the swing's shortest
/// duration, the push start and the controller's ankle zero
/// ([`WalkParams::ankle_zero`]: the thesis does not say where its foot points at ankle 0).
/// The stance ankle stays at Table 2.2's 0 and the swing ankle at its -0.25.
pub fn knobs_for(preset: Preset) -> Vec<Knob> {
    let p = preset.params();
    let o = preset.run();
    let m = preset.model();
    let weight = m.total_mass() * m.gravity;
    let s = p.speed.unwrap_or(SpeedControl::tuned(0.66));
    vec![
        knob("ankle.kp", 20.0, 500.0, p.ankle.kp),
        knob("ankle.kd", 0.5, 20.0, p.ankle.kd),
        knob("speed.k", 0.0, 3.0, s.k),
        knob("speed.v_ref", 0.3, 1.2, s.v_ref),
        knob("speed.max_angle", 0.05, 0.8, s.max_angle),
        knob(
            "touchdown_force",
            crate::LOADED_TOUCHDOWN * weight,
            weight,
            p.touchdown_force,
        ),
        knob("min_swing_time", 0.0, 0.3, p.min_swing_time),
        knob("v0", 0.3, 1.2, o.v0),
        knob("start_angle", 0.1, 0.3, o.start_angle),
        knob("ankle_zero", -0.5, 0.2, p.ankle_zero),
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
            "ankle_zero" => p.ankle_zero = x,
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

/// A CMA-ES search of the 2D gait's unstated parameters ([`knobs_2d`]) over seeded noisy
/// walks, minimising the mean [`cost_2d`]. `Default` is the CLI's `strider biped tune`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TuneSpec {
    /// The model.
    pub model: strider_biped::BipedConfig,
    /// CMA-ES generations (1 ..= 1000).
    pub generations: usize,
    /// Candidates per generation (4 ..= 1000).
    pub population: usize,
    /// Seeded noisy walks per candidate (1 ..= 1000).
    pub seeds: u64,
    /// Steps per walk (2 ..= 10 000).
    pub steps: usize,
    /// Torso velocity kick at every touchdown, standard deviation (m/s, 0 ..= 1).
    pub noise: f64,
    /// Seed of the search; walk `k` of a candidate is seeded `seed * 1000 + k`.
    pub seed: u64,
    /// Initial CMA-ES step size (fraction of each knob's range).
    pub sigma: f64,
    /// Search a preset's unstated parameters ([`knobs_for`]) over its model and
    /// parameters instead of the 2D default's ([`knobs_2d`]); `model` is then the
    /// preset's.
    pub preset: Option<Preset>,
}

impl Default for TuneSpec {
    fn default() -> Self {
        TuneSpec {
            model: strider_biped::BipedConfig::default(),
            generations: 10,
            population: 20,
            seeds: 10,
            steps: 12,
            noise: 0.01,
            seed: 7,
            sigma: 0.25,
            preset: None,
        }
    }
}

impl TuneSpec {
    /// Walks the search takes.
    pub fn walks(&self) -> usize {
        self.generations * self.population * self.seeds as usize
    }

    /// Checks every value; the error names the first bad one and its accepted range.
    pub fn validate(&self) -> Result<(), crate::WalkError> {
        let bad = |m: String| Err(crate::WalkError::Params(format!("tune: {m}")));
        if !(1..=1000).contains(&self.generations) {
            return bad(format!(
                "generations = {}; accepted: 1 ..= 1000",
                self.generations
            ));
        }
        if !(4..=1000).contains(&self.population) {
            return bad(format!(
                "population = {}; accepted: 4 ..= 1000",
                self.population
            ));
        }
        if !(1..=1000).contains(&self.seeds) {
            return bad(format!("seeds = {}; accepted: 1 ..= 1000", self.seeds));
        }
        if !(2..=10_000).contains(&self.steps) {
            return bad(format!("steps = {}; accepted: 2 ..= 10000", self.steps));
        }
        if !(self.noise.is_finite() && (0.0..=1.0).contains(&self.noise)) {
            return bad(format!("noise = {}; accepted: 0 ..= 1 m/s", self.noise));
        }
        Ok(())
    }
}

/// What [`tune_2d`] found.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TuneReport {
    /// The best mean cost (minus mean steps survived, plus the distance to the thesis gait).
    pub best_cost: f64,
    /// The best knob values by name.
    pub knobs: std::collections::BTreeMap<String, f64>,
    /// The same in the knobs' order.
    #[serde(skip)]
    pub values: Vec<(String, f64)>,
    /// The best push-start speed (m/s).
    pub v0: f64,
    /// The best push-start half angle (rad).
    pub start_angle: f64,
    /// Walks taken.
    pub walks: usize,
    /// The best controller parameters (a walk configuration).
    #[serde(skip)]
    pub params: WalkParams,
    /// Per-generation history.
    #[serde(skip)]
    pub history: Vec<strider_search::Generation>,
}

/// Progress of [`tune_2d_resumable`]: walks taken by this run, walks a checkpoint already
/// held (not retaken), and all the search's walks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TuneProgress {
    /// Walks this run has taken.
    pub done: usize,
    /// Walks whose costs came from the checkpoint.
    pub resumed: usize,
    /// All walks of the search ([`TuneSpec::walks`]).
    pub total: usize,
}

/// Runs the search `spec` describes; `walk_done` is called (from any thread) after each
/// walk with the number done so far.
pub fn tune_2d(
    spec: &TuneSpec,
    walk_done: &(dyn Fn(usize) + Sync),
) -> Result<TuneReport, crate::WalkError> {
    tune_2d_resumable(spec, None, &|p| walk_done(p.done))
}

/// [`tune_2d`] with a checkpoint: after every generation the costs of its candidates are
/// appended to `checkpoint` (a file fingerprinted with the spec, the knobs and the crate
/// version). A rerun with the same file replays the completed generations from it without
/// walking (CMA-ES is deterministic in its seed, and so are the seeded walks) and continues:
/// the result is bit for bit that of an uninterrupted run. `progress` is called once at the
/// start and after each walk.
pub fn tune_2d_resumable(
    spec: &TuneSpec,
    checkpoint: Option<&std::path::Path>,
    progress: &(dyn Fn(TuneProgress) + Sync),
) -> Result<TuneReport, crate::WalkError> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use strider_search::checkpoint::{f64_hex, hex_f64, Checkpoint};
    spec.validate()?;
    let biped = Biped::new(spec.model.clone())?;
    let (base, knobs, run) = match spec.preset {
        Some(p) => (p.params(), knobs_for(p), p.run()),
        None => (WalkParams::two_d(), knobs_2d(), RunOptions::default()),
    };
    let mut options = RunOptions {
        steps: spec.steps,
        ..run
    };
    options.simulation.sample_dt = f64::INFINITY;
    let fingerprint = format!(
        "strider-walk {} tune_2d {}",
        env!("CARGO_PKG_VERSION"),
        serde_json::to_string(&(spec, &knobs)).unwrap_or_default()
    );
    let (mut ckpt, records) = match checkpoint {
        Some(p) => {
            let (c, r) = Checkpoint::open(p, &fingerprint)?;
            (Some(c), r)
        }
        None => (None, Vec::new()),
    };
    // A record: the candidate's knob values and its cost, as exact bits.
    let known: std::collections::HashMap<Vec<u64>, f64> = records
        .iter()
        .filter_map(|r| {
            let (x, c) = r.split_once(';')?;
            let x: Option<Vec<u64>> = x.split(',').map(|v| hex_f64(v).map(f64::to_bits)).collect();
            Some((x?, hex_f64(c)?))
        })
        .collect();
    let seeds = spec.seeds as usize;
    let total = spec.walks();
    let resumed = (known.len() * seeds).min(total);
    progress(TuneProgress {
        done: 0,
        resumed,
        total,
    });
    let done = AtomicUsize::new(0);
    let pending = std::sync::Mutex::new(Vec::<String>::new());
    let mut write_error = None;
    let opts = strider_search::SearchOptions {
        population: spec.population,
        generations: spec.generations,
        sigma: spec.sigma,
        seed: spec.seed,
    };
    let result = strider_search::search(
        &knobs,
        &opts,
        |x| {
            let key: Vec<u64> = x.iter().map(|v| v.to_bits()).collect();
            if let Some(&c) = known.get(&key) {
                return c;
            }
            let (p, o) = apply(&knobs, x, &base, &options);
            let mut c = 0.0;
            for k in 0..spec.seeds {
                let o = RunOptions {
                    disturbances: crate::WalkDisturbances {
                        noise: spec.noise,
                        seed: spec.seed * 1000 + k,
                        push: None,
                    },
                    ..o
                };
                c += try_walk(&biped, &p, &o).map_or(0.0, |r| cost_2d(&r, spec.steps));
                progress(TuneProgress {
                    done: done.fetch_add(1, Ordering::Relaxed) + 1,
                    resumed,
                    total,
                });
            }
            let c = c / spec.seeds as f64;
            let x: Vec<String> = x.iter().map(|&v| f64_hex(v)).collect();
            let record = format!("{};{}", x.join(","), f64_hex(c));
            pending
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(record);
            c
        },
        |_| {
            // A generation is complete: its costs go to disk before the next starts, sorted
            // so the file does not depend on which thread finished first.
            let mut records =
                std::mem::take(&mut *pending.lock().unwrap_or_else(|e| e.into_inner()));
            records.sort_unstable();
            if let (Some(c), None) = (ckpt.as_mut(), &write_error) {
                if let Err(e) = c.append(&records) {
                    write_error = Some(e);
                }
            }
        },
    )?;
    if let Some(e) = write_error {
        return Err(e.into());
    }
    let (params, best_options) = apply(&knobs, &result.best, &base, &options);
    let values: Vec<(String, f64)> = result
        .knobs
        .iter()
        .zip(&result.best)
        .map(|(k, v)| (k.name.clone(), *v))
        .collect();
    Ok(TuneReport {
        best_cost: result.best_cost,
        knobs: values.iter().cloned().collect(),
        values,
        v0: best_options.v0,
        start_angle: best_options.start_angle,
        walks: spec.walks(),
        params,
        history: result.history,
    })
}
