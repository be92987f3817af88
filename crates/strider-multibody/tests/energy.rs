//! Energies, centre of mass and momentum against the dynamics.

mod common;

use common::*;
use nalgebra::{DVector, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use strider_multibody::{
    center_of_mass, center_of_mass_state, configuration, crba, forward_kinematics, kinetic_energy,
    momentum, nonlinear_effects, potential_energy, Data,
};

/// T = ½ vᵀ M v; g(q) = h(q, 0) = ∂U/∂q (central differences along
/// integrate); U = -m g·com; linear momentum = m · d(com)/dt.
#[test]
fn energy_identities() {
    let mut r = ChaCha8Rng::seed_from_u64(50);
    let g = Vector3::new(0.5, -0.3, -9.81);
    let model = random_tree(&mut r, 11, g);
    let mut data = Data::new(&model);
    for _ in 0..5 {
        let q = random_q(&mut r, &model);
        let v = random_vec(&mut r, model.nv, 2.0);
        let m = crba(&model, &mut data, &q).unwrap().clone();
        let t = kinetic_energy(&model, &mut data, &q, &v).unwrap();
        assert!((t - 0.5 * v.dot(&(&m * &v))).abs() < 1e-12 * t);

        let grav = nonlinear_effects(&model, &mut data, &q, &DVector::zeros(model.nv), &[])
            .unwrap()
            .clone();
        let eps = 1e-6;
        for k in 0..model.nv {
            let mut dv = DVector::zeros(model.nv);
            dv[k] = eps;
            let up = potential_energy(
                &model,
                &mut data,
                &configuration::integrate(&model, &q, &dv).unwrap(),
            )
            .unwrap();
            let um = potential_energy(
                &model,
                &mut data,
                &configuration::integrate(&model, &q, &(-&dv)).unwrap(),
            )
            .unwrap();
            let fd = (up - um) / (2.0 * eps);
            assert!(
                (fd - grav[k]).abs() < 1e-6 * grav.amax().max(1.0),
                "k = {k}: dU/dq {fd} vs g {}",
                grav[k]
            );
        }

        let com = center_of_mass(&model, &mut data, &q).unwrap();
        assert_eq!(com, data.com);
        let u = potential_energy(&model, &mut data, &q).unwrap();
        assert!((u + model.total_mass() * g.dot(&com)).abs() < 1e-12 * u.abs().max(1.0));

        let h = 1e-6;
        let cp = center_of_mass(
            &model,
            &mut data,
            &configuration::integrate(&model, &q, &(&v * h)).unwrap(),
        )
        .unwrap();
        let cm = center_of_mass(
            &model,
            &mut data,
            &configuration::integrate(&model, &q, &(&v * -h)).unwrap(),
        )
        .unwrap();
        let vcom = (cp - cm) / (2.0 * h);
        let p = momentum(&model, &mut data, &q, &v).unwrap();
        assert!((p.linear - vcom * model.total_mass()).amax() < 1e-6 * p.linear.amax().max(1.0));

        // The state routine on the kinematics: the same centre, the momentum's velocity,
        // and the mass-weighted mean of any split of the bodies.
        forward_kinematics(&model, &mut data, &q, &v).unwrap();
        let (c, cd) = center_of_mass_state(&model, &data, |_| true);
        assert!((c - com).amax() < 1e-15 * com.amax().max(1.0));
        assert!((cd * model.total_mass() - p.linear).amax() < 1e-12 * p.linear.amax().max(1.0));
        let even = |i: usize| i % 2 == 0;
        let (ce, cde) = center_of_mass_state(&model, &data, even);
        let (co, cdo) = center_of_mass_state(&model, &data, |i| !even(i));
        let me: f64 = (0..model.nbodies())
            .filter(|&i| even(i))
            .map(|i| model.inertias[i].mass)
            .sum();
        let mo = model.total_mass() - me;
        assert!(((ce * me + co * mo) / model.total_mass() - com).amax() < 1e-12);
        assert!(
            ((cde * me + cdo * mo) / model.total_mass() - cd).amax() < 1e-12 * cd.amax().max(1.0)
        );
    }
}
