//! The motion record: time samples of every body's world pose, the contact force at each
//! foot, the centre of mass and the speed, decimated to the display rate in bounded
//! memory, plus the run's events (touchdowns, controller states, steps, the fall).
//!
//! # Decimation (what the page and the GIF get)
//! A sample is kept when at least [`Motion::interval`] (initially [`DISPLAY_DT`] = 1/60 s,
//! a display's frame rate) has passed since the last kept one; the last sample of the run
//! is always kept, so the end (a fall) is exact. The page interpolates between kept
//! samples (positions linearly, orientations by normalised quaternion interpolation). At
//! most [`MAX_FRAMES`] samples are held: when a run would exceed that, every second kept
//! sample is dropped and the interval doubles, so memory and page size stay bounded
//! however long the run (a 200-step 3D walk, ~130 s, fits at the full rate).

use serde::Serialize;

/// The initial spacing of kept samples (s): a display's frame rate.
pub const DISPLAY_DT: f64 = 1.0 / 60.0;
/// The most samples a record holds; beyond it the interval doubles.
pub const MAX_FRAMES: usize = 20_000;

/// A body frame's world pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Origin of the body frame in the world (m).
    pub position: [f64; 3],
    /// Orientation body-to-world as a unit quaternion, stored `x, y, z, w` (as the biped's
    /// configuration stores it).
    pub quaternion: [f64; 4],
}

/// The floor's reaction on one foot.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Contact {
    /// Where it acts (the foot's lowest point, world frame, m).
    pub point: [f64; 3],
    /// The force on the foot (world frame, N); zero when unloaded.
    pub force: [f64; 3],
}

/// A foot landing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Touchdown {
    /// Time (s).
    pub t: f64,
    /// Index of the foot in [`crate::Scene::feet`].
    pub foot: usize,
    /// Footprint centre on the floor (world, m).
    pub point: [f64; 3],
    /// Heading of the foot's x axis about world z (rad).
    pub yaw: f64,
}

/// A value that holds from `t` until the next mark (a controller state, a step).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StateMark {
    /// From when (s).
    pub t: f64,
    /// What the panel shows.
    pub label: String,
}

/// One step of a walk, from its start.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepMark {
    /// Start time (s).
    pub t: f64,
    /// Step number (1 = the first step).
    pub number: usize,
    /// Aligner gains `[kp, kd]` during the step (N m/rad, N m s/rad), if the walker has one.
    pub aligner: Option<[f64; 2]>,
    /// Mean forward speed over the step (m/s), once it is complete.
    pub speed: Option<f64>,
    /// Anything else about the step (the simple walker's foot placement).
    pub note: String,
}

/// The end of a run that fell.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FallMark {
    /// When (s).
    pub t: f64,
    /// Why, in words.
    pub reason: String,
}

/// A run's motion: samples and events. Build it with [`Motion::new`], [`Motion::push`]
/// and the event fields, then [`Motion::finish`].
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    bodies: usize,
    feet: usize,
    interval: f64,
    times: Vec<f64>,
    data: Vec<f32>,
    pending: Option<(f64, Vec<f32>)>,
    /// Touchdowns in time order.
    pub touchdowns: Vec<Touchdown>,
    /// Controller states in time order.
    pub states: Vec<StateMark>,
    /// Steps in time order.
    pub steps: Vec<StepMark>,
    /// The fall, if the run fell.
    pub fall: Option<FallMark>,
    /// A one-line description of the run (title of the page and the GIF).
    pub title: String,
    /// Static facts shown in the panel (name, value).
    pub info: Vec<(String, String)>,
}

/// One sample's values, borrowed.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// Time (s).
    pub t: f64,
    /// World pose of every body, in scene order.
    pub poses: &'a [Pose],
    /// Contact at every foot, in scene order.
    pub contacts: &'a [Contact],
    /// Centre of mass (world, m).
    pub com: [f64; 3],
    /// Forward speed of the centre of mass (m/s).
    pub speed: f64,
}

impl Motion {
    /// An empty record for `bodies` bodies and `feet` feet.
    pub fn new(bodies: usize, feet: usize) -> Motion {
        Motion {
            bodies,
            feet,
            interval: DISPLAY_DT,
            times: Vec::new(),
            data: Vec::new(),
            pending: None,
            touchdowns: Vec::new(),
            states: Vec::new(),
            steps: Vec::new(),
            fall: None,
            title: String::new(),
            info: Vec::new(),
        }
    }

    /// Floats per kept sample: 7 per body (position, quaternion x y z w), 6 per foot
    /// (point, force), the centre of mass (3) and the speed (1).
    pub fn stride(&self) -> usize {
        7 * self.bodies + 6 * self.feet + 4
    }

    /// Offsets of the blocks within a sample: poses, contacts, com, speed.
    pub fn layout(&self) -> [usize; 4] {
        let c = 7 * self.bodies;
        let m = c + 6 * self.feet;
        [0, c, m, m + 3]
    }

    /// The current spacing of kept samples (s).
    pub fn interval(&self) -> f64 {
        self.interval
    }

    /// Number of kept samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether nothing has been kept.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Kept sample times (s).
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The values of kept sample `k` (see [`Motion::layout`]).
    pub fn frame(&self, k: usize) -> &[f32] {
        let s = self.stride();
        &self.data[k * s..(k + 1) * s]
    }

    /// The world pose of body `b` in kept sample `k`.
    pub fn pose(&self, k: usize, b: usize) -> Pose {
        let f = &self.frame(k)[7 * b..7 * b + 7];
        let g = |i: usize| f[i] as f64;
        Pose {
            position: [g(0), g(1), g(2)],
            quaternion: [g(3), g(4), g(5), g(6)],
        }
    }

    /// The contact at foot `i` in kept sample `k`.
    pub fn contact(&self, k: usize, i: usize) -> Contact {
        let o = self.layout()[1] + 6 * i;
        let f = &self.frame(k)[o..o + 6];
        let g = |i: usize| f[i] as f64;
        Contact {
            point: [g(0), g(1), g(2)],
            force: [g(3), g(4), g(5)],
        }
    }

    /// Centre of mass in kept sample `k`.
    pub fn com(&self, k: usize) -> [f64; 3] {
        let o = self.layout()[2];
        let f = self.frame(k);
        [f[o] as f64, f[o + 1] as f64, f[o + 2] as f64]
    }

    /// The kept sample at or before `t` (the first one before the start).
    pub fn index_at(&self, t: f64) -> usize {
        self.times.partition_point(|&s| s <= t).saturating_sub(1)
    }

    /// Offers one sample; it is kept if the interval has passed (see the module docs).
    /// Samples must come in time order; a sample with a non-finite value is refused with
    /// a message naming it (NaN never reaches the page).
    pub fn push(&mut self, s: &Sample) -> Result<(), String> {
        if s.poses.len() != self.bodies || s.contacts.len() != self.feet {
            return Err(format!(
                "sample at t = {} has {} poses and {} contacts; the record takes {} and {}",
                s.t,
                s.poses.len(),
                s.contacts.len(),
                self.bodies,
                self.feet
            ));
        }
        let mut row = Vec::with_capacity(self.stride());
        for p in s.poses {
            row.extend(p.position.iter().chain(&p.quaternion).map(|&v| v as f32));
        }
        for c in s.contacts {
            row.extend(c.point.iter().chain(&c.force).map(|&v| v as f32));
        }
        row.extend(s.com.iter().map(|&v| v as f32));
        row.push(s.speed as f32);
        if !s.t.is_finite() || row.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "sample at t = {} has a non-finite value; accepted: finite times, poses, forces",
                s.t
            ));
        }
        if let Some(&last) = self.times.last() {
            if s.t < last {
                return Err(format!(
                    "sample at t = {} comes after t = {last}; accepted: samples in time order",
                    s.t
                ));
            }
            if s.t < last + self.interval * (1.0 - 1e-9) {
                self.pending = Some((s.t, row));
                return Ok(());
            }
        }
        self.keep(s.t, row);
        Ok(())
    }

    fn keep(&mut self, t: f64, row: Vec<f32>) {
        if self.times.len() == MAX_FRAMES {
            self.thin();
        }
        self.times.push(t);
        self.data.extend_from_slice(&row);
        self.pending = None;
    }

    /// Drops every second kept sample (keeping the first) and doubles the interval.
    fn thin(&mut self) {
        let s = self.stride();
        let mut times = Vec::with_capacity(self.times.len() / 2 + 1);
        let mut data = Vec::with_capacity(self.data.len() / 2 + s);
        for (k, &t) in self.times.iter().enumerate().step_by(2) {
            times.push(t);
            data.extend_from_slice(&self.data[k * s..(k + 1) * s]);
        }
        self.times = times;
        self.data = data;
        self.interval *= 2.0;
    }

    /// Keeps the last offered sample if it was not kept (the run's end is always shown).
    pub fn finish(&mut self) {
        if let Some((t, row)) = self.pending.take() {
            if !matches!(self.times.last(), Some(&last) if t <= last) {
                self.keep(t, row);
            }
        }
    }

    /// Ends recording: the first sample error a recorder met (`error`), or no sample at
    /// all, is an error; else [`Motion::finish`].
    pub(crate) fn close(&mut self, error: Option<String>) -> Result<(), crate::ViewError> {
        if let Some(e) = error {
            return Err(crate::ViewError::InvalidInput(e));
        }
        self.finish();
        if self.is_empty() {
            return Err(crate::ViewError::InvalidInput(
                "the run produced no samples; accepted: a run with at least one sample".into(),
            ));
        }
        Ok(())
    }

    /// Start and end time of the kept samples (s).
    pub fn time_span(&self) -> Option<(f64, f64)> {
        Some((*self.times.first()?, *self.times.last()?))
    }

    /// The controller state label at time `t`, if any.
    pub fn state_at(&self, t: f64) -> Option<&str> {
        let k = self.states.partition_point(|m| m.t <= t);
        self.states.get(k.checked_sub(1)?).map(|m| m.label.as_str())
    }

    /// The step under way at time `t`, if any.
    pub fn step_at(&self, t: f64) -> Option<&StepMark> {
        let k = self.steps.partition_point(|m| m.t <= t);
        self.steps.get(k.checked_sub(1)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, x: f64) -> (Vec<Pose>, Vec<Contact>, f64) {
        (
            vec![Pose {
                position: [x, 0.0, 1.0],
                quaternion: [0.0, 0.0, 0.0, 1.0],
            }],
            vec![Contact::default()],
            t,
        )
    }

    fn offer(m: &mut Motion, t: f64) {
        let (p, c, t) = sample(t, t);
        m.push(&Sample {
            t,
            poses: &p,
            contacts: &c,
            com: [t, 0.0, 0.8],
            speed: 1.0,
        })
        .unwrap();
    }

    #[test]
    fn keeps_the_display_rate_and_the_last_sample() {
        let mut m = Motion::new(1, 1);
        // 2 ms samples for 1.001 s: kept every 18 ms (the first sample past 1/60 s) + the end.
        for k in 0..=500 {
            offer(&mut m, k as f64 * 2e-3 + 1e-3 * (k == 500) as u8 as f64);
        }
        m.finish();
        let t = m.times();
        assert_eq!(t[0], 0.0);
        assert!((t[1] - 0.018).abs() < 1e-12, "{}", t[1]);
        for w in t.windows(2).take(t.len() - 2) {
            assert!(w[1] - w[0] >= DISPLAY_DT - 1e-12 && w[1] - w[0] < DISPLAY_DT + 2e-3);
        }
        assert_eq!(*t.last().unwrap(), 1.001);
        assert_eq!(m.frame(3).len(), m.stride());
        assert_eq!(m.pose(3, 0).position[0], t[3] as f32 as f64);
    }

    #[test]
    fn stays_bounded_by_halving_the_rate() {
        let mut m = Motion::new(1, 1);
        let n = 3 * MAX_FRAMES;
        for k in 0..n {
            offer(&mut m, k as f64 * DISPLAY_DT);
        }
        m.finish();
        assert!(m.len() <= MAX_FRAMES, "{}", m.len());
        assert!(m.len() > MAX_FRAMES / 2, "{}", m.len());
        assert!((m.interval() - 4.0 * DISPLAY_DT).abs() < 1e-12);
        // Still evenly spread over the whole run.
        let (a, b) = m.time_span().unwrap();
        assert_eq!(a, 0.0);
        assert!((b - (n - 1) as f64 * DISPLAY_DT).abs() < 1e-9);
        for w in m.times().windows(2) {
            assert!(w[1] - w[0] <= 4.0 * DISPLAY_DT + 1e-9);
        }
    }

    #[test]
    fn refuses_nan_and_disorder() {
        let mut m = Motion::new(1, 1);
        offer(&mut m, 1.0);
        let (p, c, _) = sample(0.5, 0.0);
        let e = m
            .push(&Sample {
                t: 0.5,
                poses: &p,
                contacts: &c,
                com: [0.0; 3],
                speed: 0.0,
            })
            .unwrap_err();
        assert!(e.contains("time order"), "{e}");
        let e = m
            .push(&Sample {
                t: 2.0,
                poses: &p,
                contacts: &c,
                com: [f64::NAN, 0.0, 0.0],
                speed: 0.0,
            })
            .unwrap_err();
        assert!(e.contains("non-finite"), "{e}");
    }

    #[test]
    fn marks_hold_until_the_next() {
        let mut m = Motion::new(1, 1);
        m.states = vec![
            StateMark {
                t: 0.0,
                label: "a".into(),
            },
            StateMark {
                t: 1.0,
                label: "b".into(),
            },
        ];
        assert_eq!(m.state_at(-0.1), None);
        assert_eq!(m.state_at(0.5), Some("a"));
        assert_eq!(m.state_at(1.0), Some("b"));
    }
}
