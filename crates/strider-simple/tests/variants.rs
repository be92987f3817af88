//! The thesis' §4.2 variants against their own physics and against today's walker: cycles to
//! residual < 1e-11, exact Jacobians against central differences to 1e-7, the limits (foot
//! mass, foot radius, knee flexion, torso mass -> 0) to 1e-8, energy bookkeeping and the
//! mid-stance symmetry where it holds and where it breaks.

use strider_hybrid::{finite_difference_jacobians, linearize, HybridModel, StrideOptions};
use strider_simple::*;

const U: [f64; 2] = [-0.3, 0.05];
const HD: f64 = 1.2;

fn tight() -> StrideOptions {
    StrideOptions::with_tolerances(1e-13, 1e-15)
}

fn cycle<W: Walker<N, M>, const N: usize, const M: usize>(w: &W, u: [f64; M]) -> LimitCycle<N, M> {
    find_cycle(w, u, SpeedSpec::HipRate(HD), &CycleOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", w.model_name()))
}

/// The cycle exists to residual < 1e-11, its exact A and B agree with central differences to
/// 1e-7, and the energy's (or E0's) eigenvalue 1 survives.
fn check_cycle<W: Walker<N, M>, const N: usize, const M: usize>(w: &W) -> LimitCycle<N, M> {
    let u: [f64; M] = std::array::from_fn(|i| if i < 2 { U[i] } else { 0.0 });
    let c = cycle(w, u);
    let name = w.model_name();
    assert!(c.residual < 1e-11, "{name}: residual {:e}", c.residual);
    let lin = linearize(w, &c.x_star, &c.u_star, &tight()).unwrap();
    let (a, b) =
        finite_difference_jacobians(w, &c.x_star, &c.u_star, &tight(), 3e-6, 3e-6).unwrap();
    let (da, db) = ((a - lin.a).abs().max(), (b - lin.b).abs().max());
    eprintln!("{name}: |A - A_fd| {da:.1e}, |B - B_fd| {db:.1e}");
    assert!(
        da < 1e-7 && db < 1e-7,
        "{name}: |A - A_fd| {da:e}, |B - B_fd| {db:e}"
    );
    let one = c
        .eig
        .iter()
        .map(|e| (e.0 - 1.0).hypot(e.1))
        .fold(f64::INFINITY, f64::min);
    assert!(one < 1e-7, "{name}: no eigenvalue 1 ({:?})", c.eig);
    // The post-impact angles are the placement: two structural zeros at least.
    let zeros = c.eig.iter().filter(|e| e.0.hypot(e.1) < 1e-9).count();
    assert!(zeros >= 2, "{name}: {:?}", c.eig);
    c
}

#[test]
fn massive_feet_cycle_and_exact_jacobians() {
    let c = check_cycle(&MassiveFeet::default());
    // The swing law is not time-symmetric: the mid-stance sideways rate is no longer 0.
    assert!(
        c.midstance_splay_rate.abs() > 1e-4,
        "{:e}",
        c.midstance_splay_rate
    );
    // Heavier feet, slower and laterally less stable (the point walker: -4.07).
    assert!(
        c.lambda.0 < -4.2 && c.step_time > 0.68,
        "{:?} {}",
        c.lambda,
        c.step_time
    );
}

#[test]
fn prescribed_knee_cycle_and_exact_jacobians() {
    let w = MassiveFeet::prescribed_knee();
    let c = check_cycle(&w);
    // The knee lifts the foot clear of the floor at mid-stance; a stiff swing leg would
    // pass below it (the scuffing its guard ignores).
    let h_knee = w
        .midstance_foot_height(&c.x_star, &c.u_star, &tight())
        .unwrap();
    let stiff = MassiveFeet::default();
    let cs = cycle(&stiff, U);
    let h_stiff = stiff
        .midstance_foot_height(&cs.x_star, &cs.u_star, &tight())
        .unwrap();
    assert!(h_knee > 0.05 && h_stiff < 1e-3, "{h_knee} vs {h_stiff}");
}

#[test]
fn arc_feet_cycle_symmetry_and_lateral_radius() {
    let c = check_cycle(&ArcFeet::thesis_biped());
    // Rolling keeps time-reversal symmetry: every cycle passes mid-stance with no sideways rate.
    assert!(
        c.midstance_splay_rate.abs() < 1e-10,
        "{:e}",
        c.midstance_splay_rate
    );
    // A rounder sole sideways makes the lateral mode less unstable.
    let mut last = f64::NEG_INFINITY;
    for ry in [0.0, 0.1125, 0.3, 0.44] {
        let w = ArcFeet {
            radius_y: ry,
            ..ArcFeet::thesis_biped()
        };
        let l = cycle(&w, U).lambda.0;
        assert!(l < -1.0 && l > last, "r_y = {ry}: lambda {l} after {last}");
        last = l;
    }
}

#[test]
fn torso_cycle_and_exact_jacobians() {
    let c = check_cycle(&Torso::default());
    // E0 is kept exactly by every stride: its row of A is a unit row.
    let lin = linearize(&Torso::default(), &c.x_star, &c.u_star, &tight()).unwrap();
    for j in 0..9 {
        let want = if j == 8 { 1.0 } else { 0.0 };
        assert!((lin.a[(8, j)] - want).abs() < 1e-12);
    }
    // The upright PD's damping breaks time reversal: no symmetric mid-stance.
    assert!(
        c.midstance_splay_rate.abs() > 1e-3,
        "{:e}",
        c.midstance_splay_rate
    );
}

/// Strides of a variant and of the point walker from matching states, compared on the first
/// four components: the stride map (state and step time) and its Jacobian blocks. A variant's
/// state is the point walker's lifted ([`Walker::lift`]: for the torso `E0 = E(x)`), so its
/// Jacobian is compared along the lift, `A L` with `L = d lift / d x` (central differences of
/// the algebraic lift).
fn limit_gap<W: Walker<N, 2>, const N: usize>(
    w: &W,
    x_minus: &[f64; 4],
    xs: &[[f64; 4]],
) -> (f64, f64) {
    let pw = w.point_limit();
    let (mut gap, mut jgap): (f64, f64) = (0.0, 0.0);
    for xp in xs {
        let x = w.lift(x_minus, xp, &U);
        let a = linearize(w, &x, &U, &tight()).unwrap();
        let b = linearize(&pw, xp, &U, &tight()).unwrap();
        let lift_col = |j: usize| -> [f64; N] {
            let (mut p, mut m) = (*xp, *xp);
            p[j] += 1e-6;
            m[j] -= 1e-6;
            let (lp, lm) = (w.lift(x_minus, &p, &U), w.lift(x_minus, &m, &U));
            std::array::from_fn(|k| (lp[k] - lm[k]) / 2e-6)
        };
        for i in 0..4 {
            gap = gap.max((a.impact.x_plus[i] - b.impact.x_plus[i]).abs());
            for j in 0..4 {
                let col = lift_col(j);
                let al: f64 = (0..N).map(|k| a.a[(i, k)] * col[k]).sum();
                jgap = jgap.max((al - b.a[(i, j)]).abs());
            }
            for j in 0..2 {
                jgap = jgap.max((a.b[(i, j)] - b.b[(i, j)]).abs());
            }
        }
        gap = gap.max((a.impact.t - b.impact.t).abs());
    }
    (gap, jgap)
}

/// Today's cycle and states around it, and the state before its impact (for the lift).
fn around() -> ([f64; 4], Vec<[f64; 4]>) {
    let pc = cycle(&SimpleWalker::default(), U);
    let xs = [(0.0, 0.0), (0.05, 0.02), (-0.04, -0.03)]
        .iter()
        .map(|&(dh, ds)| {
            let mut xp = pc.x_star;
            xp[1] += dh;
            xp[3] += ds;
            xp
        })
        .collect();
    (pc.x_minus, xs)
}

/// The stride map and its exact Jacobian to 1e-8. The swing law's smooth steps have large
/// higher derivatives, which enter the Jacobian of the feet's forces times `m_f`: at
/// `m_f = 1e-9` the Jacobian blocks still differ by 1e-7 (the stride by 4e-9), so the foot
/// mass is taken at 1e-11.
#[test]
fn each_variant_tends_to_todays_walker() {
    let (xm, xs) = around();
    let check = |name: &str, (gap, jgap): (f64, f64)| {
        assert!(
            gap < 1e-8 && jgap < 1e-8,
            "{name}: gap {gap:e}, Jacobian gap {jgap:e}"
        );
    };
    // Foot mass -> 0, with or without the knee.
    for kf in [0.0, 0.8] {
        let w = MassiveFeet {
            foot_mass: 1e-11,
            knee_flexion: kf,
            ..Default::default()
        };
        check(&format!("m_f -> 0 (knee {kf})"), limit_gap(&w, &xm, &xs));
    }
    // Foot radii -> 0 (the Jacobian converges like 17 r_x).
    let w = ArcFeet {
        radius_x: 1e-10,
        radius_y: 5e-11,
        ..ArcFeet::thesis_biped()
    };
    check("r -> 0", limit_gap(&w, &xm, &xs));
    // Massless torso.
    let w = Torso {
        torso_mass: 1e-9,
        ..Default::default()
    };
    check("m_t -> 0", limit_gap(&w, &xm, &xs));
    // And the convergence is first order in the parameter, as a perturbation should be.
    let gap_at = |mf: f64| {
        let w = MassiveFeet {
            foot_mass: mf,
            ..Default::default()
        };
        limit_gap(&w, &xm, &xs[..1]).0
    };
    let ratio = gap_at(2e-4) / gap_at(1e-4);
    assert!((ratio - 2.0).abs() < 0.05, "ratio {ratio}");
}

#[test]
fn stiff_knee_is_the_massive_feet_walker() {
    let stiff = MassiveFeet::default();
    let knee = MassiveFeet {
        knee_flexion: 1e-9,
        ..MassiveFeet::default()
    };
    let c = cycle(&stiff, U);
    let a = stiff.step(&c.x_star, &U, &tight()).unwrap();
    let b = knee.step(&c.x_star, &U, &tight()).unwrap();
    let gap = (0..7)
        .map(|i| (a.x_plus[i] - b.x_plus[i]).abs())
        .fold(0.0, f64::max);
    assert!(gap < 1e-8, "stiff knee: gap {gap:e}");
}

/// The swing law is a virtual constraint and the rolling contact does no work: the energy is
/// conserved along a step, and the balanced push-off makes the next step start with it.
#[test]
fn energy_is_conserved_through_the_step_and_the_impact() {
    fn along<W: Walker<N, 2>, const N: usize>(w: &W) {
        let c = cycle(w, U);
        let mut x0 = c.x_star;
        x0[3] += 0.02;
        let e0 = w.energy(&x0, &U);
        let mut drift: f64 = 0.0;
        let mut obs = |_t: f64, s: &[f64; N]| drift = drift.max((w.energy(s, &U) - e0).abs());
        let imp = w.step_observed(&x0, &U, &tight(), 0.01, &mut obs).unwrap();
        let jump = (w.energy(&imp.x_plus, &U) - e0).abs();
        assert!(
            drift < 1e-10 && jump < 1e-10,
            "{}: drift {drift:e}, impact {jump:e}",
            w.model_name()
        );
    }
    along(&MassiveFeet::default());
    along(&MassiveFeet::prescribed_knee());
    along(&ArcFeet::thesis_biped());
    // The torso's PD does work in a step; the push-off gives back exactly what E0 asks.
    let w = Torso::default();
    let c = cycle(&w, U);
    let mut x0 = c.x_star;
    x0[3] += 0.02;
    let imp = w.step(&x0, &U, &tight()).unwrap();
    assert!((w.energy(&imp.x_plus, &U) - x0[8]).abs() < 1e-10);
    assert!((w.energy(&imp.x_minus, &U) - x0[8]).abs() > 1e-4);
}

#[test]
fn bad_variant_parameters_are_named_errors() {
    let e = find_cycle(
        &ArcFeet {
            radius_y: 0.5,
            radius_x: 0.45,
            ..ArcFeet::thesis_biped()
        },
        U,
        SpeedSpec::HipRate(HD),
        &CycleOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("sagittal foot radius"), "{e}");
    let e = MassiveFeet {
        foot_mass: -1.0,
        ..Default::default()
    }
    .validated()
    .unwrap_err();
    assert!(
        e.to_string().contains("foot mass") && e.to_string().contains("-1"),
        "{e}"
    );
    let e = Torso {
        upright_frequency: 1.0,
        ..Default::default()
    }
    .validated()
    .unwrap_err();
    assert!(e.to_string().contains("upright frequency"), "{e}");
}

/// The passive knee: the cycle to 1e-11 through two events a step (knee strike, heel
/// strike), its exact Jacobians (saltation at both) against central differences to 1e-7; the
/// knee flexes, strikes its lock before the heel strike, and the strike takes energy.
#[test]
fn passive_knee_cycle_and_exact_jacobians() {
    let w = KneedWalker::default();
    let c = check_cycle(&w);
    let k = w.knee_swing(&c.x_star, &c.u_star).unwrap();
    eprintln!(
        "kneed cycle: lambda {:?}, speed {:.4}, step time {:.4}, residual {:e}, {k:?}",
        c.lambda, c.speed, c.step_time, c.residual
    );
    assert!(
        k.peak_flexion > 0.05 && k.lock_fraction > 0.3 && k.lock_fraction < 1.0 && k.loss > 0.0,
        "{k:?}"
    );
    // At the impact the knee is locked and remembers what its strike took.
    let imp = w.step(&c.x_star, &c.u_star, &tight()).unwrap();
    assert_eq!(imp.x_minus[knee::MODE], 1.0);
    assert!((imp.x_minus[knee::KNEE_LOSS] - k.loss).abs() < 1e-9);
}

/// Energy is conserved while the knee swings free and while it is locked; the knee strike is
/// inelastic (the loss is the Schur complement of the mass matrix times kappa_dot^2 / 2, > 0)
/// and keeps the stance angles' generalized momenta; the push-off returns it, so the energy
/// plus the stored loss is invariant through the whole stride.
#[test]
fn knee_strike_takes_energy_the_push_off_returns() {
    let w = KneedWalker::default();
    let c = cycle(&w, U);
    let mut x0 = c.x_star;
    x0[3] += 0.02;
    let e0 = w.energy(&x0, &U);
    let (mut drift, mut before_lock, mut after_lock) = (0.0_f64, f64::NAN, f64::NAN);
    let mut last = x0;
    let mut obs = |_t: f64, s: &[f64; 11]| {
        drift = drift.max((w.family_invariant(s, &U) - e0).abs());
        if s[knee::MODE] == 1.0 && last[knee::MODE] == 0.0 {
            before_lock = w.energy(&last, &U);
            after_lock = w.energy(s, &U);
        }
        last = *s;
    };
    let imp = w.step_observed(&x0, &U, &tight(), 0.005, &mut obs).unwrap();
    assert!(drift < 1e-10, "invariant drift {drift:e}");
    let loss = imp.x_minus[knee::KNEE_LOSS];
    assert!(loss > 1e-5, "knee loss {loss:e}");
    assert!(
        ((before_lock - after_lock) - loss).abs() < 1e-10,
        "{before_lock} -> {after_lock}, stored {loss}"
    );
    assert!((w.energy(&imp.x_plus, &U) - e0).abs() < 1e-10);
}

/// A knee locked from lift-off is the massive-feet walker (the same stride to round-off); a
/// stiffer knee spring tends to it (the knee strikes sooner, with less flexion), and a
/// massless shank is today's walker to 1e-8.
#[test]
fn locked_and_stiff_knee_tend_to_the_massive_feet_walker() {
    let legs = MassiveFeet::default();
    let w = KneedWalker {
        legs,
        knee_stiffness: 0.0,
    };
    let c = cycle(&legs, U);
    let mut x = w.lift(&[0.0; 4], &[0.0; 4], &U);
    x[..7].copy_from_slice(&c.x_star);
    x[knee::MODE] = 1.0;
    let a = legs.step(&c.x_star, &U, &tight()).unwrap();
    let b = w.step(&x, &U, &tight()).unwrap();
    let gap = (0..7)
        .map(|i| (a.x_plus[i] - b.x_plus[i]).abs())
        .fold((a.t - b.t).abs(), f64::max);
    // The same equations on a longer state: the integrator's step choice differs slightly.
    assert!(gap < 1e-10, "locked knee: gap {gap:e}");
    // The spring: the gap to the massive-feet stride shrinks with the stiffness.
    let (xm4, xp4): ([f64; 4], [f64; 4]) = (
        c.x_minus[..4].try_into().unwrap(),
        c.x_star[..4].try_into().unwrap(),
    );
    x[knee::MODE] = w.lift(&xm4, &xp4, &U)[knee::MODE];
    let gap_at = |k: f64| {
        let w = KneedWalker {
            legs,
            knee_stiffness: k,
        };
        let s = w.step(&x, &U, &tight()).unwrap();
        (0..4)
            .map(|i| (a.x_plus[i] - s.x_plus[i]).abs())
            .fold(0.0, f64::max)
    };
    let gaps: Vec<f64> = [10.0, 100.0, 1000.0, 10000.0]
        .iter()
        .map(|&k| gap_at(k))
        .collect();
    eprintln!("stiff knee: gaps to the massive-feet stride {gaps:?}");
    assert!(
        gaps.windows(2).all(|g| g[1] < 0.1 * g[0]) && gaps[3] < 1e-5,
        "{gaps:?}"
    );
    // A massless shank is held straight: today's walker. (The limit m_f -> 0 is not: the
    // shank's pendulum keeps its timing whatever its mass, and from today's cycle, a shorter
    // step, the foot lands before the knee has locked, an early landing.)
    let (xm, xs) = around();
    let w = KneedWalker {
        legs: MassiveFeet {
            foot_mass: 0.0,
            ..legs
        },
        knee_stiffness: 0.0,
    };
    let (g, jg) = limit_gap(&w, &xm, &xs);
    eprintln!("massless shank: gap {g:e}, Jacobian gap {jg:e}");
    assert!(
        g < 1e-8 && jg < 1e-8,
        "m_f -> 0: gap {g:e}, Jacobian gap {jg:e}"
    );
}

fn bisect() -> Torso {
    Torso {
        rule: TorsoRule::Bisect,
        ..Default::default()
    }
}

/// The bisecting-angle rule: the cycle to 1e-11, its exact Jacobians (the flow now depends on
/// the placement after mid-stance, so `B` carries the input sensitivity) against central
/// differences to 1e-7; before mid-stance it is the upright PD (the same flow), after it the
/// torso leans with the legs' bisector, which is upright again at the impact.
#[test]
fn bisecting_torso_cycle_and_exact_jacobians() {
    let w = bisect();
    let c = check_cycle(&w);
    let pd = cycle(&Torso::default(), U);
    eprintln!(
        "bisect torso: lambda {:?}, speed {:.4}, step time {:.4}, mid-stance phi_splay_dot {:+.2e}, \
         residual {:e}; PD: lambda {:?}, mid-stance {:+.2e}",
        c.lambda, c.speed, c.step_time, c.midstance_splay_rate, c.residual, pd.lambda,
        pd.midstance_splay_rate
    );
    // The same flow as the PD before mid-stance, another one after it.
    let mut x = c.x_star;
    x[0] = -0.1;
    assert_eq!(w.flow(&x, &U), Torso::default().flow(&x, &U));
    x[0] = 0.1;
    let (fb, fp) = (w.flow(&x, &U), Torso::default().flow(&x, &U));
    assert!((fb[5] - fp[5]).abs() > 1e-3, "{fb:?} vs {fp:?}");
    // The target is the legs' bisector: upright at a symmetric impact (h = -u1, s = u2).
    let mut xi = c.x_star;
    xi[0] = -U[0];
    xi[2] = U[1];
    let t = w.target(&xi, &U);
    assert!(t[0].abs() < 1e-15 && t[2].abs() < 1e-15, "{t:?}");
    // A different cycle from the PD's, and still not symmetric at mid-stance: the damping
    // before mid-stance is the PD's, which breaks time reversal.
    assert!((c.lambda.0 - pd.lambda.0).abs() > 1e-4);
    assert!(
        c.midstance_splay_rate.abs() > 1e-3,
        "{:e}",
        c.midstance_splay_rate
    );
}

/// The massless-torso limit of the bisecting rule is today's walker to 1e-8 (its torque
/// scales with the torso's inertia, like the PD's). The bisector's smooth step has large
/// higher derivatives (as the massive-feet swing law's), which enter the Jacobian times
/// `m_t`: at `m_t = 1e-9` the Jacobian blocks differ by 1.4e-8, so it is taken at 1e-10.
#[test]
fn massless_bisecting_torso_is_todays_walker() {
    let (xm, xs) = around();
    let w = Torso {
        torso_mass: 1e-10,
        ..bisect()
    };
    let (gap, jgap) = limit_gap(&w, &xm, &xs);
    eprintln!("bisect m_t -> 0: gap {gap:e}, Jacobian gap {jgap:e}");
    assert!(
        gap < 1e-8 && jgap < 1e-8,
        "gap {gap:e}, Jacobian gap {jgap:e}"
    );
}
