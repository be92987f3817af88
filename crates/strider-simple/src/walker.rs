//! The very simple 3D walker (van Oort 2005, ch. 3) as a [`HybridModel`].
//!
//! # Conventions (stated once; everything in this crate follows them)
//! - World frame: x forward, y left, z up; SI units (m, s, kg, rad).
//! - A point mass `m` at the hip, two massless rigid legs of length `l`, point feet, gravity `g`.
//! - State `x = (phi_hip, phi_hip_dot, phi_splay, phi_splay_dot)` of the **stance** leg;
//!   input `u = (u1, u2)` = the **swing** leg's `(phi_hip, phi_splay)`, fixed during a step.
//! - `phi_hip > 0`: the foot is behind the hip. `phi_splay > 0`: the leg points outward (away
//!   from the body's midline). `u1 < 0` puts the swing foot in front.
//! - The equations know no left or right: they are derived with the left leg as stance, the
//!   stance foot at the origin, and `y` is mirrored at every impact. The hip relative to the
//!   stance foot is `p = l (cos s sin h, -sin s, cos s cos h)` with `h = phi_hip`, `s = phi_splay`.

use strider_hybrid::{Direction, EventValues, HybridModel, Real, MAX_FALL_EVENTS};

use crate::error::{check, SimpleError};

/// How energy is put in at heel strike.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "mode", content = "value")]
pub enum PushOff {
    /// The thesis' push-off: an extension of the old stance leg at the instant of impact that
    /// adds exactly the energy the heel strike removes (`l_dot- = -b / (1 + a)`), so the
    /// mechanical energy is invariant.
    Balanced,
    /// A given extension rate `l_dot-` (m/s, >= 0) of the old stance leg at impact.
    Rate(f64),
    /// A given push-off impulse along the old stance leg (N s, >= 0): `l_dot- = impulse / m`.
    Impulse(f64),
    /// The balanced push-off times a factor in `[0, 2]`: below 1 every step loses energy (a
    /// controlled slow-down), above 1 it gains.
    Scaled(f64),
}

/// Parameters of the very simple 3D walker. See the module docs for the conventions.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimpleWalker {
    /// Leg length `l` (m).
    pub leg_length: f64,
    /// Gravitational acceleration `g` (m/s^2).
    pub gravity: f64,
    /// Hip mass `m` (kg).
    pub mass: f64,
    /// Energy injection at impact.
    pub push_off: PushOff,
    /// Coulomb friction coefficient of the foot: the walker slips (falls) when the stance
    /// leg's ground force leaves the friction cone. `None`: no slip check.
    pub friction: Option<f64>,
    /// Height (m) of the floor under the swing foot relative to the stance foot: positive is a
    /// step up. Zero on flat ground; set per step for an uneven floor.
    pub floor_offset: f64,
}

impl Default for SimpleWalker {
    fn default() -> Self {
        SimpleWalker {
            leg_length: 1.0,
            gravity: 9.81,
            mass: 1.0,
            push_off: PushOff::Balanced,
            friction: None,
            floor_offset: 0.0,
        }
    }
}

/// Why the simple walker fell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SimpleFall {
    /// The hip came down to the floor.
    HipAtGround,
    /// `|phi_splay|` reached `pi/2`: the leg lies sideways on the floor.
    SplayLimit,
    /// The leg force `N` became negative: a massless leg on a point foot cannot pull, the foot
    /// would leave the ground.
    LegPull,
    /// `phi_hip_dot` went negative: the walker falls back instead of passing mid-stance.
    WalkingBackward,
    /// The ground force left the friction cone: the stance foot slips.
    Slip,
    /// At impact the hip moves away from the new foot (`l_dot+ >= 0`): there is no heel strike
    /// to absorb, and the balanced or given push-off would have to pull or launch the walker.
    ImpactPull,
    /// The upper body tipped past its limit ([`crate::torso`]).
    TorsoDown,
    /// The swing foot landed before the swing leg reached the placement, its knee not yet
    /// locked ([`crate::massive_feet`]'s kneed walker).
    EarlyLanding,
}

impl SimpleFall {
    /// A short human-readable explanation.
    pub fn describe(self) -> &'static str {
        match self {
            SimpleFall::HipAtGround => "the hip reached the floor",
            SimpleFall::SplayLimit => "|phi_splay| reached pi/2",
            SimpleFall::LegPull => {
                "the leg would have to pull (leg force N < 0): the foot lifts off"
            }
            SimpleFall::WalkingBackward => {
                "phi_hip_dot < 0: the walker falls back before mid-stance"
            }
            SimpleFall::Slip => "the ground force left the friction cone: the stance foot slips",
            SimpleFall::ImpactPull => {
                "at impact the hip moves away from the new foot (the impulse would pull)"
            }
            SimpleFall::TorsoDown => "the upper body tipped past 60 degrees",
            SimpleFall::EarlyLanding => {
                "the swing foot landed before the swing knee locked at full extension"
            }
        }
    }
}

impl SimpleWalker {
    /// A walker with the given leg length, gravity and mass, validated.
    pub fn new(leg_length: f64, gravity: f64, mass: f64) -> Result<Self, SimpleError> {
        SimpleWalker {
            leg_length,
            gravity,
            mass,
            ..Default::default()
        }
        .validated()
    }

    /// Checks every parameter; returns the walker unchanged when all are valid.
    pub fn validated(self) -> Result<Self, SimpleError> {
        check(
            "leg length",
            self.leg_length,
            |v| v > 0.0,
            "a finite length > 0 m",
        )?;
        check(
            "gravity",
            self.gravity,
            |v| v > 0.0,
            "a finite acceleration > 0 m/s^2",
        )?;
        check("mass", self.mass, |v| v > 0.0, "a finite mass > 0 kg")?;
        check(
            "floor offset",
            self.floor_offset,
            |v| v.abs() < self.leg_length,
            "a finite height with |offset| < leg length",
        )?;
        if let Some(mu) = self.friction {
            check(
                "friction coefficient",
                mu,
                |v| v > 0.0,
                "a finite coefficient > 0",
            )?;
        }
        match self.push_off {
            PushOff::Balanced => {}
            PushOff::Rate(r) => {
                check(
                    "push-off rate",
                    r,
                    |v| v >= 0.0,
                    "a finite extension rate >= 0 m/s",
                )?;
            }
            PushOff::Impulse(p) => {
                check(
                    "push-off impulse",
                    p,
                    |v| v >= 0.0,
                    "a finite impulse >= 0 N s",
                )?;
            }
            PushOff::Scaled(k) => {
                check(
                    "push-off factor",
                    k,
                    |v| (0.0..=2.0).contains(&v),
                    "a factor in [0, 2] of the balanced push-off",
                )?;
            }
        }
        Ok(self)
    }

    /// Mechanical energy `E = 1/2 m l^2 (s_dot^2 + h_dot^2 cos^2 s) + m g l cos h cos s` (J),
    /// potential energy measured from the stance foot.
    pub fn energy(&self, x: &[f64; 4]) -> f64 {
        let (l, m, g) = (self.leg_length, self.mass, self.gravity);
        let cs = x[2].cos();
        0.5 * m * l * l * (x[3] * x[3] + x[1] * x[1] * cs * cs) + m * g * l * x[0].cos() * cs
    }

    /// Gradient of [`Self::energy`] with respect to the state.
    pub fn energy_gradient(&self, x: &[f64; 4]) -> [f64; 4] {
        let (l, m, g) = (self.leg_length, self.mass, self.gravity);
        let (sh, ch) = x[0].sin_cos();
        let (ss, cs) = x[2].sin_cos();
        [
            -m * g * l * sh * cs,
            m * l * l * x[1] * cs * cs,
            -m * l * l * x[1] * x[1] * cs * ss - m * g * l * ch * ss,
            m * l * l * x[3],
        ]
    }

    /// Leg (normal) force along the stance leg,
    /// `N = m (g cos h cos s - l (s_dot^2 + h_dot^2 cos^2 s))` (N); positive pushes.
    pub fn leg_force(&self, x: &[f64; 4]) -> f64 {
        let cs = x[2].cos();
        self.mass
            * (self.gravity * x[0].cos() * cs
                - self.leg_length * (x[3] * x[3] + x[1] * x[1] * cs * cs))
    }

    /// Hip position relative to the stance foot (m), in the stance-left frame.
    pub fn hip_position(&self, x: &[f64; 4]) -> [f64; 3] {
        let l = self.leg_length;
        let (sh, ch) = x[0].sin_cos();
        let (ss, cs) = x[2].sin_cos();
        [l * cs * sh, -l * ss, l * cs * ch]
    }

    /// Hip velocity relative to the stance foot (m/s), in the stance-left frame.
    pub fn hip_velocity<T: Real>(&self, x: &[T; 4]) -> [T; 3] {
        let l = self.leg_length;
        let (sh, ch) = (x[0].sin(), x[0].cos());
        let (ss, cs) = (x[2].sin(), x[2].cos());
        let (hd, sd) = (x[1], x[3]);
        [
            (hd * cs * ch - sd * ss * sh) * l,
            -(sd * cs) * l,
            (-(hd * cs * sh) - sd * ss * ch) * l,
        ]
    }

    /// Swing-foot height above the floor it will land on (m), for swing-leg angles `u`:
    /// `l (cos s cos h - cos u2 cos u1) - floor_offset`. Impact is its downward zero crossing.
    pub fn swing_foot_height<T: Real>(&self, x: &[T; 4], u: &[T; 2]) -> T {
        (x[2].cos() * x[0].cos() - u[1].cos() * u[0].cos()) * self.leg_length - self.floor_offset
    }

    /// The impact in detail: push-off rate `l_dot-`, heel-strike rate `l_dot+` and the
    /// post-impact state, generic so the hybrid layer can differentiate it.
    pub fn impact<T: Real>(&self, x: &[T; 4], u: &[T; 2]) -> ImpactDetail<T> {
        self.impact_turned(x, u, None)
    }

    /// [`Self::impact`] with the new stance frame turned by a yaw `(sin, cos)` about `+z`
    /// ([`crate::turning`]): the placement is read in the turned frame, and the new state
    /// is expressed in it.
    pub(crate) fn impact_turned<T: Real>(
        &self,
        x: &[T; 4],
        u: &[T; 2],
        yaw: Option<(T, T)>,
    ) -> ImpactDetail<T> {
        let (sh, ch) = (x[0].sin(), x[0].cos());
        let (ss, cs) = (x[2].sin(), x[2].cos());
        let (su1, cu1) = (u[0].sin(), u[0].cos());
        let (su2, cu2) = (u[1].sin(), u[1].cos());
        let e_old = [cs * sh, -ss, cs * ch];
        let rot = |v: [T; 3], sy: T, cy: T| [cy * v[0] - sy * v[1], sy * v[0] + cy * v[1], v[2]];
        let e_new0 = [cu2 * su1, su2, cu2 * cu1];
        let e_new = match yaw {
            Some((sy, cy)) => rot(e_new0, sy, cy),
            None => e_new0,
        };
        let v = self.hip_velocity(x);
        let dot = |p: &[T; 3], q: &[T; 3]| p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
        let a = dot(&e_old, &e_new);
        let b = dot(&v, &e_new);
        let l_dot_minus = match self.push_off {
            PushOff::Balanced => -b / (a + 1.0),
            PushOff::Rate(r) => T::cst(r),
            PushOff::Impulse(p) => T::cst(p / self.mass),
            PushOff::Scaled(k) => -b / (a + 1.0) * k,
        };
        let v_pre: [T; 3] = std::array::from_fn(|i| v[i] + e_old[i] * l_dot_minus);
        let l_dot_plus = dot(&v_pre, &e_new);
        let v_post: [T; 3] = std::array::from_fn(|i| v_pre[i] - e_new[i] * l_dot_plus);
        // Into the turned frame, then mirror y: the new stance leg becomes the "left" leg.
        let v_post = match yaw {
            Some((sy, cy)) => rot(v_post, -sy, cy),
            None => v_post,
        };
        let w = [v_post[0], -v_post[1], v_post[2]];
        let e_h = [cu1, T::cst(0.0), -su1];
        let e_s = [-(su2 * su1), -cu2, -(su2 * cu1)];
        let l = self.leg_length;
        let hd = dot(&w, &e_h) / (cu2 * l);
        let sd = dot(&w, &e_s) / l;
        ImpactDetail {
            l_dot_minus,
            l_dot_plus,
            x_plus: [u[0], hd, u[1], sd],
        }
    }
}

impl SimpleWalker {
    /// The fall-event values (see [`HybridModel::fall_event`] for their order) from the state
    /// and the cosines of its angles, shared by `fall_events` and `event_values`.
    fn fall_values(&self, x: &[f64; 4], ch: f64, cs: f64, out: &mut [f64]) {
        let c = ch * cs; // hip height / l
        let (hd, sd) = (x[1], x[3]);
        out[0] = c;
        out[1] = std::f64::consts::FRAC_PI_2 - x[2].abs();
        // Leg force N / (m g), as in `leg_force`.
        out[2] = c - self.leg_length * (sd * sd + hd * hd * cs * cs) / self.gravity;
        out[3] = hd;
        if let Some(mu) = self.friction {
            // Ground force along the leg: slips when tan(leg angle from vertical) > mu.
            out[4] = mu * c - (1.0 - c * c).max(0.0).sqrt();
        }
    }
}

/// How many fall events a walker with this friction declares (the friction cone is the 5th).
pub(crate) fn fall_count(friction: Option<f64>) -> usize {
    if friction.is_some() {
        5
    } else {
        4
    }
}

/// An impact whose heel strike would not compress the new leg, or whose push-off would pull.
pub(crate) fn check_pull(d: &ImpactDetail<f64>) -> Result<(), SimpleFall> {
    if d.l_dot_plus >= 0.0 || d.l_dot_minus < 0.0 {
        return Err(SimpleFall::ImpactPull);
    }
    Ok(())
}

/// The fall-event values of a walker on one contact from the ground reaction `f` (N) and the
/// weight `wt` (N): leg past horizontal, splay limit, the floor pulling, falling back, and
/// (with friction) the friction cone, in the order of [`point_fall_event`].
pub(crate) fn contact_fall_values(
    x: &[f64],
    f: [f64; 3],
    wt: f64,
    friction: Option<f64>,
    out: &mut [f64],
) {
    out[0] = x[0].cos() * x[2].cos();
    out[1] = std::f64::consts::FRAC_PI_2 - x[2].abs();
    out[2] = f[2] / wt;
    out[3] = x[1];
    if let Some(mu) = friction {
        out[4] = (mu * f[2] - f[0].hypot(f[1])) / wt;
    }
}

/// The point walker's fall events in order (hip height, splay limit, leg force, hip rate,
/// friction cone), all falling through zero; the variants declare theirs in the same order.
pub(crate) fn point_fall_event(i: usize) -> (Direction, SimpleFall) {
    let reason = match i {
        0 => SimpleFall::HipAtGround,
        1 => SimpleFall::SplayLimit,
        2 => SimpleFall::LegPull,
        3 => SimpleFall::WalkingBackward,
        _ => SimpleFall::Slip,
    };
    (Direction::Falling, reason)
}

/// What happens at one impact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpactDetail<T> {
    /// Extension rate of the old stance leg at impact (push-off), m/s; > 0 pushes.
    pub l_dot_minus: T,
    /// Rate along the new stance leg just before the heel strike removes it, m/s; < 0
    /// compresses. Energy lost at heel strike: `1/2 m l_dot_plus^2`.
    pub l_dot_plus: T,
    /// State after impact, in the new stance leg's coordinates.
    pub x_plus: [T; 4],
}

impl HybridModel<4, 2> for SimpleWalker {
    type Fall = SimpleFall;

    fn flow<T: Real>(&self, x: &[T; 4], _u: &[T; 2]) -> [T; 4] {
        let (l, g) = (self.leg_length, self.gravity);
        let (sh, ch) = x[0].sin_cos();
        let (ss, cs) = x[2].sin_cos();
        let (hd, sd) = (x[1], x[3]);
        let hdd = (sh * g + hd * sd * ss * (2.0 * l)) / (cs * l);
        let sdd = -(ss * (hd * hd * cs * l - ch * g)) / l;
        [hd, hdd, sd, sdd]
    }

    fn guard<T: Real>(&self, x: &[T; 4], u: &[T; 2]) -> T {
        self.swing_foot_height(x, u)
    }

    fn guard_direction(&self) -> Direction {
        Direction::Falling
    }

    fn reset<T: Real>(&self, x: &[T; 4], u: &[T; 2]) -> [T; 4] {
        self.impact(x, u).x_plus
    }

    fn check_impact(&self, x: &[f64; 4], u: &[f64; 2]) -> Result<(), SimpleFall> {
        check_pull(&self.impact(x, u))
    }

    fn fall_event_count(&self) -> usize {
        fall_count(self.friction)
    }

    fn fall_events(&self, x: &[f64; 4], _u: &[f64; 2], out: &mut [f64]) {
        self.fall_values(x, Real::cos(x[0]), Real::cos(x[2]), out);
    }

    fn event_values(&self, x: &[f64; 4], _fx: &[f64; 4], u: &[f64; 2]) -> EventValues {
        // One sin_cos per angle for the guard, its rate and every fall event.
        let l = self.leg_length;
        let (sh, ch) = Real::sin_cos(x[0]);
        let (ss, cs) = Real::sin_cos(x[2]);
        let (hd, sd) = (x[1], x[3]);
        let mut falls = [0.0; MAX_FALL_EVENTS];
        self.fall_values(x, ch, cs, &mut falls);
        EventValues {
            guard: l * (ch * cs - Real::cos(u[1]) * Real::cos(u[0])) - self.floor_offset,
            guard_rate: -l * (ss * ch * sd + cs * sh * hd),
            falls,
        }
    }

    fn fall_event(&self, i: usize) -> (Direction, SimpleFall) {
        point_fall_event(i)
    }
}
