//! Runs one scenario and prints its summary as JSON: `cargo run --release -p strider-biped
//! --example scenario -- drop 1.5`.
use std::ops::ControlFlow;
use strider_biped::scenarios::{run_scenario, Scenario};
use strider_biped::{Biped, BipedConfig};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scenario = match args.get(1).map(String::as_str) {
        Some("stand") => Scenario::Stand,
        Some("passive-fall") => Scenario::PassiveFall,
        _ => Scenario::Drop,
    };
    let duration = args
        .get(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(scenario.default_duration());
    let biped = Biped::new(BipedConfig::default()).expect("default model");
    let t0 = std::time::Instant::now();
    let s = run_scenario(biped, scenario, duration, &Default::default(), |_| {
        ControlFlow::Continue(())
    })
    .expect("run");
    let wall = t0.elapsed().as_secs_f64();
    println!("{}", serde_json::to_string_pretty(&s).unwrap());
    println!("wall {wall:.3} s, {:.1}x real time", s.duration / wall);
}
