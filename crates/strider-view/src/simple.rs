//! Recording the very simple walker: the hip from the walk's samples, the legs and feet
//! from the walker's own kinematics ([`World::hip`], [`World::swing_foot`]), the leg force
//! ([`SimpleWalker::leg_force`]) as the stance foot's contact force.

use nalgebra::{UnitQuaternion, Vector3};
use strider_simple::{SimpleWalker, StepRecord, World};

use crate::record::{Contact, FallMark, Motion, Pose, Sample, StateMark, StepMark, Touchdown};
use crate::scene::{Scene, SIMPLE_FOOT_BODY, SIMPLE_LEG_BODY};
use crate::ViewError;

/// Builds the motion record of a simple-walker walk. Feed it the trajectory samples
/// (`sample`) and, after each step's samples, the step (`step`, or `control_step` /
/// `walk_step` with the walk's own record); then `finish`.
pub struct SimpleRecorder {
    walker: SimpleWalker,
    motion: Motion,
    pending: Vec<(f64, [f64; 3], [f64; 4])>,
    world: World,
    last_u: Option<[f64; 2]>,
    steps: usize,
    floor_z: f64,
    error: Option<String>,
}

/// What the recorder needs of one completed step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimpleStep {
    /// Step index (0-based).
    pub k: usize,
    /// Start time (s).
    pub t_start: f64,
    /// Duration (s).
    pub step_time: f64,
    /// State at the start (after any noise).
    pub x_start: [f64; 4],
    /// The swing leg's angles during the step.
    pub u: [f64; 2],
    /// The state just before impact.
    pub x_minus: [f64; 4],
    /// Where the walker stood during the step.
    pub world: World,
}

fn stance_label(left: bool) -> String {
    if left { "left stance" } else { "right stance" }.into()
}

fn leg_rotation(hip: [f64; 3], foot: [f64; 3]) -> [f64; 4] {
    let d = Vector3::from(foot) - Vector3::from(hip);
    let r = UnitQuaternion::rotation_between(&-Vector3::z(), &d)
        // Straight up (antiparallel to -z) has no unique shortest rotation: turn about x.
        .unwrap_or_else(|| {
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        });
    let c = r.quaternion().coords;
    [c.x, c.y, c.z, c.w]
}

impl SimpleRecorder {
    /// A recorder for walks of `walker` (its scene is [`Scene::simple`]).
    pub fn new(walker: &SimpleWalker) -> SimpleRecorder {
        SimpleRecorder {
            walker: *walker,
            motion: Motion::new(5, 2),
            pending: Vec::new(),
            world: World::default(),
            last_u: None,
            steps: 0,
            floor_z: 0.0,
            error: None,
        }
    }

    /// One trajectory sample: time, world-frame hip position, stance state.
    pub fn sample(&mut self, t: f64, hip: [f64; 3], x: &[f64; 4]) {
        self.pending.push((t, hip, *x));
    }

    /// A completed step of a controlled walk (`strider_control::simulate`).
    pub fn control_step(&mut self, s: &strider_control::StepInfo) {
        self.step(&SimpleStep {
            k: s.k,
            t_start: s.t_start,
            step_time: s.step_time,
            x_start: s.x_start,
            u: s.u,
            x_minus: s.x_minus,
            world: s.world,
        });
    }

    /// A completed step of an open-loop walk (`strider_simple::walk`).
    pub fn walk_step(&mut self, r: &StepRecord) {
        self.step(&SimpleStep {
            k: r.k,
            t_start: r.t_start,
            step_time: r.step_time,
            x_start: r.x_start,
            u: r.u,
            x_minus: r.x_minus,
            world: World {
                stance_foot: r.stance_foot,
                stance_left: r.stance_left,
                // An open-loop walk of the point walker never turns.
                heading: 0.0,
            },
        });
    }

    /// A completed step: its buffered samples (those up to its end: samples may also all
    /// come first) become frames, its end a touchdown.
    pub fn step(&mut self, s: &SimpleStep) {
        let w = self.walker;
        self.flush(s.world, s.u, s.t_start + s.step_time);
        let start = s.world.hip(&w, &s.x_start)[0];
        let end = s.world.hip(&w, &s.x_minus)[0];
        self.motion.steps.push(StepMark {
            t: s.t_start,
            number: s.k + 1,
            aligner: None,
            speed: Some((end - start) / s.step_time),
            note: format!("u = ({:+.3}, {:+.3}) rad", s.u[0], s.u[1]),
        });
        self.motion.states.push(StateMark {
            t: s.t_start,
            label: stance_label(s.world.stance_left),
        });
        let mut next = s.world;
        next.advance(&w, &s.x_minus, &s.u);
        self.floor_z = self.floor_z.min(next.stance_foot[2]);
        self.motion.touchdowns.push(Touchdown {
            t: s.t_start + s.step_time,
            foot: if next.stance_left { 0 } else { 1 },
            point: next.stance_foot,
            yaw: 0.0,
        });
        self.world = next;
        self.last_u = Some(s.u);
        self.steps = s.k + 1;
    }

    fn flush(&mut self, world: World, u: [f64; 2], until: f64) {
        let w = self.walker;
        let stance = if world.stance_left { 0 } else { 1 };
        let n = self.pending.partition_point(|p| p.0 <= until + 1e-12);
        let now: Vec<_> = self.pending.drain(..n).collect();
        for (t, hip, x) in now {
            if self.error.is_some() {
                return;
            }
            let mut feet = [[0.0; 3]; 2];
            feet[stance] = world.stance_foot;
            feet[1 - stance] = world.swing_foot(&w, &x, &u);
            let mut poses = vec![
                Pose {
                    position: hip,
                    quaternion: [0.0, 0.0, 0.0, 1.0],
                };
                5
            ];
            for i in 0..2 {
                poses[SIMPLE_LEG_BODY[i]].quaternion = leg_rotation(hip, feet[i]);
                poses[SIMPLE_FOOT_BODY[i]].position = feet[i];
            }
            // The massless stance leg carries the leg force N along itself, foot to hip.
            let n = w.leg_force(&x).max(0.0);
            let mut contacts = [Contact::default(); 2];
            for i in 0..2 {
                contacts[i].point = feet[i];
            }
            let axis = Vector3::from(hip) - Vector3::from(feet[stance]);
            contacts[stance].force = (axis * (n / axis.norm())).into();
            self.floor_z = self.floor_z.min(world.stance_foot[2]);
            let r = self.motion.push(&Sample {
                t,
                poses: &poses,
                contacts: &contacts,
                com: hip,
                speed: w.hip_velocity(&x)[0],
            });
            if let Err(e) = r {
                self.error = Some(e);
            }
        }
    }

    /// The record of the walk. `fell` is the fall's time and reason; the samples of the
    /// step it fell in (no step record) are shown with the swing leg at the previous
    /// step's placement, the last the walk reported. `controller` names the controller.
    pub fn finish(
        mut self,
        fell: Option<(f64, String)>,
        controller: &str,
    ) -> Result<(Scene, Motion), ViewError> {
        if !self.pending.is_empty() {
            let u = self.last_u.unwrap_or([0.0, 0.0]);
            let world = self.world;
            self.flush(world, u, f64::INFINITY);
            let t = self.motion.touchdowns.last().map_or(0.0, |td| td.t);
            self.motion.steps.push(StepMark {
                t,
                number: self.steps + 1,
                aligner: None,
                speed: None,
                note: "u not reported (the walk ended in this step)".into(),
            });
            self.motion.states.push(StateMark {
                t,
                label: stance_label(world.stance_left),
            });
        }
        self.motion.close(self.error.take())?;
        let mut m = self.motion;
        m.fall = fell.map(|(t, reason)| FallMark { t, reason });
        let w = self.walker;
        m.title = format!(
            "very simple 3D walker, {controller}: {} steps{}",
            self.steps,
            m.fall
                .as_ref()
                .map_or(String::new(), |f| format!(", fell at {:.2} s", f.t))
        );
        m.info = vec![
            ("controller".into(), controller.into()),
            (
                "walker".into(),
                format!(
                    "l = {} m, m = {} kg, g = {} m/s²",
                    w.leg_length, w.mass, w.gravity
                ),
            ),
        ];
        Ok((Scene::simple(&w, self.floor_z), m))
    }
}
