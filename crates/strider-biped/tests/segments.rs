//! The segment observer: what it hands on is the ODE the simulation integrated.

use std::cell::RefCell;
use std::ops::ControlFlow;
use std::rc::Rc;

use strider_biped::scenarios::Scenario;
use strider_biped::segments::with_segment_observer;
use strider_biped::sim::{Simulation, SimulationOptions};
use strider_biped::{Biped, BipedConfig, NY};
use strider_stiff::Stop;

#[test]
fn segments_tile_the_run_and_reintegrate_to_the_simulated_states() {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    // The drop: the touchdown is an event, so the run has more than one segment.
    let (q, v, mode) = biped.scenario(Scenario::Drop);
    let settings = SimulationOptions::default().with_rtol(1e-9);
    let tight = SimulationOptions::default().with_rtol(1e-12);
    // (t0, t1, largest difference of the re-integrated end state from the simulation's)
    let seen = Rc::new(RefCell::new(Vec::<(f64, f64, f64)>::new()));
    let s = seen.clone();
    let mut sim = Simulation::new(biped, &q, &v, mode, &settings).unwrap();
    with_segment_observer(
        move |seg| {
            assert_eq!(seg.y0.len(), NY);
            let out = seg.system().integrate(&tight).unwrap();
            let Stop::End { t, y } = out.stop else {
                panic!("{:?}", out.stop)
            };
            assert_eq!(t, seg.t1);
            let d = y
                .iter()
                .zip(seg.y1)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            s.borrow_mut().push((seg.t0, seg.t1, d));
        },
        || sim.advance(0.5, |_| ControlFlow::Continue(())).unwrap(),
    );
    let n = seen.borrow().len();
    // No observer after the call.
    let mut sim2 = Simulation::new(
        Biped::new(BipedConfig::default()).unwrap(),
        &q,
        &v,
        mode,
        &settings,
    )
    .unwrap();
    sim2.advance(0.1, |_| ControlFlow::Continue(())).unwrap();
    assert_eq!(seen.borrow().len(), n, "observed after the call");
    let seen = seen.borrow();
    assert!(seen.len() >= 2, "{} segments", seen.len());
    assert_eq!(seen[0].0, 0.0);
    assert_eq!(seen.last().unwrap().1, 0.5);
    for w in seen.windows(2) {
        assert_eq!(w[0].1, w[1].0, "segments must tile the run");
    }
    for &(t0, t1, d) in seen.iter() {
        // The simulation at rtol 1e-9 against the segment's own ODE at 1e-12.
        assert!(
            d < 1e-6,
            "segment [{t0}, {t1}]: re-integrated end differs by {d}"
        );
    }
}
