//! CMA-ES over two box-bounded knobs: the minimum of a shifted Rosenbrock valley, seeded.
//!
//! `cargo run --release -p strider-search --example minimise_in_a_box`

use strider_search::{search, Knob, SearchOptions};

fn main() -> Result<(), strider_search::SearchError> {
    let knob = |name: &str, lo, hi, start| Knob {
        name: name.into(),
        lo,
        hi,
        start,
    };
    let knobs = [knob("a", -2.0, 2.0, -1.5), knob("b", -1.0, 3.0, 2.5)];
    let options = SearchOptions {
        population: 12,
        generations: 120,
        sigma: 0.3,
        seed: 1,
    };
    let rosenbrock = |x: &[f64]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
    let r = search(&knobs, &options, rosenbrock, |_| {})?;
    println!(
        "best a = {:.4}, b = {:.4}, cost {:.2e} after {} generations",
        r.best[0],
        r.best[1],
        r.best_cost,
        r.history.len()
    );
    Ok(())
}
