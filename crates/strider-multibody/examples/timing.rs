//! Minimum-of-batches timing of the dynamics algorithms on the biped-like
//! sample (robust to a loaded machine, unlike a mean):
//! `cargo run --release -p strider-multibody --example timing`.

use std::hint::black_box;
use std::time::Instant;

use nalgebra::DVector;
use strider_multibody::{
    aba, configuration, crba, forward_kinematics, rnea, sample, update_placements, Data,
};

fn min_ns(mut f: impl FnMut()) -> f64 {
    let batch = 2000;
    let mut best = f64::INFINITY;
    for _ in 0..300 {
        let t = Instant::now();
        for _ in 0..batch {
            f();
        }
        best = best.min(t.elapsed().as_nanos() as f64 / batch as f64);
    }
    best
}

fn main() {
    let model = sample::biped_like();
    let mut data = Data::new(&model);
    let dv = DVector::from_fn(model.nv, |i, _| 0.3 * ((i as f64) * 1.7).sin());
    let q = configuration::integrate(&model, &configuration::neutral(&model), &dv).unwrap();
    let v = DVector::from_fn(model.nv, |i, _| ((i as f64) * 0.9).cos());
    let tau = DVector::from_fn(model.nv, |i, _| ((i as f64) * 2.3).sin());
    let t_aba = min_ns(|| {
        aba(
            &model,
            &mut data,
            black_box(&q),
            black_box(&v),
            black_box(&tau),
            &[],
        )
        .unwrap();
    });
    let t_rnea = min_ns(|| {
        rnea(
            &model,
            &mut data,
            black_box(&q),
            black_box(&v),
            black_box(&tau),
            &[],
        )
        .unwrap();
    });
    let t_crba = min_ns(|| {
        crba(&model, &mut data, black_box(&q)).unwrap();
    });
    let t_fk = min_ns(|| {
        forward_kinematics(&model, &mut data, black_box(&q), black_box(&v)).unwrap();
    });
    let t_pl = min_ns(|| {
        update_placements(&model, &mut data, black_box(&q)).unwrap();
    });
    println!("min time per call (ns): aba {t_aba:.0}, rnea {t_rnea:.0}, crba {t_crba:.0}, forward_kinematics {t_fk:.0}, update_placements {t_pl:.0}");
}
