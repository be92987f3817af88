//! Prints the chain problem's foot states over time (diagnostic for the benchmark).
#[path = "../../../crates/strider-stiff/tests/common/mod.rs"]
mod common;
use common::*;
use nalgebra::DVector;
use std::ops::ControlFlow;
use strider_stiff::{integrate, Options};

fn main() {
    let mut c = Chain::new(ChainJacobian::FiniteDifferences);
    let y0 = c.y0();
    let mut next = 0.0;
    let mut y = DVector::zeros(29);
    let opts = Options {
        rtol: 1e-8,
        atol: 1e-10,
        ..Options::default()
    };
    let res = integrate(&mut c, 0.0, &y0, 0.3, &opts, |s| {
        while next <= s.t1() {
            s.eval(next, &mut y);
            println!("t {next:.3}  foot0 z {:+.5} vx {:+.6}  foot6 z {:+.5} vx {:+.6}  mid x {:.4} z {:.4}  E {:.4}",
                y[1], y[14], y[13], y[26], y[6], y[7], y[28]);
            next += 0.01;
        }
        ControlFlow::Continue(())
    }).unwrap();
    println!("{:?}", res.stats);
}
