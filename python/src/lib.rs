//! The native part of the Python module `paratol` (python/paratol/ wraps it into numpy
//! arrays and pandas DataFrames). Every table crosses as the text the library writes
//! for the command line, so the columns and values cannot drift from results.csv.

use pyo3::prelude::*;

mod batch;
mod check;
mod errors;
mod population;
mod robot;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add_class::<robot::Robot>()?;
    m.add_function(wrap_pyfunction!(batch::batch_csv, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
