//! The embedded 3D gait family (`strider-walk/data/family3d.json`) against the current step
//! map and the design's defaults: these fail when the model or the 3D controller's defaults
//! change without the file being regenerated (`strider biped gait --mode 3d --out DIR`,
//! then copy `DIR/family.json`).

use strider_biped::{AlignerParams, Biped, BipedConfig};
use strider_gait::design::{default_levels, FamilySpec};
use strider_gait::GaitOptions;
use strider_walk::lqr::{GaitFamily, LqrGait};
use strider_walk::{SectionEvent, WalkParams};

fn aligner_off(family: &GaitFamily) -> &LqrGait {
    family
        .gait_at(AlignerParams::OFF)
        .expect("the default family ends at the aligner off")
}

#[test]
fn embedded_family_was_computed_with_the_default_family_spec() {
    let family = GaitFamily::default_3d().unwrap();
    let spec = FamilySpec::default();
    family.check(&spec.model, &spec.params).unwrap();
    assert_eq!(family.levels, default_levels());
    assert_eq!(family.levels, spec.levels);
    assert_eq!(family.at, spec.at);
    assert_eq!(family.rtol, spec.rtol);
    assert_eq!(family.eps, spec.eps);
    assert_eq!(family.tol, spec.tol);
    assert_eq!(family.pieces, spec.pieces);
    assert_eq!(family.weights, spec.weights);
    assert_eq!(family.orbit_splay_range, spec.orbit_splay_range);
    assert_eq!(family.orbits[0].weights, spec.orbit_weights);
}

#[test]
fn embedded_aligner_off_gait_is_still_a_fixed_point_of_the_step_map() {
    let family = GaitFamily::default_3d().unwrap();
    let off = aligner_off(&family);
    assert_eq!(off.at, SectionEvent::Touchdown);
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let mut params = WalkParams::three_d();
    params.aligner = off.aligner;
    let opts = GaitOptions {
        simulation: family.simulation(),
        ..GaitOptions::default()
    };
    let (next, t) = opts
        .step_map(&biped, &params)
        .step(&off.state, SectionEvent::Touchdown)
        .unwrap();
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

/// The heel walker's family (`strider-walk/data/thesis-3d-family.json`) continued one small
/// step below its last level by `continue_gait`: the secant guess through the 100 and 70
/// gaits is closer to the new fixed point than the 70 gait itself, the result is a fixed
/// point to Newton's tolerance, and the step time grows as kp falls (the stall that ends
/// this family near kp 57, docs/biped.md §2.6).
#[test]
fn heel_family_continues_one_step_below_70_from_a_secant_guess() {
    use strider_gait::design::{continue_gait, family_gait_options, level, ContinuationPoint};
    let family = GaitFamily::from_json(include_str!(
        "../../strider-walk/data/thesis-3d-family.json"
    ))
    .unwrap();
    let biped = Biped::new(family.biped.clone()).unwrap();
    let opts = family_gait_options(&family);
    let n = family.gaits.len();
    let (g100, g70) = (&family.gaits[n - 2], &family.gaits[n - 1]);
    assert_eq!(g70.aligner, level(70.0));
    let mut path: Vec<ContinuationPoint> = [g100, g70]
        .iter()
        .map(|g| ContinuationPoint {
            level: g.aligner,
            state: g.state.clone(),
        })
        .collect();
    let mut substeps = 0;
    let g = continue_gait(
        &biped,
        &family.params,
        &mut path,
        level(68.0),
        &opts,
        2,
        &mut |_, _| substeps += 1,
    )
    .unwrap();
    assert!(g.residual <= family.tol, "residual {:.2e}", g.residual);
    assert_eq!(path.len(), 3 + substeps);
    let section = g70.section;
    let x = section.coords(&g.state.y);
    let (xa, xb) = (section.coords(&g100.state.y), section.coords(&g70.state.y));
    let secant = &xb + (&xb - &xa) * ((68.0 - 70.0) / (70.0 - 100.0));
    assert!(
        (&secant - &x).amax() < (&xb - &x).amax(),
        "secant {:.3e} vs last gait {:.3e}",
        (&secant - &x).amax(),
        (&xb - &x).amax()
    );
    assert!(
        g.step_time > g70.step_time + 0.03,
        "step time {} at 68 vs {} at 70",
        g.step_time,
        g70.step_time
    );
}
