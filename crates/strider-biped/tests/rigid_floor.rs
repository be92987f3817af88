//! The rigid and hybrid floors on the biped: rest, impact, mode switches, drift and the
//! cross-check of the constrained accelerations against a null-space solve.

use strider_biped::scenarios::Scenario;
use strider_biped::sim::Simulation;
use strider_biped::{Biped, BipedConfig};
use strider_contact::FloorModel;

fn biped(model: FloorModel) -> Biped {
    let mut c = BipedConfig::default();
    c.floor.model = model;
    Biped::new(c).unwrap()
}

#[test]
fn dbg_slide() {
    let b = biped(FloorModel::Rigid);
    let (q, v, mode) = b.scenario(Scenario::Slide);
    let mut sim = Simulation::new(b, &q, &v, mode).unwrap();
    let c = sim.constraints();
    eprintln!("start {:?} {:?}", sim.contacts, c);
    for k in 1..20 {
        let r = sim.advance(1e-3 * k as f64, |_| std::ops::ControlFlow::Continue(())).unwrap();
        eprintln!("{r:?} t {} {:?} {:?}", sim.t, sim.contacts, sim.stats);
    }
    panic!();
}
