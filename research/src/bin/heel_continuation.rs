//! Continues a gait family's last gaits in the aligner's gains with step-size control
//! (`strider_gait::continue_gait`) and prints every converged gait along the way: the
//! level, Newton's iterations and residual, the step time, the torso's sideways speed at
//! the section and the largest multipliers (a fold shows as one through +1). Saves the
//! path (levels, step times, multipliers, states) to `OUT` (JSON) when set.
//!
//! `FAMILY=crates/strider-walk/data/thesis-3d-family.json [HALVINGS=5] [OUT=path.json]
//! cargo run --release -p strider-research --bin heel_continuation -- 64,58,50,...,0`
//! (each level `kp`, `kd = 0.13 kp`; the family's own model, parameters and tolerances).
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
        let mut p = family.params;
        p.aligner = g0.aligner;
        let o = GaitOptions {
            section: g0.section,
            ..opts
        };
        let first = if swing {
            p.swing_ankle
        } else {
            g0.state.splay[0]
        };
        let mut path: Vec<(f64, strider_walk::GaitState)> = vec![(first, g0.state.clone())];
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
