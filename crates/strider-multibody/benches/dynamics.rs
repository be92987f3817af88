//! ABA, RNEA and CRBA on the 14-DOF biped-like sample model.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use strider_multibody::{
    aba, configuration, crba, forward_kinematics, nonlinear_effects, rnea, sample, Data,
};

fn bench(c: &mut Criterion) {
    let model = sample::biped_like();
    let mut data = Data::new(&model);
    let mut r = ChaCha8Rng::seed_from_u64(7);
    let mut rv = |n: usize, s: f64| DVector::from_fn(n, |_, _| r.gen_range(-s..s));
    let q = configuration::integrate(&model, &configuration::neutral(&model), &rv(model.nv, 1.0))
        .unwrap();
    let v = rv(model.nv, 2.0);
    let tau = rv(model.nv, 5.0);
    let a = rv(model.nv, 5.0);

    c.bench_function("aba (biped_like, nv = 14)", |b| {
        b.iter(|| {
            aba(
                &model,
                &mut data,
                black_box(&q),
                black_box(&v),
                black_box(&tau),
                &[],
            )
            .unwrap();
        })
    });
    c.bench_function("rnea (biped_like, nv = 14)", |b| {
        b.iter(|| {
            rnea(
                &model,
                &mut data,
                black_box(&q),
                black_box(&v),
                black_box(&a),
                &[],
            )
            .unwrap();
        })
    });
    c.bench_function("crba (biped_like, nv = 14)", |b| {
        b.iter(|| {
            crba(&model, &mut data, black_box(&q)).unwrap();
        })
    });
    c.bench_function("nonlinear_effects (biped_like, nv = 14)", |b| {
        b.iter(|| {
            nonlinear_effects(&model, &mut data, black_box(&q), black_box(&v), &[]).unwrap();
        })
    });
    c.bench_function("forward_kinematics (biped_like, nv = 14)", |b| {
        b.iter(|| {
            forward_kinematics(&model, &mut data, black_box(&q), black_box(&v)).unwrap();
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
