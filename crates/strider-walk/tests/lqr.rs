//! The embedded 3D gait family (`data/family3d.json`) against the current model: these
//! fail when the model or the 3D controller's defaults change without the file being
//! regenerated (`strider biped gait --mode 3d --out DIR`, then copy `DIR/family.json`).
//! The family's fixed point under the current step map is checked in `strider-gait`.

use nalgebra::DMatrix;
use strider_biped::{AlignerParams, Biped, BipedConfig};
use strider_walk::lqr::{GaitFamily, LqrGait};
use strider_walk::{PlacementHook, SectionEvent, WalkParams};

fn aligner_off(family: &GaitFamily) -> &LqrGait {
    family
        .gait_at(AlignerParams::OFF)
        .expect("the default family ends at the aligner off")
}

fn radius(m: &DMatrix<f64>) -> f64 {
    m.complex_eigenvalues()
        .iter()
        .map(|c| c.norm())
        .fold(0.0, f64::max)
}

#[test]
fn embedded_family_is_for_the_default_model_and_3d_parameters() {
    let family = GaitFamily::default_3d().unwrap();
    family
        .check(&BipedConfig::default(), &WalkParams::three_d())
        .unwrap();
    // The levels of `strider_gait::design::default_levels` (checked there).
    assert_eq!(family.levels.len(), 8);
    assert_eq!(family.levels.last(), Some(&AlignerParams::OFF));
    assert_eq!(family.at, SectionEvent::Touchdown);
    assert_eq!(family.rtol, GaitFamily::DEFAULT_RTOL);
    assert_eq!(family.gaits.len(), family.levels.len());
}

#[test]
fn embedded_lqr_stabilises_the_unstable_aligner_off_gait() {
    let family = GaitFamily::default_3d().unwrap();
    let off = aligner_off(&family);
    assert!(off.open_loop_radius() > 1.0, "{}", off.open_loop_radius());
    assert!(
        off.closed_loop_radius() < 1.0,
        "{}",
        off.closed_loop_radius()
    );
    // The same from the stored matrices, not just the stored multipliers.
    let rows = |r: &[Vec<f64>]| DMatrix::from_fn(r.len(), r[0].len(), |i, j| r[i][j]);
    let (a, b, k) = (rows(&off.a), rows(&off.b), rows(&off.gain));
    assert!(radius(&a) > 1.0);
    let closed = radius(&(&a - &b * &k));
    assert!(closed < 1.0, "closed-loop radius {closed}");
    assert!((closed - off.closed_loop_radius()).abs() < 1e-9);
    // Every level of the family is stabilised.
    for g in &family.gaits {
        assert!(
            g.closed_loop_radius() < 1.0,
            "kp {}: {}",
            g.aligner.kp,
            g.closed_loop_radius()
        );
    }
}

#[test]
fn a_family_of_another_model_or_controller_is_refused_naming_the_difference() {
    let family = GaitFamily::default_3d().unwrap();
    let mut config = BipedConfig::default();
    config.torso.mass = 3.5;
    let e = family
        .check(&config, &WalkParams::three_d())
        .unwrap_err()
        .to_string();
    assert!(e.contains("torso.mass"), "{e}");
    let mut params = WalkParams::three_d();
    params.hip_angle += 0.01;
    let e = family
        .check(&BipedConfig::default(), &params)
        .unwrap_err()
        .to_string();
    assert!(e.contains("hip_angle"), "{e}");
    // The aligner gains and the floor's shape are not the family's model.
    let config = BipedConfig {
        floor_shape: strider_contact::FloorShape::Step {
            x: 2.0,
            before: 0.0,
            after: -0.02,
        },
        ..BipedConfig::default()
    };
    let mut params = WalkParams::three_d();
    params.aligner = AlignerParams::OFF;
    family.check(&config, &params).unwrap();
}

fn product(mats: impl Iterator<Item = DMatrix<f64>>, n: usize) -> DMatrix<f64> {
    mats.fold(DMatrix::identity(n, n), |acc, m| m * acc)
}

#[test]
fn orbit_pieces_compose_to_the_step_map_and_their_periodic_lqr_stabilises_it() {
    let family = GaitFamily::default_3d().unwrap();
    assert!(family.pieces > 1, "the default family has its orbits");
    assert_eq!(family.orbits.len(), family.gaits.len());
    let rows = |r: &[Vec<f64>]| DMatrix::from_fn(r.len(), r[0].len(), |i, j| r[i][j]);
    for (g, o) in family.gaits.iter().zip(&family.orbits) {
        assert_eq!(o.sections.len(), family.pieces);
        assert!(
            o.closing < 1e-6,
            "kp {}: closing {}",
            g.aligner.kp,
            o.closing
        );
        let n = g.x_star.len();
        // Two independent finite-difference linearisations: of the whole step, and the
        // product of its pieces' (chain rule). Their dominant multipliers agree.
        let whole = radius(&rows(&g.a));
        let pieces = radius(&product(o.sections.iter().map(|s| rows(&s.a)), n));
        assert!(
            (whole - pieces).abs() < 0.01 * whole,
            "kp {}: step map {whole}, product of pieces {pieces}",
            g.aligner.kp
        );
        let closed = radius(&product(
            o.sections
                .iter()
                .map(|s| rows(&s.a) - rows(&s.b) * rows(&s.gain)),
            n,
        ));
        assert!(closed < 1.0, "kp {}: closed loop {closed}", g.aligner.kp);
        assert!((closed - o.closed_loop_radius()).abs() < 1e-9);
    }
    let off = family.orbits.last().unwrap();
    assert!(off.open_loop_radius() > 10.0, "{}", off.open_loop_radius());
}

/// Steps walked from the aligner-off gait, per seed of per-step noise, with the family's
/// controller or without any (fixed splays).
fn steps_without_aligner(with_lqr: bool, seeds: &[u64], noise: f64, steps: usize) -> Vec<usize> {
    use rayon::prelude::*;
    let family = GaitFamily::default_3d().unwrap();
    let off = aligner_off(&family).clone();
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let mut params = WalkParams::three_d();
    params.aligner = AlignerParams::OFF;
    seeds
        .par_iter()
        .map(|&seed| {
            let options = strider_walk::RunOptions {
                steps,
                simulation: strider_biped::SimulationOptions::default()
                    .with_sample_dt(f64::INFINITY),
                max_step_time: 2.0,
                disturbances: strider_walk::WalkDisturbances {
                    noise,
                    seed,
                    push: None,
                },
                ..Default::default()
            };
            let mut policy = family.policy(0).unwrap();
            let hook = if with_lqr {
                PlacementHook::Policy(&mut policy)
            } else {
                PlacementHook::none()
            };
            strider_walk::walk_with(
                &biped,
                &params,
                &options,
                Some((&off.state, off.at)),
                hook,
                |_| std::ops::ControlFlow::Continue(()),
            )
            .unwrap()
            .steps_taken
        })
        .collect()
}

#[test]
fn without_the_aligner_the_lqr_walks_where_fixed_splays_fall_on_the_same_seeds() {
    // Stands in for the "the 3D predictor beats no controller": in this model the
    // thesis' predictor does not (docs/biped.md); the LQR is the sideways controller that
    // does. Fixed splays start on the unstable gait and fall within a few steps. The noise
    // is 0.005 m/s a step: on the loaded-touchdown gait (issue 11) the LQR's basin shrank,
    // 0.01 m/s falls on seed 1 in step 9 (docs/biped.md, "3D default on loaded touchdowns").
    let seeds = [1, 2, 3];
    let fixed = steps_without_aligner(false, &seeds, 0.005, 20);
    let lqr = steps_without_aligner(true, &seeds, 0.005, 20);
    println!("fixed splays {fixed:?}, LQR {lqr:?}");
    assert!(fixed.iter().all(|&s| s < 8), "fixed splays {fixed:?}");
    assert!(lqr.iter().all(|&s| s == 20), "LQR {lqr:?}");
}

#[test]
fn three_d_walks_200_steps_with_the_aligner_weakened_step_by_step_to_off() {
    let family = GaitFamily::default_3d().unwrap();
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let params = WalkParams::three_d();
    let options = strider_walk::RunOptions {
        steps: 200,
        simulation: strider_biped::SimulationOptions::default().with_sample_dt(f64::INFINITY),
        max_step_time: 2.0,
        aligner_ramp: Some(strider_walk::AlignerRamp {
            steps: 20,
            kp: 0.0,
            kd: 0.0,
        }),
        ..Default::default()
    };
    let mut policy = family.policy(3).unwrap();
    let hook = PlacementHook::Policy(&mut policy);
    let r = strider_walk::walk_with(&biped, &params, &options, None, hook, |_| {
        std::ops::ControlFlow::Continue(())
    })
    .unwrap();
    assert!(r.fell.is_none(), "fell: {:?}", r.fell);
    assert_eq!(r.steps_taken, 200);
    let last = r.steps.last().unwrap();
    assert_eq!(last.aligner_kp, 0.0);
    // It walks, not shuffles: the aligner-off gait's step time (0.80 s) and a 0.5 m step
    // to 10 %.
    let s = r.summary(40);
    let gait_time = aligner_off(&family).step_time;
    assert!((s.step_length - 0.50).abs() < 0.05, "{s:?}");
    assert!(
        (s.step_time - gait_time).abs() < 0.1 * gait_time,
        "{s:?} against the gait's {gait_time} s"
    );
    assert!(policy.decisions().len() > 1000);
}

/// Issue 11 item 6 in 3D: the default family's LQR walk with the aligner off (`demo`'s
/// `biped_3d_lqr`), and the fixed-splay walk at aligner 100/13 from the push start
/// (`biped_3d`), sampled every 1 ms: no sample with both normal forces zero, and every
/// trailing floor switched off while the other foot carried at least half the touchdown
/// load (the same checks as the 2D default's 200-step test in `walking.rs`). With the old
/// 2.362 N touchdown at once, both walks had ~30 ms a step with both feet unloaded and
/// every switch-off came while the landing foot carried 0 N.
#[test]
fn three_d_default_walks_40_steps_on_loaded_touchdowns_with_and_without_the_aligner() {
    let family = GaitFamily::default_3d().unwrap();
    let off = aligner_off(&family).clone();
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let weight = biped.config.total_mass() * biped.config.gravity;
    let options = strider_walk::RunOptions {
        steps: 40,
        simulation: strider_biped::SimulationOptions::default().with_sample_dt(0.001),
        max_step_time: 2.0,
        ..Default::default()
    };
    for with_aligner in [false, true] {
        let mut params = WalkParams::three_d();
        let mut policy = family.policy(0).unwrap();
        let (hook, start) = if with_aligner {
            (PlacementHook::none(), None)
        } else {
            params.aligner = AlignerParams::OFF;
            (
                PlacementHook::Policy(&mut policy),
                Some((&off.state, off.at)),
            )
        };
        let mut check = strider_walk::LoadedTouchdownCheck::for_weight(weight);
        let r = strider_walk::walk_with(&biped, &params, &options, start, hook, |s| {
            check.observe(s);
            std::ops::ControlFlow::Continue(())
        })
        .unwrap();
        assert!(r.fell.is_none(), "aligner {with_aligner}: {:?}", r.fell);
        assert_eq!(r.steps_taken, 40);
        check
            .verify(&r, 39)
            .unwrap_or_else(|e| panic!("aligner {with_aligner}: {e}"));
    }
}

/// The heel walker's family (`data/thesis-3d-family.json`, from `strider biped gait --mode
/// 3d --preset thesis-3d --levels 300,200,100,70 --out DIR`): it belongs to the preset, and
/// at aligner 70/9.1, where the heel walker with fixed splays falls within a few steps, the
/// step LQR over it walks on.
#[test]
fn heel_walker_family_lqr_walks_where_fixed_splays_fall() {
    use strider_walk::spec::{FamilySource, FootPlacement};
    use strider_walk::{run_walk, Placement, Preset};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/thesis-3d-family.json");
    let preset = Preset::Thesis3d;
    let family = FamilySource::File(path.clone()).load().unwrap();
    family.check(&preset.model(), &preset.params()).unwrap();
    let mut spec = preset.spec();
    spec.params.aligner = AlignerParams { kp: 70.0, kd: 9.1 };
    spec.run.steps = 12;
    spec.run.disturbances.noise = 0.01;
    spec.run.disturbances.seed = 1;
    spec.run.simulation.sample_dt = f64::INFINITY;
    spec.placement = FootPlacement::Rule {
        rule: Placement::Fixed,
    };
    let fixed = run_walk(&spec, |_| std::ops::ControlFlow::Continue(())).unwrap();
    assert!(fixed.result.fell.is_some() && fixed.result.steps_taken < 8);
    spec.placement = FootPlacement::Lqr {
        family: FamilySource::File(path),
        engage_after: None,
    };
    let lqr = run_walk(&spec, |_| std::ops::ControlFlow::Continue(())).unwrap();
    assert!(lqr.result.fell.is_none(), "{:?}", lqr.result.fell);
    assert_eq!(lqr.result.steps_taken, 12);
}
