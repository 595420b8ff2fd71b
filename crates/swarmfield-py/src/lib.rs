//! The native part of the `swarmfield` Python package: scenarios, the batch planner (`plan`),
//! the online planner (`Planner`) and sweeps (`sweep`), with numpy arrays in and out. The
//! Python-facing documentation is in `python/swarmfield/__init__.pyi`; the package's
//! `__init__.py` re-exports this module.
//!
//! Every long computation (`plan`, `sweep`, `Planner.command`) runs with the GIL released.
//! Every input is checked: bad scenarios raise `ScenarioError` (a `ValueError`) with the
//! message `swarmfield validate` prints, wrong arrays raise `ValueError`; nothing panics across
//! the boundary (a panic would be turned into a Python exception by pyo3 anyway).

mod convert;
mod online;
mod plan;
mod scenario;
mod sweep;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

pyo3::create_exception!(
    _swarmfield,
    ScenarioError,
    pyo3::exceptions::PyValueError,
    "A scenario, a parameter or a planner input breaks a rule. The message is the one \
     `swarmfield validate` prints; `problems` lists each problem as a dict with `path`, `value`, \
     `rule`, `line` and `column` (`None` where unknown)."
);

/// The library's error as a `ScenarioError` with its problems attached.
pub(crate) fn scenario_error(py: Python<'_>, error: &swarmfield::Error) -> PyErr {
    let err = ScenarioError::new_err(error.to_string());
    let problems = PyList::empty(py);
    let add = |path: &str, value: &str, rule: &str, at: Option<(usize, usize)>| -> PyResult<()> {
        let d = PyDict::new(py);
        d.set_item("path", path)?;
        d.set_item("value", value)?;
        d.set_item("rule", rule)?;
        d.set_item("line", at.map(|a| a.0))?;
        d.set_item("column", at.map(|a| a.1))?;
        problems.append(d)
    };
    let filled = match error {
        swarmfield::Error::Invalid { problems: list, .. } => {
            list.iter().try_for_each(|p| add(&p.path, &p.value, &p.rule, p.location.map(|l| (l.line, l.column))))
        }
        swarmfield::Error::InvalidParameter { field, value, rule } => add(field, value, rule, None),
        other => add("(file)", "", &other.to_string(), None),
    };
    if filled.is_ok() {
        // Best effort: the message alone is the documented part.
        let _ = err.value(py).setattr("problems", problems);
    }
    err
}

/// A `ScenarioError` for an argument `field` whose `value` breaks `rule`: the message
/// `FIELD = VALUE: RULE`, and one problem.
pub(crate) fn invalid(py: Python<'_>, field: &str, value: &str, rule: &str) -> PyErr {
    scenario_error(
        py,
        &swarmfield::Error::InvalidParameter {
            field: field.to_owned(),
            value: value.to_owned(),
            rule: rule.to_owned(),
        },
    )
}

/// `obj` as Python's `repr` writes it, for an error's value (`?` where that fails).
pub(crate) fn repr(obj: &Bound<'_, PyAny>) -> String {
    obj.repr().map_or_else(|_| "?".to_owned(), |r| r.to_string())
}

/// The integer argument `field`, from 0 to `T`'s largest, or a `ScenarioError` naming it
/// (pyo3's own extraction raises an `OverflowError` that names neither).
pub(crate) fn unsigned<T: TryFrom<u64>>(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<T> {
    let fail = || {
        let value = repr(obj);
        let rule = format!("must be an integer from 0 to 2^{} - 1", 8 * std::mem::size_of::<T>());
        invalid(obj.py(), field, &value, &rule)
    };
    if obj.is_instance_of::<pyo3::types::PyBool>() || !obj.is_instance_of::<pyo3::types::PyInt>() {
        return Err(fail());
    }
    obj.extract::<u64>().ok().and_then(|v| T::try_from(v).ok()).ok_or_else(fail)
}

#[pymodule]
fn _swarmfield(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<plan::PlanResult>()?;
    m.add_class::<online::Planner>()?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    Ok(())
}
