//! `kinrel._kinrel`: the Python module of kinrel, an adapter over the library.
//!
//! Every number comes from the library's own entry points, the ones the command line calls
//! (`kinrel analyze`, `path`, `map`, `error`, `fk`, `ik`), so the same seed gives the same bits
//! from Python as from the CLI. The module only converts: Python arguments and numpy arrays in
//! (file units: the study's length and angle units), the library's reports out (as dicts equal to
//! the CLI's JSON, or numpy arrays), and the library's errors as Python exceptions with the same
//! messages. The Python package `kinrel` (python/kinrel) wraps the dicts in result objects.

// pyo3 extracts arguments as owned values (`PathBuf`, `Vec<f64>`): passing them by value is
// the binding's shape, not a needless copy.
#![allow(clippy::needless_pass_by_value)]

mod convert;
mod model;
mod robot;
mod study;

use pyo3::prelude::*;

pyo3::create_exception!(
    kinrel,
    KinrelError,
    pyo3::exceptions::PyException,
    "Base class of kinrel's errors that are not a value error (a method that cannot answer, a solver that did not converge)."
);
pyo3::create_exception!(
    kinrel,
    StudyError,
    pyo3::exceptions::PyValueError,
    "A study or robot file (or text) that cannot be parsed or has a value out of its domain; the message names the field and the fix."
);
pyo3::create_exception!(
    kinrel,
    InputError,
    pyo3::exceptions::PyValueError,
    "A value given from Python out of its domain: a wrong array shape, a NaN, a joint value outside its limits, a wrong number of joint values."
);
pyo3::create_exception!(
    kinrel,
    UnreachableError,
    pyo3::exceptions::PyValueError,
    "A target position or pose out of the robot's reach within its joint limits."
);
pyo3::create_exception!(
    kinrel,
    MethodError,
    KinrelError,
    "A method that cannot answer here (singular configuration, method not applicable, solver not converged, run cancelled)."
);
pyo3::create_exception!(kinrel, FileError, pyo3::exceptions::PyOSError, "A file that cannot be read.");

/// The Python exception of a library error, with the library's message.
pub(crate) fn to_py(e: &kinrel::Error) -> PyErr {
    use kinrel::Error as E;
    let msg = e.to_string();
    match e {
        E::Io { .. } => FileError::new_err(msg),
        E::Parse { .. } | E::Invalid { .. } | E::InFile { .. } | E::Urdf { .. } => StudyError::new_err(msg),
        E::Input { .. } | E::JointCount { .. } | E::OutsideLimits { .. } => InputError::new_err(msg),
        E::Unreachable { .. } => UnreachableError::new_err(msg),
        _ => MethodError::new_err(msg),
    }
}

/// `kinrel::Result<T>` → `PyResult<T>`.
pub(crate) trait OrPy<T> {
    /// The value, or the Python exception of the library error.
    fn or_py(self) -> PyResult<T>;
}

impl<T> OrPy<T> for kinrel::Result<T> {
    fn or_py(self) -> PyResult<T> {
        self.map_err(|e| to_py(&e))
    }
}

/// The native module; the package `kinrel` re-exports it.
#[pymodule]
fn _kinrel(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("KinrelError", py.get_type::<KinrelError>())?;
    m.add("StudyError", py.get_type::<StudyError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("UnreachableError", py.get_type::<UnreachableError>())?;
    m.add("MethodError", py.get_type::<MethodError>())?;
    m.add("FileError", py.get_type::<FileError>())?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<study::Study>()?;
    m.add_class::<model::ErrorModel>()?;
    m.add_class::<model::Marginal>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
