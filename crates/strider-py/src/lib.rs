//! `strider._strider`: the Python extension module behind the `strider` package.
//!
//! Thin wrappers over the library crates; conventions are those of the crates (stated once
//! in `strider-simple/src/walker.rs`, `strider-simplest/src/lib.rs` and
//! `strider-biped/src/lib.rs`) and repeated in the Python docstrings and `.pyi` stubs.
//! Arrays are NumPy `float64`; long computations release the GIL; falls are outcome
//! objects, bad input raises `strider.errors.InvalidInput` with the CLI's message.

use pyo3::prelude::*;

mod arrays;
mod biped;
mod errors;
mod gait;
mod outcome;
mod policy;
mod simple;
mod simplest;

#[pymodule]
fn _strider(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    simple::register(m)?;
    simplest::register(m)?;
    biped::register(m)?;
    gait::register(m)?;
    m.add_class::<policy::WalkContext>()?;
    Ok(())
}
