//! Finds the 2D periodic gait and prints its multipliers.
use strider_biped::{Biped, BipedConfig};
use strider_gait::gait::{find_gait, guess_from_walk, GaitOptions};
use strider_gait::WalkParams;

fn main() {
    let mut config = BipedConfig::default();
    config.integrator.rtol = 1e-9;
    config.integrator.atol = 1e-11;
    let biped = Biped::new(config).unwrap();
    let params = WalkParams::two_d();
    let t0 = std::time::Instant::now();
    let guess = guess_from_walk(&biped, &params, 20).unwrap();
    println!("guess after {:.1}s", t0.elapsed().as_secs_f64());
    let g = find_gait(&biped, &params, &guess, &GaitOptions::default()).unwrap();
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
