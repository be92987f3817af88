//! The map a user declares: a TOML spec ([`MapSpec`]) with the walk (preset, controller,
//! aligner, steps, when the push comes, where the floor steps down) and the grid's axes
//! ([`Grid`]), each a list of values or an evenly spaced range; any axis left out holds
//! one value (no push, no noise, a flat floor, seed 1).

use serde::{Deserialize, Serialize};
use strider_biped::AlignerParams;
use strider_walk::{ControllerName, Start, TorsoPush, WalkMode, WalkSpec};

use crate::RobustnessError;

/// The most values on one axis of the grid.
pub const MAX_AXIS: usize = 1000;
/// The most cells of one map (all shards together): ~11 core-hours of 20-step 3D walks
/// per 80 000 cells; the rows are held in memory.
pub const MAX_MAP_CELLS: usize = 200_000;
/// The most steps of one walk.
pub const MAX_STEPS: usize = 500;
/// The largest push (m/s) and the largest step in the floor (m) a spec may ask for.
pub const MAX_PUSH: f64 = 5.0;
/// See [`MAX_PUSH`].
pub const MAX_STEP_DOWN: f64 = 0.2;
/// The largest noise level (m/s, standard deviation of the touchdown kick).
pub const MAX_NOISE: f64 = 2.0;

/// One axis of the grid: `[v0, v1, ...]` or `{ from = A, to = B, n = N }` (N evenly
/// spaced values, both ends included; N = 1: `from`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Axis {
    /// Listed values.
    Values(Vec<f64>),
    /// An evenly spaced range.
    Range {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// Number of values.
        n: usize,
    },
}

impl Axis {
    fn one(v: f64) -> Axis {
        Axis::Values(vec![v])
    }

    /// The axis' values, checked: 1 ..= [`MAX_AXIS`] finite values in `range`.
    pub fn values(&self, name: &str, range: (f64, f64)) -> Result<Vec<f64>, RobustnessError> {
        let v = match self {
            Axis::Values(v) => v.clone(),
            Axis::Range { from, to, n } => {
                if *n == 0 || *n > MAX_AXIS {
                    return Err(RobustnessError::spec(
                        format!("grid.{name}.n"),
                        n,
                        format!("1 ..= {MAX_AXIS}"),
                    ));
                }
                (0..*n)
                    .map(|i| match n {
                        1 => *from,
                        _ => from + (to - from) * i as f64 / (n - 1) as f64,
                    })
                    .collect()
            }
        };
        if v.is_empty() || v.len() > MAX_AXIS {
            return Err(RobustnessError::spec(
                format!("grid.{name}"),
                format!("{} values", v.len()),
                format!("1 ..= {MAX_AXIS} values"),
            ));
        }
        if let Some(bad) = v
            .iter()
            .find(|x| !x.is_finite() || **x < range.0 || **x > range.1)
        {
            return Err(RobustnessError::spec(
                format!("grid.{name}"),
                bad,
                format!("{} ..= {}", range.0, range.1),
            ));
        }
        Ok(v)
    }
}

/// The grid's axes. Every cell is one walk; the cells run through the axes with
/// `magnitude` fastest, then `phase`, `seed`, `noise`, `step_down`, `direction`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Grid {
    /// Push magnitude: the change of the torso's horizontal velocity (m/s); 0 = no push.
    pub magnitude: Axis,
    /// When the push comes: fraction of the previous step's duration after the push
    /// step's touchdown (0 ..= [`TorsoPush::MAX_PHASE`]).
    pub phase: Axis,
    /// Push direction in the horizontal plane (degrees from world +x towards +y: 90 is a
    /// push to the left, -90 to the right, 0 from behind).
    pub direction: Axis,
    /// Standard deviation of the random torso velocity kick at every touchdown (m/s).
    pub noise: Axis,
    /// Height of a step down in the floor at `step_x` (m; negative: a step up).
    pub step_down: Axis,
    /// Seeds of the noise (one walk per seed and per other point).
    pub seeds: Vec<u64>,
}

impl Default for Grid {
    fn default() -> Self {
        Grid {
            magnitude: Axis::one(0.0),
            phase: Axis::one(0.5),
            direction: Axis::one(90.0),
            noise: Axis::one(0.0),
            step_down: Axis::one(0.0),
            seeds: vec![1],
        }
    }
}

/// A robustness map of the biped, as written in its TOML spec.
///
/// ```toml
/// preset = "3d"            # the walk's mode and defaults: 2d | 3d
/// controller = "capture"   # none | predictor | symmetry | capture | xcom | lqr
/// aligner = [100.0, 13.0]  # kp (N m/rad), kd (N m s/rad); default: the preset's
/// steps = 12               # a walk survives when it takes them all
/// push_step = 4
/// [grid]
/// magnitude = { from = 0.0, to = 0.4, n = 5 }
/// phase = [0.1, 0.5, 0.9]
/// direction = [90.0, -90.0]
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    /// The walk's mode and its defaults (model, gains, push start).
    pub preset: WalkMode,
    /// Who places the feet sideways (3D only; `none` in 2D).
    #[serde(default = "no_controller")]
    pub controller: ControllerName,
    /// The aligner's gains `[kp, kd]`; default: the preset's.
    #[serde(default)]
    pub aligner: Option<[f64; 2]>,
    /// Steps per walk; a walk that takes them all survived.
    #[serde(default = "default_steps")]
    pub steps: usize,
    /// The step during which the push comes (0 = the first).
    #[serde(default = "default_push_step")]
    pub push_step: usize,
    /// Where the floor steps down (m along x from the start).
    #[serde(default = "default_step_x")]
    pub step_x: f64,
    /// Under `controller = "lqr"`: start at the family's gait (`gait`) or the push start
    /// (`push`); default: the gait if the family has one at the aligner's gains.
    #[serde(default)]
    pub start: Option<strider_walk::StartKind>,
    /// The grid.
    #[serde(default)]
    pub grid: Grid,
}

fn no_controller() -> ControllerName {
    ControllerName::None
}
fn default_steps() -> usize {
    12
}
fn default_push_step() -> usize {
    4
}
fn default_step_x() -> f64 {
    1.0
}

impl MapSpec {
    /// Parses a spec's TOML text; `source` names it in errors.
    pub fn from_toml(text: &str, source: &str) -> Result<MapSpec, RobustnessError> {
        toml::from_str(text).map_err(|e| RobustnessError::Toml {
            file: source.to_string(),
            message: e.to_string(),
        })
    }

    /// The spec's TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a map spec serialises")
    }

    /// The spec checked and its axes spelled out.
    pub fn resolve(&self) -> Result<ResolvedMap, RobustnessError> {
        if self.steps == 0 || self.steps > MAX_STEPS {
            return Err(RobustnessError::spec(
                "steps",
                self.steps,
                format!("1 ..= {MAX_STEPS}"),
            ));
        }
        if self.push_step >= self.steps {
            return Err(RobustnessError::spec(
                "push_step",
                self.push_step,
                format!("0 ..= {} (below steps)", self.steps - 1),
            ));
        }
        if !self.step_x.is_finite() || !(0.0..=100.0).contains(&self.step_x) {
            return Err(RobustnessError::spec("step_x", self.step_x, "0 ..= 100 m"));
        }
        if let Some([kp, kd]) = self.aligner {
            if !(kp.is_finite() && kd.is_finite() && kp >= 0.0 && kd >= 0.0) {
                return Err(RobustnessError::spec(
                    "aligner",
                    format!("[{kp}, {kd}]"),
                    "finite gains >= 0",
                ));
            }
        }
        let g = &self.grid;
        if g.seeds.is_empty() || g.seeds.len() > MAX_AXIS {
            return Err(RobustnessError::spec(
                "grid.seeds",
                format!("{} seeds", g.seeds.len()),
                format!("1 ..= {MAX_AXIS} seeds"),
            ));
        }
        let r = ResolvedMap {
            spec: self.clone(),
            magnitude: g.magnitude.values("magnitude", (0.0, MAX_PUSH))?,
            phase: g.phase.values("phase", (0.0, TorsoPush::MAX_PHASE))?,
            direction: g.direction.values("direction", (-360.0, 360.0))?,
            noise: g.noise.values("noise", (0.0, MAX_NOISE))?,
            step_down: g
                .step_down
                .values("step_down", (-MAX_STEP_DOWN, MAX_STEP_DOWN))?,
            seeds: g.seeds.clone(),
        };
        let cells = r
            .lens()
            .iter()
            .try_fold(1usize, |a, &n| a.checked_mul(n))
            .unwrap_or(usize::MAX);
        if cells > MAX_MAP_CELLS {
            return Err(RobustnessError::spec(
                "grid",
                format!("{cells} cells (the product of the axes' lengths)"),
                format!("at most {MAX_MAP_CELLS} cells"),
            ));
        }
        // Every walk's spec is checked before any runs: a bad value is the spec's error,
        // never a column of failed rows.
        r.base().validate()?;
        Ok(r)
    }
}

/// A checked map: the spec and every axis' values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResolvedMap {
    /// The spec as given.
    pub spec: MapSpec,
    /// Push magnitudes (m/s).
    pub magnitude: Vec<f64>,
    /// Push phases.
    pub phase: Vec<f64>,
    /// Push directions (degrees).
    pub direction: Vec<f64>,
    /// Noise levels (m/s).
    pub noise: Vec<f64>,
    /// Step-down heights (m).
    pub step_down: Vec<f64>,
    /// Seeds.
    pub seeds: Vec<u64>,
}

/// One cell's point of the grid: the indices on each axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Point {
    /// Index into [`ResolvedMap::magnitude`].
    pub magnitude: usize,
    /// Index into [`ResolvedMap::phase`].
    pub phase: usize,
    /// Index into [`ResolvedMap::seeds`].
    pub seed: usize,
    /// Index into [`ResolvedMap::noise`].
    pub noise: usize,
    /// Index into [`ResolvedMap::step_down`].
    pub step_down: usize,
    /// Index into [`ResolvedMap::direction`].
    pub direction: usize,
}

impl ResolvedMap {
    /// The axes' lengths, fastest first (the order of [`Point`]'s fields).
    fn lens(&self) -> [usize; 6] {
        [
            self.magnitude.len(),
            self.phase.len(),
            self.seeds.len(),
            self.noise.len(),
            self.step_down.len(),
            self.direction.len(),
        ]
    }

    /// Cells of the map.
    pub fn cells(&self) -> usize {
        self.lens().iter().product()
    }

    /// The grid point of cell `index`.
    pub fn point(&self, index: usize) -> Point {
        let mut rest = index;
        let mut at = [0usize; 6];
        for (a, n) in at.iter_mut().zip(self.lens()) {
            *a = rest % n;
            rest /= n;
        }
        Point {
            magnitude: at[0],
            phase: at[1],
            seed: at[2],
            noise: at[3],
            step_down: at[4],
            direction: at[5],
        }
    }

    /// The walk every cell starts from: the preset, controller, aligner, steps.
    pub fn base(&self) -> WalkSpec {
        let s = &self.spec;
        let mut w = WalkSpec::new(s.preset);
        w.placement = s.controller.placement();
        if let Some([kp, kd]) = s.aligner {
            w.params.aligner = AlignerParams { kp, kd };
        }
        w.start = match s.start {
            None => Start::Auto,
            Some(strider_walk::StartKind::Push) => Start::Push,
            Some(strider_walk::StartKind::Gait) => Start::FamilyGait,
        };
        w.run.steps = s.steps;
        // A row needs no trajectory (`biped walk --sample-dt inf` replays a cell).
        w.run.simulation.sample_dt = f64::INFINITY;
        w
    }

    /// The walk of cell `index`.
    pub fn walk(&self, index: usize) -> WalkSpec {
        let p = self.point(index);
        let mut w = self.base();
        let (m, deg) = (self.magnitude[p.magnitude], self.direction[p.direction]);
        if m > 0.0 {
            let a = deg.to_radians();
            w.run.disturbances.push = Some(TorsoPush {
                step: self.spec.push_step,
                phase: self.phase[p.phase],
                delta_v: [m * a.cos(), m * a.sin(), 0.0],
            });
        }
        w.run.disturbances.noise = self.noise[p.noise];
        w.run.disturbances.seed = self.seeds[p.seed];
        let h = self.step_down[p.step_down];
        if h != 0.0 {
            w.model.floor_shape = strider_contact::FloorShape::Step {
                x: self.spec.step_x,
                before: 0.0,
                after: -h,
            };
        }
        w
    }
}
