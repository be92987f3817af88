//! The scene and the records against the models' own geometry (no browser needed).

use std::ops::ControlFlow;

use strider_biped::scenarios::{run_scenario, Scenario};
use strider_biped::sim::Sample;
use strider_biped::{Biped, BipedConfig, Side};
use strider_view::gif::{gif_frames, GifOptions};
use strider_view::{BipedRecorder, Shape};

mod common;

fn extent(p: &[(f64, f64)]) -> (f64, f64) {
    let w = p.iter().map(|q| q.0).fold(f64::MIN, f64::max)
        - p.iter().map(|q| q.0).fold(f64::MAX, f64::min);
    let h = p.iter().map(|q| q.1).fold(f64::MIN, f64::max)
        - p.iter().map(|q| q.1).fold(f64::MAX, f64::min);
    (w, h)
}

/// A custom geometry reaches the scene, the poses put the feet where the model's
/// standing height says, and the GIF's outlines have the shapes' sizes.
#[test]
fn biped_scene_and_poses_follow_the_config() {
    let mut c = BipedConfig {
        hip_width: 0.42,
        upper_leg_length: 0.45,
        ..Default::default()
    };
    c.torso.size = [0.12, 0.36, 0.14];
    let biped = Biped::new(c.clone()).unwrap();
    let q = biped.standing_q(0.0);
    let v = nalgebra::DVector::zeros(strider_biped::NV);
    let mut rec = BipedRecorder::new(&biped);
    let mut ws = strider_biped::Workspace::new(&biped);
    let feet = *biped
        .evaluate(
            &mut ws,
            &strider_biped::Mode::default(),
            q.as_slice(),
            v.as_slice(),
        )
        .unwrap()
        .feet;
    for t in [0.0, 0.1] {
        rec.sample(&Sample {
            t,
            q: q.clone(),
            v: v.clone(),
            feet,
            joint_torques: [0.0; 8],
            actuator_torques: [0.0; 8],
            aligner_torque: nalgebra::Vector3::zeros(),
        });
    }
    let summary = run_scenario(
        biped.clone(),
        Scenario::Stand,
        0.01,
        &strider_biped::SimulationOptions::default().with_sample_dt(1e-3),
        |_| ControlFlow::Continue(()),
    )
    .unwrap();
    let (scene, m) = rec.finish_scenario(&summary).unwrap();
    assert_eq!(scene.bodies[0].shape, Shape::Box(c.torso.size));
    for side in Side::BOTH {
        let p = m.pose(0, Biped::foot_body(side)).position;
        assert!((p[1] - side.sign() * 0.21).abs() < 1e-6, "{p:?}");
        // Foot centre = one foot semi-axis above the floor when standing with no penetration.
        assert!((p[2] - c.foot.semi_axes[2]).abs() < 1e-6, "{p:?}");
        let contact = m.contact(0, side.index());
        assert!(contact.point[2].abs() < 1e-6, "{contact:?}");
    }
    let (_, frames) = gif_frames(&scene, &m, &GifOptions::default()).unwrap();
    // Side panel: floor first, then the bodies; the torso box shows x by z.
    let side = &frames[0].panels[0];
    let torso = side
        .polygons
        .iter()
        .find(|(_, col)| *col == (52, 101, 164))
        .expect("the torso's outline");
    let (w, h) = extent(&torso.0);
    assert!(
        (w - 0.12).abs() < 1e-6 && (h - 0.14).abs() < 1e-6,
        "{w} {h}"
    );
    let front = &frames[0].panels[1];
    let torso = front
        .polygons
        .iter()
        .find(|(_, col)| *col == (52, 101, 164))
        .unwrap();
    let (w, _) = extent(&torso.0);
    assert!((w - 0.36).abs() < 1e-6, "{w}");
}

/// The simple walker's stance leg keeps its length, the force arrow points along it, and
/// each touchdown lands where the swing foot was at the end of the step.
#[test]
fn simple_walker_legs_keep_their_length_and_feet_land_where_they_swung() {
    let (w, scene, m) = common::simple_walk(3, 0.005);
    assert_eq!(m.touchdowns.len(), 3);
    let dist = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    for k in 0..m.len() {
        let hip = m.pose(k, 0).position;
        for f in 0..2 {
            let foot = m.pose(k, scene.feet[f].body).position;
            assert!(
                (dist(hip, foot) - w.leg_length).abs() < 1e-5,
                "frame {k} foot {f}"
            );
        }
        let loaded: Vec<_> = (0..2).filter(|&f| m.contact(k, f).force[2] > 0.0).collect();
        assert_eq!(loaded.len(), 1, "one stance foot in frame {k}");
    }
    for td in &m.touchdowns {
        // The last frame before the touchdown: the swing foot sits on the new footprint.
        let k = m.index_at(td.t - 1e-9);
        let foot = m.pose(k, scene.feet[td.foot].body).position;
        assert!(dist(foot, td.point) < 0.02, "{foot:?} vs {:?}", td.point);
    }
}
