//! Which signal says what drove a fall: the known cases (a 2D-held walk pushed from behind
//! / from the front, the heel walker with fixed splays at 100/13, a 3D walk pushed
//! sideways), each signal in the torso's heading frame at the last touchdown (fwd, lat).
//! `cargo run --release -p strider-research --bin fall_cause`
use nalgebra::Vector3;
use std::ops::ControlFlow;
use strider_biped::{torso_orientation, Biped, BipedConfig};
use strider_walk::{
    walk_with, Placement, PlacementHook, Preset, RunOptions, TorsoPush, WalkDisturbances, WalkMode,
    WalkParams,
};

fn case(name: &str, model: &BipedConfig, params: &WalkParams, run: &RunOptions) {
    let biped = Biped::new(model.clone()).unwrap();
    let mut samples: Vec<(f64, Vector3<f64>, Vector3<f64>, Vector3<f64>)> = Vec::new();
    let r = walk_with(
        &biped,
        params,
        run,
        None,
        PlacementHook::Rule(Placement::Fixed),
        |s| {
            let rot = torso_orientation(s.q.as_slice());
            let v = rot * Vector3::new(s.v[0], s.v[1], s.v[2]);
            let up = rot * Vector3::z();
            samples.push((s.t, Vector3::new(s.q[0], s.q[1], s.q[2]), v, up));
            ControlFlow::Continue(())
        },
    )
    .unwrap();
    let yaw_end = torso_orientation(&r.final_state).euler_angles().2;
    let dev: Vec<String> = (2..r.footfalls.len())
        .map(|k| {
            let (f, l) = strider_walk::FallDrive::stride_deviation(
                &r.footfalls[k],
                &r.footfalls[k - 2],
                yaw_end,
                9.81,
            );
            format!("({f:+.3},{l:+.3})")
        })
        .collect();
    println!("{name}: stride deviations {}", dev.join(" "));
    let Some(f) = &r.fell else {
        println!("{name}: walked {}", r.steps_taken);
        return;
    };
    let td = r.footfalls.last().unwrap();
    let yaw = torso_orientation(&r.final_state).euler_angles().2;
    let (c, s) = (yaw.cos(), yaw.sin());
    let h = |v: Vector3<f64>| (c * v.x + s * v.y, -s * v.x + c * v.y);
    let end = samples.last().unwrap();
    let a = Vector3::from(td.ankle);
    let (vf, vl) = h(end.2);
    let (uf, ul) = h(end.3);
    let (of, ol) = h(end.1 - a);
    let (otf, otl) = h(Vector3::from(td.torso) - a);
    // The torso's velocity change over the last step.
    let (dvf, dvl) = h(end.2 - Vector3::from(td.torso_velocity));
    // Mean velocity over the walk (the gait's own motion).
    let t0 = r.footfalls.first().map_or(0.0, |f| f.t);
    let p0 = samples.iter().find(|x| x.0 >= t0).unwrap();
    let vm = (Vector3::from(td.torso) - p0.1) / (td.t - t0).max(1e-9);
    let (vmf, vml) = h(vm);
    let vys: Vec<String> = r
        .footfalls
        .iter()
        .map(|f| {
            let (a, b) = h(Vector3::from(f.torso_velocity));
            let (oa, ob) = h(Vector3::from(f.torso) - Vector3::from(f.ankle));
            format!(
                "[{:?} t{:.2} v({a:+.2},{b:+.2}) o({oa:+.2},{ob:+.2})]",
                f.stance, f.t
            )
        })
        .collect();
    println!(
        "{name}: {} steps, {} at {:.2}s (last td {:.2}s), dir(now) {:?}\n  v_end ({vf:+.2},{vl:+.2}) v_mean ({vmf:+.2},{vml:+.2}) dv_step ({dvf:+.2},{dvl:+.2}) tilt ({uf:+.2},{ul:+.2}) off_end ({of:+.3},{ol:+.3}) off_td ({otf:+.3},{otl:+.3})\n  tds: {}",
        r.steps_taken, f.reason, f.t, td.t, r.fall_drive, vys.join("\n   ")
    );
}

fn main() {
    let m2 = BipedConfig::default();
    let p2 = WalkParams::two_d();
    for dv in [1.0, -1.0] {
        for ph in [0.6] {
            let run = RunOptions {
                steps: 12,
                disturbances: WalkDisturbances {
                    push: Some(TorsoPush {
                        step: 5,
                        phase: ph,
                        delta_v: [dv, 0.0, 0.0],
                    }),
                    ..Default::default()
                },
                ..Default::default()
            };
            case(&format!("2D push x {dv:+} at {ph}"), &m2, &p2, &run);
        }
    }
    let spec = Preset::Thesis3d.spec();
    for seed in 1..=5 {
        let run = RunOptions {
            steps: 40,
            disturbances: WalkDisturbances {
                noise: 0.01,
                seed,
                push: None,
            },
            ..spec.run
        };
        case(
            &format!("heel fixed 100/13 seed {seed}"),
            &spec.model,
            &spec.params,
            &run,
        );
    }
    let p3 = WalkParams::for_mode(WalkMode::ThreeD);
    for seed in 1..=3 {
        let run = RunOptions {
            steps: 40,
            disturbances: WalkDisturbances {
                noise: 0.02,
                seed,
                push: None,
            },
            ..Default::default()
        };
        case(&format!("3D noise 0.02 seed {seed}"), &m2, &p3, &run);
        case(&format!("2D noise 0.02 seed {seed}"), &m2, &p2, &run);
        let held = WalkParams {
            aligner: strider_biped::AlignerParams::WALK_2D,
            ..spec.params
        };
        let run = RunOptions {
            steps: 40,
            disturbances: WalkDisturbances {
                noise: 0.02,
                seed,
                push: None,
            },
            ..spec.run
        };
        case(
            &format!("heel held noise 0.02 seed {seed}"),
            &spec.model,
            &held,
            &run,
        );
    }
    for dv in [0.8, 1.0, -1.0, -1.2] {
        let run = RunOptions {
            steps: 14,
            disturbances: WalkDisturbances {
                push: Some(TorsoPush::sideways(6, 0.3, dv)),
                ..Default::default()
            },
            ..Default::default()
        };
        case(&format!("3D push y {dv:+}"), &m2, &p3, &run);
    }
}
