//! Conversions between Python values and the library's: JSON reports to dicts, numpy arrays in
//! and out with their shape, dtype and NaN checks.

use numpy::{PyArray1, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::InputError;

/// A JSON value as Python objects: objects → dict, arrays → list, integers → int, other
/// numbers → float (the same f64), null → None.
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as V;
    Ok(match v {
        V::Null => py.None().into_bound(py),
        V::Bool(b) => b.into_bound_py_any(py)?,
        V::Number(n) => {
            if let Some(u) = n.as_u64() {
                u.into_bound_py_any(py)?
            } else if let Some(i) = n.as_i64() {
                i.into_bound_py_any(py)?
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_bound_py_any(py)?
            }
        }
        V::String(s) => s.into_bound_py_any(py)?,
        V::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(json_to_py(py, x)?)?;
            }
            l.into_any()
        }
        V::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A serializable report as Python objects (through its JSON value, as the CLI prints it).
pub fn to_py_value<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let value = serde_json::to_value(v).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    json_to_py(py, &value)
}

/// Wraps a dict in one of the result classes of the Python package (`kinrel._results`).
pub fn wrap<'py>(py: Python<'py>, class: &str, value: Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    py.import("kinrel._results")?.getattr(class)?.call1((value,))
}

/// A float64 numpy array of `obj` with its shape. Lists and tuples of numbers are converted by
/// numpy; a numpy array of another dtype is refused (a silent cast would hide a mistake).
pub fn float_array<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<(Bound<'py, PyAny>, Vec<usize>)> {
    let py = obj.py();
    let arr = if let Ok(a) = obj.cast::<PyUntypedArray>() {
        let dt = a.dtype();
        if !dt.is_equiv_to(&numpy::dtype::<f64>(py)) {
            return Err(PyTypeError::new_err(format!(
                "{what} has dtype {}; give a float64 array (e.g. {what}.astype(numpy.float64))",
                dt.str()?
            )));
        }
        obj.clone()
    } else {
        let np = py.import("numpy")?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("dtype", np.getattr("float64")?)?;
        np.call_method("asarray", (obj,), Some(&kwargs))
            .map_err(|e| PyTypeError::new_err(format!("{what} must be an array of numbers (float64): {e}")))?
    };
    let shape = arr.cast::<PyUntypedArray>()?.shape().to_vec();
    Ok((arr, shape))
}

/// The values of a float64 array of `obj` in C order, checked to be finite, with its shape.
pub fn finite_values(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let (arr, shape) = float_array(obj, what)?;
    let a = arr.cast::<numpy::PyArrayDyn<f64>>()?;
    let ro = a.readonly();
    let view = ro.as_array();
    let values: Vec<f64> = view.iter().copied().collect();
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        let idx = unravel(i, &shape);
        return Err(InputError::new_err(format!(
            "{what}{idx:?} is {}: every value must be a finite number",
            values[i]
        )));
    }
    Ok((values, shape))
}

/// The multi-index of flat index `i` in C order.
pub fn unravel(mut i: usize, shape: &[usize]) -> Vec<usize> {
    let mut idx = vec![0; shape.len()];
    for (k, &n) in shape.iter().enumerate().rev() {
        if n > 0 {
            idx[k] = i % n;
            i /= n;
        }
    }
    idx
}

/// A 1-D list of `n` finite numbers (a configuration, a position).
pub fn vector(obj: &Bound<'_, PyAny>, what: &str, n: Option<usize>) -> PyResult<Vec<f64>> {
    let (v, shape) = finite_values(obj, what)?;
    if shape.len() != 1 || n.is_some_and(|n| shape[0] != n) {
        let want = n.map_or_else(|| "a 1-D list of numbers".to_owned(), |n| format!("{n} numbers"));
        return Err(InputError::new_err(format!("{what} must be {want}, got an array of shape {shape:?}")));
    }
    Ok(v)
}

/// A numpy array of `shape` holding `values` (C order).
pub fn array<'py>(py: Python<'py>, values: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, values).reshape(shape)?.into_any())
}
