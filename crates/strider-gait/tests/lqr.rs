//! The embedded 3D gait family (`data/family3d.json`) against the current model: these
//! fail when the model or the 3D controller's defaults change without the file being
//! regenerated (`strider biped gait --mode 3d --out DIR`, then copy `DIR/family.json`).

use nalgebra::DMatrix;
use strider_biped::{AlignerParams, Biped, BipedConfig};
use strider_gait::gait::{step_map, SectionEvent};
use strider_gait::step_lqr::{default_levels, GaitFamily, LqrGait};
use strider_gait::WalkParams;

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
    assert_eq!(family.levels, default_levels());
    assert_eq!(family.at, SectionEvent::Touchdown);
    assert_eq!(family.rtol, GaitFamily::DEFAULT_RTOL);
    assert_eq!(family.gaits.len(), family.levels.len());
}

#[test]
fn embedded_aligner_off_gait_is_still_a_fixed_point_of_the_step_map() {
    let family = GaitFamily::default_3d().unwrap();
    let off = aligner_off(&family);
    assert_eq!(off.at, SectionEvent::Touchdown);
    let mut config = BipedConfig::default();
    config.integrator.rtol = family.rtol;
    config.integrator.atol = family.atol;
    let biped = Biped::new(config).unwrap();
    let mut params = WalkParams::three_d();
    params.aligner = off.aligner;
    let (next, t) = step_map(&biped, &params, &off.state, 3.0).unwrap();
    let x0 = off.section.coords(&off.state.y);
    let x1 = off.section.coords(&next.y);
    let d = (&x1 - &x0).amax();
    println!("|P(x*) - x*| = {d:.3e}, step time {t:.6} s");
    assert!(
        d < 1e-5,
        "the aligner-off gait no longer returns to itself: |P(x*) - x*| = {d:.3e}; \
         regenerate data/family3d.json"
    );
    assert!(
        (t - off.step_time).abs() < 1e-4,
        "step time {t} vs {}",
        off.step_time
    );
    assert_eq!(next.splay, off.state.splay);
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
    // The aligner gains, the integrator and the floor's shape are not the family's model.
    let mut config = BipedConfig::default();
    config.integrator.rtol = 1e-5;
    config.aligner = AlignerParams::WALK_2D;
    let mut params = WalkParams::three_d();
    params.aligner = AlignerParams::OFF;
    family.check(&config, &params).unwrap();
}
