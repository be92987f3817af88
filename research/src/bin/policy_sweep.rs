//! Jacobian-reuse policy of the W-method on the 29-dim chain: RHS evaluations and error
//! for several `jacobian_max_age` / `hold_ratio` settings (diagnostic for the defaults).
#[path = "../../../crates/strider-stiff/tests/common/mod.rs"]
mod common;
use common::*;
use strider_stiff::{integrate, no_observer, Method, Options};

fn main() {
    let y0 = Chain::new(ChainJacobian::FiniteDifferences).y0();
    let reference = integrate(
        &mut Chain::new(ChainJacobian::Analytic),
        0.0,
        &y0,
        0.3,
        &Options {
            method: Method::Rodas4,
            rtol: 1e-12,
            atol: 1e-14,
            ..Options::default()
        },
        no_observer,
    )
    .unwrap()
    .y()
    .clone();
    println!("| method | J | max_age | hold | steps | RHS | J evals | LU | error (tol units) | est. time with 3 µs RHS |");
    for (method, jac) in [
        (Method::Ros34pw2, ChainJacobian::FiniteDifferences),
        (Method::Ros34pw2, ChainJacobian::Analytic),
        (Method::Rodas4, ChainJacobian::FiniteDifferences),
        (Method::Rodas4, ChainJacobian::Analytic),
    ] {
        for age in [1usize, 5, 20, 100] {
            for hold in [1.0, 1.2, 2.0] {
                if method == Method::Rodas4 && (age != 1 || hold != 1.0) {
                    continue;
                }
                let opts = Options {
                    method,
                    jacobian_max_age: age,
                    hold_ratio: hold,
                    ..Options::default()
                };
                let start = std::time::Instant::now();
                let res =
                    integrate(&mut Chain::new(jac), 0.0, &y0, 0.3, &opts, no_observer).unwrap();
                let wall = start.elapsed().as_secs_f64();
                let err = res
                    .y()
                    .iter()
                    .zip(reference.iter())
                    .map(|(a, r)| (a - r).abs() / (1e-8 + 1e-6 * r.abs()))
                    .fold(0.0, f64::max);
                let s = res.stats;
                println!(
                    "| {method:?} | {jac:?} | {age} | {hold} | {} | {} | {} | {} | {err:.2} | {:.1} ms |",
                    s.steps,
                    s.rhs_evals,
                    s.jac_evals,
                    s.lu_factorizations,
                    1e3 * wall + s.rhs_evals as f64 * 3e-3
                );
            }
        }
    }
}
