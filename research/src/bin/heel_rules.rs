//! Why the sole walker's placement rules fall on the heel walker (issue 11 item 5): each
//! rule's walk on `--preset thesis-3d` (aligner 100/13, seed 1, noise 0.01), one line per
//! touchdown: step time, the new stance leg's splay at touchdown, the torso's sideways
//! velocity, the lateral offset of the new stance contact (the heel) from its ankle and of
//! the torso from that contact, and the fall.
//! `cargo run --release -p strider-research --bin heel_rules` (the trace);
//! `... -- tune symmetry|xcom|capture` the rule's free gains by CMA-ES over seeds (4 seeds
//! x 20 steps at noise 0.01, population 8, 6 generations: 192 walks, as `heel_predictor`);
//! `... -- table` fixed splays and each rule, with the sole walker's gains and with the
//! preset's heel gains ([`Preset::rule`]), at aligner 100/13 and ramped from 100/13 to off
//! over 20 steps: 20 seeds x noise {0, 0.01, 0.02}, 40 steps: steps to fall, fall
//! direction, slips per step.
use std::ops::ControlFlow;

use rayon::prelude::*;
use strider_walk::tune::knob;

use strider_biped::{Biped, Joint};
use strider_walk::{
    walk_with, AlignerRamp, ControllerName, FallDirection, FootPlacement, Placement, PlacementHook,
    Preset, RunOptions, WalkDisturbances,
};

/// One output sample: time, splay per side, contact (world y, position on the foot's long
/// axis) per side, torso y.
type Row = (f64, [f64; 2], [Option<(f64, f64)>; 2], f64);

/// The rule `name` with the knobs `x` (see [`knobs`]).
fn rule(name: &str, x: &[f64]) -> Placement {
    match name {
        "symmetry" => Placement::SymmetryContinuous {
            gain: x[0],
            position_gain: x[1],
            y_line: 0.0,
        },
        "xcom" => Placement::Xcom {
            offset: x[0],
            gain: x[1],
            step_time: x[2],
            max_horizon: x[3],
        },
        "capture" => Placement::CapturePoint { offset: x[0] },
        _ => panic!("rule {name}: accepted symmetry, xcom, capture"),
    }
}

fn knobs(name: &str) -> Vec<strider_search::Knob> {
    match name {
        "symmetry" => vec![
            knob("gain", 0.0, 1.5, 0.5),
            knob("position_gain", -2.0, 2.0, 0.0),
        ],
        "xcom" => vec![
            knob("offset", -0.1, 0.1, 0.0),
            knob("gain", 0.0, 1.5, 0.5),
            knob("step_time", 0.3, 1.2, 0.72),
            knob("max_horizon", 0.0, 0.6, 0.3),
        ],
        "capture" => vec![knob("offset", -0.15, 0.15, 0.0)],
        _ => panic!("rule {name}: accepted symmetry, xcom, capture"),
    }
}

/// One walk: steps taken, fall direction, slips.
fn walk(
    rule: Placement,
    seed: u64,
    noise: f64,
    ramp: bool,
) -> (usize, Option<FallDirection>, usize) {
    let spec = Preset::Thesis3d.spec();
    let biped = Biped::new(spec.model.clone()).unwrap();
    let run = RunOptions {
        steps: 40,
        disturbances: WalkDisturbances::noise(noise, seed),
        aligner_ramp: ramp.then_some(AlignerRamp {
            steps: 20,
            kp: 0.0,
            kd: 0.0,
        }),
        ..spec.run
    };
    match strider_research::walk_rule(&biped, &spec.params, &run, rule) {
        Some(r) => (r.steps_taken, r.fell_direction, r.slips),
        None => (0, None, 0),
    }
}

fn table() {
    let mut rules = vec![("none".to_string(), Placement::Fixed)];
    for name in [
        ControllerName::Symmetry,
        ControllerName::Xcom,
        ControllerName::Capture,
    ] {
        let sole = match name.placement() {
            FootPlacement::Rule { rule } => rule,
            FootPlacement::Lqr { .. } => unreachable!(),
        };
        rules.push((format!("{name:?} (sole gains)").to_lowercase(), sole));
        if let Some(heel) = Preset::Thesis3d.rule(name) {
            rules.push((format!("{name:?} (heel gains)").to_lowercase(), heel));
        }
    }
    println!("| controller | aligner | noise (m/s) | steps to fall, mean (min-max), cap 40 | walked 40 | fall direction | slips per step |");
    println!("|---|---|---|---|---|---|---|");
    for (name, rule) in &rules {
        for ramp in [false, true] {
            for noise in [0.0, 0.01, 0.02] {
                let r: Vec<(usize, Option<FallDirection>, usize)> = (1..=20u64)
                    .into_par_iter()
                    .map(|seed| walk(*rule, seed, noise, ramp))
                    .collect();
                let st: Vec<usize> = r.iter().map(|x| x.0).collect();
                let mean = st.iter().sum::<usize>() as f64 / st.len() as f64;
                let count = |d: FallDirection| r.iter().filter(|x| x.1 == Some(d)).count();
                let dirs: Vec<String> = [
                    ("sideways", FallDirection::Sideways),
                    ("forward", FallDirection::Forward),
                    ("backward", FallDirection::Backward),
                ]
                .iter()
                .filter(|(_, d)| count(*d) > 0)
                .map(|(w, d)| format!("{w} {}", count(*d)))
                .collect();
                let slips = r.iter().map(|x| x.2).sum::<usize>() as f64
                    / r.iter().map(|x| x.0.max(1)).sum::<usize>() as f64;
                println!(
                    "| {name} | {} | {noise} | {mean:.1} ({}-{}) | {} | {} | {slips:.2} |",
                    if ramp {
                        "100/13 -> off in 20 steps"
                    } else {
                        "100/13"
                    },
                    st.iter().min().unwrap(),
                    st.iter().max().unwrap(),
                    r.iter().filter(|x| x.1.is_none()).count(),
                    if dirs.is_empty() {
                        "-".to_string()
                    } else {
                        dirs.join(", ")
                    },
                );
            }
        }
    }
}

fn steps(rule: Placement, seed: u64, steps: usize, noise: f64) -> usize {
    let spec = Preset::Thesis3d.spec();
    let biped = Biped::new(spec.model.clone()).unwrap();
    let run = RunOptions {
        steps,
        simulation: strider_biped::SimulationOptions::default().with_sample_dt(f64::INFINITY),
        disturbances: WalkDisturbances::noise(noise, seed),
        ..spec.run
    };
    strider_research::walk_rule(&biped, &spec.params, &run, rule).map_or(0, |r| r.steps_taken)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("tune") {
        let name = args.get(1).expect("tune RULE").clone();
        let cost = |x: &[f64]| {
            let total: usize = (1..=4u64)
                .into_par_iter()
                .map(|seed| steps(rule(&name, x), 100 + seed, 20, 0.01))
                .sum();
            -(total as f64) / 4.0
        };
        strider_research::search_steps_to_fall(&knobs(&name), 6, cost);
        return;
    }
    if args.first().map(String::as_str) == Some("table") {
        table();
        return;
    }
    let spec = Preset::Thesis3d.spec();
    let biped = Biped::new(spec.model.clone()).unwrap();
    for (name, rule) in [
        ("fixed", Placement::Fixed),
        ("symmetry", Placement::symmetry()),
        ("xcom", Placement::xcom()),
        ("capture", Placement::capture()),
    ] {
        let run = RunOptions {
            steps: 40,
            disturbances: WalkDisturbances::noise(0.01, 1),
            ..spec.run
        };
        let mut rows: Vec<Row> = Vec::new();
        let r = walk_with(
            &biped,
            &spec.params,
            &run,
            None,
            PlacementHook::Rule(rule),
            |s| {
                let splay = |side: strider_biped::Side| s.q[Biped::q_index(Joint::Splay.of(side))];
                let c = |i: usize| s.feet[i].contact.map(|c| (c.point.y, c.point_body.x));
                rows.push((
                    s.t,
                    [
                        splay(strider_biped::Side::Left),
                        splay(strider_biped::Side::Right),
                    ],
                    [c(0), c(1)],
                    s.q[1],
                ));
                ControlFlow::Continue(())
            },
        )
        .unwrap();
        println!(
            "== {name}: {} steps, {:?} {:?}",
            r.steps_taken,
            r.fell.as_ref().map(|f| f.reason.to_string()),
            r.fell_direction
        );
        let mut t0 = 0.0;
        for f in &r.footfalls {
            let i = rows.partition_point(|x| x.0 < f.t).min(rows.len() - 1);
            let (_, splay, contact, _) = rows[i];
            let k = f.stance.index();
            let (cy, cx_body) = contact[k].unwrap_or((f64::NAN, f64::NAN));
            println!(
                "  td {:.3} {:?} step {:.3} splay {:+.3} vy {:+.3} heel-ankle y {:+.3} torso-contact y {:+.3} contact on long axis {:+.3}",
                f.t,
                f.stance,
                f.t - t0,
                splay[k],
                f.torso_velocity[1],
                cy - f.ankle[1],
                f.torso[1] - cy,
                cx_body
            );
            t0 = f.t;
        }
    }
}
