//! Bad input is an error naming the value; numerical trouble is a clean stop with a reason.

use std::time::Instant;

use nalgebra::{DMatrix, DVector};
use strider_stiff::{
    integrate, no_observer, IntegrationFailure, Method, Options, OptionsError, StiffSystem, Stop,
};

/// y' = y² from y(0) = 1 (blows up at t = 1), or NaN everywhere / after `nan_after`.
struct Blowup {
    nan_always: bool,
    nan_after: f64,
    nan_jacobian: bool,
}

impl StiffSystem for Blowup {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        dy[0] = if self.nan_always || t > self.nan_after {
            f64::NAN
        } else {
            y[0] * y[0]
        };
    }
    fn jacobian(
        &mut self,
        _t: f64,
        y: &DVector<f64>,
        _f: &DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> bool {
        j[(0, 0)] = if self.nan_jacobian {
            f64::NAN
        } else {
            2.0 * y[0]
        };
        true
    }
}

fn sys() -> Blowup {
    Blowup {
        nan_always: false,
        nan_after: f64::INFINITY,
        nan_jacobian: false,
    }
}

fn one() -> DVector<f64> {
    DVector::from_element(1, 1.0)
}

#[test]
fn finite_time_blowup_stops_cleanly() {
    for method in Method::ALL {
        let start = Instant::now();
        let opts = Options {
            method,
            ..Options::default()
        };
        let res = integrate(&mut sys(), 0.0, &one(), 2.0, &opts, no_observer).unwrap();
        let Stop::Failure { reason, t, y } = &res.stop else {
            panic!("{method:?}: {:?}", res.stop)
        };
        eprintln!(
            "{method:?}: {reason} (t = {t}, y = {}), {:?}",
            y[0], res.stats
        );
        // Near the pole a linearly implicit step may hop a hair past t = 1 before overflowing.
        assert!(*t < 1.001 && *t > 0.99, "stopped at {t}");
        assert!(y[0].is_finite());
        assert!(start.elapsed().as_secs_f64() < 1.0 && res.stats.steps < 100_000);
    }
}

#[test]
fn non_finite_rhs_at_the_start_stops_at_once() {
    let mut s = Blowup {
        nan_always: true,
        ..sys()
    };
    let res = integrate(&mut s, 0.0, &one(), 1.0, &Options::default(), no_observer).unwrap();
    assert!(
        matches!(
            res.stop,
            Stop::Failure {
                reason: IntegrationFailure::NonFiniteRhs { t: 0.0, index: 0 },
                ..
            }
        ),
        "{:?}",
        res.stop
    );
    assert_eq!(res.stats.steps, 0);
    let msg = match &res.stop {
        Stop::Failure { reason, .. } => reason.to_string(),
        _ => unreachable!(),
    };
    assert!(msg.contains("non-finite"), "{msg}");
}

#[test]
fn non_finite_rhs_past_a_time_stops_with_the_reason() {
    for method in Method::ALL {
        let mut s = Blowup {
            nan_after: 0.5,
            ..sys()
        };
        let y0 = DVector::from_element(1, 0.1);
        let opts = Options {
            method,
            ..Options::default()
        };
        let res = integrate(&mut s, 0.0, &y0, 1.0, &opts, no_observer).unwrap();
        let Stop::Failure { reason, t, .. } = &res.stop else {
            panic!("{:?}", res.stop)
        };
        eprintln!("{method:?}: {reason}, {:?}", res.stats);
        assert!(
            matches!(reason, IntegrationFailure::NonFiniteStages { .. }),
            "{reason:?}"
        );
        assert!(*t <= 0.5 && *t > 0.49, "{t}");
        assert!(res.stats.steps + res.stats.rejected < 20_000);
    }
}

#[test]
fn non_finite_rhs_at_a_fixed_step_stops_instead_of_retrying_it() {
    // A fixed step cannot shrink, so a non-finite stage must end the run (it used to retry
    // the same step forever).
    for method in Method::ALL {
        let start = Instant::now();
        let mut s = Blowup {
            nan_after: 0.45,
            ..sys()
        };
        let y0 = DVector::from_element(1, 0.1);
        let opts = Options {
            method,
            fixed_step: Some(0.1),
            ..Options::default()
        };
        let res = integrate(&mut s, 0.0, &y0, 1.0, &opts, no_observer).unwrap();
        let Stop::Failure { reason, t, y } = &res.stop else {
            panic!("{method:?}: {:?}", res.stop)
        };
        assert!(
            matches!(
                reason,
                IntegrationFailure::NonFiniteStages { .. }
                    | IntegrationFailure::NewtonFailed { .. }
            ),
            "{method:?}: {reason:?}"
        );
        assert!((*t - 0.4).abs() < 1e-12, "{method:?} stopped at {t}");
        assert!(y[0].is_finite());
        assert_eq!(res.stats.steps, 4, "{method:?}");
        assert!(start.elapsed().as_secs_f64() < 1.0);
    }
}

#[test]
fn non_finite_jacobian_stops_at_once() {
    let mut s = Blowup {
        nan_jacobian: true,
        ..sys()
    };
    let res = integrate(&mut s, 0.0, &one(), 0.5, &Options::default(), no_observer).unwrap();
    assert!(
        matches!(
            res.stop,
            Stop::Failure {
                reason: IntegrationFailure::NonFiniteJacobian { row: 0, col: 0, .. },
                ..
            }
        ),
        "{:?}",
        res.stop
    );
}

#[test]
fn a_warm_start_below_the_step_floor_is_estimated_afresh_not_an_underflow() {
    // A segment restarted with the step its predecessor proposed after a last step
    // clipped to 4e-17 s (the gym environment's control grid met an event there).
    for method in [Method::Rodas4, Method::Radau5] {
        let opts = Options {
            method,
            h0: Some(4e-17),
            ..Options::default()
        };
        let (t0, t1) = (0.06, 0.07);
        let y0 = DVector::from_element(1, 1.0 / (1.0 - t0));
        let res = integrate(&mut sys(), t0, &y0, t1, &opts, no_observer).unwrap();
        let Stop::End { t, y } = &res.stop else {
            panic!("{method:?}: {:?}", res.stop)
        };
        assert_eq!(*t, t1);
        assert!(
            (y[0] - 1.0 / (1.0 - t1)).abs() < 1e-5,
            "{method:?}: {}",
            y[0]
        );
    }
}

#[test]
fn max_steps_is_a_failure_with_the_state_reached() {
    let opts = Options {
        max_steps: 3,
        max_step: 0.01,
        h0: Some(0.01),
        ..Options::default()
    };
    let res = integrate(&mut sys(), 0.0, &one(), 0.5, &opts, no_observer).unwrap();
    let Stop::Failure {
        reason: IntegrationFailure::MaxSteps { t, max_steps: 3 },
        y,
        ..
    } = &res.stop
    else {
        panic!("{:?}", res.stop)
    };
    assert!((t - 0.03).abs() < 1e-12);
    assert!((y[0] - 1.0 / (1.0 - t)).abs() < 1e-6);
}

#[test]
fn bad_input_is_an_error_naming_the_value() {
    let err = |opts: Options, t0: f64, y0: DVector<f64>, t_end: f64| {
        integrate(&mut sys(), t0, &y0, t_end, &opts, no_observer).unwrap_err()
    };
    let d = Options::default;
    let e = err(Options { rtol: -1e-6, ..d() }, 0.0, one(), 1.0);
    assert!(matches!(e, OptionsError::OutOfRange { name: "rtol", .. }));
    assert!(
        e.to_string().contains("rtol = -0.000001") && e.to_string().contains("> 0"),
        "{e}"
    );
    assert!(matches!(
        err(Options { atol: 0.0, ..d() }, 0.0, one(), 1.0),
        OptionsError::OutOfRange { name: "atol", .. }
    ));
    assert!(matches!(
        err(
            Options {
                rtol: f64::NAN,
                ..d()
            },
            0.0,
            one(),
            1.0
        ),
        OptionsError::OutOfRange { name: "rtol", .. }
    ));
    assert!(matches!(
        err(d(), 0.0, one(), -1.0),
        OptionsError::OutOfRange { name: "t_end", .. }
    ));
    assert!(matches!(
        err(d(), f64::NAN, one(), 1.0),
        OptionsError::OutOfRange { name: "t0", .. }
    ));
    assert!(matches!(
        err(d(), 0.0, DVector::zeros(2), 1.0),
        OptionsError::WrongLength {
            name: "y0",
            got: 2,
            expected: 1
        }
    ));
    assert!(matches!(
        err(d(), 0.0, DVector::from_element(1, f64::INFINITY), 1.0),
        OptionsError::BadComponent {
            name: "y0",
            index: 0,
            ..
        }
    ));
    assert!(matches!(
        err(
            Options {
                atol_vec: Some(vec![1e-6, 1e-6]),
                ..d()
            },
            0.0,
            one(),
            1.0
        ),
        OptionsError::WrongLength {
            name: "atol_vec",
            ..
        }
    ));
    assert!(matches!(
        err(
            Options {
                max_step: 0.0,
                ..d()
            },
            0.0,
            one(),
            1.0
        ),
        OptionsError::OutOfRange {
            name: "max_step",
            ..
        }
    ));
    assert!(matches!(
        err(
            Options {
                h0: Some(-1.0),
                ..d()
            },
            0.0,
            one(),
            1.0
        ),
        OptionsError::OutOfRange { name: "h0", .. }
    ));
    assert!(matches!(
        err(Options { safety: 1.5, ..d() }, 0.0, one(), 1.0),
        OptionsError::OutOfRange { name: "safety", .. }
    ));
    assert!(matches!(
        err(
            Options {
                event_tol: 0.0,
                ..d()
            },
            0.0,
            one(),
            1.0
        ),
        OptionsError::OutOfRange {
            name: "event_tol",
            ..
        }
    ));
    assert!(matches!(
        err(
            Options {
                jacobian_max_age: 0,
                ..d()
            },
            0.0,
            one(),
            1.0
        ),
        OptionsError::OutOfRange {
            name: "jacobian_max_age",
            ..
        }
    ));
    // t_end == t0 is not an error: nothing to do.
    let res = integrate(&mut sys(), 1.0, &one(), 1.0, &d(), no_observer).unwrap();
    assert!(matches!(res.stop, Stop::End { t: 1.0, .. }));
}
