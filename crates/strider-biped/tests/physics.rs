//! The biped's physics against what the force laws and mechanics predict.

use std::ops::ControlFlow;

use nalgebra::{DVector, Matrix3, Vector3};
use strider_biped::scenarios::{run_scenario, Scenario};
use strider_biped::sim::{SimEnd, SimEvent, Simulation, SimulationOptions};
use strider_biped::{Biped, BipedConfig, Drive, Joint, KneeLock, Mode, Side, NQ, NV};
use strider_contact::{contact_force, ContactPoint, Ellipsoid, FloorParams, FloorShape};
use strider_multibody::{
    aba, forward_kinematics, BodyDesc, Data, Force, Inertia, JointKind, ModelBuilder, SE3,
};
use strider_stiff::{integrate, Options, StiffSystem, Stop};

fn go() -> impl FnMut(&strider_biped::sim::Sample) -> ControlFlow<()> {
    |_| ControlFlow::Continue(())
}

#[test]
fn dropped_biped_rests_at_the_penetration_of_its_weight() {
    for n in [1.0, 1.5] {
        let mut config = BipedConfig::default();
        config.floor.n = n;
        let weight = config.total_mass() * config.gravity;
        let expected = config.floor.static_penetration(weight / 2.0);
        let biped = Biped::new(config).unwrap();
        let s = run_scenario(
            biped,
            Scenario::Drop,
            1.5,
            &SimulationOptions::default(),
            go(),
        )
        .unwrap();
        assert!(s.fell.is_none());
        for side in 0..2 {
            let rel = (s.penetration[side] - expected).abs() / expected;
            assert!(
                rel < 0.05,
                "n = {n}: penetration {} vs {expected}",
                s.penetration[side]
            );
            assert!((s.normal_force[side] - weight / 2.0).abs() < 0.05 * weight / 2.0);
        }
        // Both feet land at the free-fall time from 5 cm, located on the dense output.
        let t_fall = (2.0 * 0.05 / 9.81f64).sqrt();
        let touchdowns: Vec<f64> = s
            .events
            .iter()
            .filter_map(|e| match e {
                SimEvent::Contact { t, .. } => Some(*t),
                _ => None,
            })
            .collect();
        assert_eq!(touchdowns.len(), 2, "{:?}", s.events);
        for t in touchdowns {
            assert!(
                (t - t_fall).abs() < 1e-6,
                "touchdown at {t}, free fall {t_fall}"
            );
        }
        // The floor dissipated the impact: energy went down.
        assert!(s.energy_end < s.energy_start);
    }
}

/// A foot-shaped ellipsoid block on the floor, free-floating, with its rotational inertia
/// scaled up 1e6-fold so it slides without rocking: the friction law alone decides where it stops.
struct SlidingFoot {
    model: strider_multibody::Model,
    data: Data,
    foot: Ellipsoid,
    floor: FloorParams,
    q: DVector<f64>,
    v: DVector<f64>,
    tau: DVector<f64>,
    f: Vec<Force>,
}

impl StiffSystem for SlidingFoot {
    fn dim(&self) -> usize {
        13
    }
    fn is_autonomous(&self) -> bool {
        true
    }
    fn rhs(&mut self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        self.q.copy_from(&y.rows(0, 7));
        self.v.copy_from(&y.rows(7, 6));
        let n = self.q.rows(3, 4).norm();
        for k in 3..7 {
            self.q[k] /= n;
        }
        forward_kinematics(&self.model, &mut self.data, &self.q, &self.v).unwrap();
        let pose = self.data.o_m_i[0];
        let r = pose.rotation;
        let tw = self.data.v[0];
        let c = ContactPoint::locate(
            &self.foot,
            &pose.translation,
            &r,
            &(r * tw.linear),
            &(r * tw.angular),
            &FloorShape::default(),
        );
        let w = r * tw.angular;
        let cf = contact_force(&self.floor, &c, w.z);
        self.f[0] = Force {
            linear: r.transpose() * cf.force(),
            angular: r.transpose() * cf.torque_about(&c.point, &pose.translation),
        };
        let a = aba(
            &self.model,
            &mut self.data,
            &self.q,
            &self.v,
            &self.tau,
            &self.f,
        )
        .unwrap();
        let qd = strider_multibody::configuration::q_dot(&self.model, &self.q, &self.v).unwrap();
        dy.rows_mut(0, 7).copy_from(&qd);
        dy.rows_mut(7, 6).copy_from(a);
    }
}

#[test]
fn sliding_foot_stops_where_the_friction_law_says() {
    let floor = FloorParams::default();
    let (m, g) = (0.2, 9.81);
    let mut b = ModelBuilder::new(Vector3::new(0.0, 0.0, -g));
    b.add_body(BodyDesc {
        name: "foot".into(),
        parent: None,
        joint: JointKind::FreeFlyer,
        placement: SE3::identity(),
        inertia: Inertia {
            mass: m,
            lever: Vector3::zeros(),
            rotational: Matrix3::from_diagonal(&Vector3::new(325.0, 1000.0, 1125.0)),
        },
    })
    .unwrap();
    let model = b.build().unwrap();
    let foot = Ellipsoid::new(0.15, 0.075, 0.05).unwrap();
    let d0 = floor.static_penetration(m * g);
    let mut sys = SlidingFoot {
        data: Data::new(&model),
        model,
        foot,
        floor,
        q: DVector::zeros(7),
        v: DVector::zeros(6),
        tau: DVector::zeros(6),
        f: vec![Force::zero()],
    };
    let v0 = 0.5;
    let mut y0 = DVector::zeros(13);
    y0[2] = 0.05 - d0;
    y0[6] = 1.0;
    y0[7] = v0;
    let opts = Options {
        rtol: 1e-8,
        atol: 1e-10,
        max_step: 0.01,
        ..Options::default()
    };
    let run = integrate(
        &mut sys,
        0.0,
        &y0,
        0.5,
        &opts,
        |_| ControlFlow::Continue(()),
    )
    .unwrap();
    let Stop::End { y, .. } = run.stop else {
        panic!("{:?}", run.stop)
    };
    // The law integrated by hand: m dv/dt = -F_N c(v) with F_N = m g, so the distance is
    // the integral of v / (g c(v)) dv from 0 to v0 (finite: c(v) ~ v mu_st / v_sl near 0).
    let n = 200_000;
    let mut dist = 0.0;
    for k in 0..n {
        let v = v0 * (k as f64 + 0.5) / n as f64;
        dist += v / (g * floor.friction_coefficient(v)) * (v0 / n as f64);
    }
    let rel = (y[0] - dist).abs() / dist;
    eprintln!(
        "sliding foot: {:.6} m, friction law {:.6} m ({rel:.2e})",
        y[0], dist
    );
    assert!(rel < 0.01, "slid {:.6} m, friction law {:.6} m", y[0], dist);
    // And it has stopped (creep of a loaded foot is far below this).
    assert!(y[7].abs() < 1e-6, "still sliding at {} m/s", y[7]);
}

#[test]
fn results_converge_as_the_tolerance_tightens() {
    // The stand scenario's state at 0.5 s, against a tight reference.
    let state = |rtol: f64| {
        let biped = Biped::new(BipedConfig::default()).unwrap();
        let (q, v, mode) = biped.scenario(Scenario::Stand);
        let settings = SimulationOptions::default().with_rtol(rtol);
        let mut sim = Simulation::new(biped, &q, &v, mode, &settings).unwrap();
        // Knock it so the state is far from rest.
        sim.y[NQ + 4] = 0.5;
        assert_eq!(sim.advance(0.5, go()).unwrap(), SimEnd::Reached);
        sim.y.clone()
    };
    let reference = state(1e-11);
    let tols = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8];
    let errs: Vec<f64> = tols
        .iter()
        .map(|&t| (state(t) - &reference).amax())
        .collect();
    for w in errs.windows(2) {
        assert!(w[1] < w[0], "errors do not shrink: {errs:?}");
    }
    // Error proportional to tol^p with p near 1 for a controller of the local error.
    let p = (errs[0] / errs[4]).log10() / 4.0;
    eprintln!("convergence: errors {errs:?} at rtol {tols:?}; exponent {p:.2}");
    assert!(p > 0.6 && p < 1.4, "observed exponent {p}, errors {errs:?}");
    assert!(errs[4] < 1e-5, "{errs:?}");
}

#[test]
fn without_floor_and_damping_energy_is_conserved() {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let tight = SimulationOptions::default().with_rtol(1e-9);
    let mut q = biped.standing_q(0.0).as_slice().to_vec();
    for (j, a) in [0.3, 0.1, 0.5, -0.2, -0.4, 0.05, 0.8, 0.3]
        .iter()
        .enumerate()
    {
        q[7 + j] = *a;
    }
    let mut v = vec![0.0; NV];
    v[3] = 0.4;
    v[5] = -0.7;
    v[6] = 2.0;
    v[10] = -1.0;
    let mode = Mode {
        floors: [strider_contact::FloorSwitch::default(); 2],
        ..Mode::default()
    };
    // Knee end stops are dissipative; move their range out of reach for this test.
    let mut sim = Simulation::new(biped, &q, &v, mode, &tight).unwrap();
    sim.biped.config.joints.knee_range = [-10.0, 10.0];
    sim.fall_height = -1e9;
    let e0 = sim.energy().total();
    assert_eq!(sim.advance(2.0, go()).unwrap(), SimEnd::Reached);
    let e1 = sim.energy().total();
    assert!(((e1 - e0) / e0).abs() < 1e-6, "energy {e0} -> {e1}");
    let quat: f64 = sim.y.rows(3, 4).norm();
    assert!((quat - 1.0).abs() < 1e-9, "|quat| = {quat}");
}

#[test]
fn knee_lock_engages_at_full_extension_and_holds() {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let mut q = biped.standing_q(0.0).as_slice().to_vec();
    let knee = Biped::q_index(Joint::Knee.of(Side::Left));
    q[knee] = 0.6;
    let v = vec![0.0; NV];
    let mut mode = Mode {
        floors: [strider_contact::FloorSwitch::default(); 2],
        ..Mode::default()
    };
    // Hold everything but the left knee, which falls open under gravity? No: with the
    // torso held upright the lower leg hangs, so drive the knee towards extension.
    for j in 0..8 {
        mode.drives[j] = Drive::Hold {
            angle: q[7 + j],
            gains: biped.config.joints.hold,
        };
    }
    mode.drives[Joint::Knee.of(Side::Left)] = Drive::Pd {
        setpoint: -0.5,
        gains: strider_biped::Gains { kp: 20.0, kd: 0.5 },
    };
    mode.knee_locks[0] = KneeLock {
        locked: true,
        engaged: false,
    };
    let mut sim = Simulation::new(biped, &q, &v, mode, &SimulationOptions::default()).unwrap();
    sim.fall_height = -1e9;
    let mut knee_track = Vec::new();
    sim.advance(1.0, |s| {
        knee_track.push((s.t, s.q[knee]));
        ControlFlow::Continue(())
    })
    .unwrap();
    let t_lock = sim
        .events
        .iter()
        .find_map(|e| match e {
            SimEvent::KneeLocked {
                side: Side::Left,
                t,
            } => Some(*t),
            _ => None,
        })
        .expect("the lock engaged");
    assert!(sim.mode.knee_locks[0].engaged);
    // Before the lock the knee was above zero; after it, held near zero (within the
    // stiff hold's deflection under the PD that keeps pushing).
    assert!(knee_track
        .iter()
        .filter(|(t, _)| *t < t_lock - 1e-3)
        .all(|(_, k)| *k > 0.0));
    let after: Vec<f64> = knee_track
        .iter()
        .filter(|(t, _)| *t > t_lock + 0.2)
        .map(|(_, k)| *k)
        .collect();
    assert!(!after.is_empty());
    assert!(after.iter().all(|k| k.abs() < 2e-3), "{:?}", &after[..5]);
}

#[test]
fn deferred_switch_on_waits_until_the_foot_is_out() {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    // Sunk 2 cm into the floor with both floors off, then switched on: no force until out.
    let q = biped.standing_q(0.02).as_slice().to_vec();
    let mut v = vec![0.0; NV];
    v[2] = 1.0; // rising
    let mut mode = Mode::default();
    for j in 0..8 {
        mode.drives[j] = Drive::Hold {
            angle: q[7 + j],
            gains: biped.config.joints.hold,
        };
    }
    mode.floors = [strider_contact::FloorSwitch::default(); 2];
    mode.floors[0].request(true, 0.02);
    mode.floors[1].request(true, 0.02);
    let mut sim = Simulation::new(biped, &q, &v, mode, &SimulationOptions::default()).unwrap();
    assert!(!sim.mode.floors[0].active && sim.mode.floors[0].armed);
    let mut forces_while_in = 0.0f64;
    sim.advance(0.06, |s| {
        if let Some(c) = s.feet[0].contact {
            if c.penetration > 0.0 {
                forces_while_in = forces_while_in.max(s.feet[0].force.normal);
            }
        }
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!(forces_while_in, 0.0);
    assert!(
        sim.mode.floors[0].active,
        "switch-on completed once the foot was out"
    );
    let on = sim
        .events
        .iter()
        .find_map(|e| match e {
            SimEvent::FloorOn {
                side: Side::Left,
                t,
            } => Some(*t),
            _ => None,
        })
        .unwrap();
    // Rising at 1 m/s against gravity from 2 cm deep: out when 0.02 = t - g t^2 / 2.
    let t_out = (1.0 - (1.0f64 - 2.0 * 9.81 * 0.02).sqrt()) / 9.81;
    assert!(
        (on - t_out).abs() < 1e-4,
        "switched on at {on}, foot out at {t_out}"
    );
}

#[test]
fn bad_states_are_errors_not_nan() {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let q = biped.standing_q(0.0).as_slice().to_vec();
    let mut bad = q.clone();
    bad[9] = f64::NAN;
    let e = Simulation::new(
        biped.clone(),
        &bad,
        &[0.0; NV],
        Mode::default(),
        &SimulationOptions::default(),
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("q[9]"), "{e}");
    let mut bad = q.clone();
    bad[6] = 2.0;
    let e = Simulation::new(
        biped.clone(),
        &bad,
        &[0.0; NV],
        Mode::default(),
        &SimulationOptions::default(),
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("quaternion"), "{e}");
    let e = Simulation::new(
        biped,
        &q[..10],
        &[0.0; NV],
        Mode::default(),
        &SimulationOptions::default(),
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("exactly 15"), "{e}");
}

#[test]
fn the_method_follows_the_tolerance_and_a_looser_velocity_atol_keeps_the_result() {
    use strider_stiff::Method;
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let (q, v, mode) = biped.scenario(Scenario::Drop);
    let run = |settings: SimulationOptions| {
        let mut sim = Simulation::new(biped.clone(), &q, &v, mode, &settings).unwrap();
        assert_eq!(sim.advance(0.6, go()).unwrap(), SimEnd::Reached);
        (sim.method(), sim.y.clone())
    };
    let tight = SimulationOptions::default().with_rtol(1e-8);
    let (loose_method, _) = run(SimulationOptions::default());
    let (tight_method, y) = run(tight);
    let (_, y_scaled) = run(SimulationOptions {
        velocity_atol_scale: 100.0,
        ..tight
    });
    // `auto`: RODAS4 at the default rtol 1e-6, Radau5 at 1e-8.
    assert_eq!(
        (loose_method, tight_method),
        (Method::Rodas4, Method::Radau5)
    );
    // Velocities weighed by one longest step (10 ms): the state through the drop's
    // impacts agrees with the evenly weighted run to the tolerance's order.
    let dq = (0..NQ)
        .map(|i| (y[i] - y_scaled[i]).abs())
        .fold(0.0, f64::max);
    let dv = (NQ..NQ + NV)
        .map(|i| (y[i] - y_scaled[i]).abs())
        .fold(0.0, f64::max);
    assert!(dq < 1e-7 && dv < 1e-5, "dq {dq:e}, dv {dv:e}");
    for bad in [0.5, f64::NAN, 1e5] {
        let e = SimulationOptions {
            velocity_atol_scale: bad,
            ..tight
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("velocity_atol_scale"), "{e}");
    }
}
