//! Results and scratch buffers of the algorithms ([`Data`]).

use nalgebra::{DMatrix, DVector, Matrix3xX, Matrix6, Matrix6xX, Vector3, Vector6};

use crate::model::Model;
use crate::spatial::{Force, Inertia, Motion, SE3};
use crate::ModelError;

/// Everything the algorithms compute, preallocated for one [`Model`]
/// (Pinocchio's `Data`). Build it once with [`Data::new`] and reuse it: no
/// algorithm allocates. Per-body vectors are indexed by body index; each
/// field's doc says which algorithm writes it and in which frame.
#[derive(Clone, Debug)]
pub struct Data {
    /// `parent_M_i`: pose of body `i` in its parent's frame (world for a
    /// root), at the last `q` seen by any algorithm taking `q`.
    pub li_m_i: Vec<SE3>,
    /// `world_M_i`: pose of body `i` in the world frame, same update rule.
    pub o_m_i: Vec<SE3>,
    /// Twist of body `i` in its own frame; written by every algorithm
    /// taking `v`.
    pub v: Vec<Motion>,
    /// Spatial acceleration of body `i` in its own frame (no gravity term);
    /// written by [`crate::forward_kinematics_acc`].
    pub a: Vec<Motion>,
    /// Spatial acceleration of body `i` in its own frame **minus gravity**
    /// (the base is given the acceleration `-g`, Featherstone's trick);
    /// written by [`crate::rnea`] and [`crate::nonlinear_effects`].
    pub a_gf: Vec<Motion>,
    /// Wrench transmitted to body `i` by its joint, in body `i`'s frame
    /// (including what body `i` passes on to its subtree); written by
    /// [`crate::rnea`] and [`crate::nonlinear_effects`].
    pub f: Vec<Force>,
    /// Generalized forces of the last [`crate::rnea`] (length nv).
    pub tau: DVector<f64>,
    /// `h(q, v) = C(q, v) v + g(q) - J^T f_ext` of the last
    /// [`crate::nonlinear_effects`] (length nv).
    pub nle: DVector<f64>,
    /// `dv/dt` of the last [`crate::aba`] (length nv).
    pub ddq: DVector<f64>,
    /// Joint-space inertia matrix of the last [`crate::crba`] (nv × nv, full, symmetric).
    pub mass_matrix: DMatrix<f64>,
    /// Composite rigid-body inertia of the subtree rooted at body `i`,
    /// expressed in the world axes about body 0's origin (the world frame
    /// translated to `o_m_i[0].translation`); written by [`crate::crba`].
    pub ycrb: Vec<Inertia>,
    /// Body Jacobian of the last [`crate::body_jacobian`] (6 × nv).
    pub body_jacobian: Matrix6xX<f64>,
    /// Point Jacobian of the last [`crate::point_jacobian`] (3 × nv, world frame).
    pub point_jacobian: Matrix3xX<f64>,
    /// Centre of mass of the whole tree (world frame), of the last [`crate::center_of_mass`].
    pub com: Vector3<f64>,
    // --- ABA / CRBA scratch (world frame) ------------------------------------
    pub(crate) ov: Vec<Motion>,
    pub(crate) oa: Vec<Motion>,
    pub(crate) s: Vec<Motion>,
    pub(crate) c: Vec<Motion>,
    pub(crate) ia: Vec<Matrix6<f64>>,
    pub(crate) pa: Vec<Vector6<f64>>,
    pub(crate) u: Vec<Vector6<f64>>,
    pub(crate) dinv: Vec<f64>,
    pub(crate) uu: Vec<f64>,
}

impl Data {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.nbodies();
        let nv = model.nv;
        Self {
            li_m_i: vec![SE3::identity(); n],
            o_m_i: vec![SE3::identity(); n],
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            a_gf: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            tau: DVector::zeros(nv),
            nle: DVector::zeros(nv),
            ddq: DVector::zeros(nv),
            mass_matrix: DMatrix::zeros(nv, nv),
            ycrb: vec![Inertia::zero(); n],
            body_jacobian: Matrix6xX::zeros(nv),
            point_jacobian: Matrix3xX::zeros(nv),
            com: Vector3::zeros(),
            ov: vec![Motion::zero(); n],
            oa: vec![Motion::zero(); n],
            s: vec![Motion::zero(); n],
            c: vec![Motion::zero(); n],
            ia: vec![Matrix6::zeros(); n],
            pa: vec![Vector6::zeros(); n],
            u: vec![Vector6::zeros(); n],
            dinv: vec![0.0; n],
            uu: vec![0.0; n],
        }
    }

    /// Refuses a `Data` built for another model.
    pub(crate) fn check(&self, model: &Model) -> Result<(), ModelError> {
        // (tau / nle are briefly moved out while RNEA fills them: not checked.)
        if self.li_m_i.len() == model.nbodies() && self.mass_matrix.nrows() == model.nv {
            Ok(())
        } else {
            Err(ModelError::DataMismatch {
                data_bodies: self.li_m_i.len(),
                data_nv: self.mass_matrix.nrows(),
                model_bodies: model.nbodies(),
                model_nv: model.nv,
            })
        }
    }
}
