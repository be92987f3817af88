//! Properties of the designs, controllers and sweeps (each can fail).

use strider_control::sweep::{self, RegionSpec};
use strider_control::*;
use strider_simple::{
    find_cycle, invariant_gradient, midstance, CycleOptions, LimitCycle, SimpleWalker, SpeedSpec,
};
use strider_sweep::SweepError;

fn cycle(u: [f64; 2], hd: f64) -> LimitCycle {
    find_cycle(
        &SimpleWalker::default(),
        u,
        SpeedSpec::HipRate(hd),
        &CycleOptions::default(),
    )
    .expect("cycle exists")
}

fn default_cycle() -> LimitCycle {
    cycle([-0.3, 0.05], 1.2)
}

/// Sorted eigenvalues of A - B K, closest to each requested pole.
fn assert_poles(d: &Design, c: &LimitCycle, want: &[(f64, f64)]) {
    let acl = c.a - c.b * d.k;
    let mut ev: Vec<(f64, f64)> = strider_hybrid::eigenvalues(&acl);
    let mut targets: Vec<(f64, f64)> = want.to_vec();
    targets.push((1.0, 0.0)); // the uncontrollable energy mode stays
    for t in &targets {
        let (i, dist) = ev
            .iter()
            .enumerate()
            .map(|(i, e)| (i, (e.0 - t.0).hypot(e.1 - t.1)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            dist < 1e-8,
            "pole {t:?}: closest eigenvalue off by {dist:e} ({ev:?})"
        );
        ev.remove(i);
    }
}

#[test]
fn pole_placement_puts_the_controllable_poles_where_asked() {
    let c = default_cycle();
    let w = SimpleWalker::default();
    for poles in [
        vec![(0.1, 0.0), (-0.2, 0.0), (0.3, 0.0)],
        vec![(0.2, 0.1), (0.2, -0.1), (-0.1, 0.0)],
        vec![(0.5, 0.0), (0.0, 0.0), (-0.4, 0.0)],
    ] {
        let d = design_poles(
            &c,
            &poles,
            Some(invariant_gradient(&w, &c.x_star, &c.u_star)),
        )
        .unwrap();
        assert_eq!(d.controllable_dim, 3);
        assert_poles(&d, &c, &poles);
        // The energy is the uncontrollable mode, detected and explained.
        assert_eq!(d.uncontrollable.len(), 1);
        let u = &d.uncontrollable[0];
        assert!((u.eigenvalue[0] - 1.0).abs() < 1e-8);
        assert!(u.energy_alignment > 0.999, "{u:?}");
        assert!(u.pbh_sigma_min < 1e-8);
    }
    // Four poles cannot be placed: a clear error naming the count.
    let e = design_poles(
        &c,
        &[(0.1, 0.0); 4],
        Some(invariant_gradient(&w, &c.x_star, &c.u_star)),
    )
    .unwrap_err();
    assert!(e.to_string().contains("number of poles"), "{e}");
}

#[test]
fn lqr_stabilizes_the_controllable_part() {
    let c = default_cycle();
    let d = design_lqr(&c, 1.0, 1.0, None).unwrap();
    assert_poles(
        &d,
        &c,
        &d.placed.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
    );
    assert!(d.placed.iter().all(|p| p[0].hypot(p[1]) < 1.0 - 1e-3));
    assert!(design_lqr(&c, -1.0, 1.0, None).is_err());
}

fn last_midstance(c: &LimitCycle, ctrl: &mut dyn Controller, x0: [f64; 4], steps: usize) -> f64 {
    let w = SimpleWalker::default();
    let mut mids = Vec::new();
    let o = simulate(
        &w,
        &x0,
        steps,
        ctrl,
        &Disturbances::default(),
        &SimOptions {
            measure_midstance: true,
            nominal_step_time: c.step_time,
            ..Default::default()
        },
        &mut |s| mids.push(s.midstance.map_or(f64::NAN, |m| m[3])),
        None,
    );
    assert!(o.fell.is_none(), "fell: {:?}", o.fell);
    *mids.last().unwrap()
}

#[test]
fn symmetry_controller_zeroes_midstance_splay_rate_across_the_family() {
    let w = SimpleWalker::default();
    // Different speeds, step lengths and widths; one setting each.
    let cycles = [
        cycle([-0.3, 0.05], 1.2),
        cycle([-0.25, 0.08], 1.0),
        cycle([-0.35, 0.03], 1.5),
        cycle([-0.2, 0.05], 1.6),
    ];
    for c in &cycles {
        let mut x0 = c.x_star;
        x0[3] += 0.03;
        // Open loop, the perturbed walk's mid-stance rate is far from zero (or it falls).
        let mut mpc = Symmetry::predictive(w, c.u_star[0], Default::default());
        let m = last_midstance(c, &mut mpc, x0, 25);
        assert!(m.abs() < 1e-7, "predictive: {m:e} on {:?}", c.x_star);
        let mut lin = Symmetry::linear(w, c.u_star[0], DEFAULT_LINEAR_GAIN);
        let m = last_midstance(c, &mut lin, x0, 25);
        assert!(m.abs() < 1e-6, "linear: {m:e} on {:?}", c.x_star);
    }
}

#[test]
fn open_loop_falls_sideways_where_the_controllers_keep_walking() {
    let c = default_cycle();
    assert!(c.lambda.0 < -3.0, "the 3D cycle is laterally unstable");
    let w = SimpleWalker::default();
    let mut x0 = c.x_star;
    x0[3] += 0.02;
    let run = |ctrl: &mut dyn Controller| {
        simulate(
            &w,
            &x0,
            40,
            ctrl,
            &Disturbances::default(),
            &SimOptions::default(),
            &mut |_| {},
            None,
        )
    };
    let o = run(&mut OpenLoop { u: c.u_star });
    assert!(o.fell.is_some() && o.steps_taken < 10, "{o:?}");
    let pole = design_poles(&c, &[(0.1, 0.0), (0.0, 0.0), (-0.1, 0.0)], None).unwrap();
    let lqr = design_lqr(&c, 1.0, 1.0, None).unwrap();
    let mut ctrls: Vec<Box<dyn Controller>> = vec![
        Box::new(StateFeedback::from_design(&pole)),
        Box::new(StateFeedback::from_design(&lqr)),
        Box::new(Symmetry::predictive(w, c.u_star[0], Default::default())),
        Box::new(Symmetry::linear(w, c.u_star[0], DEFAULT_LINEAR_GAIN)),
    ];
    for ctrl in ctrls.iter_mut() {
        let o = run(ctrl.as_mut());
        assert!(o.fell.is_none(), "{} fell: {o:?}", ctrl.name());
        assert!(
            o.last_change < 1e-6,
            "{} did not settle: {o:?}",
            ctrl.name()
        );
    }
}

#[test]
fn a_zero_push_splits_the_step_without_changing_it() {
    let c = default_cycle();
    let w = SimpleWalker::default();
    let mut ctrl = OpenLoop { u: c.u_star };
    let mut x0 = c.x_star;
    x0[3] += 1e-3;
    let go = |d: &Disturbances, ctrl: &mut OpenLoop| {
        simulate(
            &w,
            &x0,
            3,
            ctrl,
            d,
            &SimOptions::default(),
            &mut |_| {},
            None,
        )
    };
    let plain = go(&Disturbances::default(), &mut ctrl);
    let mut d = Disturbances {
        push: Some(Push {
            step: 1,
            phase: 0.4,
            dv: 0.0,
        }),
        ..Default::default()
    };
    let split = go(&d, &mut ctrl);
    for i in 0..4 {
        assert!((plain.final_state[i] - split.final_state[i]).abs() < 1e-8);
    }
    // A real push changes the walk.
    d.push.as_mut().unwrap().dv = 0.05;
    let pushed = go(&d, &mut ctrl);
    assert!((pushed.final_state[3] - plain.final_state[3]).abs() > 1e-3);
}

fn noise_cells() -> Vec<Option<sweep::NoiseCell>> {
    let c = default_cycle();
    let w = SimpleWalker::default();
    let ctrl = AnyController::Symmetry(Symmetry::linear(w, c.u_star[0], DEFAULT_LINEAR_GAIN));
    sweep::noise_robustness(
        &w,
        &c,
        &ctrl,
        &[0.01, 0.03],
        8,
        30,
        7,
        true,
        None,
        &sweep::no_progress,
    )
    .unwrap()
}

#[test]
fn sweeps_do_not_depend_on_the_thread_count() {
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one = pool(1).install(noise_cells);
    let two = pool(2).install(noise_cells);
    assert_eq!(one, two);
    // The noise is real: not every run is the same.
    let steps: Vec<usize> = one.iter().flatten().map(|c| c.steps_taken).collect();
    assert!(steps.iter().any(|&s| s != steps[0]) || steps.iter().all(|&s| s < 30));
}

#[test]
fn an_interrupted_region_sweep_resumes_to_the_same_table() {
    let c = default_cycle();
    let w = SimpleWalker::default();
    let ctrl = AnyController::Symmetry(Symmetry::linear(w, c.u_star[0], DEFAULT_LINEAR_GAIN));
    let spec = RegionSpec {
        grid: 11,
        dh: (-0.3, 0.3),
        ds: (-0.3, 0.3),
        steps: 30,
    };
    let dir = std::env::temp_dir().join(format!("strider-control-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (a, b) = (dir.join("interrupted.csv"), dir.join("full.csv"));
    let _ = std::fs::remove_file(&a);
    let _ = std::fs::remove_file(&b);
    // "Interrupt" after 60 of 121 cells.
    let part = sweep::stability_region(&w, &c, &ctrl, &spec, Some(&a), &|d, _| d < 60).unwrap();
    let done_first = part.iter().flatten().count();
    assert!((60..121).contains(&done_first), "{done_first}");
    let lines = std::fs::read_to_string(&a).unwrap().lines().count() - 2; // run line, header
    assert_eq!(lines, done_first, "every finished cell is on disk");
    // Resume: only the missing cells are run.
    let first_progress = std::sync::Mutex::new(None);
    let resumed = sweep::stability_region(&w, &c, &ctrl, &spec, Some(&a), &|d, _| {
        first_progress.lock().unwrap().get_or_insert(d);
        true
    })
    .unwrap();
    assert!(first_progress.lock().unwrap().unwrap() > done_first);
    let full =
        sweep::stability_region(&w, &c, &ctrl, &spec, Some(&b), &sweep::no_progress).unwrap();
    assert!(resumed.iter().all(|c| c.is_some()));
    assert_eq!(resumed, full);
    // The files hold the same table too (order aside).
    let table = |p: &std::path::Path| {
        let mut v: Vec<String> = std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .map(String::from)
            .collect();
        v.sort();
        v
    };
    assert_eq!(table(&a), table(&b));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn midstance_is_symmetric_on_the_cycle() {
    // Sanity of the quantity the symmetry controller targets.
    let c = default_cycle();
    let (_, m) = midstance(&SimpleWalker::default(), &c.x_star, &Default::default()).unwrap();
    assert!(m[3].abs() < 1e-8);
}

/// The symmetry controllers leave two directions neutral (energy and step width: the walker
/// settles on a neighbouring cycle) and contract the lateral mode with one setting on several
/// cycles: the predictive form is deadbeat, the linear rule contracts above ~0.75 m/s. The
/// closed-loop map is differentiated by central differences and cross-checked against the
/// exact A - B K for a state-feedback design.
#[test]
fn closed_loop_linearization_of_the_controllers() {
    let w = SimpleWalker::default();
    let tight = strider_hybrid::StrideOptions::with_tolerances(1e-12, 1e-14);
    let c0 = default_cycle();
    let d = design_poles(
        &c0,
        &[(0.1, 0.0), (0.0, 0.0), (-0.1, 0.0)],
        Some(invariant_gradient(&w, &c0.x_star, &c0.u_star)),
    )
    .unwrap();
    let mut fb = StateFeedback::from_design(&d);
    let j = closed_loop_jacobian(&w, &c0.x_star, &mut fb, &tight, 1e-5).unwrap();
    let exact = c0.a - c0.b * d.k;
    assert!((j - exact).abs().max() < 1e-6, "FD {j} vs exact {exact}");
    for hd in [1.2, 1.4, 1.8] {
        let c = cycle([-0.3, 0.05], hd);
        let mut p = Symmetry::predictive(w, -0.3, tight);
        p.mode = SymmetryMode::Predictive {
            max_iter: 30,
            tol: 1e-13,
        };
        let mut l = Symmetry::linear(w, -0.3, DEFAULT_LINEAR_GAIN);
        let jp = closed_loop_jacobian(&w, &c.x_star, &mut p, &tight, 1e-5).unwrap();
        let jl = closed_loop_jacobian(&w, &c.x_star, &mut l, &tight, 1e-5).unwrap();
        let (rp, np) = spectral_radius_off_family(&jp);
        let (rl, nl) = spectral_radius_off_family(&jl);
        assert_eq!((np, nl), (2, 2), "two neutral directions at hd {hd}");
        assert!(rp < 1e-3, "predictive not deadbeat at hd {hd}: {rp}");
        assert!(rl < 0.9, "linear rule does not contract at hd {hd}: {rl}");
        // Open loop for comparison: |lambda| > 1 on every one of these cycles.
        assert!(c.lambda.0.hypot(c.lambda.1) > 1.5);
    }
}

/// The seeded noise sweep resumes too: a resumed run redraws exactly the noise the missing
/// cells would have had (per-cell seeds), so it equals an uninterrupted one; so does the push
/// sweep.
#[test]
fn interrupted_noise_and_push_sweeps_resume_to_the_same_results() {
    let c = default_cycle();
    let w = SimpleWalker::default();
    let ctrl = AnyController::Symmetry(Symmetry::linear(w, c.u_star[0], DEFAULT_LINEAR_GAIN));
    let dir = std::env::temp_dir().join(format!("strider-control-resume2-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let noise = |csv: &std::path::Path, stop: Option<usize>| {
        sweep::noise_robustness(
            &w,
            &c,
            &ctrl,
            &[0.005, 0.02],
            8,
            40,
            5,
            true,
            Some(csv),
            &|d, _| stop.is_none_or(|s| d < s),
        )
        .unwrap()
    };
    let (a, b) = (dir.join("noise_a.csv"), dir.join("noise_b.csv"));
    let part = noise(&a, Some(6));
    assert!(
        part.iter().flatten().count() < 16,
        "the interruption took effect"
    );
    let resumed = noise(&a, None);
    assert_eq!(resumed, noise(&b, None));
    let push = |csv: &std::path::Path, stop: Option<usize>| {
        sweep::push_survival(
            &w,
            &c,
            &ctrl,
            &[0.1, 0.4, 0.7],
            10,
            1.0,
            Some(csv),
            &|d, _| stop.is_none_or(|s| d < s),
        )
        .unwrap()
    };
    let (a, b) = (dir.join("push_a.csv"), dir.join("push_b.csv"));
    let part = push(&a, Some(2));
    assert!(part.iter().flatten().count() < 6);
    assert_eq!(push(&a, None), push(&b, None));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A results file written by another run (here: another grid range) is refused, not mixed in.
#[test]
fn a_results_file_of_another_run_is_not_reused() {
    let c = default_cycle();
    let w = SimpleWalker::default();
    let ctrl = AnyController::Open(OpenLoop { u: c.u_star });
    let dir = std::env::temp_dir().join(format!("strider-control-stale-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("region.csv");
    let _ = std::fs::remove_file(&csv);
    let spec = |r: f64| RegionSpec {
        grid: 3,
        dh: (-r, r),
        ds: (-r, r),
        steps: 5,
    };
    sweep::stability_region(&w, &c, &ctrl, &spec(0.1), Some(&csv), &sweep::no_progress).unwrap();
    // The same run resumes (nothing left to do) ...
    sweep::stability_region(&w, &c, &ctrl, &spec(0.1), Some(&csv), &sweep::no_progress).unwrap();
    // ... another one is refused.
    let e = sweep::stability_region(&w, &c, &ctrl, &spec(0.2), Some(&csv), &sweep::no_progress)
        .unwrap_err();
    assert!(
        matches!(e, ControlError::Sweep(SweepError::StaleResults { .. })),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
