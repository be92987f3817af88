//! Quick look at a walk, one line a step:
//! `cargo run --release -p strider-research --bin walk2d -- [steps] [2d|3d]`.
//! Environment overrides (for exploration): HIP HKP HKD AKP AKD SWA STA MST TDF, SPK VREF
//! SPMAX (speed control), PLACE=fixed|predictor|symmetry|capture with GAIN/OFF, ALKP ALKD
//! (aligner), SPLAY, V0, ANGLE, FLOOROFF=0|1, NOISE, SEED; PRESET=thesis-2d|thesis-3d|..
//! (model, parameters and push start from the preset), SPEED=none, SPLAYOFF (model
//! splay_offset), SAR (stance ankle setpoint rate), TDW (touchdown dwell), ANKZ (ankle
//! zero), FLK FLL (floor stiffness k and damping lambda), KLKP KLKD (knee
//! lock gains), SDT (output sample interval, s).
//! POWER=1: after the steps, where the energy went (per joint, floor, aligner; the
//! balance), averaged over steps 6.. (`strider_walk::energy`).
use std::cell::RefCell;
use std::ops::ControlFlow;
use strider_biped::{Biped, BipedConfig};
use strider_walk::energy::{EnergyLedger, StepEnergy};
use strider_walk::{walk_with_progress, Placement, PlacementHook, SpeedControl, WalkParams};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let preset = std::env::var("PRESET")
        .ok()
        .map(|n| strider_walk::Preset::from_name(&n).unwrap());
    let mut params = match (preset, args.get(2).map(String::as_str)) {
        (Some(p), _) => p.params(),
        (None, Some("3d")) => WalkParams::three_d(),
        _ => WalkParams::two_d(),
    };
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    let set = |v: &mut f64, k: &str| {
        if let Some(x) = env(k) {
            *v = x;
        }
    };
    set(&mut params.hip_angle, "HIP");
    set(&mut params.hip.kp, "HKP");
    set(&mut params.hip.kd, "HKD");
    set(&mut params.ankle.kp, "AKP");
    set(&mut params.ankle.kd, "AKD");
    set(&mut params.swing_ankle, "SWA");
    set(&mut params.stance_ankle, "STA");
    set(&mut params.min_swing_time, "MST");
    set(&mut params.touchdown_force, "TDF");
    set(&mut params.touchdown_dwell, "TDW");
    set(&mut params.stance_ankle_rate, "SAR");
    set(&mut params.ankle_zero, "ANKZ");
    set(&mut params.aligner.kp, "ALKP");
    set(&mut params.aligner.kd, "ALKD");
    set(&mut params.splay, "SPLAY");
    set(&mut params.splay_gains.kp, "SKP");
    set(&mut params.splay_gains.kd, "SKD");
    if let Some(k) = env("SPK") {
        params.speed = Some(SpeedControl {
            k,
            v_ref: env("VREF").unwrap_or(0.66),
            max_angle: env("SPMAX").unwrap_or(0.4),
            profile: None,
        });
    }
    if std::env::var("SPEED").as_deref() == Ok("none") {
        params.speed = None;
    }
    if let Some(kp) = env("ROLLKP") {
        params.roll = Some(strider_biped::Gains {
            kp,
            kd: env("ROLLKD").unwrap_or(30.0),
        });
    }
    if let Some(off) = env("FLOOROFF") {
        params.swing_floor_off = off == 1.0;
    }
    let placement = match std::env::var("PLACE").as_deref() {
        Ok("predictor") => Placement::Predictor { y_desired: 0.0 },
        Ok("symmetry") => Placement::Symmetry {
            y_line: 0.0,
            gain: env("GAIN").unwrap_or(0.0),
        },
        Ok("linear") => Placement::SymmetryLinear {
            gain: env("GAIN").unwrap_or(0.5),
            position_gain: env("PGAIN").unwrap_or(0.0),
            y_line: 0.0,
        },
        Ok("continuous") => Placement::SymmetryContinuous {
            gain: env("GAIN").unwrap_or(0.5),
            position_gain: env("PGAIN").unwrap_or(0.0),
            y_line: 0.0,
        },
        Ok("capture") => Placement::CapturePoint {
            offset: env("OFF").unwrap_or(0.05),
        },
        _ => Placement::Fixed,
    };
    let mut opts = strider_research::common3d::run_options_from_env(steps);
    if let Some(dt) = env("SDT") {
        opts.simulation = opts.simulation.with_sample_dt(dt);
    }
    // A preset brings its own push start unless V0 / ANGLE override it.
    if let Some(p) = preset {
        let run = p.run();
        if env("V0").is_none() {
            opts.v0 = run.v0;
        }
        if env("ANGLE").is_none() {
            opts.start_angle = run.start_angle;
        }
    }
    let mut model = preset.map_or_else(BipedConfig::default, |p| p.model());
    if let Some(x) = env("SPLAYOFF") {
        model.splay_offset = x;
    }
    set(&mut model.floor.k, "FLK");
    set(&mut model.floor.lambda, "FLL");
    set(&mut model.joints.knee_lock.kp, "KLKP");
    set(&mut model.joints.knee_lock.kd, "KLKD");
    let biped = Biped::new(model).unwrap();
    let t0 = std::time::Instant::now();
    let hook = PlacementHook::Rule(placement);
    // TRACE=1: one line every 10 ms (torso, joints, normal forces) on stderr.
    let trace = std::env::var("TRACE").is_ok();
    let mut next = 0.0;
    let power = std::env::var("POWER").is_ok();
    let ledger = RefCell::new(EnergyLedger::for_walk(&biped, &params));
    let ledgers = RefCell::new(Vec::<StepEnergy>::new());
    let on_step = |_: &strider_walk::StepMetrics| {
        if power {
            ledgers.borrow_mut().push(ledger.borrow_mut().close_step());
        }
    };
    let r = walk_with_progress(&biped, &params, &opts, None, hook, |s| {
        if power {
            ledger.borrow_mut().add(s);
        }
        if trace && s.t >= next {
            next = s.t + std::env::var("TRACE").ok().and_then(|v| v.parse().ok()).unwrap_or(0.01);
            let q = s.q.as_slice();
            // Torso pitch about y (quaternion x, y, z, w at q[3..7]); > 0 = leaning forward.
            let pitch = (2.0 * (q[6] * q[4] - q[5] * q[3])).clamp(-1.0, 1.0).asin();
            // Contact point along the foot's long axis (foot frame, + = toward the toes).
            let cx = |i: usize| s.feet[i].contact.map_or(f64::NAN, |c| c.point_body.x);
            eprintln!(
                "t {:.3} x {:+.3} z {:.3} vx {:+.3} pitch {:+.3} hips {:+.3} {:+.3} knees {:.3} {:.3} ankles {:+.3} {:+.3} cx {:+.3} {:+.3} N {:6.1} {:6.1} floors {} {}",
                s.t, q[0], q[2], s.v[0], pitch, q[7], q[11], q[9], q[13], q[10], q[14],
                cx(0), cx(1),
                s.feet[0].force.normal, s.feet[1].force.normal,
                s.feet[0].floor_on as u8, s.feet[1].floor_on as u8
            );
        }
        ControlFlow::Continue(())
    }, on_step)
    .unwrap();
    let wall = t0.elapsed().as_secs_f64();
    for s in &r.steps {
        println!(
            "step {:3} al {:6.1} T {:.3} L {:.3} v {:.3} clr {:+.4} P {:.2} peak {:.1} SR {:.3} pen {:.4} drop {:.4} y {:+.3} vy {:+.3} Ppos {:.2} unloaded {:.4} slips {}",
            s.step, s.aligner_kp, s.step_time, s.step_length, s.speed, s.clearance, s.mean_power, s.peak_power,
            s.specific_resistance, s.penetration, s.hip_drop, s.torso_y, s.torso_vy, s.positive_power,
            s.unloaded_time, s.slips
        );
    }
    for p in &r.placements {
        println!(
            "place t {:.3} {:?} splay {:+.3} y_end {:+.3}",
            p.t, p.swing, p.splay, p.predicted_y
        );
    }
    println!("fell: {:?}", r.fell);
    if power {
        let all = ledgers.into_inner();
        let skip = 5.min(all.len().saturating_sub(1));
        strider_research::energy_report::print(&all[skip..], &r.steps[skip..], &biped);
    }
    println!(
        "simulated {:.2} s in {:.3} s wall ({:.1}x), {:?}",
        r.duration,
        wall,
        r.duration / wall,
        r.stats
    );
}
