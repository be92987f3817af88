//! The biped's costs: one ABA (`free_dynamics`), one full right-hand side (`evaluate`:
//! submodels, both feet loaded on the floor, aligner, ABA), and whole scenarios (wall time
//! per run; simulated seconds per wall second = simulated time / that).

use std::ops::ControlFlow;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use strider_biped::scenarios::{run_scenario, Scenario};
use strider_biped::{Biped, BipedConfig, Workspace};

/// A generic state: tilted torso, every joint away from zero, nonzero rates and torques.
fn generic_state() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let quat = nalgebra::UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3);
    let c = quat.coords;
    let mut q = vec![0.1, -0.05, 1.0, c.x, c.y, c.z, c.w];
    q.extend([0.3, 0.05, 0.4, -0.2, -0.25, 0.08, 0.6, 0.1]);
    let v = vec![
        0.2, -0.1, 0.05, 0.3, -0.4, 0.1, 1.0, -0.5, 0.7, 0.2, -1.1, 0.3, -0.6, 0.9,
    ];
    let tau = vec![1.0, -2.0, 0.5, 0.3, -1.5, 0.7, -0.4, 0.2];
    (q, v, tau)
}

fn dynamics(c: &mut Criterion) {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let mut ws = Workspace::new(&biped);

    let (q, v, tau) = generic_state();
    c.bench_function("free_dynamics (ABA, nv = 14)", |b| {
        b.iter(|| {
            black_box(
                biped
                    .free_dynamics(&mut ws, black_box(&q), black_box(&v), black_box(&tau))
                    .unwrap()[0],
            );
        })
    });

    let (q, v, mode) = biped.scenario(Scenario::Stand);
    let e = biped.evaluate(&mut ws, &mode, &q, &v).unwrap();
    assert!(
        e.feet.iter().all(|f| f.force.normal > 0.0),
        "the stand scenario's start must load both feet"
    );
    c.bench_function("evaluate (stand: both feet loaded)", |b| {
        b.iter(|| {
            black_box(
                biped
                    .evaluate(&mut ws, black_box(&mode), black_box(&q), black_box(&v))
                    .unwrap()
                    .v_dot[0],
            );
        })
    });
}

fn scenarios(c: &mut Criterion) {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let mut g = c.benchmark_group("scenario");
    g.sample_size(10);
    // Output samples every 1 ms, as the CLI takes them, handed to an observer that keeps
    // nothing.
    for (name, scenario, duration) in [
        ("stand 2 s", Scenario::Stand, 2.0),
        (
            "passive-fall to the fall",
            Scenario::PassiveFall,
            Scenario::PassiveFall.default_duration(),
        ),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let s = run_scenario(
                    biped.clone(),
                    scenario,
                    duration,
                    &Default::default(),
                    |s| {
                        black_box(s.t);
                        ControlFlow::Continue(())
                    },
                )
                .unwrap();
                black_box(s.duration)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, dynamics, scenarios);
criterion_main!(benches);
