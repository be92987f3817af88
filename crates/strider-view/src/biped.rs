//! Recording the 8-DOF biped: every body's pose by forward kinematics of the run's own
//! multibody model (`strider-multibody`), the floor's reaction at each foot as the
//! simulation reported it, the centre of mass and its forward speed from the model's
//! momentum; events from the walk's result.

use nalgebra::{DVector, Rotation3, UnitQuaternion};
use strider_biped::scenarios::Summary;
use strider_biped::sim::{Sample as SimSample, SimEvent};
use strider_biped::{Biped, BipedConfig, Side, NQ, NV};
use strider_multibody::{center_of_mass, momentum, Data};
use strider_walk::{FootPlacement, Placement, WalkMode, WalkReport, WalkSpec};

use crate::record::{Contact, FallMark, Motion, Pose, Sample, StateMark, StepMark, Touchdown};
use crate::scene::Scene;
use crate::ViewError;

/// Builds the motion record of a biped run from its simulation samples.
pub struct BipedRecorder {
    biped: Biped,
    data: Data,
    q: DVector<f64>,
    v: DVector<f64>,
    motion: Motion,
    poses: Vec<Pose>,
    error: Option<String>,
}

/// A short name of a walk's foot placement, for the panel.
pub fn placement_name(p: &FootPlacement) -> &'static str {
    match p {
        FootPlacement::Rule { rule } => rule_name(rule),
        FootPlacement::Lqr { .. } => "step-to-step LQR",
    }
}

/// A short name of a foot-placement rule.
fn rule_name(p: &Placement) -> &'static str {
    match p {
        Placement::Fixed => "none (splays at their setpoints)",
        Placement::Predictor { .. } | Placement::PredictorWith(_) => "trajectory predictor",
        Placement::Symmetry { .. }
        | Placement::SymmetryLinear { .. }
        | Placement::SymmetryContinuous { .. } => "symmetry rule",
        Placement::CapturePoint { .. } => "capture point",
        Placement::Xcom { .. } => "extrapolated centre of mass",
    }
}

/// The controller state's meaning (thesis Table 2.2).
pub fn state_label(state: u8) -> String {
    let what = match state {
        1 => "right stance, left foot behind",
        2 => "right stance, left foot passed",
        3 => "left stance, right foot behind",
        4 => "left stance, right foot passed",
        _ => "unknown",
    };
    format!("{state}: {what}")
}

fn yaw_of(q: [f64; 4]) -> f64 {
    let r = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]));
    let x = r * nalgebra::Vector3::x();
    x.y.atan2(x.x)
}

impl BipedRecorder {
    /// A recorder for runs of `biped` (its scene is [`Scene::biped`]).
    pub fn new(biped: &Biped) -> BipedRecorder {
        let n = biped.model.nbodies();
        BipedRecorder {
            biped: biped.clone(),
            data: Data::new(&biped.model),
            q: DVector::zeros(NQ),
            v: DVector::zeros(NV),
            motion: Motion::new(n, 2),
            poses: Vec::with_capacity(n),
            error: None,
        }
    }

    /// A recorder for runs of the biped `config` describes (a walk's `spec.model`).
    pub fn for_config(config: &BipedConfig) -> Result<BipedRecorder, ViewError> {
        Ok(BipedRecorder::new(&Biped::new(config.clone())?))
    }

    /// Records one simulation sample (kept at the display rate). A bad sample is
    /// remembered and reported by the `finish_*` call, so this fits in an observer.
    pub fn sample(&mut self, s: &SimSample) {
        if self.error.is_some() {
            return;
        }
        if let Err(e) = self.try_sample(s) {
            self.error = Some(e);
        }
    }

    fn try_sample(&mut self, s: &SimSample) -> Result<(), String> {
        let model = &self.biped.model;
        if s.q.len() != NQ || s.v.len() != NV {
            return Err(format!(
                "sample at t = {} has {} q and {} v entries; accepted: {NQ} and {NV}",
                s.t,
                s.q.len(),
                s.v.len()
            ));
        }
        self.q.copy_from(&s.q);
        self.v.copy_from(&s.v);
        // momentum runs forward kinematics: the body poses land in data.o_m_i.
        let h = momentum(model, &mut self.data, &self.q, &self.v).map_err(|e| e.to_string())?;
        self.poses.clear();
        for m in &self.data.o_m_i {
            let r =
                UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m.rotation));
            let c = r.quaternion().coords; // nalgebra stores i, j, k, w
            self.poses.push(Pose {
                position: m.translation.into(),
                quaternion: [c.x, c.y, c.z, c.w],
            });
        }
        let com = center_of_mass(model, &mut self.data, &self.q).map_err(|e| e.to_string())?;
        let speed = h.linear.x / model.total_mass();
        let contacts = s.feet.map(|f| match f.contact {
            Some(c) => Contact {
                point: c.point.into(),
                force: f.force.force().into(),
            },
            None => Contact::default(),
        });
        self.motion.push(&Sample {
            t: s.t,
            poses: &self.poses,
            contacts: &contacts,
            com: com.into(),
            speed,
        })
    }

    fn finish(mut self) -> Result<(Scene, Motion), ViewError> {
        self.motion.close(self.error.take())?;
        Ok((Scene::biped(&self.biped), self.motion))
    }

    fn footprint(&self, t: f64, side: Side, ankle: [f64; 3]) -> Touchdown {
        let m = &self.motion;
        let k = m.index_at(t);
        let foot = Biped::foot_body(side);
        let z = self.biped.config.floor_shape.height_at(ankle[0], ankle[1]);
        Touchdown {
            t,
            foot: side.index(),
            point: [ankle[0], ankle[1], z],
            yaw: yaw_of(m.pose(k, foot).quaternion),
        }
    }

    /// The record of the walk `spec` that reported `report`: touchdowns, the controller's
    /// states, every step with its aligner gains and mean speed, the fall.
    pub fn finish_walk(
        self,
        spec: &WalkSpec,
        report: &WalkReport,
    ) -> Result<(Scene, Motion), ViewError> {
        let (result, params, options) = (&report.result, &report.params, &spec.run);
        let controller = placement_name(&spec.placement);
        let touchdowns: Vec<Touchdown> = result
            .footfalls
            .iter()
            .map(|td| self.footprint(td.t, td.stance, td.ankle))
            .collect();
        let hip_width = self.biped.config.hip_width;
        let (scene, mut m) = self.finish()?;
        m.touchdowns = touchdowns;
        let first = result.transitions.first().map_or(1, |tr| tr.from);
        m.states.push(StateMark {
            t: 0.0,
            label: state_label(first),
        });
        m.states
            .extend(result.transitions.iter().map(|tr| StateMark {
                t: tr.t,
                label: state_label(tr.to),
            }));
        let gains = |k: usize| {
            let a = options
                .aligner_ramp
                .map_or(params.aligner, |r| r.gains_at(params.aligner, k));
            [a.kp, a.kd]
        };
        let mut t_next = 0.0;
        for (k, s) in result.steps.iter().enumerate() {
            m.steps.push(StepMark {
                t: s.t_start,
                number: s.step,
                aligner: Some(gains(k)),
                speed: Some(s.speed),
                note: String::new(),
            });
            t_next = s.t_start + s.step_time;
        }
        if result.steps_taken < options.steps {
            // The step under way when the walk ended (fell or stopped).
            let k = result.steps.len();
            m.steps.push(StepMark {
                t: t_next,
                number: k + 1,
                aligner: Some(gains(k)),
                speed: None,
                note: String::new(),
            });
        }
        m.fall = result.fell.as_ref().map(|f| FallMark {
            t: f.t,
            reason: f.reason.to_string(),
        });
        let mode = match params.mode {
            WalkMode::TwoD => "2D (aligner holds the torso upright)",
            WalkMode::ThreeD => "3D",
        };
        m.title = format!(
            "8-DOF biped walk, {}, {controller}: {} steps{}",
            if params.mode == WalkMode::TwoD {
                "2D"
            } else {
                "3D"
            },
            result.steps_taken,
            result
                .fell
                .as_ref()
                .map(|f| format!(", fell at {:.2} s", f.t))
                .or_else(|| result
                    .numerical_failure
                    .as_ref()
                    .map(|f| format!(", numerical failure at {:.2} s", f.t)))
                .unwrap_or_default()
        );
        m.info = vec![
            ("mode".into(), mode.into()),
            ("foot placement".into(), controller.into()),
            ("hip width".into(), format!("{hip_width:.3} m")),
        ];
        Ok((scene, m))
    }

    /// The record of a ready-made scenario (`strider biped simulate`): the floor's
    /// touchdown events as footprints, the scenario as the state, the fall.
    pub fn finish_scenario(self, summary: &Summary) -> Result<(Scene, Motion), ViewError> {
        let mut touchdowns = Vec::new();
        for e in &summary.events {
            if let SimEvent::Contact { side, t } = *e {
                let k = self.motion.index_at(t);
                let c = self.motion.pose(k, Biped::foot_body(side)).position;
                touchdowns.push(self.footprint(t, side, c));
            }
        }
        let name = summary.scenario.clone();
        let hip_width = self.biped.config.hip_width;
        let (scene, mut m) = self.finish()?;
        m.touchdowns = touchdowns;
        m.states.push(StateMark {
            t: 0.0,
            label: format!("scenario {name}"),
        });
        m.fall = summary.fell.as_ref().map(|f| FallMark {
            t: f.t,
            reason: f.reason.to_string(),
        });
        m.title = format!(
            "8-DOF biped, scenario {name}: {:.2} s{}",
            summary.duration,
            summary
                .fell
                .as_ref()
                .map(|f| format!(", fell at {:.2} s", f.t))
                .or_else(|| summary
                    .numerical_failure
                    .as_ref()
                    .map(|f| format!(", numerical failure at {:.2} s", f.t)))
                .unwrap_or_default()
        );
        m.info = vec![("hip width".into(), format!("{hip_width:.3} m"))];
        Ok((scene, m))
    }
}
