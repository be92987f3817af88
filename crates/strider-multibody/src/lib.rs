//! Rigid-body dynamics on kinematic trees with a floating base, in the style
//! of Featherstone's book and Pinocchio: spatial (screw) algebra, a constant
//! [`Model`] built once from [`BodyDesc`]s, a preallocated [`Data`] holding
//! every result, and O(n) algorithms taking `(model, data, q, v, ...)`:
//!
//! | algorithm | result |
//! | --- | --- |
//! | [`forward_kinematics`] / [`forward_kinematics_acc`] / [`update_placements`] | `data.o_m_i`, `data.li_m_i`, `data.v`, `data.a` |
//! | [`rnea`] | `data.tau` = inverse dynamics |
//! | [`nonlinear_effects`] | `data.nle` = `C v + g - Jᵀ f_ext` |
//! | [`crba`] | `data.mass_matrix` = `M(q)` |
//! | [`aba`] | `data.ddq` = forward dynamics |
//! | [`body_jacobian`], [`point_jacobian`], [`point_velocity`], [`point_acceleration`] | Jacobians, point kinematics |
//! | [`kinetic_energy`], [`potential_energy`], [`center_of_mass`], [`center_of_mass_state`], [`momentum`] | scalars / vectors |
//!
//! The configuration space (free-flyer quaternions) is handled by the
//! [`configuration`] module. Units are SI, scalars `f64`. Conventions are
//! stated once on each type: [`Motion`], [`Force`], [`SE3`], [`Inertia`],
//! [`JointKind`], [`Model`].
//!
//! ```
//! use strider_multibody::{aba, configuration, sample, Data};
//! use nalgebra::DVector;
//! let model = sample::biped_like();
//! let mut data = Data::new(&model);
//! let q = configuration::neutral(&model);
//! let v = DVector::zeros(model.nv);
//! let tau = DVector::zeros(model.nv);
//! let ddq = aba(&model, &mut data, &q, &v, &tau, &[]).unwrap();
//! // Free fall: the torso accelerates at -9.81 m/s² along z (body = world axes at q0).
//! assert!((ddq[2] + 9.81).abs() < 1e-12);
//! ```

#![warn(missing_docs)]

mod aba;
pub mod configuration;
mod crba;
mod data;
mod energy;
mod error;
mod jacobian;
mod kinematics;
mod model;
mod rnea;
pub mod sample;
pub mod spatial;

pub use aba::aba;
pub use crba::crba;
pub use data::Data;
pub use energy::{
    center_of_mass, center_of_mass_state, kinetic_energy, momentum, potential_energy,
};
pub use error::ModelError;
pub use jacobian::{body_jacobian, point_acceleration, point_jacobian, point_velocity};
pub use kinematics::{forward_kinematics, forward_kinematics_acc, update_placements};
pub use model::{BodyDesc, JointKind, Model, ModelBuilder};
pub use rnea::{nonlinear_effects, rnea};
pub use spatial::{Force, Inertia, Motion, SE3};
