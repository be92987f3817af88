//! The biped on a rigid or hybrid floor (`[floor] model = "rigid" | "hybrid"`): the
//! contact constraints at each foot's support point assembled in contact space, the
//! acceleration-level solve inside the right-hand side, the impact at touchdown and the
//! projection onto the constraints at every event.
//!
//! # Equations
//! With `M(q)` from CRBA and the free acceleration `a_0` from ABA (every joint torque, the
//! aligner and gravity, no floor), a foot in contact adds four rows `J` (normal z,
//! tangential x, y, spin about z; see [`strider_contact::rigid`]) and
//! `M a = M a_0 + Jᵀ λ`. The rows' accelerations are `J a + γ`, `γ = J̇ v`:
//! for the normal, with the support offset `r = -S e_z / σ` (`S = R A² Rᵀ`, `σ² = S_zz`,
//! `A` the semi-axes), `ḧ = e_z·(a_c + α × r + ω × ṙ)` — not the material point's
//! acceleration, since the support point moves over the sole as the foot rolls
//! (`ṙ ≠ ω × r`); the tangential rows (rolling without slip is a velocity constraint) use
//! the same expression in x, y and the spin row `α_z` (never constrained: torsion follows
//! the torsion law). The rows a law constrains are set to a critically damped
//! correction, `ḧ = -2 ḣ/τ - h/τ²` and `ẇ = -w/τ`
//! (`τ = floor.constraint_time`), so drift decays instead of growing; the state is also
//! projected onto the constraints at every event.
//! `λ = solve(W, J a_0 + γ, target)` with `W = J M⁻¹ Jᵀ`, then `a = a_0 + M⁻¹ Jᵀ λ`.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector4};
use strider_contact::rigid::{self, Law, Partner};
use strider_contact::{ContactForce, ContactMode, FloorModel};
use strider_multibody::{
    aba, body_jacobian, configuration, crba, forward_kinematics_acc, point_acceleration,
    point_jacobian,
};

use crate::model::{Biped, Side, NQ, NV};
pub use crate::supervisor::ConstraintReport;
use crate::supervisor::Supervisor;
use crate::{BipedError, Workspace};

/// Slip speed (m/s) below which a touching rigid foot is taken to roll (stick) rather than
/// slide when its mode is chosen.
pub const STICK_SPEED: f64 = 1e-6;
/// Height (m) below which a foot counts as touching the floor when modes are chosen.
pub const TOUCH_HEIGHT: f64 = 1e-7;

/// One foot's constraint rows at one state.
#[derive(Clone, Debug)]
pub struct FootRows {
    /// Rows `J` (4 × 14): normal, x, y, spin.
    pub j: DMatrix<f64>,
    /// `γ = J̇ v` (4).
    pub gamma: Vector4<f64>,
    /// Row velocities `u = J v`.
    pub u: Vector4<f64>,
    /// Height of the support point above the floor (m), `-penetration`.
    pub h: f64,
}

fn model_err(e: strider_multibody::ModelError) -> BipedError {
    BipedError::Model(e.to_string())
}

impl Biped {
    /// The floor's constraint rows of `side`'s foot from the kinematics in `ws.data` (and
    /// the foot reports of the last `floor_and_aligner`), with the bias accelerations
    /// from `ws.data.a` (forward kinematics with zero acceleration).
    fn foot_rows(&self, ws: &mut Workspace, side: Side) -> Result<FootRows, BipedError> {
        let i = Biped::foot_body(side);
        let c = ws.feet[side.index()]
            .contact
            .ok_or_else(|| BipedError::State("foot report missing".into()))?;
        let pose = ws.data.o_m_i[i];
        let rot = pose.rotation;
        let twist = ws.data.v[i];
        let omega = rot * twist.angular;
        let mut j = DMatrix::zeros(4, NV);
        {
            let pj =
                point_jacobian(&self.model, &mut ws.data, i, &c.point_body).map_err(model_err)?;
            for col in 0..NV {
                j[(0, col)] = pj[(2, col)];
                j[(1, col)] = pj[(0, col)];
                j[(2, col)] = pj[(1, col)];
            }
        }
        {
            let bj = body_jacobian(&self.model, &mut ws.data, i).map_err(model_err)?;
            for col in 0..NV {
                j[(3, col)] = (0..3).map(|k| rot[(2, k)] * bj[(3 + k, col)]).sum();
            }
        }
        // Bias: the foot origin's classical acceleration and the angular one at a = 0.
        let a_c =
            point_acceleration(&self.model, &ws.data, i, &Vector3::zeros()).map_err(model_err)?;
        let alpha = rot * ws.data.a[i].angular;
        let semi = self.foot.semi_axes();
        let s_mat = rot * Matrix3::from_diagonal(&semi.component_mul(&semi)) * rot.transpose();
        let s = s_mat.column(2).into_owned();
        let sigma = s.z.sqrt();
        let r = -s / sigma;
        let ez = Vector3::z();
        let s_dot = omega.cross(&s) - s_mat * omega.cross(&ez);
        let sigma_dot = omega.dot(&s.cross(&ez)) / sigma;
        let r_dot = -s_dot / sigma + s * (sigma_dot / (sigma * sigma));
        let lin = a_c + alpha.cross(&r) + omega.cross(&r_dot);
        let gamma = Vector4::new(lin.z, lin.x, lin.y, alpha.z);
        let vel = c.velocity;
        let u = Vector4::new(vel.z, vel.x, vel.y, omega.z);
        Ok(FootRows {
            j,
            gamma,
            u,
            h: -c.penetration,
        })
    }

    /// The law of a foot in `mode` at row velocities `u`.
    fn law(&self, mode: ContactMode, u: &Vector4<f64>) -> Law {
        let p = &self.config.floor;
        match mode {
            ContactMode::Stick => Law::Stick {
                torsion: rigid::torsion_ratio(p, u.as_slice()),
            },
            // Friction along the slide's direction, fixed over the segment: the current
            // slip's direction is singular at zero slip (a damper of mu λ_n W / |w|), so it
            // is updated at the slide events instead (slip reversal, or a turn beyond
            // SLIDE_TURN; see `slide_event`).
            ContactMode::Slide { direction } => Law::Ratio(rigid::slide_ratio(
                p,
                &Vector3::from(direction),
                u.as_slice(),
            )),
            ContactMode::Friction | ContactMode::Flight => {
                Law::Ratio(rigid::hybrid_ratio(p, u.as_slice()))
            }
        }
    }

    /// Forward dynamics on a rigid or hybrid floor: `dv/dt` at `(q, v)` with the feet in
    /// `contacts`, written to the workspace ([`Workspace::constrained_acceleration`]); the
    /// contact forces go to `ws.feet` and `ws.constraints`. Counts one constraint solve.
    pub fn evaluate_constrained(
        &self,
        ws: &mut Workspace,
        mode: &crate::Mode,
        contacts: &[ContactMode; 2],
        q: &[f64],
        v: &[f64],
        control: Option<(&dyn Supervisor, f64)>,
    ) -> Result<(), BipedError> {
        self.prepare_forces(ws, mode, q, v, control)?;
        ws.evaluations += 1;
        let a0 = aba(&self.model, &mut ws.data, &ws.q, &ws.v, &ws.tau, &ws.f_ext)
            .map_err(model_err)?
            .clone();
        let active: Vec<Side> = Side::BOTH
            .into_iter()
            .filter(|s| contacts[s.index()].in_contact())
            .collect();
        ws.constraints = ConstraintReport::default();
        for side in Side::BOTH {
            let c = ws.feet[side.index()].contact;
            ws.constraints.h[side.index()] = c.map_or(1.0, |c| -c.penetration);
            ws.constraints.u[side.index()] = c.map_or(Vector4::zeros(), |c| {
                Vector4::new(c.velocity.z, c.velocity.x, c.velocity.y, 0.0)
            });
        }
        if active.is_empty() {
            ws.constrained_acc.copy_from(&a0);
            return Ok(());
        }
        ws.constraint_solves += 1;
        let zero = DVector::zeros(NV);
        forward_kinematics_acc(&self.model, &mut ws.data, &ws.q, &ws.v, &zero)
            .map_err(model_err)?;
        let rows: Vec<FootRows> = active
            .iter()
            .map(|&s| self.foot_rows(ws, s))
            .collect::<Result<_, _>>()?;
        let nc = 4 * active.len();
        let mut j = DMatrix::zeros(nc, NV);
        let mut b = DVector::zeros(nc);
        let mut target = DVector::zeros(nc);
        let tau_c = self.config.floor.constraint_time;
        let mut laws = Vec::with_capacity(active.len());
        for (k, (side, r)) in active.iter().zip(&rows).enumerate() {
            j.rows_mut(4 * k, 4).copy_from(&r.j);
            let ja = &r.j * &a0;
            for i in 0..4 {
                b[4 * k + i] = ja[i] + r.gamma[i];
            }
            target[4 * k] = -2.0 * r.u[0] / tau_c - r.h / (tau_c * tau_c);
            for i in 1..3 {
                target[4 * k + i] = -r.u[i] / tau_c;
            }
            laws.push(self.law(contacts[side.index()], &r.u));
        }
        let (minv_jt, w) = inverse_inertia(self, ws, &j)?;
        let lambda = rigid::solve(&w, &b, &target, &laws)
            .ok_or_else(|| BipedError::State("singular contact-space system".into()))?;
        let acc = &w * &lambda + &b;
        ws.constrained_acc.copy_from(&(a0 + &minv_jt * &lambda));
        for (k, side) in active.iter().enumerate() {
            let s = side.index();
            let l = Vector4::new(
                lambda[4 * k],
                lambda[4 * k + 1],
                lambda[4 * k + 2],
                lambda[4 * k + 3],
            );
            ws.constraints.lambda[s] = l;
            ws.constraints.u[s] = rows[k].u;
            ws.constraints.acc[s] =
                Vector4::new(acc[4 * k], acc[4 * k + 1], acc[4 * k + 2], acc[4 * k + 3]);
            ws.feet[s].force = ContactForce {
                normal: l[0],
                friction: nalgebra::Vector2::new(l[1], l[2]),
                torsion: l[3],
            };
        }
        Ok(())
    }

    /// The ODE right-hand side on a rigid or hybrid floor (see [`Biped::rhs`]).
    pub(crate) fn rhs_constrained(
        &self,
        ws: &mut Workspace,
        mode: &crate::Mode,
        contacts: &[ContactMode; 2],
        y: &[f64],
        dy: &mut [f64],
        control: Option<(&dyn Supervisor, f64)>,
    ) {
        let (q, v) = y.split_at(NQ);
        if self
            .evaluate_constrained(ws, mode, contacts, q, v, control)
            .is_err()
        {
            dy.fill(f64::NAN);
            return;
        }
        dy[NQ..].copy_from_slice(ws.constrained_acc.as_slice());
        self.kinematic_rates(ws, q, v, dy);
    }
}

/// Cosine of the angle by which a sliding foot's slip may turn away from its slide's
/// direction before the direction is renewed (10°).
pub const SLIDE_TURN: f64 = 0.984_807_753_012_208;

/// The slide event of a rigid foot sliding along `direction` with rows `u`:
/// `w·d - cos(10°) |w| + STICK_SPEED`, positive while the slip follows `d`, crossing
/// zero when the slip reverses or turns away.
pub fn slide_event(u: &[f64], direction: &[f64; 3]) -> f64 {
    let w = rigid::generalized_slip(u);
    // Offset by STICK_SPEED: a slide starts at zero slip, and a function that starts at
    // zero would not fire when the slip develops against the direction.
    w.dot(&Vector3::from(*direction)) - SLIDE_TURN * w.norm() + STICK_SPEED
}

/// What [`settle_contacts`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Settled {
    /// Impacts applied.
    pub impacts: usize,
    /// Kinetic energy before and after the impacts (J).
    pub impact_energy: (f64, f64),
    /// Largest |h| corrected by the position projection (m).
    pub projected: f64,
}

/// The rows, `W`, `M⁻¹ Jᵀ` of `sides` at the loaded state.
struct Assembly {
    j: DMatrix<f64>,
    minv_jt: DMatrix<f64>,
    w: DMatrix<f64>,
    u: DVector<f64>,
}

fn assemble(
    biped: &Biped,
    ws: &mut Workspace,
    rows: &[FootRows; 2],
    sides: &[Side],
) -> Result<Assembly, BipedError> {
    let nc = 4 * sides.len();
    let mut j = DMatrix::zeros(nc, NV);
    for (k, s) in sides.iter().enumerate() {
        j.rows_mut(4 * k, 4).copy_from(&rows[s.index()].j);
    }
    let (minv_jt, w) = inverse_inertia(biped, ws, &j)?;
    let u = &j * &ws.v;
    Ok(Assembly { j, minv_jt, w, u })
}

/// The minimum-norm least-squares solution of `a x = b` (redundant constraint rows).
fn min_norm_solve(a: DMatrix<f64>, b: &DVector<f64>) -> Result<DVector<f64>, BipedError> {
    let svd = a.svd(true, true);
    let tol = 1e-10 * svd.singular_values.max();
    svd.solve(b, tol)
        .map_err(|e| BipedError::State(format!("projection: {e}")))
}

/// `M⁻¹ Jᵀ` and `W = J M⁻¹ Jᵀ` at the loaded configuration (CRBA, Cholesky).
fn inverse_inertia(
    biped: &Biped,
    ws: &mut Workspace,
    j: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), BipedError> {
    crba(&biped.model, &mut ws.data, &ws.q).map_err(model_err)?;
    let chol = ws
        .data
        .mass_matrix
        .clone()
        .cholesky()
        .ok_or_else(|| BipedError::Model("mass matrix not positive definite".into()))?;
    let minv_jt = chol.solve(&j.transpose());
    let w = j * &minv_jt;
    Ok((minv_jt, w))
}

/// Rows of both feet at `y` (kinematics, floor reports, bias accelerations).
fn both_rows(
    biped: &Biped,
    ws: &mut Workspace,
    mode: &crate::Mode,
    y: &[f64],
) -> Result<[FootRows; 2], BipedError> {
    let (q, v) = y.split_at(NQ);
    biped.prepare_forces(ws, mode, q, v, None)?;
    let zero = DVector::zeros(NV);
    forward_kinematics_acc(&biped.model, &mut ws.data, &ws.q, &ws.v, &zero).map_err(model_err)?;
    Ok([
        biped.foot_rows(ws, Side::Left)?,
        biped.foot_rows(ws, Side::Right)?,
    ])
}

/// Chooses the contact modes after an event (or at the start) and makes the state
/// consistent with them: feet whose floor is off fly; a touching foot (support point
/// within [`TOUCH_HEIGHT`] of the floor or below it) is projected onto the floor; one
/// approaching it takes the inelastic frictional impact ([`rigid::impact`]); then an
/// active-set pass picks stick / slide / flight (rigid) or contact / flight (hybrid) so
/// that every normal force pushes and every sticking force is inside the static cone, and
/// the velocities are projected onto the chosen constraints.
pub fn settle_contacts(
    biped: &Biped,
    ws: &mut Workspace,
    mode: &crate::Mode,
    contacts: &mut [ContactMode; 2],
    y: &mut DVector<f64>,
) -> Result<Settled, BipedError> {
    let params = biped.config.floor;
    let rigid_floor = params.model == FloorModel::Rigid;
    let mut out = Settled::default();
    for s in Side::BOTH {
        if !mode.floors[s.index()].active {
            contacts[s.index()] = ContactMode::Flight;
        }
    }
    let touching = |rows: &[FootRows; 2], s: Side| {
        mode.floors[s.index()].active && rows[s.index()].h <= TOUCH_HEIGHT
    };
    // Position projection of the touching feet onto h = 0 (Gauss-Newton in the M metric).
    for _ in 0..4 {
        let rows = both_rows(biped, ws, mode, y.as_slice())?;
        let sides: Vec<Side> = Side::BOTH
            .into_iter()
            .filter(|&s| touching(&rows, s))
            .collect();
        let hmax = sides
            .iter()
            .map(|s| rows[s.index()].h.abs())
            .fold(0.0, f64::max);
        if sides.is_empty() || hmax < 1e-13 {
            break;
        }
        out.projected = out.projected.max(hmax);
        let a = assemble(biped, ws, &rows, &sides)?;
        let nr: Vec<usize> = (0..sides.len()).map(|k| 4 * k).collect();
        let wn = DMatrix::from_fn(nr.len(), nr.len(), |i, k| a.w[(nr[i], nr[k])]);
        let h = DVector::from_iterator(nr.len(), sides.iter().map(|s| rows[s.index()].h));
        let x = min_norm_solve(wn, &h)?;
        let mut dv = DVector::zeros(NV);
        for (i, &r) in nr.iter().enumerate() {
            dv.axpy(-x[i], &a.minv_jt.column(r), 1.0);
        }
        let q = DVector::from_column_slice(&y.as_slice()[..NQ]);
        let qn = configuration::integrate(&biped.model, &q, &dv).map_err(model_err)?;
        y.rows_mut(0, NQ).copy_from(&qn);
    }
    // Impacts, the most approaching touching foot first, until none approaches.
    for _ in 0..6 {
        let rows = both_rows(biped, ws, mode, y.as_slice())?;
        let sides: Vec<Side> = Side::BOTH
            .into_iter()
            .filter(|&s| touching(&rows, s))
            .collect();
        let Some(&landing) = sides
            .iter()
            .filter(|s| rows[s.index()].u[0] < -1e-9)
            .min_by(|a, b| rows[a.index()].u[0].total_cmp(&rows[b.index()].u[0]))
        else {
            break;
        };
        // Partners: the other touching feet that are not separating.
        let mut set: Vec<Side> = sides
            .iter()
            .copied()
            .filter(|&s| s == landing || rows[s.index()].u[0] <= 1e-9)
            .collect();
        let (imp, a) = loop {
            let a = assemble(biped, ws, &rows, &set)?;
            let partners: Vec<Partner> = set
                .iter()
                .map(|s| match contacts[s.index()] {
                    ContactMode::Slide { direction } => Partner::Slide {
                        direction,
                        hybrid: false,
                    },
                    _ if !rigid_floor => Partner::Slide {
                        direction: [1.0, 0.0, 0.0],
                        hybrid: true,
                    },
                    _ => Partner::Stick,
                })
                .collect();
            let li = set.iter().position(|&s| s == landing).unwrap_or(0);
            let imp = rigid::impact(&a.w, &a.u, li, &partners, &params, rigid_floor)
                .map_err(|e| BipedError::State(e.to_string()))?;
            // A partner pulled by the floor lets go instead.
            let pulled = set
                .iter()
                .enumerate()
                .filter(|&(k, &s)| s != landing && imp.impulse[4 * k] < 0.0)
                .map(|(_, &s)| s)
                .next();
            match pulled {
                Some(p) => set.retain(|&s| s != p),
                None => break (imp, a),
            }
        };
        let ke = |ws: &Workspace, v: &DVector<f64>| 0.5 * v.dot(&(&ws.data.mass_matrix * v));
        let v0 = DVector::from_column_slice(&y.as_slice()[NQ..]);
        let dv = &a.minv_jt * &imp.impulse;
        let v1 = &v0 + dv;
        if out.impacts == 0 {
            out.impact_energy.0 = ke(ws, &v0);
        }
        out.impact_energy.1 = ke(ws, &v1);
        y.rows_mut(NQ, NV).copy_from(&v1);
        out.impacts += 1;
        if rigid_floor {
            let li = set.iter().position(|&s| s == landing).unwrap_or(0);
            let slip = rigid::generalized_slip(&imp.velocity.as_slice()[4 * li..4 * li + 4]);
            contacts[landing.index()] = if imp.stuck || slip.norm() <= STICK_SPEED {
                ContactMode::Stick
            } else {
                ContactMode::Slide {
                    direction: slip.normalize().into(),
                }
            };
        } else {
            contacts[landing.index()] = ContactMode::Friction;
        }
        let _ = a.j;
    }
    // Active set on the touching feet.
    let rows = both_rows(biped, ws, mode, y.as_slice())?;
    for s in Side::BOTH {
        let i = s.index();
        if !touching(&rows, s) {
            contacts[i] = ContactMode::Flight;
        } else if let ContactMode::Slide { direction } = contacts[i] {
            // The slide-end event: the slip along the slide's direction reached zero; try
            // sticking (the cone check below turns it back into a slide if it must).
            let w = rigid::generalized_slip(rows[i].u.as_slice());
            if w.dot(&Vector3::from(direction)) <= STICK_SPEED {
                contacts[i] = ContactMode::Stick;
            } else if slide_event(rows[i].u.as_slice(), &direction) <= 0.0 {
                // Turned away: slide on along the slip.
                contacts[i] = ContactMode::Slide {
                    direction: w.normalize().into(),
                };
            }
        } else if !contacts[i].in_contact() && rows[i].u[0] <= 1e-9 {
            contacts[i] = if !rigid_floor {
                ContactMode::Friction
            } else {
                let w = rigid::generalized_slip(rows[i].u.as_slice());
                if w.norm() <= STICK_SPEED {
                    ContactMode::Stick
                } else {
                    ContactMode::Slide {
                        direction: w.normalize().into(),
                    }
                }
            };
        }
    }
    let (q, v) = {
        let (q, v) = y.as_slice().split_at(NQ);
        (q.to_vec(), v.to_vec())
    };
    for _ in 0..12 {
        biped.evaluate_constrained(ws, mode, contacts, &q, &v, None)?;
        let rep = ws.constraints;
        let mut changed = false;
        // The most pulling contact lets go first.
        let pulling = Side::BOTH
            .into_iter()
            .filter(|s| contacts[s.index()].in_contact() && rep.lambda[s.index()][0] < 0.0)
            .min_by(|a, b| rep.lambda[a.index()][0].total_cmp(&rep.lambda[b.index()][0]));
        if let Some(s) = pulling {
            contacts[s.index()] = ContactMode::Flight;
            changed = true;
        }
        for s in Side::BOTH {
            let i = s.index();
            if changed {
                break;
            }
            // A slide from rest must develop along its direction (friction opposes the
            // slip): where the slip accelerates elsewhere, turn the direction towards it.
            if let ContactMode::Slide { direction } = contacts[i] {
                let w = rigid::generalized_slip(rep.u[i].as_slice());
                let acc = Vector3::new(rep.acc[i][1], rep.acc[i][2], 0.0);
                let d = Vector3::from(direction);
                if w.norm() <= STICK_SPEED
                    && acc.norm() > 0.0
                    && acc.dot(&d) < SLIDE_TURN * acc.norm()
                {
                    contacts[i] = ContactMode::Slide {
                        direction: acc.normalize().into(),
                    };
                    changed = true;
                    continue;
                }
            }
            if contacts[i] == ContactMode::Stick
                && rigid::cone_margin(&params, rep.lambda[i].as_slice()) < 0.0
            {
                let l = rep.lambda[i];
                let g = Vector3::new(l[1], l[2], 0.0);
                contacts[i] = ContactMode::Slide {
                    direction: (-g.normalize()).into(),
                };
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    // Velocity projection onto the chosen constraints (M-orthogonal: never adds energy).
    let sides: Vec<Side> = Side::BOTH
        .into_iter()
        .filter(|s| contacts[s.index()].in_contact())
        .collect();
    if !sides.is_empty() {
        let rows = both_rows(biped, ws, mode, y.as_slice())?;
        let a = assemble(biped, ws, &rows, &sides)?;
        let mut idx = Vec::new();
        for (k, s) in sides.iter().enumerate() {
            let n = match contacts[s.index()] {
                ContactMode::Stick => 3,
                _ => 1,
            };
            idx.extend((0..n).map(|i| 4 * k + i));
        }
        let wr = DMatrix::from_fn(idx.len(), idx.len(), |i, k| a.w[(idx[i], idx[k])]);
        let ur = DVector::from_iterator(idx.len(), idx.iter().map(|&i| a.u[i]));
        if let Ok(x) = min_norm_solve(wr, &ur) {
            let mut v = DVector::from_column_slice(&y.as_slice()[NQ..]);
            for (i, &r) in idx.iter().enumerate() {
                v.axpy(-x[i], &a.minv_jt.column(r), 1.0);
            }
            y.rows_mut(NQ, NV).copy_from(&v);
        }
    }
    Ok(out)
}
