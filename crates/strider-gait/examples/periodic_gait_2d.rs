//! Finds the 2D periodic gait and prints its multipliers.
use strider_biped::{Biped, BipedConfig};
use strider_gait::{find_gait, GaitOptions};
use strider_walk::WalkParams;

fn main() {
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let params = WalkParams::two_d();
    let opts = GaitOptions {
        simulation: strider_biped::SimulationOptions::default().with_rtol(1e-9),
        ..GaitOptions::default()
    };
    let t0 = std::time::Instant::now();
    let guess = opts.step_map(&biped, &params).guess_from_walk(20).unwrap();
    println!("guess after {:.1}s", t0.elapsed().as_secs_f64());
    let g = find_gait(&biped, &params, &guess, &opts).unwrap();
    println!(
        "residual {:.3e} iterations {} step time {:.6} in {:.1}s",
        g.residual,
        g.iterations,
        g.step_time,
        t0.elapsed().as_secs_f64()
    );
    for m in &g.multipliers {
        println!("  {:+.6} {:+.6}i  |{:.6}|", m[0], m[1], m[0].hypot(m[1]));
    }
}
