//! Python extension module `sonine._sonine`: the library's command line run in-process
//! (`sonine::cli::run_in_process`), so that Python shares the CLI's defaults, refusals, verdicts
//! and JSON serialisation exactly. The typed Python layer (`python/sonine/`) builds the
//! arguments and turns the JSON into result objects. The computation runs with the GIL released.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use sonine::cli::{run_in_process, RunError};

/// Run `sonine ARGS...` in this process and return its stdout (JSON when `--json` is among the
/// arguments). Bad input raises ValueError, a failed computation RuntimeError, both with the
/// library's one-line message.
#[pyfunction]
fn run(py: Python<'_>, args: Vec<String>) -> PyResult<String> {
    py.detach(|| run_in_process(args)).map_err(|e| match e {
        RunError::Input(m) => PyValueError::new_err(m),
        RunError::Computation(m) => PyRuntimeError::new_err(m),
    })
}

#[pymodule]
fn _sonine(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
