//! Scratch: why the aligner-off LQR walker falls after a small push.
use nalgebra::{DMatrix, DVector, Vector3};
use strider_biped::sim::Simulation;
use strider_biped::{torso_orientation, Biped, BipedConfig, NQ};
use strider_gait::gait::mirror_state;
use strider_gait::gait::{step_map, GaitState};
use strider_gait::step_lqr::{dlqr, LqrGait, StepLqr};
use strider_gait::walk::StepPolicy;
use strider_gait::{Phase, WalkingController};

/// Swing splay by LQR; the stance splay's setpoint = the angle it landed with (no jump).
struct NoJump {
    g: LqrGait,
    k: DMatrix<f64>,
    mix: f64,
    range: f64,
}

impl StepPolicy for NoJump {
    fn at_touchdown(&mut self, sim: &Simulation, ctrl: &mut WalkingController) {
        let y = sim.y.as_slice();
        let (state, swing, stance) = match ctrl.phase {
            Phase::One | Phase::Two => (y.to_vec(), 0usize, 1usize),
            _ => (mirror_state(y), 1, 0),
        };
        let dx = self.g.section.coords(&state) - DVector::from_vec(self.g.x_star.clone());
        let u = (self.g.state.splay[0] - (&self.k * &dx)[0]).clamp(-self.range, self.range);
        ctrl.splay_setpoints[swing] = u;
        // state-1 stance = right splay, q index 12.
        let landed = state[12];
        ctrl.splay_setpoints[stance] =
            self.g.state.splay[1] + self.mix * (landed - self.g.x_star[9]);
        if std::env::var("DBG").is_ok() {
            eprintln!(
                "t {:.3} |dx| {:.4} sw {u:+.4} st {:+.4} landed {landed:+.4} x* {:+.4}",
                sim.t,
                dx.norm(),
                ctrl.splay_setpoints[stance],
                self.g.x_star[9]
            );
        }
    }
}
use strider_gait::walk::Push;
use strider_gait::{walk_with, Disturbances, WalkOptions, WalkParams};

fn rows(m: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(m.len(), m[0].len(), |i, j| m[i][j])
}

/// Walks from the aligner-off gait one step at a time, turning the state about the vertical
/// at every touchdown so the torso's yaw is 0 (what the family's step map assumes; with it
/// the speed controller's world-x velocity becomes the velocity along the touchdown heading).
/// Returns the steps survived.
#[allow(clippy::too_many_arguments)]
fn walk_turned(
    biped: &Biped,
    p0: &WalkParams,
    off: &LqrGait,
    family: &[LqrGait],
    range: f64,
    noise: f64,
    seed: u64,
    push: Option<(usize, f64, f64)>,
    steps: usize,
) -> usize {
    use rand::SeedableRng;
    use rand_distr::Distribution;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let nd = rand_distr::Normal::new(0.0, noise.max(1e-300)).unwrap();
    let mut state = off.state.clone();
    for n in 0..steps {
        let mut lqr = StepLqr::new(family.to_vec()).unwrap();
        lqr.splay_range = (-range, range);
        let pu = push.filter(|p| p.0 == n).map(|p| Push {
            step: 0,
            phase: p.1 * off.step_time / 0.65,
            delta_v: [0.0, if n % 2 == 0 { p.2 } else { -p.2 }, 0.0],
        });
        let opts = WalkOptions {
            steps: 1,
            sample_dt: f64::INFINITY,
            max_step_time: 2.0,
            disturbances: Disturbances {
                noise: 0.0,
                seed: 0,
                push: pu,
            },
            ..Default::default()
        };
        let Ok(r) = walk_with(
            biped,
            p0,
            &opts,
            Some((&state, off.at)),
            Some(&mut lqr),
            |_| std::ops::ControlFlow::Continue(()),
        ) else {
            return n;
        };
        if r.steps_taken < 1 {
            return n;
        }
        let mut y = mirror_state(&r.final_state);
        let q = torso_orientation(&y);
        let (_, _, yaw) = q.euler_angles();
        let q = nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.0, -yaw) * q;
        y[0] = 0.0;
        y[1] = 0.0;
        y[3] = q.i;
        y[4] = q.j;
        y[5] = q.k;
        y[6] = q.w;
        if noise > 0.0 {
            let dv = Vector3::new(nd.sample(&mut rng), nd.sample(&mut rng), 0.0);
            let b = q.inverse() * dv;
            for c in 0..3 {
                y[NQ + c] += b[c];
            }
        }
        let mut mode = off.state.mode;
        mode.knee_locks[1].engaged = y[13] <= 1e-4;
        state = GaitState {
            y,
            mode,
            splay: off.state.splay,
        };
    }
    steps
}

fn main() {
    let path = std::env::var("FAMILY").unwrap_or("/work/lqr_family_td.json".into());
    let family: Vec<LqrGait> =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let params = WalkParams::three_d();
    let off = family.iter().find(|g| g.aligner.kp == 0.0).unwrap().clone();
    let mut p0 = params;
    p0.aligner = off.aligner;
    let a = rows(&off.a);
    let b = rows(&off.b);
    let k = rows(&off.gain);
    let xs = DVector::from_vec(off.x_star.clone());
    println!(
        "u* {:?} K row norms {:.3} {:.3}",
        off.state.splay,
        k.row(0).norm(),
        k.row(1).norm()
    );
    let names = [
        "z", "roll", "pitch", "yaw", "lh", "ls", "lk", "la", "rh", "rs", "rk", "ra", "vx", "vy",
        "vz", "wx", "wy", "wz", "dlh", "dls", "dlk", "dla", "drh", "drs", "drk", "dra",
    ];
    // K's largest entries.
    for r in 0..2 {
        let mut e: Vec<(usize, f64)> = k.row(r).iter().copied().enumerate().collect();
        e.sort_by(|x, y| y.1.abs().total_cmp(&x.1.abs()));
        let s: Vec<String> = e[..8]
            .iter()
            .map(|(i, v)| format!("{}:{:.2}", names[*i], v))
            .collect();
        println!("K[{r}] {}", s.join(" "));
    }
    let mode = std::env::var("PART").unwrap_or("all".into());
    if mode == "all" || mode == "lin" {
        // A: linear vs nonlinear one step, for a sideways torso velocity kick at touchdown.
        for dir in ["vy", "wx"] {
            for d in [0.005, 0.01, 0.02, 0.03, 0.05, 0.08] {
                let mut y = off.state.y.clone();
                let r = torso_orientation(&y);
                let kick = if dir == "vy" {
                    r.inverse() * Vector3::new(0.0, d, 0.0)
                } else {
                    Vector3::new(d * 5.0, 0.0, 0.0)
                };
                let base = if dir == "vy" { NQ } else { NQ + 3 };
                for c in 0..3 {
                    y[base + c] += kick[c];
                }
                let dx = off.section.coords(&y) - &xs;
                let du = -&k * &dx;
                for (label, du) in [("lqr", du.clone()), ("open", DVector::zeros(2))] {
                    let u = [off.state.splay[0] + du[0], off.state.splay[1] + du[1]];
                    let pred = &a * &dx + &b * &du;
                    let start = GaitState {
                        y: y.clone(),
                        mode: off.state.mode,
                        splay: u,
                    };
                    match step_map(&biped, &p0, &start, 2.0) {
                        Ok((next, t)) => {
                            let sim = off.section.coords(&next.y) - &xs;
                            let err = (&sim - &pred).norm();
                            println!(
                                "{dir} {d:.3} {label}: du [{:+.3},{:+.3}] |dx| {:.4} |pred| {:.4} |sim| {:.4} |err| {:.4} rel {:.2} roll p/s {:+.4}/{:+.4} wx {:+.3}/{:+.3} vy {:+.3}/{:+.3} t {:.3}",
                                du[0], du[1], dx.norm(), pred.norm(), sim.norm(), err, err / pred.norm(),
                                pred[1], sim[1], pred[15], sim[15], pred[13], sim[13], t
                            );
                        }
                        Err(e) => println!(
                            "{dir} {d:.3} {label}: du [{:+.3},{:+.3}] FAIL {e}",
                            du[0], du[1]
                        ),
                    }
                }
            }
        }
    }
    if mode == "fixed" {
        let (next, t) = step_map(&biped, &p0, &off.state, 2.0).unwrap();
        let e = off.section.coords(&next.y) - &xs;
        let mut v: Vec<(usize, f64)> = e.iter().copied().enumerate().collect();
        v.sort_by(|x, y| y.1.abs().total_cmp(&x.1.abs()));
        println!("fixed point with the default integrator: |P(x*) - x*| {:.2e} (step {t:.4} s vs {:.4}); largest {:?}", e.norm(), off.step_time,
            v[..5].iter().map(|(i, x)| format!("{}:{:+.2e}", names[*i], x)).collect::<Vec<_>>());
        println!("mode at x*: {:?}", off.state.mode);
        println!("mode after: {:?}", next.mode);
    }
    if mode == "nojump" {
        let mix: f64 = std::env::var("MIX")
            .unwrap_or("1.0".into())
            .parse()
            .unwrap();
        // Effective map with the stance setpoint = mix * landed + (1 - mix) u*.
        let mut a2 = a.clone();
        for i in 0..a.nrows() {
            a2[(i, 9)] += mix * b[(i, 1)];
        }
        let b2 = b.columns(0, 1).into_owned();
        let n = a.nrows();
        let mut q = DMatrix::identity(n, n);
        for i in 12..n {
            q[(i, i)] = 0.1;
        }
        q[(3, 3)] = 0.0;
        let r = DMatrix::identity(1, 1);
        let k1 = dlqr(&a2, &b2, &q, &r).unwrap();
        let cl = &a2 - &b2 * &k1;
        let ev = cl.complex_eigenvalues();
        let rad = ev.iter().map(|c| c.norm()).fold(0.0, f64::max);
        let ol = a2
            .complex_eigenvalues()
            .iter()
            .map(|c| c.norm())
            .fold(0.0, f64::max);
        println!("no-jump mix {mix}: open |m| {ol:.3}, closed |m| {rad:.3}, ||A-BK|| {:.2} vs default {:.2}", cl.norm(), (&a - &b * &k).norm());
        let run = |dist: Disturbances, steps: usize| {
            let mut pol = NoJump {
                g: off.clone(),
                k: k1.clone(),
                mix,
                range: 0.25,
            };
            let opts = WalkOptions {
                steps,
                sample_dt: f64::INFINITY,
                max_step_time: 2.0,
                disturbances: dist,
                ..Default::default()
            };
            walk_with(
                &biped,
                &p0,
                &opts,
                Some((&off.state, off.at)),
                Some(&mut pol),
                |_| std::ops::ControlFlow::Continue(()),
            )
            .unwrap()
            .steps_taken
        };
        println!("  undisturbed 60: {}", run(Disturbances::default(), 60));
        for dv in [0.02, 0.03, 0.05, -0.05, 0.08, 0.12] {
            println!(
                "  push {dv} ph 0.5: {}",
                run(
                    Disturbances {
                        noise: 0.0,
                        seed: 0,
                        push: Some(Push {
                            step: 4,
                            phase: 0.5,
                            delta_v: [0.0, dv, 0.0]
                        })
                    },
                    30
                )
            );
        }
        for sigma in [0.01, 0.02] {
            let v: Vec<usize> = (0..4)
                .map(|seed| {
                    run(
                        Disturbances {
                            noise: sigma,
                            seed,
                            push: None,
                        },
                        60,
                    )
                })
                .collect();
            println!("  noise {sigma}: {v:?}");
        }
    }
    if mode == "walkcheck" {
        for steps in 1..=4 {
            let opts = WalkOptions {
                steps,
                sample_dt: f64::INFINITY,
                max_step_time: 2.0,
                ..Default::default()
            };
            let r = walk_with(&biped, &p0, &opts, Some((&off.state, off.at)), None, |_| {
                std::ops::ControlFlow::Continue(())
            })
            .unwrap();
            let y = if steps % 2 == 1 {
                mirror_state(&r.final_state)
            } else {
                r.final_state.clone()
            };
            let e = off.section.coords(&y) - &xs;
            let mut v: Vec<(usize, f64)> = e.iter().copied().enumerate().collect();
            v.sort_by(|x, y| y.1.abs().total_cmp(&x.1.abs()));
            println!(
                "walk {steps} steps: t {:.4} |dx| {:.2e} {:?}",
                r.duration,
                e.norm(),
                v[..4]
                    .iter()
                    .map(|(i, x)| format!("{}:{:+.2e}", names[*i], x))
                    .collect::<Vec<_>>()
            );
        }
    }
    if mode == "leftstep" {
        let mm = |mode: &strider_biped::Mode| {
            let mut m = *mode;
            for j in 0..4 {
                m.drives[j] = mode.drives[4 + j];
                m.drives[4 + j] = mode.drives[j];
            }
            m.knee_locks = [mode.knee_locks[1], mode.knee_locks[0]];
            m.floors = [mode.floors[1], mode.floors[0]];
            m
        };
        let y0 = mirror_state(&off.state.y);
        let mut sim =
            Simulation::new(biped.clone(), &y0[..NQ], &y0[NQ..], mm(&off.state.mode)).unwrap();
        sim.sample_dt = f64::INFINITY;
        let mut ctrl =
            WalkingController::new(p0, Phase::Three, 0.0, strider_gait::Placement::Fixed);
        ctrl.splay_setpoints = off.state.splay;
        strider_gait::walk::apply_initial(&mut sim, &ctrl);
        println!("left-step start mode {:?}", sim.mode);
        while ctrl.phase != Phase::One {
            let o = sim
                .advance_with(2.0, &mut ctrl, |_| std::ops::ControlFlow::Continue(()))
                .unwrap();
            if !matches!(o, strider_biped::sim::Advance::Stopped) {
                println!("{o:?}");
                break;
            }
        }
        let e = off.section.coords(sim.y.as_slice()) - &xs;
        let mut v: Vec<(usize, f64)> = e.iter().copied().enumerate().collect();
        v.sort_by(|x, y| y.1.abs().total_cmp(&x.1.abs()));
        println!(
            "left step from mirror(x*), fresh: t {:.4} |dx| {:.2e} {:?}",
            sim.t,
            e.norm(),
            v[..4]
                .iter()
                .map(|(i, x)| format!("{}:{:+.2e}", names[*i], x))
                .collect::<Vec<_>>()
        );
    }
    if mode == "yaw" {
        let (_, _, yaw0) = torso_orientation(&off.state.y).euler_angles();
        let opts1 = WalkOptions {
            steps: 1,
            sample_dt: f64::INFINITY,
            max_step_time: 2.0,
            ..Default::default()
        };
        let r1 = walk_with(
            &biped,
            &p0,
            &opts1,
            Some((&off.state, off.at)),
            None,
            |_| std::ops::ControlFlow::Continue(()),
        )
        .unwrap();
        let (_, _, yaw1) = torso_orientation(&r1.final_state).euler_angles();
        println!("gait yaw at its touchdown {yaw0:+.4}, after one step {yaw1:+.4} (straight gait: {:+.4})", -yaw0);
        for th in [0.0, 0.02, 0.05, 0.1, -0.1] {
            let mut st = off.state.clone();
            let q = nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.0, th)
                * torso_orientation(&st.y);
            st.y[3] = q.i;
            st.y[4] = q.j;
            st.y[5] = q.k;
            st.y[6] = q.w;
            let opts = WalkOptions {
                steps: 2,
                sample_dt: f64::INFINITY,
                max_step_time: 2.0,
                ..Default::default()
            };
            let r = walk_with(&biped, &p0, &opts, Some((&st, off.at)), None, |_| {
                std::ops::ControlFlow::Continue(())
            })
            .unwrap();
            let e = off.section.coords(&r.final_state) - &xs;
            let opts = WalkOptions { steps: 1, ..opts };
            let r = walk_with(&biped, &p0, &opts, Some((&st, off.at)), None, |_| {
                std::ops::ControlFlow::Continue(())
            })
            .unwrap();
            let e1 = off.section.coords(&mirror_state(&r.final_state)) - &xs;
            println!(
                "start yaw turned by {th:+.2}: |dx| after 1 step {:.2e}, after 2 steps {:.2e}",
                e1.norm(),
                e.norm()
            );
        }
    }
    if mode == "yaw2" {
        let mut p1 = p0;
        p1.speed = None;
        let one = |th: f64| {
            let mut st = off.state.clone();
            let q = nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.0, th)
                * torso_orientation(&st.y);
            st.y[3] = q.i;
            st.y[4] = q.j;
            st.y[5] = q.k;
            st.y[6] = q.w;
            let opts = WalkOptions {
                steps: 1,
                sample_dt: f64::INFINITY,
                max_step_time: 2.0,
                ..Default::default()
            };
            let r = walk_with(&biped, &p1, &opts, Some((&st, off.at)), None, |_| {
                std::ops::ControlFlow::Continue(())
            })
            .unwrap();
            off.section.coords(&mirror_state(&r.final_state))
        };
        let base = one(0.0);
        for th in [0.02, 0.1, -0.1, 0.5] {
            println!(
                "speed control off: start yaw turned by {th:+.2}: 1-step difference {:.2e}",
                (one(th) - &base).norm()
            );
        }
    }
    if mode == "turned" {
        use rayon::prelude::*;
        let range = 0.25;
        println!(
            "undisturbed 60: turned {} / plain {}",
            walk_turned(&biped, &p0, &off, &family, range, 0.0, 0, None, 60),
            {
                let mut lqr = StepLqr::new(family.clone()).unwrap();
                let opts = WalkOptions {
                    steps: 60,
                    sample_dt: f64::INFINITY,
                    max_step_time: 2.0,
                    ..Default::default()
                };
                walk_with(
                    &biped,
                    &p0,
                    &opts,
                    Some((&off.state, off.at)),
                    Some(&mut lqr),
                    |_| std::ops::ControlFlow::Continue(()),
                )
                .unwrap()
                .steps_taken
            }
        );
        for sigma in [0.01, 0.02, 0.03, 0.05] {
            let v: Vec<usize> = (0..8u64)
                .into_par_iter()
                .map(|seed| walk_turned(&biped, &p0, &off, &family, range, sigma, seed, None, 60))
                .collect();
            println!("turned, noise {sigma}: {v:?}");
        }
        for dv in [0.03, 0.05, 0.1, 0.2, 0.3] {
            let v: Vec<usize> = [0.1, 0.3, 0.5, 0.7, 0.9]
                .par_iter()
                .map(|&ph| {
                    walk_turned(
                        &biped,
                        &p0,
                        &off,
                        &family,
                        range,
                        0.0,
                        0,
                        Some((4, ph, dv)),
                        30,
                    )
                })
                .collect();
            println!("turned, push {dv} at phases 0.1..0.9: {v:?}");
        }
    }
    if mode == "plain" {
        use rayon::prelude::*;
        let run = |dist: Disturbances, steps: usize| {
            let mut lqr = StepLqr::new(family.clone()).unwrap();
            let opts = WalkOptions {
                steps,
                sample_dt: f64::INFINITY,
                max_step_time: 2.0,
                disturbances: dist,
                ..Default::default()
            };
            walk_with(
                &biped,
                &p0,
                &opts,
                Some((&off.state, off.at)),
                Some(&mut lqr),
                |_| std::ops::ControlFlow::Continue(()),
            )
            .map_or(0, |r| r.steps_taken)
        };
        println!(
            "family at {:?}: undisturbed 60: {}",
            off.at,
            run(Disturbances::default(), 60)
        );
        for sigma in [0.01, 0.02, 0.03] {
            let v: Vec<usize> = (0..8u64)
                .into_par_iter()
                .map(|seed| {
                    run(
                        Disturbances {
                            noise: sigma,
                            seed,
                            push: None,
                        },
                        60,
                    )
                })
                .collect();
            println!("plain, noise {sigma}: {v:?}");
        }
        for dv in [0.03, 0.05, 0.1, 0.2] {
            let v: Vec<usize> = [0.1, 0.3, 0.5, 0.7, 0.9]
                .par_iter()
                .map(|&ph| {
                    run(
                        Disturbances {
                            noise: 0.0,
                            seed: 0,
                            push: Some(Push {
                                step: 4,
                                phase: ph,
                                delta_v: [0.0, dv, 0.0],
                            }),
                        },
                        30,
                    )
                })
                .collect();
            println!("plain, push {dv} at phases 0.1..0.9: {v:?}");
        }
    }
    if mode == "iter" {
        let kicks: Vec<f64> = std::env::var("KICKS")
            .unwrap_or("0.03,0.05,0.08".into())
            .split(',')
            .map(|s| s.parse().unwrap())
            .collect();
        let range: f64 = std::env::var("RANGE")
            .unwrap_or("0.25".into())
            .parse()
            .unwrap();
        for d in kicks {
            let mut y = off.state.y.clone();
            let r = torso_orientation(&y);
            let kick = r.inverse() * Vector3::new(0.0, d, 0.0);
            for c in 0..3 {
                y[NQ + c] += kick[c];
            }
            let mut st = GaitState {
                y,
                mode: off.state.mode,
                splay: off.state.splay,
            };
            println!("closed loop from a touchdown kick vy {d}:");
            for n in 0..12 {
                let dx = off.section.coords(&st.y) - &xs;
                let mut du = -&k * &dx;
                for i in 0..2 {
                    du[i] = (off.state.splay[i] + du[i]).clamp(-range, range) - off.state.splay[i];
                }
                st.splay = [off.state.splay[0] + du[0], off.state.splay[1] + du[1]];
                let pred = &a * &dx + &b * &du;
                match step_map(&biped, &p0, &st, 2.0) {
                    Ok((next, t)) => {
                        let sim = off.section.coords(&next.y) - &xs;
                        println!(
                            "  {n}: |dx| {:.3} roll {:+.3} wx {:+.3} vy {:+.3} z {:+.4} rs {:+.3} ls {:+.3} u [{:+.3},{:+.3}] -> |pred| {:.3} |sim| {:.3} rel err {:.2} t {:.3}",
                            dx.norm(), dx[1], dx[15], dx[13], dx[0], dx[9], dx[5], st.splay[0], st.splay[1], pred.norm(), sim.norm(), (&sim - &pred).norm() / pred.norm(), t
                        );
                        if std::env::var("ERR").is_ok() {
                            let e = &sim - &pred;
                            let mut v: Vec<(usize, f64)> = e.iter().copied().enumerate().collect();
                            v.sort_by(|x, y| y.1.abs().total_cmp(&x.1.abs()));
                            println!(
                                "     err {:?}",
                                v[..6]
                                    .iter()
                                    .map(|(i, x)| format!("{}:{:+.3}", names[*i], x))
                                    .collect::<Vec<_>>()
                            );
                            println!("     mode same: {}", next.mode == off.state.mode);
                        }
                        st = next;
                    }
                    Err(e) => {
                        println!(
                            "  {n}: |dx| {:.3} u [{:+.3},{:+.3}] FAIL {e}",
                            dx.norm(),
                            st.splay[0],
                            st.splay[1]
                        );
                        break;
                    }
                }
            }
        }
    }
    if mode == "all" || mode == "trace" {
        let dv: f64 = std::env::var("DV")
            .unwrap_or("0.03".into())
            .parse()
            .unwrap();
        let ph: f64 = std::env::var("PH").unwrap_or("0.5".into()).parse().unwrap();
        let range: f64 = std::env::var("RANGE")
            .unwrap_or("0.25".into())
            .parse()
            .unwrap();
        let mut lqr = StepLqr::new(family.clone()).unwrap();
        lqr.splay_range = (-range, range);
        let opts = WalkOptions {
            steps: 12,
            sample_dt: 0.02,
            max_step_time: 2.0,
            disturbances: Disturbances {
                noise: 0.0,
                seed: 0,
                push: Some(Push {
                    step: 4,
                    phase: ph,
                    delta_v: [0.0, dv, 0.0],
                }),
            },
            ..Default::default()
        };
        let mut rows_out = Vec::new();
        let r = walk_with(&biped, &p0, &opts, Some((&off.state, off.at)), Some(&mut lqr), |s| {
            let q = s.q.as_slice();
            let (roll, _pitch, yaw) = torso_orientation(q).euler_angles();
            rows_out.push(format!(
                "{:.2} z {:.3} roll {:+.3} yaw {:+.3} splay L {:+.3} R {:+.3} knee L {:.2} R {:.2} Fn L {:5.1} R {:5.1} tau sp L {:+6.1} R {:+6.1} y {:+.3} vy {:+.3}",
                s.t, q[2], roll, yaw, q[8], q[12], q[9], q[13], s.feet[0].force.normal, s.feet[1].force.normal,
                s.actuator_torques[1], s.actuator_torques[5], q[1], s.v[1]
            ));
            std::ops::ControlFlow::Continue(())
        })
        .unwrap();
        println!(
            "push {dv} at phase {ph}: steps {} fell {:?}",
            r.steps_taken, r.fell
        );
        for (i, (t, u)) in lqr.decisions.iter().enumerate() {
            let td = r.touchdowns.get(i.wrapping_sub(1));
            println!(
                "decision {i} t {t:.3} u [{:+.4}, {:+.4}] td {:?}",
                u[0],
                u[1],
                td.map(|t| (t.stance, t.torso[1], t.torso_velocity[1]))
            );
        }
        if std::env::var("SAMPLES").is_ok() {
            let t4 = r.touchdowns.get(2).map_or(0.0, |t| t.t);
            for l in rows_out
                .iter()
                .filter(|l| l.split(' ').next().unwrap().parse::<f64>().unwrap() >= t4)
            {
                println!("{l}");
            }
        }
    }
}
