//! Between Python and Rust: JSON-shaped values (dicts, lists, numbers, strings) both ways, and
//! numpy arrays of points in and out.
//!
//! Inputs are checked, never trusted: an array must be `float64` of the stated shape, a value
//! nested deeper than [`MAX_DEPTH`] (a dict that holds itself) is refused, and a float that
//! is not finite becomes the string `"nan"` or `"inf"`, so that validation names its key
//! (`planner.dt = "nan": invalid type`) where JSON has no way to write it.

use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::{Map, Number, Value};
use swarmfield::Vec3;

/// Deepest nesting of a value given from Python.
pub const MAX_DEPTH: usize = 64;

/// A serialisable value as the Python object its JSON reads as (dicts keep the fields' order,
/// floats round-trip exactly: the text is the shortest that reads back to the same float).
pub fn to_python<'py, T: serde::Serialize + ?Sized>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyValueError::new_err(format!("cannot convert: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A Python value as JSON: dicts with string keys, lists and tuples, numbers (numpy scalars and
/// arrays through `item()` and `tolist()`), strings, booleans and `None`.
pub fn from_python(obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    from_python_at(obj, "", 0)
}

fn from_python_at(obj: &Bound<'_, PyAny>, path: &str, depth: usize) -> PyResult<Value> {
    let here = || if path.is_empty() { "the value".to_owned() } else { path.to_owned() };
    if depth > MAX_DEPTH {
        return Err(PyValueError::new_err(format!("{}: nested deeper than {MAX_DEPTH} levels", here())));
    }
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(u) = obj.extract::<u64>() {
            return Ok(Value::from(u));
        }
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::from(i));
        }
        // Beyond 64 bits: as a float, which the rules then judge (or name as too large).
        return Ok(float_value(obj.extract::<f64>().unwrap_or(f64::INFINITY)));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(float_value(f.value()));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.extract::<String>()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = Map::new();
        for (k, v) in d.iter() {
            let Ok(key) = k.cast::<PyString>() else {
                return Err(PyValueError::new_err(format!("{}: keys must be strings, not {}", here(), k.repr()?)));
            };
            let key: String = key.extract()?;
            let child = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
            map.insert(key, from_python_at(&v, &child, depth + 1)?);
        }
        return Ok(Value::Object(map));
    }
    if obj.cast::<PyList>().is_ok() || obj.cast::<PyTuple>().is_ok() {
        let mut items = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            items.push(from_python_at(&item?, &format!("{}[{i}]", here()), depth + 1)?);
        }
        return Ok(Value::Array(items));
    }
    // numpy: an array as its nested lists, a scalar as its Python number.
    for method in ["tolist", "item"] {
        if obj.hasattr(method)? {
            let plain = obj.call_method0(method)?;
            if !plain.is(obj) {
                return from_python_at(&plain, path, depth + 1);
            }
        }
    }
    Err(PyValueError::new_err(format!(
        "{}: {} is not a dict, list, number, string, bool or None",
        here(),
        obj.get_type().name()?
    )))
}

/// A float as JSON; one that is not finite as the string Python prints for it.
fn float_value(f: f64) -> Value {
    Number::from_f64(f).map_or_else(|| Value::String(format!("{f}").to_lowercase()), Value::Number)
}

/// `obj` as `n` points (or any number of points with `n = None`): a `float64` array of shape
/// `(n, 3)`, or a sequence that numpy reads as one (a list of triples).
///
/// # Errors
/// `ValueError` naming `name` for another dtype or shape, or values that are not numbers.
pub fn points(obj: &Bound<'_, PyAny>, name: &str, n: Option<usize>) -> PyResult<Vec<Vec3>> {
    let py = obj.py();
    let wanted = n.map_or_else(|| "(N, 3)".to_owned(), |n| format!("({n}, 3)"));
    let array = if obj.hasattr("dtype")? {
        obj.clone()
    } else {
        py.import("numpy")?
            .call_method1("asarray", (obj, "float64"))
            .map_err(|e| PyValueError::new_err(format!("{name}: not an array of shape {wanted} of numbers: {e}")))?
    };
    let dtype = array.getattr("dtype")?.str()?.to_string();
    if dtype != "float64" {
        return Err(PyValueError::new_err(format!(
            "{name}: must be a float64 array of shape {wanted}, not {dtype} (convert with .astype(numpy.float64))"
        )));
    }
    let shape: Vec<usize> = array.getattr("shape")?.extract()?;
    let fits = shape.len() == 2 && shape[1] == 3 && n.is_none_or(|n| shape[0] == n);
    if !fits {
        return Err(PyValueError::new_err(format!("{name}: must have shape {wanted}, not {shape:?}")));
    }
    let array = array
        .cast::<PyArray2<f64>>()
        .map_err(|_| PyValueError::new_err(format!("{name}: must be a numpy float64 array of shape {wanted}")))?;
    let view = array.readonly();
    Ok(view.as_array().rows().into_iter().map(|r| Vec3::new(r[0], r[1], r[2])).collect())
}

/// One point: three numbers.
///
/// # Errors
/// `ValueError` naming `name` when `obj` is not three numbers.
pub fn point(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec3> {
    let v: Vec<f64> = obj
        .extract()
        .or_else(|_| obj.call_method0("tolist").and_then(|l| l.extract()))
        .map_err(|_| PyValueError::new_err(format!("{name}: must be three numbers [x, y, z]")))?;
    match v.as_slice() {
        [x, y, z] => Ok(Vec3::new(*x, *y, *z)),
        _ => Err(PyValueError::new_err(format!("{name}: must be three numbers [x, y, z], not {}", v.len()))),
    }
}

/// Points as a `float64` array of shape `(len, 3)`.
pub fn points_array<'py>(py: Python<'py>, points: &[Vec3]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = points.iter().flat_map(|p| p.to_array()).collect();
    PyArray1::from_vec(py, flat).reshape([points.len(), 3])
}

/// Frames of points (`frames x drones x 3`) as a `float64` array of that shape.
pub fn frames_array<'py>(
    py: Python<'py>,
    drones: usize,
    frames: impl ExactSizeIterator<Item = impl AsRef<[Vec3]>>,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let count = frames.len();
    let flat: Vec<f64> =
        frames.flat_map(|f| f.as_ref().iter().flat_map(|p| p.to_array()).collect::<Vec<_>>()).collect();
    let array = Array3::from_shape_vec((count, drones, 3), flat)
        .map_err(|e| PyValueError::new_err(format!("frames of unequal size: {e}")))?;
    Ok(array.into_pyarray(py))
}
