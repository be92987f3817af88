//! Writes models, states and this crate's results as JSON for the Pinocchio
//! cross-check `tests/pinocchio_check.py` (which runs this example itself):
//! `cargo run --release -p strider-multibody --example export_cases -- out.json`.

#[path = "../tests/common/mod.rs"]
mod common;

use std::fmt::Write as _;

use nalgebra::{DVector, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use strider_multibody::{
    aba, crba, kinetic_energy, nonlinear_effects, rnea, sample, Data, Force, JointKind, Model,
};

fn list(x: impl IntoIterator<Item = f64>) -> String {
    let v: Vec<String> = x.into_iter().map(|f| format!("{f:e}")).collect();
    format!("[{}]", v.join(", "))
}

fn model_json(m: &Model) -> String {
    let mut bodies = Vec::new();
    for i in 0..m.nbodies() {
        let (kind, axis) = match &m.joints[i] {
            JointKind::FreeFlyer => ("free_flyer", [0.0; 3]),
            JointKind::Revolute { axis } => ("revolute", [axis.x, axis.y, axis.z]),
        };
        let pl = &m.placements[i];
        let inr = &m.inertias[i];
        bodies.push(format!(
            "{{\"name\": \"{}\", \"parent\": {}, \"joint\": \"{kind}\", \"axis\": {}, \"rotation\": {}, \"translation\": {}, \"mass\": {:e}, \"lever\": {}, \"rotational\": {}}}",
            m.names[i],
            m.parents[i].map_or(-1, |p| p as i64),
            list(axis),
            list(pl.rotation.transpose().iter().copied()), // row-major
            list(pl.translation.iter().copied()),
            inr.mass,
            list(inr.lever.iter().copied()),
            list(inr.rotational.transpose().iter().copied()),
        ));
    }
    format!(
        "{{\"gravity\": {}, \"bodies\": [{}]}}",
        list(m.gravity.iter().copied()),
        bodies.join(", ")
    )
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "pinocchio_cases.json".into());
    let mut r = ChaCha8Rng::seed_from_u64(2024);
    let models = [
        sample::biped_like(),
        common::random_tree(&mut r, 14, Vector3::new(0.2, -0.1, -9.81)),
    ];
    let mut out = String::from("{\"models\": [");
    for (k, model) in models.iter().enumerate() {
        if k > 0 {
            out.push_str(", ");
        }
        let mut data = Data::new(model);
        let mut cases = Vec::new();
        for c in 0..10 {
            let q = common::random_q(&mut r, model);
            let v = common::random_vec(&mut r, model.nv, 2.0);
            let tau = common::random_vec(&mut r, model.nv, 10.0);
            let fext: Vec<Force> = if c % 2 == 0 {
                common::random_fext(&mut r, model)
            } else {
                vec![Force::zero(); model.nbodies()]
            };
            let ddq = aba(model, &mut data, &q, &v, &tau, &fext).unwrap().clone();
            let a: DVector<f64> = common::random_vec(&mut r, model.nv, 3.0);
            let tau_rnea = rnea(model, &mut data, &q, &v, &a, &fext).unwrap().clone();
            let nle = nonlinear_effects(model, &mut data, &q, &v, &[])
                .unwrap()
                .clone();
            let mm = crba(model, &mut data, &q).unwrap().clone();
            let ke = kinetic_energy(model, &mut data, &q, &v).unwrap();
            let mut s = String::new();
            write!(
                s,
                "{{\"q\": {}, \"v\": {}, \"tau\": {}, \"fext\": {}, \"ddq\": {}, \"a\": {}, \"tau_rnea\": {}, \"nle\": {}, \"M\": {}, \"kinetic\": {:e}}}",
                list(q.iter().copied()),
                list(v.iter().copied()),
                list(tau.iter().copied()),
                list(fext.iter().flat_map(|f| f.to_vector().iter().copied().collect::<Vec<_>>())),
                list(ddq.iter().copied()),
                list(a.iter().copied()),
                list(tau_rnea.iter().copied()),
                list(nle.iter().copied()),
                list(mm.transpose().iter().copied()),
                ke
            )
            .unwrap();
            cases.push(s);
        }
        write!(
            out,
            "{{\"model\": {}, \"cases\": [{}]}}",
            model_json(model),
            cases.join(", ")
        )
        .unwrap();
    }
    out.push_str("]}");
    std::fs::write(&path, out).unwrap();
    println!("wrote {path}");
}
