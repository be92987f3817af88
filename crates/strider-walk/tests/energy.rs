//! The energy ledger of a walk (`strider_walk::energy`, issue 11 "where the power goes"):
//! every step's change of kinetic plus potential energy equals the work of everything that
//! acts on the walker, to integration error, and the ledger's parts have the signs physics
//! gives them.

use std::cell::RefCell;
use std::ops::ControlFlow;

use strider_biped::{Biped, BipedConfig, SimulationOptions};
use strider_walk::energy::{EnergyLedger, StepEnergy};
use strider_walk::{walk_with_progress, PlacementHook, RunOptions, StepMetrics, WalkParams};

/// The 2D default walked `steps` steps with output samples every `sample_dt`: each step's
/// ledger and the runner's metrics.
fn ledgers(sample_dt: f64, steps: usize) -> (Vec<StepEnergy>, Vec<StepMetrics>) {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let params = WalkParams::two_d();
    let ledger = RefCell::new(EnergyLedger::for_walk(&biped, &params));
    let out = RefCell::new(Vec::new());
    let r = walk_with_progress(
        &biped,
        &params,
        &RunOptions {
            steps,
            simulation: SimulationOptions::default().with_sample_dt(sample_dt),
            ..Default::default()
        },
        None,
        PlacementHook::none(),
        |s| {
            ledger.borrow_mut().add(s);
            ControlFlow::Continue(())
        },
        |_| out.borrow_mut().push(ledger.borrow_mut().close_step()),
    )
    .unwrap();
    assert!(r.fell.is_none(), "the 2D default fell: {:?}", r.fell);
    (out.into_inner(), r.steps)
}

#[test]
fn every_step_closes_its_energy_balance_and_the_parts_have_their_signs() {
    let (fine, steps) = ledgers(5e-5, 6);
    let (coarse, _) = ledgers(1e-3, 6);
    let residual = |l: &[StepEnergy]| l[1..].iter().map(|e| e.residual().abs()).sum::<f64>();
    let net: f64 = fine[1..].iter().map(StepEnergy::actuator_net).sum();
    // Measured: 1.2 % of the actuators' net work at 50 us samples, 8 % at 1 ms (the knee
    // lock's engagement and the touchdowns are a few ms long).
    assert!(net > 0.0, "the actuators must feed the walker: net {net} J");
    assert!(
        residual(&fine) < 0.03 * net,
        "balance residual {} J of {net} J net actuator work",
        residual(&fine)
    );
    assert!(
        residual(&fine) < residual(&coarse),
        "finer samples must close the balance better: {} vs {} J",
        residual(&fine),
        residual(&coarse)
    );
    for (e, m) in fine.iter().zip(&steps).skip(1) {
        assert!(
            e.floor_damping() > 0.0,
            "step {}: floor damping {}",
            m.step,
            e.floor_damping()
        );
        assert!(
            e.floor_friction <= 0.0,
            "step {}: friction {}",
            m.step,
            e.floor_friction
        );
        assert!(e.switched_off >= 0.0);
        for a in &e.actuators {
            assert!(a.negative <= 0.0 && a.positive >= 0.0 && a.damper <= 0.0);
            assert!((a.abs - (a.positive - a.negative)).abs() < 1e-9 * (1.0 + a.abs));
        }
        // The runner's mean |P| (rectangle rule on the same samples) is the ledger's
        // actuator |P| (trapezoid) divided by the step time.
        let p = e.actuator_abs() / e.duration;
        assert!(
            (p - m.mean_power).abs() < 0.01 * m.mean_power,
            "step {}: ledger {p} W vs runner {} W",
            m.step,
            m.mean_power
        );
    }
}

#[test]
fn the_runners_mean_power_at_its_default_samples_is_the_converged_integral() {
    // The runner's mean |P| at the CLI's 2 ms samples against the ledger's at 50 us (the
    // same walk): before issue 11's fix each step's integral started afresh at its first
    // sample, dropping the interval that spans the touchdown, where the power peaks
    // (measured: 6.68 W against 6.93 W, -3.6 %).
    let (fine, _) = ledgers(5e-5, 6);
    let (_, coarse) = ledgers(RunOptions::default().simulation.sample_dt, 6);
    let converged: f64 = fine[1..]
        .iter()
        .map(|e| e.actuator_abs() / e.duration)
        .sum::<f64>()
        / 5.0;
    let runner: f64 = coarse[1..].iter().map(|m| m.mean_power).sum::<f64>() / 5.0;
    assert!(
        (runner - converged).abs() < 0.015 * converged,
        "runner {runner} W at 2 ms vs {converged} W converged"
    );
}
