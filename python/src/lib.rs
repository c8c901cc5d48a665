//! Python extension module `sonine._sonine`: the library's command line run in-process
//! (`sonine::cli::run_in_process`), so that Python shares the CLI's defaults, refusals, verdicts
//! and JSON serialisation exactly. The typed Python layer (`python/sonine/`) builds the
//! arguments and turns the JSON into result objects. The computation runs with the GIL released.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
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

/// Little-endian f64 bytes of a real matrix in row-major order.
fn real_bytes(a: &faer::Mat<f64>) -> Vec<u8> {
    let mut out = Vec::with_capacity(8 * a.nrows() * a.ncols());
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            out.extend_from_slice(&a[(i, j)].to_le_bytes());
        }
    }
    out
}

/// Little-endian (re, im) f64 pairs of a complex matrix in row-major order (numpy complex128).
fn complex_bytes(a: &faer::Mat<faer::c64>) -> Vec<u8> {
    let mut out = Vec::with_capacity(16 * a.nrows() * a.ncols());
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            out.extend_from_slice(&a[(i, j)].re.to_le_bytes());
            out.extend_from_slice(&a[(i, j)].im.to_le_bytes());
        }
    }
    out
}

fn vec_bytes(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn input_error(e: sonine::SonineError) -> PyErr {
    if e.is_input() {
        PyValueError::new_err(e.to_string())
    } else {
        PyRuntimeError::new_err(e.to_string())
    }
}

/// The Galerkin operator (`sonine::operator::operator`) as raw little-endian f64 buffers that the
/// Python layer wraps into numpy arrays without conversion (so they keep every bit): a dict with
/// the scalars, `blocks` (one dict per l: `lambda`, `collision`, `drift` (N x N real),
/// `eigenvalues` (N complex), `right`, `left` (N x N complex, eigenvectors as columns),
/// `condition` (N real)) and `vectors` (`y_sigma`, `x3`, `x1`, `y_d`, `x2`).
#[pyfunction]
#[pyo3(signature = (dim, alpha, basis, theta, blocks, reference))]
fn operator<'py>(
    py: Python<'py>,
    dim: usize,
    alpha: f64,
    basis: usize,
    theta: f64,
    blocks: Vec<usize>,
    reference: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let spec: sonine::model::reference::ReferenceSpec = reference.parse().map_err(input_error)?;
    let req = sonine::operator::OperatorRequest {
        d: dim,
        alpha,
        reference: spec,
        basis,
        theta,
        blocks,
    };
    let op = py
        .detach(|| sonine::operator::operator(&req))
        .map_err(input_error)?;
    let out = PyDict::new(py);
    out.set_item("dim", op.d)?;
    out.set_item("alpha", op.alpha)?;
    out.set_item("basis", op.basis)?;
    out.set_item("theta", op.theta)?;
    out.set_item("reference", &op.reference)?;
    out.set_item("a", op.a.clone())?;
    out.set_item("zeta0", op.zeta0)?;
    out.set_item("kappa0", op.kappa0)?;
    out.set_item("eta0", op.eta0)?;
    let blocks = PyList::empty(py);
    for b in &op.blocks {
        let d = PyDict::new(py);
        d.set_item("l", b.l)?;
        d.set_item("lambda", PyBytes::new(py, &real_bytes(&b.lambda)))?;
        d.set_item("collision", PyBytes::new(py, &real_bytes(&b.collision)))?;
        d.set_item("drift", PyBytes::new(py, &real_bytes(&b.drift)))?;
        let ev: Vec<u8> = b
            .eigenvalues
            .iter()
            .flat_map(|v| v.re.to_le_bytes().into_iter().chain(v.im.to_le_bytes()))
            .collect();
        d.set_item("eigenvalues", PyBytes::new(py, &ev))?;
        d.set_item("right", PyBytes::new(py, &complex_bytes(&b.right)))?;
        d.set_item("left", PyBytes::new(py, &complex_bytes(&b.left)))?;
        d.set_item("condition", PyBytes::new(py, &vec_bytes(&b.condition)))?;
        blocks.append(d)?;
    }
    out.set_item("blocks", blocks)?;
    let v = PyDict::new(py);
    for (k, x) in [
        ("y_sigma", &op.vectors.y_sigma),
        ("x3", &op.vectors.x3),
        ("x1", &op.vectors.x1),
        ("y_d", &op.vectors.y_d),
        ("x2", &op.vectors.x2),
    ] {
        v.set_item(k, PyBytes::new(py, &vec_bytes(x)))?;
    }
    out.set_item("vectors", v)?;
    Ok(out)
}

/// The radial basis functions R_nl(c/sqrt theta) at the speeds `c`
/// (`sonine::operator::radial_functions`), as row-major f64 bytes of shape (len(c), basis).
#[pyfunction]
#[pyo3(signature = (dim, l, basis, theta, c))]
fn radial_functions<'py>(
    py: Python<'py>,
    dim: usize,
    l: usize,
    basis: usize,
    theta: f64,
    c: Vec<f64>,
) -> PyResult<Bound<'py, PyBytes>> {
    let r = sonine::operator::radial_functions(dim, l, basis, theta, &c).map_err(input_error)?;
    let flat: Vec<f64> = r.into_iter().flatten().collect();
    Ok(PyBytes::new(py, &vec_bytes(&flat)))
}

#[pymodule]
fn _sonine(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(operator, m)?)?;
    m.add_function(wrap_pyfunction!(radial_functions, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
