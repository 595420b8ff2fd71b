//! `swarmfield.plan`: the batch run of a scenario (as `swarmfield run`), with the GIL
//! released, and its result as numpy arrays and the `run --json` report as a dict.

use crate::convert::{frames_array, points_array, to_python};
use crate::scenario::Scenario;
use crate::{invalid, scenario_error, unsigned};
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyList;
use swarmfield::safety::SafetyMode;
use swarmfield::scenario::check_record_budget;
use swarmfield::sim::Record;
use swarmfield::{Method, PlanOutcome, SimOptions, Simulation};

/// The outcome of [`plan`] (see the stub file for the Python documentation).
#[pyclass(module = "swarmfield", frozen)]
pub struct PlanResult {
    outcome: PlanOutcome,
    ids: Vec<String>,
}

/// `scenario` with the method, seed and safety mode a call names (each `None`: the scenario's).
pub(crate) fn configured(
    py: Python<'_>,
    scenario: &Scenario,
    method: Option<&str>,
    seed: Option<&Bound<'_, PyAny>>,
    safety: Option<&str>,
) -> PyResult<swarmfield::Scenario> {
    let mut s = scenario.inner.clone();
    if let Some(name) = method {
        s.params.method = parse_method(py, name)?;
    }
    if let Some(name) = safety {
        s.params.safety = parse_safety(py, name)?;
    }
    if let Some(seed) = seed {
        s.seed = unsigned(seed, "seed")?;
    }
    Ok(s)
}

/// A method by name.
pub(crate) fn parse_method(py: Python<'_>, name: &str) -> PyResult<Method> {
    Method::from_name(name).ok_or_else(|| {
        invalid(
            py,
            "method",
            &format!("{name:?}"),
            "must be one of \"classical\", \"modified\", \"escape\", \"full\", \"guided\"",
        )
    })
}

/// A safety mode by name.
pub(crate) fn parse_safety(py: Python<'_>, name: &str) -> PyResult<SafetyMode> {
    SafetyMode::from_name(name)
        .ok_or_else(|| invalid(py, "safety", &format!("{name:?}"), "must be \"filter\" or \"off\""))
}

/// The report of `run --json` as a Python dict.
pub(crate) fn report_dict<'py>(py: Python<'py>, outcome: &PlanOutcome) -> PyResult<Bound<'py, PyAny>> {
    to_python(py, &outcome.report)
}

#[pyfunction]
#[pyo3(signature = (scenario, method = None, seed = None, safety = None, record_every = None))]
pub fn plan(
    py: Python<'_>,
    scenario: &Scenario,
    method: Option<&str>,
    seed: Option<&Bound<'_, PyAny>>,
    safety: Option<&str>,
    record_every: Option<&Bound<'_, PyAny>>,
) -> PyResult<PlanResult> {
    let s = configured(py, scenario, method, seed, safety)?;
    let record_every: usize = record_every.map_or(Ok(1), |r| unsigned(r, "record_every"))?;
    if record_every > 0 {
        check_record_budget(s.drones.len(), s.params.max_steps, record_every).map_err(|e| scenario_error(py, &e))?;
    }
    let record = if record_every == 0 { Record::None } else { Record::Every(record_every) };
    let ids = s.drones.iter().map(|d| d.id.clone()).collect();
    let outcome = py.detach(move || Simulation::new(&s, SimOptions { record, ..SimOptions::default() }).run());
    Ok(PlanResult { outcome, ids })
}

#[pymethods]
impl PlanResult {
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        report_dict(py, &self.outcome)
    }

    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let frames = &self.outcome.trajectory.frames;
        frames_array(py, self.ids.len(), frames.iter().map(|f| &f.positions))
    }

    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let frames = &self.outcome.trajectory.frames;
        frames_array(py, self.ids.len(), frames.iter().map(|f| &f.velocities))
    }

    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.outcome.trajectory.frames.iter().map(|f| f.time_s).collect())
    }

    #[getter]
    fn steps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        PyArray1::from_vec(py, self.outcome.trajectory.frames.iter().map(|f| f.step as u64).collect())
    }

    #[getter]
    fn ids(&self) -> Vec<String> {
        self.ids.clone()
    }

    #[getter]
    fn success(&self) -> bool {
        self.outcome.report.success
    }

    /// Each drone's shortened via-points (`full` only; empty otherwise).
    #[getter]
    fn shortened<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        self.outcome.shortened.iter().map(|s| points_array(py, &s.points)).collect()
    }

    /// Every escape that started: dicts of `drone` (index), `step`, `position`, `direction`.
    #[getter]
    fn escapes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for e in &self.outcome.escapes {
            let v = serde_json::json!({
                "drone": e.drone, "step": e.step, "position": e.position.to_array(), "direction": e.direction.to_array(),
            });
            list.append(to_python(py, &v)?)?;
        }
        Ok(list)
    }

    fn __repr__(&self) -> String {
        let r = &self.outcome.report;
        format!(
            "PlanResult({:?}, method {:?}, success {}, {} steps, {} frames)",
            r.scenario,
            r.method,
            r.success,
            r.steps,
            self.outcome.trajectory.frames.len()
        )
    }
}
