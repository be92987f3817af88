//! What the integration tests share: an open-loop simple-walker walk, recorded.

use strider_simple::{find_cycle, CycleOptions, SimpleWalker, SpeedSpec};
use strider_view::{Motion, Scene, SimpleRecorder};

/// `steps` open-loop steps of the default walker from its limit cycle at `u = (-0.3, 0.05)`,
/// hip rate 1.2 rad/s, sampled every `dt` seconds, as the viewer's scene and record.
pub fn simple_walk(steps: usize, dt: f64) -> (SimpleWalker, Scene, Motion) {
    let w = SimpleWalker::default();
    let c = find_cycle(
        &w,
        [-0.3, 0.05],
        SpeedSpec::HipRate(1.2),
        &CycleOptions::default(),
    )
    .unwrap();
    let mut rec = SimpleRecorder::new(&w);
    let mut samples = Vec::new();
    let mut records = Vec::new();
    let mut obs = |t: f64, hip: [f64; 3], x: &[f64; 4]| samples.push((t, hip, *x));
    strider_simple::walk(
        &w,
        &c.x_star,
        steps,
        &Default::default(),
        |_, _| c.u_star,
        |r| records.push(*r),
        Some((dt, &mut obs)),
    );
    samples.iter().for_each(|(t, h, x)| rec.sample(*t, *h, x));
    records.iter().for_each(|r| rec.walk_step(r));
    let (scene, motion) = rec.finish(None, "open loop").unwrap();
    (w, scene, motion)
}
