//! The 3D default's touchdowns, issue 11 item 6: one line per walk with the gait's figures
//! and the touchdown checks (`strider_walk::LoadedTouchdownCheck`), at 1 ms samples.
//! `cargo run --release -p strider-research --bin touchdown3d -- [steps] [fixed|lqr|both]`:
//! `fixed` = fixed splays at aligner 100/13 from the push start, `lqr` = the gait family's
//! LQR with the aligner off from its aligner-off gait (`FAMILY=path`, default: embedded).
//! Environment: TDF (touchdown force, N), TDW (dwell, s), SAR (stance ankle rate, rad/s),
//! NOISE, SEED, SKIP (steps left out of the means, default 4), TRACE=t0,t1 (1 ms lines of the
//! normal forces, floors and state between t0 and t1, on stderr), STEPS=1 (a line a step).
use std::ops::ControlFlow;
use strider_biped::{AlignerParams, Biped, BipedConfig};
use strider_research::common3d::env;
use strider_walk::lqr::GaitFamily;
use strider_walk::spec::FamilySource;
use strider_walk::{walk_with, LoadedTouchdownCheck, PlacementHook, RunOptions, WalkParams};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(40);
    let which = args.get(2).map_or("both", String::as_str);
    let skip = env("SKIP").unwrap_or(4.0) as usize;
    let mut params = WalkParams::three_d();
    let set = |v: &mut f64, k: &str| {
        if let Some(x) = env(k) {
            *v = x;
        }
    };
    set(&mut params.touchdown_force, "TDF");
    set(&mut params.touchdown_dwell, "TDW");
    set(&mut params.stance_ankle_rate, "SAR");
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let weight = biped.config.total_mass() * biped.config.gravity;
    let family: Option<GaitFamily> = (which != "fixed").then(|| match std::env::var("FAMILY") {
        Ok(p) => FamilySource::File(p.into()).load().unwrap(),
        Err(_) => GaitFamily::default_3d().unwrap(),
    });
    let trace: Option<(f64, f64)> = std::env::var("TRACE").ok().and_then(|v| {
        let mut it = v.split(',').map(|x| x.parse::<f64>().ok());
        Some((it.next()??, it.next()??))
    });
    let walks: &[&str] = match which {
        "fixed" => &["fixed"],
        "lqr" => &["lqr"],
        _ => &["fixed", "lqr"],
    };
    for &w in walks {
        let mut p = params;
        let mut options = RunOptions {
            steps,
            simulation: strider_biped::SimulationOptions::default().with_sample_dt(0.001),
            max_step_time: 2.0,
            ..Default::default()
        };
        set(&mut options.disturbances.noise, "NOISE");
        if let Some(s) = env("SEED") {
            options.disturbances.seed = s as u64;
        }
        let mut policy = None;
        let mut start = None;
        if w == "lqr" {
            let f = family.as_ref().unwrap();
            // With overridden touchdown parameters the family belongs to other parameters:
            // say so, and walk anyway (the comparison this tool is for).
            if let Err(e) = f.check(&biped.config, &p) {
                eprintln!("note: {e}");
            }
            p.aligner = AlignerParams::OFF;
            let off = f.gait_at(AlignerParams::OFF).unwrap();
            start = Some((off.state.clone(), off.at));
            policy = Some(f.policy(0).unwrap());
        }
        let hook = match policy.as_mut() {
            Some(pol) => PlacementHook::Policy(pol),
            None => PlacementHook::none(),
        };
        let mut check = LoadedTouchdownCheck::for_weight(weight);
        let t0 = std::time::Instant::now();
        let r = walk_with(
            &biped,
            &p,
            &options,
            start.as_ref().map(|(s, at)| (s, *at)),
            hook,
            |s| {
                check.observe(s);
                if let Some((a, b)) = trace {
                    if s.t >= a && s.t <= b {
                        eprintln!(
                            "t {:.3} z {:.4} vz {:+.3} N {:6.1} {:6.1} floors {} {}",
                            s.t,
                            s.q[2],
                            s.v[2],
                            s.feet[0].force.normal,
                            s.feet[1].force.normal,
                            s.feet[0].floor_on as u8,
                            s.feet[1].floor_on as u8
                        );
                    }
                }
                ControlFlow::Continue(())
            },
        )
        .unwrap();
        let wall = t0.elapsed().as_secs_f64();
        if std::env::var("STEPS").is_ok() {
            for m in &r.steps {
                println!(
                    "  step {:3} T {:.3} L {:.3} v {:.3} y {:+.3} vy {:+.3} unloaded {:.3} slips {} peak {:.0}",
                    m.step, m.step_time, m.step_length, m.speed, m.torso_y, m.torso_vy,
                    m.unloaded_time, m.slips, m.peak_power
                );
            }
            for (t, k, u) in policy.as_ref().map(|p| p.decisions()).unwrap_or_default() {
                println!(
                    "  decide t {t:.3} section {k} splays {:+.3} {:+.3}",
                    u[0], u[1]
                );
            }
        }
        let s = r.summary(skip);
        let tail = &r.steps[skip.min(r.steps.len())..];
        let n = tail.len().max(1) as f64;
        let peak_mean = tail.iter().map(|m| m.peak_power).sum::<f64>() / n;
        let unloaded_ms = 1e3 * tail.iter().map(|m| m.unloaded_time).sum::<f64>() / n;
        let slips = tail.iter().map(|m| m.slips).sum::<usize>() as f64 / n;
        println!(
            "{w:5} steps {} fell {:?} | T {:.3} L {:.3} v {:.3} |P| {:.2} P+ {:.2} peak {:.0} (max {:.0}) SR {:.3} \
             | unloaded {:.1} ms/step (longest {:.1} ms) switch-offs {} light(<{:.0} N) {} lightest {:.1} N | slips/step {:.2} | {:.1} s wall",
            r.steps_taken,
            r.fell.as_ref().map(|f| format!("{:.2} {:?}", f.t, f.reason)),
            s.step_time,
            s.step_length,
            s.speed,
            s.mean_power,
            s.positive_power,
            peak_mean,
            s.peak_power,
            s.specific_resistance,
            unloaded_ms,
            1e3 * check.longest_unloaded,
            check.switch_offs,
            check.min_load,
            check.light_switch_offs,
            check.lightest_at_switch_off,
            slips,
            wall
        );
    }
}
