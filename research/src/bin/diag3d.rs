//! Per-step diagnostics of a 3D walk: the centre of mass's sideways state (world and heading
//! frame) at touchdown and mid-stance, torso yaw and roll, footprints relative to the
//! centre of mass, and each placement decision's predicted end-of-step y against the
//! simulated one. Configured like `walk2d` through the environment (see `common3d.rs`).
//! `cargo run --release -p strider-research --bin diag3d -- [steps]`
use std::ops::ControlFlow;
use strider_biped::sim::Probe;
use strider_biped::{Biped, BipedConfig, Workspace, NQ};
use strider_walk::placement::com_state;
use strider_walk::{walk_with, PlacementHook};

use strider_research::common3d;

struct Rec {
    t: f64,
    com: [f64; 3],
    vcom: [f64; 3],
    yaw: f64,
    roll: f64,
    ankles: [[f64; 3]; 2],
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let (params, mut opts, rule) = common3d::from_env(steps);
    opts.simulation.sample_dt = 0.005;
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let mut ws = Workspace::new(&biped);
    let mut recs: Vec<Rec> = Vec::new();
    let r = walk_with(&biped, &params, &opts, None, PlacementHook::Rule(rule), |s| {
        let (q, v) = (s.q.as_slice(), s.v.as_slice());
        let _ = biped.evaluate(&mut ws, &strider_biped::Mode::default(), q, v);
        let probe = Probe { biped: &biped, t: s.t, q: ws.q_normalised(), v, data: &ws.data, feet: &ws.feet };
        let (com, vcom) = com_state(&probe);
        let rot = probe.torso_rotation();
        let yaw = rot[(1, 0)].atan2(rot[(0, 0)]);
        let roll = rot[(2, 1)].atan2(rot[(1, 1)]);
        let a = |side| -> [f64; 3] { probe.ankle(side).into() };
        if let Some(from) = common3d::env("TRACE") {
            if s.t >= from && (s.t / 0.02).fract() < 0.25 {
                let (sn, cs) = yaw.sin_cos();
                println!(
                    "t {:.3} yaw {:+.3} wz {:+.2} roll {:+.3} comy {:+.3} vy_h {:+.3} splL {:+.3} splR {:+.3} hipL {:+.2} hipR {:+.2} FN {:5.1} {:5.1} tors {:+.2} {:+.2} fr {:+.1},{:+.1} {:+.1},{:+.1} tq {:+.1} {:+.1}",
                    s.t, yaw, probe.torso_angular_velocity().z, roll, com[1], -sn * vcom[0] + cs * vcom[1],
                    s.q[8], s.q[12], s.q[7], s.q[11], s.feet[0].force.normal, s.feet[1].force.normal,
                    s.feet[0].force.torsion, s.feet[1].force.torsion,
                    s.feet[0].force.friction.x, s.feet[0].force.friction.y, s.feet[1].force.friction.x, s.feet[1].force.friction.y,
                    s.joint_torques[1], s.joint_torques[5]
                );
            }
        }
        recs.push(Rec { t: s.t, com, vcom, yaw, roll, ankles: [a(strider_biped::Side::Left), a(strider_biped::Side::Right)] });
        let _ = NQ;
        ControlFlow::Continue(())
    })
    .unwrap();
    let at = |t: f64| -> &Rec {
        let i = recs.partition_point(|r| r.t < t).min(recs.len() - 1);
        &recs[i]
    };
    // heading frame: rotate world xy by -yaw
    let h = |v: [f64; 3], yaw: f64| -> (f64, f64) {
        let (s, c) = yaw.sin_cos();
        (c * v[0] + s * v[1], -s * v[0] + c * v[1])
    };
    println!("step stance | TD: yaw roll comy vy(w) vy(h) | MID: t vy(h) yaw | foot-com y(h) at TD | width(h)");
    let mut prev_td: Option<strider_walk::Footfall> = None;
    for (k, td) in r.footfalls.iter().enumerate() {
        let rc = at(td.t);
        let (_, vyh) = h(rc.vcom, rc.yaw);
        let rel = [td.ankle[0] - rc.com[0], td.ankle[1] - rc.com[1], 0.0];
        let (_, fy) = h(rel, rc.yaw);
        let width = prev_td.map_or(f64::NAN, |p| {
            let d = [td.ankle[0] - p.ankle[0], td.ankle[1] - p.ankle[1], 0.0];
            h(d, rc.yaw).1 * td.stance.sign()
        });
        // mid-stance of the step starting here: the next pass transition after td.t
        let mid = r
            .transitions
            .iter()
            .find(|tr| tr.t > td.t + 1e-9 && (tr.to == 2 || tr.to == 4));
        let (mt, mvy, myaw) = mid.map_or((f64::NAN, f64::NAN, f64::NAN), |tr| {
            let m = at(tr.t);
            (tr.t, h(m.vcom, m.yaw).1, m.yaw)
        });
        println!(
            "{:3} {:?} | {:+.3} {:+.3} {:+.3} {:+.3} {:+.3} | {:.2} {:+.3} {:+.3} | {:+.3} | {:+.3}",
            k + 1, td.stance, rc.yaw, rc.roll, rc.com[1], rc.vcom[1], vyh, mt, mvy, myaw, fy, width
        );
        prev_td = Some(*td);
    }
    for p in &r.placements {
        // the end of this step: the next touchdown after p.0
        let end = r.footfalls.iter().find(|td| td.t > p.t);
        let actual = end.map_or(f64::NAN, |td| at(td.t).com[1]);
        let foot = end.map_or(f64::NAN, |td| td.ankle[1]);
        println!(
            "place t {:.3} {:?} splay {:+.3} y_end pred {:+.3} sim {:+.3} | foot y {:+.3}",
            p.t, p.swing, p.splay, p.predicted_y, actual, foot
        );
    }
    let last = recs.last().unwrap();
    println!(
        "fell: {:?} steps {} final yaw {:+.3}",
        r.fell.map(|f| (f.reason, f.t)),
        r.steps_taken,
        last.yaw
    );
    let _ = last.ankles;
}
