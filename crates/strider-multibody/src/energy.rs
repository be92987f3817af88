//! Energies, centre of mass and momentum of the whole tree.

use nalgebra::{DVector, Vector3};

use crate::data::Data;
use crate::kinematics::{forward_kinematics, update_placements};
use crate::model::Model;
use crate::spatial::Force;
use crate::ModelError;

/// Kinetic energy `½ Σ v_i · (I_i v_i) = ½ vᵀ M v` (J).
///
/// Arguments: `q` (length nq), `v` (length nv). Runs
/// [`forward_kinematics`] (so writes `li_m_i`, `o_m_i`, `v`).
pub fn kinetic_energy(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<f64, ModelError> {
    forward_kinematics(model, data, q, v)?;
    Ok(model
        .inertias
        .iter()
        .zip(&data.v)
        .map(|(i, vi)| i.kinetic_energy(vi))
        .sum())
}

/// Gravitational potential energy `-Σ m_i g · c_i` (J), `c_i` the world
/// position of body `i`'s centre of mass (zero at the world origin).
///
/// Arguments: `q` (length nq). Runs [`update_placements`].
pub fn potential_energy(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
) -> Result<f64, ModelError> {
    update_placements(model, data, q)?;
    Ok(model
        .inertias
        .iter()
        .zip(&data.o_m_i)
        .map(|(i, m)| -i.mass * model.gravity.dot(&m.act_point(&i.lever)))
        .sum())
}

/// Centre of mass of the whole tree in the world frame (m).
///
/// Arguments: `q` (length nq). Runs [`update_placements`]; result also in
/// `data.com`.
pub fn center_of_mass(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
) -> Result<Vector3<f64>, ModelError> {
    update_placements(model, data, q)?;
    let (s, _, mass) = weighted_sums(model, data, |_| true, false);
    data.com = s / mass;
    Ok(data.com)
}

/// Centre of mass and its velocity in the world frame (m, m/s) of the bodies `include`
/// selects (all: the whole tree's; without a swing leg: what a law on that leg may feed
/// back), read from the kinematics already in `data`: call [`forward_kinematics`] first.
/// Nothing is written.
pub fn center_of_mass_state(
    model: &Model,
    data: &Data,
    include: impl Fn(usize) -> bool,
) -> (Vector3<f64>, Vector3<f64>) {
    let (s, sv, mass) = weighted_sums(model, data, include, true);
    (s / mass, sv / mass)
}

/// `(sum m_i c_i, sum m_i c_dot_i, sum m_i)` over the included bodies, `c_i` the world
/// position of body `i`'s centre of mass (its velocity only if asked).
fn weighted_sums(
    model: &Model,
    data: &Data,
    include: impl Fn(usize) -> bool,
    velocity: bool,
) -> (Vector3<f64>, Vector3<f64>, f64) {
    let (mut s, mut sv, mut mass) = (Vector3::zeros(), Vector3::zeros(), 0.0);
    for (i, (inr, pose)) in model.inertias.iter().zip(&data.o_m_i).enumerate() {
        if !include(i) {
            continue;
        }
        s += pose.act_point(&inr.lever) * inr.mass;
        if velocity {
            let tw = &data.v[i];
            sv += inr.mass * (pose.rotation * (tw.linear + tw.angular.cross(&inr.lever)));
        }
        mass += inr.mass;
    }
    (s, sv, mass)
}

/// Spatial momentum of the whole tree in the world frame: linear momentum
/// (kg·m/s) and angular momentum about the world origin (kg·m²/s),
/// `Σ o_m_i.act_force(I_i v_i)`.
///
/// Arguments: `q` (length nq), `v` (length nv). Runs [`forward_kinematics`].
pub fn momentum(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<Force, ModelError> {
    forward_kinematics(model, data, q, v)?;
    let mut h = Force::zero();
    for ((i, m), vi) in model.inertias.iter().zip(&data.o_m_i).zip(&data.v) {
        h += m.act_force(&(i * vi));
    }
    Ok(h)
}
