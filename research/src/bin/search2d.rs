//! CMA-ES over the 2D gait's unstated parameters; prints the best per generation and the
//! final TOML-ready values. `cargo run --release -p strider-research --bin search2d -- [gens] [pop] [steps]`.
use strider_biped::{Biped, BipedConfig};
use strider_search::{search, SearchOptions};
use strider_walk::tune::{apply, cost_2d, knobs_2d, try_walk};
use strider_walk::{RunOptions, WalkParams};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let gens = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(15);
    let pop = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(12);
    let steps = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(12);
    let floor_off = args.get(4).map(|s| s == "1").unwrap_or(true);
    let biped = Biped::new(BipedConfig::default()).unwrap();
    let mut base = WalkParams::two_d();
    base.swing_floor_off = floor_off;
    let opts = RunOptions {
        steps,
        ..Default::default()
    };
    let knobs = knobs_2d();
    let t0 = std::time::Instant::now();
    let r = search(
        &knobs,
        &SearchOptions {
            population: pop,
            generations: gens,
            sigma: 0.25,
            seed: 7,
        },
        |x| {
            let (p, o) = apply(&knobs, x, &base, &opts);
            try_walk(&biped, &p, &o).map_or(1e3, |r| cost_2d(&r, steps))
        },
        strider_research::print_generation(t0, 3),
    )
    .unwrap();
    strider_research::print_best(&r);
}
