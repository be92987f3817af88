//! Event location on a bouncing ball with a stiff linear floor, where every crossing time
//! is known in closed form.

use std::ops::ControlFlow;

use nalgebra::DVector;
use strider_stiff::{integrate, Crossing, Method, Options, StiffSystem, Stop};

const G: f64 = 9.81;
const M: f64 = 0.3;
const K: f64 = 1e4;
const Z0: f64 = 0.5;
const MARK: f64 = 0.25;

/// y = [z, vz]. Flight: z'' = −g. Contact (a mode, switched at events): z'' = −g − k z / m.
/// Events: 0 = z (falling in flight, rising in contact), 1 = z − MARK (rising only).
struct Ball {
    in_contact: bool,
}

impl StiffSystem for Ball {
    fn dim(&self) -> usize {
        2
    }
    fn is_autonomous(&self) -> bool {
        true
    }
    fn rhs(&mut self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        dy[0] = y[1];
        dy[1] = -G - if self.in_contact { K * y[0] / M } else { 0.0 };
    }
    fn n_events(&self) -> usize {
        2
    }
    fn events(&mut self, _t: f64, y: &DVector<f64>, out: &mut [f64]) {
        out[0] = y[0];
        out[1] = y[0] - MARK;
    }
    fn event_direction(&self, index: usize) -> Crossing {
        match (index, self.in_contact) {
            (0, false) => Crossing::Falling,
            _ => Crossing::Rising,
        }
    }
}

#[test]
fn bounce_times_are_located_to_1e_10() {
    // Closed-form crossing times.
    let t_impact = (2.0 * Z0 / G).sqrt();
    let v_in = G * t_impact;
    let omega = (K / M).sqrt();
    let e = M * G / K;
    let t_liftoff =
        t_impact + (2.0 * std::f64::consts::PI - 2.0 * (v_in / (omega * e)).atan()) / omega;
    let t_mark = t_liftoff + (v_in - (v_in * v_in - 2.0 * G * MARK).sqrt()) / G;
    let t_impact2 = t_liftoff + 2.0 * v_in / G;
    let expected = [(0, t_impact), (0, t_liftoff), (1, t_mark), (0, t_impact2)];

    for method in Method::ALL {
        let mut ball = Ball { in_contact: false };
        let mut t = 0.0;
        let mut y = DVector::from_vec(vec![Z0, 0.0]);
        let mut opts = Options {
            method,
            rtol: 1e-11,
            atol: 1e-13,
            ..Options::default()
        };
        for &(want_index, want_t) in &expected {
            let mut last_t1 = t;
            let mut monotone = true;
            let res = integrate(&mut ball, t, &y, 1.0, &opts, |s| {
                monotone &= s.t0() >= last_t1 - 1e-15 && s.t1() >= s.t0();
                last_t1 = s.t1();
                ControlFlow::Continue(())
            })
            .unwrap();
            let Stop::Event {
                index,
                t: te,
                y: ye,
                direction,
            } = &res.stop
            else {
                panic!(
                    "{method:?}: expected an event near {want_t}, got {:?}",
                    res.stop
                )
            };
            eprintln!("{method:?}: event {index} {direction:?} at {te:.15} (exact {want_t:.15}, error {:.1e}), {:?}", te - want_t, res.stats);
            assert_eq!(*index, want_index);
            assert!(
                (te - want_t).abs() < 1e-10,
                "{method:?}: event {index} at {te}, exact {want_t}"
            );
            assert!(
                monotone && last_t1 == *te,
                "observer saw the step cut at the event"
            );
            // Restart on the far side of the root: the event function already has its new sign.
            if *index == 0 {
                assert!(
                    if ball.in_contact {
                        ye[0] >= 0.0
                    } else {
                        ye[0] <= 0.0
                    },
                    "{ye}"
                );
                ball.in_contact = !ball.in_contact;
            }
            t = *te;
            y = ye.clone();
            opts.h0 = Some(res.h_next);
        }
    }
}

#[test]
fn direction_filter_and_no_retrigger_on_restart() {
    // From rest at the mark, falling: event 1 (rising only) must not fire on the way down.
    let mut ball = Ball { in_contact: false };
    let y0 = DVector::from_vec(vec![MARK, 0.0]);
    let opts = Options::default();
    let res = integrate(&mut ball, 0.0, &y0, 1.0, &opts, |_| {
        ControlFlow::Continue(())
    })
    .unwrap();
    let Stop::Event { index, t, .. } = res.stop else {
        panic!("{:?}", res.stop)
    };
    assert_eq!(index, 0);
    assert!((t - (2.0 * MARK / G).sqrt()).abs() < 1e-9);
    // g_1 is exactly zero at t0 and leaves zero: no event from the starting point itself.
}

#[test]
fn observer_can_interrupt_and_streams_dense_output() {
    let mut ball = Ball { in_contact: false };
    let y0 = DVector::from_vec(vec![Z0, 0.0]);
    let mut n = 0;
    let mut worst: f64 = 0.0;
    let mut y = DVector::zeros(2);
    let opts = Options {
        rtol: 1e-8,
        atol: 1e-10,
        max_step: 0.01,
        ..Options::default()
    };
    let res = integrate(&mut ball, 0.0, &y0, 1.0, &opts, |s| {
        n += 1;
        let tm = 0.5 * (s.t0() + s.t1());
        s.eval(tm, &mut y);
        worst = worst.max((y[0] - (Z0 - 0.5 * G * tm * tm)).abs());
        if n == 5 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap();
    assert!(
        matches!(res.stop, Stop::Interrupted { .. }),
        "{:?}",
        res.stop
    );
    assert_eq!(res.stats.steps, 5);
    assert!(res.t() <= 0.05 + 1e-15, "max_step respected");
    assert!(
        worst < 1e-12,
        "dense output of a quadratic is exact up to rounding: {worst:e}"
    );
}
