//! `pamkit._pamkit`: the Python face of pamkit, built by maturin as one abi3 extension module.
//! The pure-Python package `pamkit` (python/pamkit/) re-exports it and adds the conveniences that
//! are easier in Python (DataFrames, pandas); everything that computes is the Rust library's.

#![forbid(unsafe_code)]

mod calib;
mod design;
mod errors;
mod json;
mod land;
mod plan;
mod robot;
mod scenario;
mod simulate;
mod write;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _pamkit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<simulate::Result>()?;
    m.add_class::<plan::Plan>()?;
    m.add_class::<land::LandPlan>()?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(land::plan_land, m)?)?;
    calib::register(m)?;
    design::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
