//! Continues a gait family's last gaits in the aligner's gains with step-size control
//! (`strider_gait::continue_gait`) and prints every converged gait along the way: the
//! level, Newton's iterations and residual, the step time, the torso's sideways speed at
//! the section and the largest multipliers (a fold shows as one through +1). Saves the
//! path (levels, step times, multipliers, states) to `OUT` (JSON) when set.
//!
//! `FAMILY=crates/strider-walk/data/thesis-3d-family.json [HALVINGS=5] [OUT=path.json]
//! cargo run --release -p strider-research --bin heel_continuation -- 64,58,50,...,0`
//! (each level `kp`, `kd = 0.13 kp`; the family's own model, parameters and tolerances).
//!
//! `HOMOTOPY=crates/strider-walk/data/family3d.json ... heel_continuation -- 0.25,...,2`:
//! instead, the path in `lambda` from the sole family's aligner-off gait to the heel
//! family's model at kp 0 (`homotopy_at`). `START=saved.json SPLAY=-0.25 START_KP=70
//! SPLAY_AT=70 SWING_ANKLE=1`: the swing ankle path from a saved gait of another splay.
use std::time::Instant;

use strider_biped::Biped;
use strider_gait::design::{continue_gait, family_gait_options, level, ContinuationPoint};
use strider_gait::{GaitOptions, PeriodicGait};
use strider_walk::lqr::GaitFamily;

fn line(kp: f64, kd: f64, g: &PeriodicGait, tag: &str, secs: f64) -> serde_json::Value {
    let m: Vec<String> = g
        .multipliers
        .iter()
        .take(3)
        .map(|[re, im]| format!("{re:+.3}{im:+.3}i"))
        .collect();
    // [q; v]: v starts at 15 (torso linear velocity first).
    let (vx, vy) = (g.state.y[15], g.state.y[16]);
    println!(
        "{tag:>8} kp {kp:7.3} kd {kd:6.3}  it {} res {:.1e}  T {:.4} s  vx {vx:+.3} vy {vy:+.3}  m {}  ({secs:.0} s)",
        g.iterations,
        g.residual,
        g.step_time,
        m.join(" ")
    );
    serde_json::json!({"kp": kp, "kd": kd, "step_time": g.step_time, "residual": g.residual,
        "iterations": g.iterations, "multipliers": g.multipliers, "state": g.state})
}

/// The homotopy from the sole family's aligner-off gait (`from`, its kp-0 gait) to the heel
/// family's model and parameters with the aligner off, at `lam` in [0, 2]:
/// - [0, 1], the sole family's parameters with its speed controller faded out: gain
///   `k (1 - lam)`, and `ankle_zero = lam * stance_ankle` (the stance ankle and swing ankle
///   setpoints shifted back by it, so their joint setpoints stay), so that at 1 the early
///   stance target `k (v - v_ref) + ankle_zero` equals the late stance setpoint;
/// - at 1 the speed controller is switched off (`speed: None`, the same stance setpoint);
/// - [1, 2], every number that differs moves linearly from the sole to the heel values:
///   stance and swing ankle setpoints, ankle gains, nominal splay, the splay joints' offset,
///   touchdown force, dwell and the minimum swing time.
fn homotopy_at(
    sole: &GaitFamily,
    heel: &GaitFamily,
    lam: f64,
) -> (strider_biped::BipedConfig, strider_walk::WalkParams) {
    let lerp = |a: f64, b: f64, u: f64| a + u * (b - a);
    let (a, b) = (&sole.params, &heel.params);
    let mut p = *a;
    p.aligner = level(0.0);
    let mut cfg = heel.biped.clone();
    cfg.splay_offset = sole.biped.splay_offset;
    if lam < 1.0 {
        let speed = a.speed.expect("the sole family walks under speed control");
        p.speed = Some(strider_walk::SpeedControl {
            k: speed.k * (1.0 - lam),
            ..speed
        });
        p.ankle_zero = lam * a.stance_ankle;
        p.stance_ankle = a.stance_ankle - p.ankle_zero;
        p.swing_ankle = a.swing_ankle - p.ankle_zero;
        return (cfg, p);
    }
    let u = (lam - 1.0).min(1.0);
    p.speed = None;
    p.ankle_zero = 0.0;
    p.stance_ankle_rate = 0.0;
    // `HOMOTOPY_GROUPS=ankle,splay,touchdown` (default all; `ankle` = `stance,swing,gains`): which numbers move in [1, 2];
    // the others keep the sole family's values (which one stops the path).
    let groups =
        std::env::var("HOMOTOPY_GROUPS").unwrap_or_else(|_| "ankle,splay,touchdown".into());
    if groups.contains("stance") || groups.contains("ankle") {
        p.stance_ankle = lerp(a.stance_ankle, b.stance_ankle, u);
    }
    if groups.contains("swing") || groups.contains("ankle") {
        p.swing_ankle = lerp(a.swing_ankle, b.swing_ankle, u);
    }
    if groups.contains("gains") || groups.contains("ankle") {
        p.ankle.kp = lerp(a.ankle.kp, b.ankle.kp, u);
        p.ankle.kd = lerp(a.ankle.kd, b.ankle.kd, u);
    }
    if groups.contains("splay") {
        p.splay = lerp(a.splay, b.splay, u);
        cfg.splay_offset = lerp(sole.biped.splay_offset, heel.biped.splay_offset, u);
    }
    if groups.contains("touchdown") {
        p.touchdown_force = lerp(a.touchdown_force, b.touchdown_force, u);
        p.touchdown_dwell = lerp(a.touchdown_dwell, b.touchdown_dwell, u);
        p.min_swing_time = lerp(a.min_swing_time, b.min_swing_time, u);
    }
    (cfg, p)
}

/// `HOMOTOPY=crates/strider-walk/data/family3d.json` (with `FAMILY` the heel family): the
/// path [`homotopy_at`] from the sole family's kp-0 gait through the `targets` (values of
/// lam, increasing), secant guesses in the free-heading section's coordinates, the step
/// halved up to `halvings` times when Newton does not reach the heel family's tolerance.
fn homotopy(from: &str, heel: &GaitFamily, targets: &[f64], halvings: usize) {
    let sole = GaitFamily::from_json(&std::fs::read_to_string(from).expect("sole family file"))
        .expect("sole family JSON");
    let g0 = sole.gaits.last().expect("a gait");
    assert!(
        g0.aligner.kp == 0.0 && g0.aligner.kd == 0.0,
        "the sole family ends at kp 0"
    );
    let opts = GaitOptions {
        section: strider_gait::design::section_for(level(0.0)),
        ..family_gait_options(heel)
    };
    let sec = opts.section;
    let t0 = Instant::now();
    let mut out = Vec::new();
    let mut path: Vec<(f64, strider_walk::GaitState)> = vec![(0.0, g0.state.clone())];
    if let Ok(file) = std::env::var("HOMOTOPY_START") {
        // Start from the saved gait of lambda `HOMOTOPY_START_AT` (default 1) of an
        // earlier run's `OUT`.
        let at: f64 = std::env::var("HOMOTOPY_START_AT")
            .map(|s| s.parse().expect("HOMOTOPY_START_AT = a lambda"))
            .unwrap_or(1.0);
        let saved: Vec<serde_json::Value> =
            serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
        let e = saved
            .iter()
            .find(|p| p["lambda"].as_f64() == Some(at))
            .expect("a saved gait of that lambda");
        path = vec![(at, serde_json::from_value(e["state"].clone()).unwrap())];
    }
    for &target in targets {
        let mut dt = target - path.last().unwrap().0;
        let min_dt = dt * 0.5f64.powi(halvings as i32);
        while path.last().unwrap().0 < target - 1e-12 {
            let here = path.last().unwrap().0;
            // Never step across the speed controller's switch at 1.
            let mut lam = (here + dt).min(target);
            if here < 1.0 && lam > 1.0 {
                lam = 1.0;
            }
            let (cfg, p) = homotopy_at(&sole, heel, lam);
            let biped = Biped::new(cfg).unwrap();
            let mut guess = path.last().unwrap().1.clone();
            if path.len() > 1 {
                let (a, b) = (&path[path.len() - 2], &path[path.len() - 1]);
                let f = ((lam - b.0) / (b.0 - a.0)).clamp(-2.0, 2.0);
                let (xa, xb) = (sec.coords(&a.1.y), sec.coords(&b.1.y));
                guess.y = sec.state(&(&xb + (&xb - &xa) * f));
            }
            guess.splay = [p.splay, p.splay];
            let r = strider_gait::find_gait(&biped, &p, &guess, &opts);
            let secs = t0.elapsed().as_secs_f64();
            match r {
                Ok(g) if g.residual <= opts.tol => {
                    let (vx, vy) = (g.state.y[15], g.state.y[16]);
                    let m = g.multipliers.first().map_or(0.0, |[re, im]| re.hypot(*im));
                    println!(
                        "lambda {lam:.4}  it {} res {:.1e}  T {:.4} s  vx {vx:+.3} vy {vy:+.3}  |m|max {m:.3}  stance {:+.3} swing {:+.3} splay {:+.3} F {:.2}  ({secs:.0} s)",
                        g.iterations, g.residual, g.step_time, p.stance_ankle_joint(),
                        p.swing_ankle_joint(), p.splay, p.touchdown_force
                    );
                    out.push(serde_json::json!({"lambda": lam, "step_time": g.step_time,
                        "residual": g.residual, "iterations": g.iterations,
                        "multipliers": g.multipliers, "state": g.state, "params": p,
                        "splay_offset": biped.config.splay_offset}));
                    path.push((lam, g.state));
                    dt = 2.0 * (lam - here);
                }
                other => {
                    let why = match other {
                        Ok(g) => format!("Newton res {:.1e} after {} it", g.residual, g.iterations),
                        Err(e) => e.to_string(),
                    };
                    println!("lambda {lam:.4}: {why} ({secs:.0} s)");
                    if (lam - here) * 0.5 < min_dt * (1.0 - 1e-12) {
                        println!("stopped at lambda {here:.4}");
                        write_out(&out);
                        return;
                    }
                    // Half the step taken (it may have been cut at a target or at 1).
                    dt = 0.5 * (lam - here);
                }
            }
            write_out(&out);
        }
    }
}

fn write_out(out: &[serde_json::Value]) {
    if let Ok(f) = std::env::var("OUT") {
        std::fs::write(&f, serde_json::to_string(out).unwrap()).unwrap();
    }
}

fn main() {
    let path = std::env::var("FAMILY")
        .unwrap_or_else(|_| "crates/strider-walk/data/thesis-3d-family.json".into());
    let family = GaitFamily::from_json(&std::fs::read_to_string(&path).expect("family file"))
        .expect("family JSON");
    let halvings: usize = std::env::var("HALVINGS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let targets: Vec<f64> = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "64,58,50,40,30,20,10,0".into())
        .split(',')
        .map(|s| s.trim().parse().expect("a kp"))
        .collect();
    let biped = Biped::new(family.biped.clone()).unwrap();
    let opts = family_gait_options(&family);
    let n = family.gaits.len();
    let mut params = family.params;
    let mut pts: Vec<ContinuationPoint> = family.gaits[n.saturating_sub(2)..]
        .iter()
        .map(|g| ContinuationPoint {
            level: g.aligner,
            state: g.state.clone(),
        })
        .collect();
    if let (Ok(file), Ok(splay)) = (std::env::var("START"), std::env::var("SPLAY")) {
        // Start from the gait of nominal splay `SPLAY` of a `SPLAY_AT` run's `OUT` (its
        // `kd` column holds the splay): the continuation in kp at that splay.
        let splay: f64 = splay.parse().expect("SPLAY = rad");
        let saved: Vec<serde_json::Value> =
            serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
        // `START_KP`: the saved gait of that kp instead (an earlier run of this mode).
        let e = match std::env::var("START_KP") {
            Ok(kp) => saved
                .iter()
                .find(|p| p["kp"].as_f64() == kp.parse().ok())
                .expect("a saved gait of that kp"),
            Err(_) => saved
                .iter()
                .find(|p| p["kd"].as_f64() == Some(splay))
                .expect("a saved gait of that splay"),
        };
        params.splay = splay;
        pts = vec![ContinuationPoint {
            level: level(e["kp"].as_f64().unwrap()),
            // (kd = 0.13 kp: every saved level is one of `level`'s.)
            state: serde_json::from_value(e["state"].clone()).unwrap(),
        }];
    }
    let mut out = Vec::new();
    let t0 = Instant::now();
    if let Ok(file) = std::env::var("TRACE") {
        // One step of the saved gait of stiffness `targets[0]` (from `OUT` of an earlier
        // run), fixed splays, sampled every 0.05 s: where the step's time goes.
        let pts: Vec<serde_json::Value> =
            serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
        let e = pts
            .iter()
            .find(|p| p["kp"].as_f64() == Some(targets[0]))
            .expect("a saved gait of that kp");
        let state: strider_walk::GaitState = serde_json::from_value(e["state"].clone()).unwrap();
        let mut p = family.params;
        p.aligner = level(targets[0]);
        let run = strider_walk::RunOptions {
            steps: 1,
            max_step_time: 5.0,
            simulation: family.simulation().with_sample_dt(0.05),
            ..strider_walk::RunOptions::default()
        };
        let r = strider_walk::walk_with(
            &biped,
            &p,
            &run,
            Some((&state, strider_walk::SectionEvent::Touchdown)),
            strider_walk::PlacementHook::Rule(strider_walk::Placement::Fixed),
            |s| {
                let f = &s.feet[1];
                println!(
                    "t {:.2}  torso x {:+.3} y {:+.3} z {:.3}  vx {:+.3} vy {:+.3}  right foot {:?}",
                    s.t, s.q[0], s.q[1], s.q[2], s.v[0], s.v[1], f
                );
                std::ops::ControlFlow::Continue(())
            },
        );
        println!("{:?}", r.map(|r| r.steps.len()));
        return;
    }
    if let Ok(from) = std::env::var("HOMOTOPY") {
        homotopy(&from, &family, &targets, halvings);
        return;
    }
    if let Ok(kp) = std::env::var("SPLAY_AT") {
        // Continuation in the nominal splay (the map's inputs, both legs) at the family's
        // gait of stiffness `SPLAY_AT`; the arguments are the splays (rad), in order.
        // `SWING_ANKLE=1`: in the swing ankle's setpoint instead (the splay stays).
        let swing = std::env::var("SWING_ANKLE").is_ok();
        let kp: f64 = kp.parse().expect("SPLAY_AT = a kp of the family");
        let g0 = family
            .gaits
            .iter()
            .find(|g| g.aligner.kp == kp)
            .expect("a gait of that kp");
        // With `START`/`SPLAY` (above): from that saved gait and its splay instead of the
        // family's (it must be of stiffness `SPLAY_AT`), e.g. the swing ankle at splay -0.25.
        let from_saved = std::env::var("START").is_ok() && std::env::var("SPLAY").is_ok();
        let mut p = params;
        p.aligner = g0.aligner;
        // `START_SWING`: the swing ankle the saved gait was found at (a swing run's `OUT`).
        if let Ok(a) = std::env::var("START_SWING") {
            p.swing_ankle = a.parse().expect("START_SWING = rad");
        }
        let o = GaitOptions {
            section: g0.section,
            ..opts
        };
        let state0 = if from_saved {
            pts[0].state.clone()
        } else {
            g0.state.clone()
        };
        let first = if swing {
            p.swing_ankle
        } else {
            state0.splay[0]
        };
        let mut path: Vec<(f64, strider_walk::GaitState)> = vec![(first, state0)];
        for s in targets {
            let mut guess = path.last().unwrap().1.clone();
            if path.len() > 1 {
                let (a, b) = (&path[path.len() - 2], &path[path.len() - 1]);
                let f = (s - b.0) / (b.0 - a.0);
                let (xa, xb) = (o.section.coords(&a.1.y), o.section.coords(&b.1.y));
                guess.y = o.section.state(&(&xb + (&xb - &xa) * f));
            }
            if swing {
                p.swing_ankle = s;
            } else {
                guess.splay = [s, s];
                p.splay = s;
            }
            match strider_gait::find_gait(&biped, &p, &guess, &o) {
                Ok(g) if g.residual > o.tol => {
                    line(kp, s, &g, "no conv.", t0.elapsed().as_secs_f64());
                    break;
                }
                Ok(g) => {
                    out.push(line(kp, s, &g, "splay", t0.elapsed().as_secs_f64()));
                    path.push((s, g.state));
                }
                Err(e) => {
                    println!("splay {s}: {e} ({:.0} s)", t0.elapsed().as_secs_f64());
                    break;
                }
            }
            if let Ok(f) = std::env::var("OUT") {
                std::fs::write(&f, serde_json::to_string(&out).unwrap()).unwrap();
            }
        }
        // The last value reached (a failed value was already set in `p`).
        let reached = path.last().unwrap().0;
        if swing {
            p.swing_ankle = reached;
        } else {
            p.splay = reached;
        }
        // `THEN_KP=60,50,...`: then on in kp at the last parameter value reached.
        if let Ok(kps) = std::env::var("THEN_KP") {
            let (_, last) = path.last().unwrap().clone();
            let mut pts = vec![ContinuationPoint {
                level: g0.aligner,
                state: last,
            }];
            for kp in kps
                .split(',')
                .map(|k| k.trim().parse::<f64>().expect("a kp"))
            {
                let to = level(kp);
                let r = continue_gait(&biped, &p, &mut pts, to, &opts, halvings, &mut |l, g| {
                    out.push(line(l.kp, l.kd, g, "substep", t0.elapsed().as_secs_f64()))
                });
                match r {
                    Ok(g) => out.push(line(to.kp, to.kd, &g, "level", t0.elapsed().as_secs_f64())),
                    Err(e) => {
                        println!("stopped: {e} ({:.0} s)", t0.elapsed().as_secs_f64());
                        break;
                    }
                }
                if let Ok(f) = std::env::var("OUT") {
                    std::fs::write(&f, serde_json::to_string(&out).unwrap()).unwrap();
                }
            }
        }
        return;
    }
    for kp in targets {
        let to = level(kp);
        let r = continue_gait(
            &biped,
            &params,
            &mut pts,
            to,
            &opts,
            halvings,
            &mut |l, g| out.push(line(l.kp, l.kd, g, "substep", t0.elapsed().as_secs_f64())),
        );
        match r {
            Ok(g) => out.push(line(to.kp, to.kd, &g, "level", t0.elapsed().as_secs_f64())),
            Err(e) => {
                println!("stopped: {e} ({:.0} s)", t0.elapsed().as_secs_f64());
                break;
            }
        }
        if let Ok(p) = std::env::var("OUT") {
            std::fs::write(&p, serde_json::to_string(&out).unwrap()).unwrap();
        }
    }
    if let Ok(p) = std::env::var("OUT") {
        std::fs::write(&p, serde_json::to_string(&out).unwrap()).unwrap();
    }
}
