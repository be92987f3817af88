//! The analytic Jacobian `∂f/∂y` of the biped's right-hand side, for the stiff integrator.
//!
//! A classical Rosenbrock method (RODAS4) needs the exact Jacobian at every step; forward
//! differences cost one full right-hand side per state component (29). This module gets
//! the same matrix for a few right-hand sides' worth of work:
//!
//! - The kinematic rows (`dq/dt`) are differentiated by hand.
//! - The dynamic rows use the inverse-dynamics identity: with `a*` the current `dv/dt`,
//!   `G(y) = RNEA(q, v, a*) - J^T f_ext(y) - tau(y)` vanishes, so
//!   `∂(dv/dt)/∂y = -M^{-1} ∂G/∂y`. `∂G/∂y` is propagated through a world-frame
//!   Newton–Euler pass by the product rule (the "rigid-body" part, exact), and `M` comes
//!   from CRBA + Cholesky.
//! - The force laws are differentiated where they are small, by forward differences of
//!   the law itself: each foot's floor wrench against a perturbation of that foot's pose
//!   and twist (12 cheap evaluations), the aligner against the torso's rotation and
//!   angular velocity, the joint submodels against their joint's angle and rate and the
//!   torso pitch. Differencing the laws rather than differentiating them by hand keeps
//!   this module right when a law changes.
//! - A supervisor's continuous torques are opaque ([`Supervisor::torques`] sees a
//!   [`Probe`]), so they are differenced in each state component with the kinematics
//!   re-run (velocities and torso translations without new poses), unless they are
//!   exactly zero at the state (a controller that is not acting then is taken to have no
//!   slope). Within an integration segment only the components seen to matter at the
//!   last full look are differenced (see [`JacobianWorkspace::reset_supervisor_pattern`]).
//! - `∂f/∂t` ([`Biped::analytic_time_derivative`]) comes from the supervisor alone, and
//!   the stage systems are solved on the velocities only ([`ShiftedSolver`]).
//!
//! Cost at a loaded standing state: about 8 right-hand sides (14 µs against 50 µs for
//! forward differences; `examples/integrator_cost.rs`). Checked against central
//! differences in `tests/jacobian.rs`.
//!
//! Frames: everything below is in the world axes about the point `O` = the torso origin
//! at the state being differentiated (as the multibody code, so no precision is lost far
//! from the world origin); spatial vectors are `[linear; angular]` ([`Motion`], [`Force`]).
//! The derivative directions are: the torso pose as a body-frame screw (3 translations,
//! 3 rotations), the 8 joint angles, and the 14 velocity coordinates; they are mapped to
//! the state's coordinates (world position, quaternion) at the end.

// Index loops over the small fixed blocks read closer to the formulas than iterators.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Complex, ComplexField, DMatrix, Matrix3, Rotation3, Vector3};
use strider_contact::{contact_force, ContactPoint};
use strider_multibody::{crba, Force, Inertia, JointKind, Motion};

use crate::dynamics::Workspace;
use crate::model::{Biped, Side, NQ, NV};
use crate::submodels::{aligner_torque, Mode};
use crate::supervisor::{Probe, Supervisor};

/// Dimension of the state.
const NY: usize = NQ + NV;
/// Number of bodies of the biped.
const NB: usize = 9;
/// Derivative directions: torso pose (6), joint angles (8), velocities (14).
const ND: usize = 6 + 8 + NV;

/// Rate (1/s) of the quaternion-norm stabilisation, as in the right-hand side.
use crate::dynamics::QUAT_STABILISATION;

/// Scratch space of the analytic Jacobian, allocated once.
#[derive(Clone, Debug)]
pub struct JacobianWorkspace {
    /// A second biped workspace for the supervisor's differences (the main one keeps the
    /// base state).
    probe_ws: Workspace,
    s: [Motion; NB],
    s0: [Motion; 6],
    vel: [Motion; NB],
    acc: [Motion; NB],
    inertia: [Inertia; NB],
    h: [Force; NB],
    force: [Force; NB],
    fext: [Force; NB],
    /// `subtree[b][i]`: body `i` is in the subtree of body `b` (itself included).
    subtree: [[bool; NB]; NB],
    /// Per foot: the floor wrench's derivative against a world screw of the foot's pose
    /// (columns 0..6) and against its world twist (columns 6..12).
    foot_jac: [[Force; 12]; 2],
    /// Bodies with an external wrench law (feet, torso).
    has_fext: [bool; NB],
    /// Each foot's centre relative to O.
    center: [Vector3<f64>; 2],
    /// Aligner torque's derivative against a world rotation of the torso (0..3) and its
    /// world angular velocity (3..6).
    aligner_jac: [Vector3<f64>; 6],
    /// `∂G/∂direction`, one 14-column per direction.
    g_dir: [[f64; NV]; ND],
    /// `∂G/∂y`, row-major (a row per generalized force), then overwritten by
    /// `M^{-1} ∂G/∂y`: the solves run along rows of 29 (vectorizable).
    g_y: [[f64; NY]; NV],
    y_pert: Vec<f64>,
    /// Cholesky factor of the last mass matrix (lower) and its inverse diagonal.
    chol: [[f64; NV]; NV],
    chol_inv: [f64; NV],
    /// The supervisor acted (non-zero torques) at the last Jacobian's state.
    sup_active: bool,
    /// The last Jacobian call succeeded (its factor and state can be used).
    pub(crate) valid: bool,
    /// The structured stage-system solver (real shifts).
    pub(crate) solver: ShiftedSolver,
    /// The same for Radau5's complex shift.
    pub(crate) solver_complex: ShiftedSolver<Complex<f64>>,
    /// State components the supervisor's torques were seen to depend on, and how many
    /// Jacobians ago that was looked at in full (see [`JacobianWorkspace::reset_supervisor_pattern`]).
    sup_pattern: [bool; NY],
    sup_pattern_age: usize,
}

/// Jacobians after which the supervisor's dependence pattern is looked at in full again
/// (a clamp in a controller can hide a dependence for a while).
const SUP_PATTERN_REFRESH: usize = 16;

impl JacobianWorkspace {
    /// Forgets which state components the supervisor's torques depend on, so the next
    /// Jacobian differences them in all 29. Call when the supervisor or the mode may have
    /// changed (a new integration segment); within a segment a controller's torques
    /// (`&self`) read the same components, so only those are differenced, with a full
    /// look every few Jacobians. Only the Jacobian's cost depends on this, not the
    /// solution (the integrator's error control does not trust the Jacobian).
    pub fn reset_supervisor_pattern(&mut self) {
        self.sup_pattern_age = usize::MAX;
    }

    /// Scratch space for `biped`.
    pub fn new(biped: &Biped) -> Self {
        let mut subtree = [[false; NB]; NB];
        for (b, row) in subtree.iter_mut().enumerate() {
            for (i, cell) in row.iter_mut().enumerate() {
                let mut k = Some(i);
                while let Some(j) = k {
                    if j == b {
                        *cell = true;
                        break;
                    }
                    // A parent always has a smaller index; anything else ends the walk.
                    k = biped
                        .model
                        .parents
                        .get(j)
                        .copied()
                        .flatten()
                        .filter(|&p| p < j);
                }
            }
        }
        JacobianWorkspace {
            probe_ws: Workspace::new(biped),
            s: [Motion::zero(); NB],
            s0: [Motion::zero(); 6],
            vel: [Motion::zero(); NB],
            acc: [Motion::zero(); NB],
            inertia: [Inertia::zero(); NB],
            h: [Force::zero(); NB],
            force: [Force::zero(); NB],
            fext: [Force::zero(); NB],
            subtree,
            foot_jac: [[Force::zero(); 12]; 2],
            center: [Vector3::zeros(); 2],
            has_fext: std::array::from_fn(|i| {
                i == 0 || i == Biped::foot_body(Side::Left) || i == Biped::foot_body(Side::Right)
            }),
            aligner_jac: [Vector3::zeros(); 6],
            g_dir: [[0.0; NV]; ND],
            g_y: [[0.0; NY]; NV],
            y_pert: vec![0.0; NY],
            chol: [[0.0; NV]; NV],
            chol_inv: [0.0; NV],
            sup_active: false,
            valid: false,
            solver: ShiftedSolver::default(),
            solver_complex: ShiftedSolver::default(),
            sup_pattern: [true; NY],
            sup_pattern_age: usize::MAX,
        }
    }
}

fn motion6(v: &[f64; 6]) -> Motion {
    Motion::new(
        Vector3::new(v[0], v[1], v[2]),
        Vector3::new(v[3], v[4], v[5]),
    )
}

fn unit_screw(m: usize) -> Motion {
    let mut e = [0.0; 6];
    e[m] = 1.0;
    motion6(&e)
}

/// Forward-difference step for a quantity of size `x` (as the integrator's FD Jacobian).
fn fd_step(x: f64) -> f64 {
    let d = f64::EPSILON.sqrt() * x.abs().max(1.0);
    (x + d) - x
}

impl Biped {
    /// The floor's wrench on `side`'s foot (world axes, about `origin`) with the foot at
    /// rotation `r`, centre `center` (world), centre velocity `vel` and angular velocity
    /// `omega` (world).
    #[allow(clippy::too_many_arguments)]
    fn floor_wrench(
        &self,
        mode: &Mode,
        side: Side,
        r: &Matrix3<f64>,
        center: &Vector3<f64>,
        vel: &Vector3<f64>,
        omega: &Vector3<f64>,
        origin: &Vector3<f64>,
    ) -> Force {
        if !mode.floors[side.index()].active {
            return Force::zero();
        }
        let contact =
            ContactPoint::locate(&self.foot, center, r, vel, omega, &self.config.floor_shape);
        let force = contact_force(&self.config.floor, &contact, omega.z);
        if force.normal > 0.0 {
            let f = force.force();
            let torque = force.torque_about(&contact.point, center) + (center - origin).cross(&f);
            Force::new(f, torque)
        } else {
            Force::zero()
        }
    }

    /// Whether `self.model` is the tree [`Biped::new`] builds (free-flying torso, then two
    /// chains of four revolute joints in joint order), which this module's indexing
    /// assumes. The fields are public, so a replaced model is refused, not trusted.
    fn has_biped_tree(&self) -> bool {
        let m = &self.model;
        m.nbodies() == NB
            && m.nv == NV
            && m.nq == NQ
            && matches!(m.joints[0], JointKind::FreeFlyer)
            && m.parents[0].is_none()
            && m.idx_v[0] == 0
            && (1..NB).all(|i| {
                matches!(m.joints[i], JointKind::Revolute { .. })
                    && m.idx_v[i] == 5 + i
                    && m.parents[i].is_some_and(|p| p < i)
            })
    }

    /// Writes `∂f/∂y` at `(t, y)` into `jac` (29 × 29), given `f = f(t, y)`.
    ///
    /// `ws` is left at the state `y` (kinematics, feet, torques). Errors only on a state of
    /// the wrong length.
    #[allow(clippy::too_many_arguments)]
    pub fn analytic_jacobian(
        &self,
        ws: &mut Workspace,
        jw: &mut JacobianWorkspace,
        mode: &Mode,
        y: &[f64],
        f: &[f64],
        control: Option<(&dyn Supervisor, f64)>,
        jac: &mut DMatrix<f64>,
    ) -> Result<(), crate::BipedError> {
        if y.len() != NY || f.len() != NY || jac.nrows() != NY || jac.ncols() != NY {
            return Err(crate::BipedError::State(format!(
                "y has {}, f {} entries and the Jacobian is {}x{}; accepted: {NY} and {NY}x{NY}",
                y.len(),
                f.len(),
                jac.nrows(),
                jac.ncols()
            )));
        }
        jw.valid = false;
        if !self.has_biped_tree() {
            return Err(crate::BipedError::Model(
                "the analytic Jacobian needs the biped's own tree (Biped::new)".into(),
            ));
        }
        let (q, v) = y.split_at(NQ);
        self.prepare_forces(ws, mode, q, v, control)?;
        let model = &self.model;
        let origin = ws.data.o_m_i[0].translation;
        let r0 = ws.data.o_m_i[0].rotation;
        let a_star = &f[NQ..];
        let a_world = Motion::new(-model.gravity, Vector3::zeros());

        // --- Base quantities: world (about O) motion subspaces, twists, accelerations,
        // inertias, momenta, external wrenches and body wrenches.
        for i in 0..NB {
            let pose = &ws.data.o_m_i[i];
            let p = pose.translation - origin;
            let shifted = strider_multibody::SE3::new(pose.rotation, p);
            jw.inertia[i] = model.inertias[i].transform(&shifted);
            jw.fext[i] = shifted.act_force(&ws.f_ext[i]);
            let iv = model.idx_v[i];
            match &model.joints[i] {
                JointKind::FreeFlyer => {
                    let mut vel = Motion::zero();
                    let mut acc = a_world;
                    for m in 0..6 {
                        let s = shifted.act_motion(&unit_screw(m));
                        jw.s0[m] = s;
                        vel += s * v[iv + m];
                        acc += s * a_star[iv + m];
                    }
                    jw.s[i] = Motion::zero();
                    jw.vel[i] = vel;
                    jw.acc[i] = acc;
                }
                JointKind::Revolute { axis } => {
                    let w = pose.rotation * axis.into_inner();
                    let s = Motion::new(p.cross(&w), w);
                    jw.s[i] = s;
                    let parent = model.parents[i].unwrap_or(0);
                    let (vp, ap) = (jw.vel[parent], jw.acc[parent]);
                    let vj = s * v[iv];
                    let vel = vp + vj;
                    jw.vel[i] = vel;
                    jw.acc[i] = (ap + (s * a_star[iv])) + vel.cross_motion(&vj);
                }
            }
            jw.h[i] = jw.inertia[i] * jw.vel[i];
            let ia = jw.inertia[i] * jw.acc[i];
            jw.force[i] = (ia + jw.vel[i].cross_force(&jw.h[i])) - jw.fext[i];
        }
        // Composite wrenches (leaves to root).
        let mut composite = jw.force;
        for i in (1..NB).rev() {
            if let Some(p) = model.parents[i] {
                composite[p] += composite[i];
            }
        }

        // --- Force-law derivatives by differences of the laws.
        // The foot's law is differenced against its pose at fixed centre velocity and
        // angular velocity (so a rigid transport of the foot, which leaves them turned but
        // not changed in size, does not appear as two large cancelling terms).
        for side in Side::BOTH {
            let b = Biped::foot_body(side);
            let k = side.index();
            let pose = ws.data.o_m_i[b];
            let omega = jw.vel[b].angular;
            jw.center[k] = pose.translation - origin;
            let vel = jw.vel[b].linear + omega.cross(&(pose.translation - origin));
            // A foot without floor, or clearly above it (the perturbations below move it by
            // nanometres), has a zero law in a neighbourhood.
            let clear = ws.feet[k].contact.is_none_or(|c| c.penetration < -1e-6);
            if !mode.floors[k].active || clear {
                jw.foot_jac[k] = [Force::zero(); 12];
                continue;
            }
            let base = self.floor_wrench(
                mode,
                side,
                &pose.rotation,
                &pose.translation,
                &vel,
                &omega,
                &origin,
            );
            for m in 0..12 {
                let mut r = pose.rotation;
                let mut c = pose.translation;
                let (mut vc, mut om) = (vel, omega);
                let d;
                if m < 6 {
                    let z = unit_screw(m);
                    d = fd_step(0.0);
                    r = Rotation3::new(z.angular * d).into_inner() * r;
                    c += (z.linear + z.angular.cross(&(c - origin))) * d;
                } else if m < 9 {
                    d = fd_step(vel[m - 6]);
                    vc[m - 6] += d;
                } else {
                    d = fd_step(omega[m - 9]);
                    om[m - 9] += d;
                }
                let w = self.floor_wrench(mode, side, &r, &c, &vc, &om, &origin);
                jw.foot_jac[k][m] = (w - base) * (1.0 / d);
            }
        }
        let omega0 = jw.vel[0].angular;
        let t_al = aligner_torque(mode.aligner, &r0, &omega0);
        for m in 0..6 {
            let d = if m < 3 {
                fd_step(0.0)
            } else {
                fd_step(omega0[m - 3])
            };
            let mut e = Vector3::zeros();
            e[m % 3] = d;
            let t = if m < 3 {
                aligner_torque(
                    mode.aligner,
                    &(Rotation3::new(e).into_inner() * r0),
                    &omega0,
                )
            } else {
                aligner_torque(mode.aligner, &r0, &(omega0 + e))
            };
            jw.aligner_jac[m] = (t - t_al) / d;
        }
        // Joint submodels: each joint's torque depends on its own angle and rate (and the
        // torso pitch for balance drives), so one difference per argument serves all eight.
        let qj = &q[7..];
        let vj = &v[6..];
        let pitch = r0[(0, 2)].atan2(r0[(2, 2)]);
        let pitch_rate = omega0.y;
        let tau0 = self.submodel_torques(mode, qj, vj, (pitch, pitch_rate));
        let mut dtau_dq = [0.0; 8];
        let mut dtau_dv = [0.0; 8];
        {
            let mut qp = [0.0; 8];
            let mut vp = [0.0; 8];
            let mut dq = [0.0; 8];
            let mut dv = [0.0; 8];
            for j in 0..8 {
                dq[j] = fd_step(qj[j]);
                dv[j] = fd_step(vj[j]);
                qp[j] = qj[j] + dq[j];
                vp[j] = vj[j] + dv[j];
            }
            let tq = self.submodel_torques(mode, &qp, vj, (pitch, pitch_rate));
            let tv = self.submodel_torques(mode, qj, &vp, (pitch, pitch_rate));
            for j in 0..8 {
                dtau_dq[j] = (tq[j] - tau0[j]) / dq[j];
                dtau_dv[j] = (tv[j] - tau0[j]) / dv[j];
            }
        }
        let dp = fd_step(pitch);
        let dpr = fd_step(pitch_rate);
        let tp = self.submodel_torques(mode, qj, vj, (pitch + dp, pitch_rate));
        let tpr = self.submodel_torques(mode, qj, vj, (pitch, pitch_rate + dpr));
        let dtau_dpitch: [f64; 8] = std::array::from_fn(|j| (tp[j] - tau0[j]) / dp);
        let dtau_dpr: [f64; 8] = std::array::from_fn(|j| (tpr[j] - tau0[j]) / dpr);
        let c2 = Vector3::new(r0[(0, 2)], r0[(1, 2)], r0[(2, 2)]);
        let pitch_den = r0[(0, 2)].powi(2) + r0[(2, 2)].powi(2);

        // --- ∂G/∂direction, one column per direction.
        let mut dv_b = [Motion::zero(); NB];
        let mut da_b = [Motion::zero(); NB];
        let mut df_c = [Force::zero(); NB];
        let mut ds = [Motion::zero(); NB];
        for d in 0..ND {
            df_c.fill(Force::zero());
            ds.fill(Motion::zero());
            let mut dpitch = 0.0;
            let mut dpitch_rate = 0.0;
            let mut own_joint: Option<(usize, f64)> = None;
            // The body whose subtree the direction moves.
            let b;
            if d < 6 {
                // Torso pose: the whole tree moves rigidly with the screw z. Everything is
                // carried along (and the generalized forces, being invariant, do not
                // change) except gravity, which stays put, and the external wrenches, whose
                // change differs from a rigid transport: only those two terms remain.
                b = 0;
                let z = jw.s0[d];
                let da_w = z.cross_motion(&a_world) * (-1.0);
                let turns = z.angular != Vector3::zeros();
                for i in 0..NB {
                    let mut df = if turns {
                        jw.inertia[i] * da_w
                    } else {
                        Force::zero()
                    };
                    if jw.has_fext[i] {
                        let dvi = z.cross_motion(&jw.vel[i]);
                        let dext = self.dfext(jw, i, &z, &dvi);
                        let transported = z.cross_force(&jw.fext[i]);
                        df -= dext - transported;
                    }
                    df_c[i] = df;
                }
                let zc = z.angular.cross(&c2);
                dpitch = (r0[(2, 2)] * zc.x - r0[(0, 2)] * zc.z) / pitch_den;
                dpitch_rate = z.angular.cross(&omega0).y;
            } else if d < 14 {
                // Joint angle: the subtree of the joint's body turns about its axis z.
                b = 1 + (d - 6);
                let z = jw.s[b];
                own_joint = Some((model.idx_v[b] - 6, dtau_dq[model.idx_v[b] - 6]));
                for i in b..NB {
                    if !jw.subtree[b][i] {
                        continue;
                    }
                    let iv = model.idx_v[i];
                    let (dvp, dap) = if i == b {
                        (Motion::zero(), Motion::zero())
                    } else {
                        let p = model.parents[i].unwrap_or(0);
                        (dv_b[p], da_b[p])
                    };
                    let dsi = z.cross_motion(&jw.s[i]);
                    ds[i] = dsi;
                    let dsq = dsi * v[iv];
                    let dvi = dvp + dsq;
                    let sq = jw.s[i] * v[iv];
                    let dai = (dap + (dsi * a_star[iv]))
                        + (dvi.cross_motion(&sq) + jw.vel[i].cross_motion(&dsq));
                    dv_b[i] = dvi;
                    da_b[i] = dai;
                    df_c[i] = self.body_force_derivative(jw, i, Some(&z), &dvi, &dai);
                }
            } else {
                // Velocity coordinate c.
                let c = d - 14;
                b = if c < 6 { 0 } else { 1 + (c - 6) };
                if c >= 6 {
                    own_joint = Some((c - 6, dtau_dv[c - 6]));
                } else if c >= 3 {
                    dpitch_rate = jw.s0[c].angular.y;
                }
                for i in b..NB {
                    if !jw.subtree[b][i] {
                        continue;
                    }
                    let iv = model.idx_v[i];
                    let (dvi, dai) = if i == b {
                        if b == 0 {
                            // d(v_0 × v_0) = 0: the torso's own acceleration is unchanged.
                            (jw.s0[c], Motion::zero())
                        } else {
                            // d(v_b × S_b q̇_b) = v_b × S_b for a unit rate change.
                            (jw.s[b], jw.vel[b].cross_motion(&jw.s[b]))
                        }
                    } else {
                        let p = model.parents[i].unwrap_or(0);
                        let dvi = dv_b[p];
                        let sq = jw.s[i] * v[iv];
                        (dvi, (da_b[p] + dvi.cross_motion(&sq)))
                    };
                    dv_b[i] = dvi;
                    da_b[i] = dai;
                    df_c[i] = self.body_force_derivative(jw, i, None, &dvi, &dai);
                }
            }
            // Backward: composite wrench derivatives (the subtree, then b's ancestors).
            for i in (1..NB).rev() {
                if jw.subtree[b][i] && i != b {
                    if let Some(p) = model.parents[i] {
                        df_c[p] += df_c[i];
                    }
                }
            }
            let mut k = b;
            while let Some(p) = model.parents[k] {
                df_c[p] += df_c[k];
                k = p;
            }
            let col = &mut jw.g_dir[d];
            for m in 0..6 {
                col[m] = jw.s0[m].dot(&df_c[0]);
            }
            for i in 1..NB {
                let row = model.idx_v[i];
                let j = row - 6;
                let mut val = jw.s[i].dot(&df_c[i]) + ds[i].dot(&composite[i])
                    - dtau_dpitch[j] * dpitch
                    - dtau_dpr[j] * dpitch_rate;
                if let Some((oj, slope)) = own_joint {
                    if oj == j {
                        val -= slope;
                    }
                }
                col[row] = val;
            }
        }

        // --- Map the directions onto the state's coordinates.
        let (x, yq, z, w) = (y[3], y[4], y[5], y[6]);
        let n2 = x * x + yq * yq + z * z + w * w;
        let u = Vector3::new(x, yq, z);
        let th: [Vector3<f64>; 4] = std::array::from_fn(|k| quat_rotation_direction(&u, w, n2, k));
        for row in 0..NV {
            let g = |d: usize| jw.g_dir[d][row];
            let out = &mut jw.g_y[row];
            for k in 0..3 {
                out[k] = r0[(k, 0)] * g(0) + r0[(k, 1)] * g(1) + r0[(k, 2)] * g(2);
            }
            for (k, t) in th.iter().enumerate() {
                out[3 + k] = t[0] * g(3) + t[1] * g(4) + t[2] * g(5);
            }
            for k in 0..8 {
                out[7 + k] = g(6 + k);
            }
            for k in 0..NV {
                out[NQ + k] = g(14 + k);
            }
        }
        // The supervisor's torques, by differences with the kinematics re-run.
        jw.sup_active = false;
        if let Some((sup, t)) = control {
            let base = ws.supervisor_torques;
            jw.sup_active = base.iter().any(|&x| x != 0.0);
            if jw.sup_active {
                jw.y_pert.copy_from_slice(y);
                let full = jw.sup_pattern_age >= SUP_PATTERN_REFRESH;
                if full {
                    jw.sup_pattern_age = 0;
                } else {
                    jw.sup_pattern_age += 1;
                }
                for k in 0..NY {
                    if !full && !jw.sup_pattern[k] {
                        continue;
                    }
                    let yk = y[k];
                    let d = fd_step(yk);
                    jw.y_pert[k] = yk + d;
                    let (qp, vp) = jw.y_pert.split_at(NQ);
                    let pw = &mut jw.probe_ws;
                    self.load(pw, qp, vp);
                    if k < 3 {
                        // A translation of the torso moves every pose by the same amount.
                        for i in 0..NB {
                            pw.data.o_m_i[i] = ws.data.o_m_i[i];
                            pw.data.o_m_i[i].translation[k] += d;
                            pw.data.li_m_i[i] = ws.data.li_m_i[i];
                            pw.data.v[i] = ws.data.v[i];
                        }
                        pw.data.li_m_i[0].translation[k] += d;
                        self.floor_and_aligner(pw, mode);
                    } else if k >= NQ {
                        // A velocity changes the twists only: no new poses.
                        for i in 0..NB {
                            pw.data.o_m_i[i] = ws.data.o_m_i[i];
                            pw.data.li_m_i[i] = ws.data.li_m_i[i];
                            let iv = model.idx_v[i];
                            let vj = match &model.joints[i] {
                                JointKind::FreeFlyer => motion6(&[
                                    vp[iv],
                                    vp[iv + 1],
                                    vp[iv + 2],
                                    vp[iv + 3],
                                    vp[iv + 4],
                                    vp[iv + 5],
                                ]),
                                JointKind::Revolute { axis } => {
                                    Motion::new(Vector3::zeros(), axis.into_inner() * vp[iv])
                                }
                            };
                            pw.data.v[i] = match model.parents[i] {
                                Some(p) => pw.data.li_m_i[i].inv_act_motion(&pw.data.v[p]) + vj,
                                None => vj,
                            };
                        }
                        self.floor_and_aligner(pw, mode);
                    } else if self.external_forces(pw, mode).is_err() {
                        jw.y_pert[k] = yk;
                        continue;
                    }
                    let mut extra = [0.0; 8];
                    let probe = Probe {
                        biped: self,
                        t,
                        q: pw.q.as_slice(),
                        v: pw.v.as_slice(),
                        data: &pw.data,
                        feet: &pw.feet,
                    };
                    sup.torques(&probe, &mut extra);
                    jw.y_pert[k] = yk;
                    let mut any = false;
                    for j in 0..8 {
                        let slope = (extra[j] - base[j]) / d;
                        any |= slope != 0.0;
                        jw.g_y[6 + j][k] -= slope;
                    }
                    if full {
                        jw.sup_pattern[k] = any;
                    }
                }
            }
        }

        // --- Dynamic rows: -M^{-1} ∂G/∂y, by a Cholesky factorization of M on plain
        // arrays (the generic triangular solves cost more than the rest of this step).
        let m = crba(model, &mut ws.data, &ws.q)
            .map_err(|e| crate::BipedError::Model(e.to_string()))?;
        let mut l = [[0.0f64; NV]; NV];
        let mut inv = [0.0f64; NV];
        for j in 0..NV {
            let mut dd = m[(j, j)];
            for k in 0..j {
                dd -= l[j][k] * l[j][k];
            }
            if !(dd > 0.0 && dd.is_finite()) {
                return Err(crate::BipedError::Model(format!(
                    "mass matrix not positive definite (pivot {dd} at {j})"
                )));
            }
            let dj = dd.sqrt();
            l[j][j] = dj;
            inv[j] = 1.0 / dj;
            for i in j + 1..NV {
                let mut s = m[(i, j)];
                for k in 0..j {
                    s -= l[i][k] * l[j][k];
                }
                l[i][j] = s / dj;
            }
        }
        jw.chol = l;
        jw.chol_inv = inv;
        jw.valid = true;
        // L X = G, then L^T X' = X, a row of 29 at a time.
        let xs = &mut jw.g_y;
        for i in 0..NV {
            for k in 0..i {
                let lik = l[i][k];
                let (lo, hi) = xs.split_at_mut(i);
                for (a, b) in hi[0].iter_mut().zip(lo[k].iter()) {
                    *a -= lik * b;
                }
            }
            for a in xs[i].iter_mut() {
                *a *= inv[i];
            }
        }
        for i in (0..NV).rev() {
            for k in i + 1..NV {
                let lki = l[k][i];
                let (lo, hi) = xs.split_at_mut(k);
                for (a, b) in lo[i].iter_mut().zip(hi[0].iter()) {
                    *a -= lki * b;
                }
            }
            for a in xs[i].iter_mut() {
                *a *= inv[i];
            }
        }
        let js = jac.as_mut_slice();
        for c in 0..NY {
            let col = &mut js[c * NY..(c + 1) * NY];
            col[..NQ].fill(0.0);
            for r in 0..NV {
                col[NQ + r] = -xs[r][c];
            }
        }

        // --- Kinematic rows (zeroed above).
        // Torso position rate R v_lin: R depends on the (normalised) quaternion.
        let vlin = Vector3::new(v[0], v[1], v[2]);
        for (k, t) in th.iter().enumerate() {
            let d = r0 * t.cross(&vlin);
            for r in 0..3 {
                jac[(r, 3 + k)] = d[r];
            }
        }
        for r in 0..3 {
            for c in 0..3 {
                jac[(r, NQ + c)] = r0[(r, c)];
            }
        }
        // Quaternion rate 1/2 quat ⊗ (omega, 0) + K (1 - |q|^2) q.
        let (wx, wy, wz) = (v[3], v[4], v[5]);
        let s = QUAT_STABILISATION * (1.0 - n2);
        let qv = [x, yq, z, w];
        // ∂/∂(x, y, z, w) of the bilinear part.
        let bil = [
            [0.0, 0.5 * wz, -0.5 * wy, 0.5 * wx],
            [-0.5 * wz, 0.0, 0.5 * wx, 0.5 * wy],
            [0.5 * wy, -0.5 * wx, 0.0, 0.5 * wz],
            [-0.5 * wx, -0.5 * wy, -0.5 * wz, 0.0],
        ];
        for r in 0..4 {
            for c in 0..4 {
                let mut val = bil[r][c] - 2.0 * QUAT_STABILISATION * qv[r] * qv[c];
                if r == c {
                    val += s;
                }
                jac[(3 + r, 3 + c)] = val;
            }
        }
        // ∂/∂omega.
        let dom = [
            [0.5 * w, -0.5 * z, 0.5 * yq],
            [0.5 * z, 0.5 * w, -0.5 * x],
            [-0.5 * yq, 0.5 * x, 0.5 * w],
            [-0.5 * x, -0.5 * yq, -0.5 * z],
        ];
        for r in 0..4 {
            for c in 0..3 {
                jac[(3 + r, NQ + 3 + c)] = dom[r][c];
            }
        }
        for j in 0..8 {
            jac[(7 + j, NQ + 6 + j)] = 1.0;
        }
        Ok(())
    }

    /// External-wrench derivative of body `i` for a pose screw `z` of it (world, about O;
    /// zero for none) and a twist change `dv`.
    fn dfext(&self, jw: &JacobianWorkspace, i: usize, z: &Motion, dv: &Motion) -> Force {
        let mut out = Force::zero();
        for side in Side::BOTH {
            if i == Biped::foot_body(side) {
                let a = &jw.foot_jac[side.index()];
                // Centre velocity and angular velocity changes from the twist change and
                // the centre's displacement.
                let rc = jw.center[side.index()];
                let omega = jw.vel[i].angular;
                let dc = z.linear + z.angular.cross(&rc);
                let dvc = dv.linear + dv.angular.cross(&rc) + omega.cross(&dc);
                let zs = [
                    z.linear.x,
                    z.linear.y,
                    z.linear.z,
                    z.angular.x,
                    z.angular.y,
                    z.angular.z,
                ];
                let ds = [
                    dvc.x,
                    dvc.y,
                    dvc.z,
                    dv.angular.x,
                    dv.angular.y,
                    dv.angular.z,
                ];
                for m in 0..6 {
                    out += a[m] * zs[m];
                    out += a[6 + m] * ds[m];
                }
            }
        }
        if i == 0 {
            let a = &jw.aligner_jac;
            let mut t = Vector3::zeros();
            for m in 0..3 {
                t += a[m] * z.angular[m] + a[3 + m] * dv.angular[m];
            }
            out += Force::new(Vector3::zeros(), t);
        }
        out
    }

    /// `df_i` for body `i` with twist change `dv`, acceleration change `da`, and, if the
    /// body turns with a screw `z`, the change of its world inertia.
    fn body_force_derivative(
        &self,
        jw: &JacobianWorkspace,
        i: usize,
        z: Option<&Motion>,
        dv: &Motion,
        da: &Motion,
    ) -> Force {
        let inertia = &jw.inertia[i];
        let v = &jw.vel[i];
        let zero = Motion::zero();
        let zz = z.unwrap_or(&zero);
        // With dI x = z ×* (I x) - I (z × x):
        // df = dI a + I da + dv ×* h + v ×* (dI v + I dv) - dfext.
        let ia = *inertia * jw.acc[i];
        let t1 = zz.cross_force(&ia) + (*inertia * (*da - zz.cross_motion(&jw.acc[i])));
        let dh = zz.cross_force(&jw.h[i]) + (*inertia * (*dv - zz.cross_motion(v)));
        let t2 = dv.cross_force(&jw.h[i]) + v.cross_force(&dh);
        let df = t1 + t2;
        if jw.has_fext[i] {
            df - self.dfext(jw, i, zz, dv)
        } else {
            df
        }
    }
}

impl Biped {
    /// Writes `∂f/∂t` at the state of the last [`Biped::analytic_jacobian`] call (which
    /// left `ws` and `jw` there) into `ft`: the right-hand side depends on time only
    /// through the supervisor's torques, so this is `M^{-1} ∂tau/∂t` in the velocity rows
    /// (one supervisor call) and zero elsewhere. Returns `false` (and writes nothing) if
    /// that call failed or `ft` has the wrong length.
    pub fn analytic_time_derivative(
        &self,
        ws: &Workspace,
        jw: &JacobianWorkspace,
        control: Option<(&dyn Supervisor, f64)>,
        ft: &mut [f64],
    ) -> bool {
        if !jw.valid || ft.len() != NY {
            return false;
        }
        ft.fill(0.0);
        let Some((sup, t)) = control else { return true };
        if !jw.sup_active {
            return true;
        }
        let dt = fd_step(t);
        let probe = Probe {
            biped: self,
            t: t + dt,
            q: ws.q.as_slice(),
            v: ws.v.as_slice(),
            data: &ws.data,
            feet: &ws.feet,
        };
        let mut extra = [0.0; 8];
        sup.torques(&probe, &mut extra);
        let mut x = [0.0f64; NV];
        for j in 0..8 {
            x[6 + j] = (extra[j] - ws.supervisor_torques[j]) / dt;
        }
        let (l, inv) = (&jw.chol, &jw.chol_inv);
        for i in 0..NV {
            let mut s = x[i];
            for k in 0..i {
                s -= l[i][k] * x[k];
            }
            x[i] = s * inv[i];
        }
        for i in (0..NV).rev() {
            let mut s = x[i];
            for k in i + 1..NV {
                s -= l[k][i] * x[k];
            }
            x[i] = s * inv[i];
        }
        ft[NQ..].copy_from_slice(&x);
        true
    }
}

/// The body-frame rotation `δθ` produced by a unit change of quaternion component `k`
/// (`x, y, z, w` = 0..3) of the (unnormalised) quaternion `(u, w)` with `|q|^2 = n2`:
/// `δθ = 2 vec(conj(q) ⊗ δq) / |q|^2` (the scaling part of `δq` turns nothing).
fn quat_rotation_direction(u: &Vector3<f64>, w: f64, n2: f64, k: usize) -> Vector3<f64> {
    let th = if k < 3 {
        let mut e = Vector3::zeros();
        e[k] = 1.0;
        e * w - u.cross(&e)
    } else {
        -u
    };
    th * (2.0 / n2)
}

/// LU with partial pivoting of a small row-major matrix in place; `false` if singular.
/// `T` is `f64` or `Complex<f64>` (pivot by `|re| + |im|`).
fn lu_factor<T: ComplexField<RealField = f64> + Copy, const N: usize>(
    a: &mut [[T; N]; N],
    piv: &mut [usize; N],
) -> bool {
    for k in 0..N {
        let mut p = k;
        for i in k + 1..N {
            if a[i][k].norm1() > a[p][k].norm1() {
                p = i;
            }
        }
        let pivot = a[p][k].norm1();
        if !(pivot != 0.0 && pivot.is_finite()) {
            return false;
        }
        piv[k] = p;
        a.swap(k, p);
        let inv = T::one() / a[k][k];
        let rk = a[k];
        for row in a.iter_mut().skip(k + 1) {
            let l = row[k] * inv;
            row[k] = l;
            if l != T::zero() {
                for j in k + 1..N {
                    row[j] -= l * rk[j];
                }
            }
        }
    }
    true
}

/// Solves with the factors of [`lu_factor`] in place.
fn lu_solve<T: ComplexField<RealField = f64> + Copy, const N: usize>(
    a: &[[T; N]; N],
    piv: &[usize; N],
    b: &mut [T; N],
) {
    for k in 0..N {
        b.swap(k, piv[k]);
    }
    for i in 0..N {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * b[k];
        }
        b[i] = s;
    }
    for i in (0..N).rev() {
        let mut s = b[i];
        for k in i + 1..N {
            s -= a[i][k] * b[k];
        }
        b[i] = s / a[i][i];
    }
}

/// `Σ` in iteration order (as `Iterator::sum` for `f64`, for any scalar).
fn sum<T: ComplexField<RealField = f64> + Copy>(terms: impl Iterator<Item = T>) -> T {
    terms.fold(T::zero(), |a, b| a + b)
}

/// Solver of the integrator's stage systems `(c I − J) x = b` for the analytic Jacobian's
/// structure: the kinematic rows are `c x_p − J_pq x_quat − R z_lin` (torso position),
/// `(c I − J_qq) x_quat − J_qω z_ω` (quaternion) and `c x_j − z_j` (joints), so `x` is
/// eliminated and only the 14 × 14 Schur complement on the velocities `z` is factorized
/// (a 29 × 29 LU costs about six times as much). `T = f64` for a real shift `c`
/// (Rosenbrock stages, Radau5's real block), `T = Complex<f64>` for Radau5's complex one;
/// `J` itself is real either way.
#[derive(Clone, Debug)]
pub struct ShiftedSolver<T = f64> {
    c: T,
    q_lu: [[T; 4]; 4],
    q_piv: [usize; 4],
    jpq: [[f64; 4]; 3],
    rot: [[f64; 3]; 3],
    jqw: [[f64; 3]; 4],
    cm: [[f64; NQ]; NV],
    s_lu: [[T; NV]; NV],
    s_piv: [usize; NV],
}

impl<T: ComplexField<RealField = f64> + Copy> Default for ShiftedSolver<T> {
    fn default() -> Self {
        ShiftedSolver {
            c: T::zero(),
            q_lu: [[T::zero(); 4]; 4],
            q_piv: [0; 4],
            jpq: [[0.0; 4]; 3],
            rot: [[0.0; 3]; 3],
            jqw: [[0.0; 3]; 4],
            cm: [[0.0; NQ]; NV],
            s_lu: [[T::zero(); NV]; NV],
            s_piv: [0; NV],
        }
    }
}

impl<T: ComplexField<RealField = f64> + Copy> ShiftedSolver<T> {
    /// Factorizes `c I − jac` for a `jac` with the structure of
    /// [`Biped::analytic_jacobian`]; `false` if singular or of the wrong size, or if `c`
    /// is not finite with a positive real part.
    pub fn factor(&mut self, c: T, jac: &DMatrix<f64>) -> bool {
        if jac.nrows() != NY || jac.ncols() != NY || !(c.is_finite() && c.real() > 0.0) {
            return false;
        }
        let j = |r: usize, k: usize| jac[(r, k)];
        let re = |x: f64| T::from_real(x);
        self.c = c;
        for r in 0..4 {
            for k in 0..4 {
                self.q_lu[r][k] = if r == k { c } else { T::zero() } - re(j(3 + r, 3 + k));
            }
            for k in 0..3 {
                self.jqw[r][k] = j(3 + r, NQ + 3 + k);
            }
        }
        for r in 0..3 {
            for k in 0..4 {
                self.jpq[r][k] = j(r, 3 + k);
            }
            for k in 0..3 {
                self.rot[r][k] = j(r, NQ + k);
            }
        }
        if !lu_factor(&mut self.q_lu, &mut self.q_piv) {
            return false;
        }
        // x_quat = Q J_qω z_ω; x_p = (J_pq x_quat + R z_lin) / c; x_j = z_j / c.
        let mut qj = [[T::zero(); 3]; 4];
        for k in 0..3 {
            let mut col = [
                re(self.jqw[0][k]),
                re(self.jqw[1][k]),
                re(self.jqw[2][k]),
                re(self.jqw[3][k]),
            ];
            lu_solve(&self.q_lu, &self.q_piv, &mut col);
            for r in 0..4 {
                qj[r][k] = col[r];
            }
        }
        let mut pw = [[T::zero(); 3]; 3];
        for r in 0..3 {
            for k in 0..3 {
                pw[r][k] = sum((0..4).map(|m| qj[m][k].scale(self.jpq[r][m]))) / c;
            }
        }
        for i in 0..NV {
            for k in 0..NQ {
                self.cm[i][k] = j(NQ + i, k);
            }
            let ci = &self.cm[i];
            let row = &mut self.s_lu[i];
            for k in 0..NV {
                row[k] = if i == k { c } else { T::zero() } - re(j(NQ + i, NQ + k));
            }
            for k in 0..3 {
                let lin: f64 = (0..3).map(|m| ci[m] * self.rot[m][k]).sum();
                row[k] -= re(lin) / c;
                row[3 + k] -= sum((0..3).map(|m| pw[m][k].scale(ci[m])))
                    + sum((0..4).map(|m| qj[m][k].scale(ci[3 + m])));
            }
            for jj in 0..8 {
                row[6 + jj] -= re(ci[7 + jj]) / c;
            }
        }
        lu_factor(&mut self.s_lu, &mut self.s_piv)
    }

    /// Solves `(c I − jac) x = b` in place with the last factors; `false` if not finite.
    pub fn solve(&self, b: &mut [T]) -> bool {
        if b.len() != NY {
            return false;
        }
        let c = self.c;
        let mut xq = [b[3], b[4], b[5], b[6]];
        lu_solve(&self.q_lu, &self.q_piv, &mut xq);
        let mut x0 = [T::zero(); NQ];
        for r in 0..3 {
            x0[r] = (b[r] + sum((0..4).map(|m| xq[m].scale(self.jpq[r][m])))) / c;
        }
        x0[3..7].copy_from_slice(&xq);
        for k in 7..NQ {
            x0[k] = b[k] / c;
        }
        let mut z = [T::zero(); NV];
        for i in 0..NV {
            z[i] = b[NQ + i] + sum((0..NQ).map(|k| x0[k].scale(self.cm[i][k])));
        }
        lu_solve(&self.s_lu, &self.s_piv, &mut z);
        let mut xquat = [b[3], b[4], b[5], b[6]];
        for r in 0..4 {
            xquat[r] += sum((0..3).map(|k| z[3 + k].scale(self.jqw[r][k])));
        }
        lu_solve(&self.q_lu, &self.q_piv, &mut xquat);
        for r in 0..3 {
            b[r] = (b[r]
                + sum((0..4).map(|m| xquat[m].scale(self.jpq[r][m])))
                + sum((0..3).map(|k| z[k].scale(self.rot[r][k]))))
                / c;
        }
        b[3..7].copy_from_slice(&xquat);
        for jj in 0..8 {
            b[7 + jj] = (b[7 + jj] + z[6 + jj]) / c;
        }
        b[NQ..].copy_from_slice(&z);
        b.iter().all(|x| x.is_finite())
    }
}
