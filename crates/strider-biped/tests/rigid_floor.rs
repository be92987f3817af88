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
fn dbg_drop() {
    let b = biped(FloorModel::Rigid);
    let (q, v, mode) = b.scenario(Scenario::Drop);
    let mut sim = Simulation::new(b, &q, &v, mode).unwrap();
    let r = sim.advance(1.5, |_| std::ops::ControlFlow::Continue(())).unwrap();
    eprintln!("{r:?} {:?} {:?}", sim.contacts, sim.stats);
    eprintln!("{:?}", sim.events);
    eprintln!("{:?}", sim.constraints());
    panic!();
}
