//! The discrete LQR of an inverted pendulum sampled at 10 ms (`x = [angle, rate]`, torque
//! input): the gain from `dare`, and the closed loop's spectral radius below 1.
//!
//! `cargo run --release -p strider-numerics --example lqr_inverted_pendulum`

use nalgebra::DMatrix;
use strider_numerics::{dare, sorted_eigenvalues, spectral_radius};

fn main() -> Result<(), strider_numerics::RiccatiError> {
    // theta'' = (g/l) theta + u / (m l^2), forward Euler at dt.
    let (g, l, m, dt) = (9.81, 1.0, 1.0, 0.01);
    let a = DMatrix::from_row_slice(2, 2, &[1.0, dt, g / l * dt, 1.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, dt / (m * l * l)]);
    let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![10.0, 1.0]));
    let r = DMatrix::from_element(1, 1, 0.1);
    let k = dare(&a, &b, &q, &r)?;
    let open = spectral_radius(&sorted_eigenvalues(&a));
    let closed = spectral_radius(&sorted_eigenvalues(&(&a - &b * &k)));
    println!("K = [{:.3}, {:.3}]", k[(0, 0)], k[(0, 1)]);
    println!("spectral radius: open loop {open:.4}, closed loop {closed:.4}");
    Ok(())
}
