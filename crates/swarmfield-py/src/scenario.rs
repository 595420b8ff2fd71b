//! `swarmfield.Scenario`: a validated scenario, from a file, TOML or JSON text, a dict, or a
//! generated family, with its resolved values readable as Python dicts.

use crate::convert::{from_python, to_python};
use crate::{invalid, scenario_error, unsigned};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use swarmfield::generate::{Family, GenOptions, generate};
use swarmfield::scenario::{Format, Override};

/// A validated scenario (see the stub file for the Python documentation).
#[pyclass(module = "swarmfield", frozen)]
#[derive(Clone)]
pub struct Scenario {
    pub(crate) inner: swarmfield::Scenario,
}

/// `KEY=VALUE` overrides, parsed; a malformed one is a `ScenarioError` naming it.
pub(crate) fn parse_overrides(py: Python<'_>, overrides: Option<Vec<String>>) -> PyResult<Vec<Override>> {
    overrides
        .unwrap_or_default()
        .iter()
        .map(|text| Override::parse(text).map_err(|rule| invalid(py, "override", &format!("{text:?}"), &rule)))
        .collect()
}

/// The generator's family by name.
pub(crate) fn family(py: Python<'_>, name: &str) -> PyResult<Family> {
    Family::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = Family::ALL.iter().map(|f| f.name()).collect();
        invalid(py, "family", &format!("{name:?}"), &format!("must be one of {}", names.join(", ")))
    })
}

/// A generated scene of `family` under `seed`, validated with `overrides`.
pub(crate) fn generated(
    py: Python<'_>,
    family: Family,
    seed: u64,
    options: &GenOptions,
    overrides: &[Override],
) -> PyResult<swarmfield::Scenario> {
    let file = generate(family, seed, options).map_err(|e| scenario_error(py, &e))?;
    swarmfield::Scenario::from_file_with(&file, &format!("{family}-{seed}"), overrides)
        .map_err(|e| scenario_error(py, &e))
}

impl Scenario {
    fn text(py: Python<'_>, text: &str, format: Format, name: &str, overrides: Option<Vec<String>>) -> PyResult<Self> {
        let overrides = parse_overrides(py, overrides)?;
        swarmfield::Scenario::from_str_with(text, format, name, &overrides)
            .map(|inner| Self { inner })
            .map_err(|e| scenario_error(py, &e))
    }
}

#[pymethods]
impl Scenario {
    #[staticmethod]
    #[pyo3(signature = (path, overrides = None))]
    fn load(py: Python<'_>, path: PathBuf, overrides: Option<Vec<String>>) -> PyResult<Self> {
        let overrides = parse_overrides(py, overrides)?;
        swarmfield::Scenario::from_path_with(&path, &overrides)
            .map(|inner| Self { inner })
            .map_err(|e| scenario_error(py, &e))
    }

    #[staticmethod]
    #[pyo3(signature = (text, name = "<toml>", overrides = None))]
    fn from_toml(py: Python<'_>, text: &str, name: &str, overrides: Option<Vec<String>>) -> PyResult<Self> {
        Self::text(py, text, Format::Toml, name, overrides)
    }

    #[staticmethod]
    #[pyo3(signature = (text, name = "<json>", overrides = None))]
    fn from_json(py: Python<'_>, text: &str, name: &str, overrides: Option<Vec<String>>) -> PyResult<Self> {
        Self::text(py, text, Format::Json, name, overrides)
    }

    #[staticmethod]
    #[pyo3(signature = (data, name = "<dict>", overrides = None))]
    fn from_dict(
        py: Python<'_>,
        data: &Bound<'_, PyAny>,
        name: &str,
        overrides: Option<Vec<String>>,
    ) -> PyResult<Self> {
        if !data.is_instance_of::<PyDict>() {
            let kind = data.get_type().name()?.to_string();
            return Err(invalid(py, "data", &kind, &format!("{name}: a scenario must be a dict")));
        }
        let value = from_python(data).map_err(|e| invalid(py, "data", name, &e.value(py).to_string()))?;
        let text = serde_json::to_string_pretty(&value).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let overrides = parse_overrides(py, overrides)?;
        // A dict has no lines and columns: its problems are named by key path only.
        swarmfield::Scenario::from_str_with(&text, Format::Json, name, &overrides).map(|inner| Self { inner }).map_err(
            |e| match e {
                swarmfield::Error::Invalid { source_name, mut problems } => {
                    problems.iter_mut().for_each(|p| p.location = None);
                    scenario_error(py, &swarmfield::Error::Invalid { source_name, problems })
                }
                e => scenario_error(py, &e),
            },
        )
    }

    #[staticmethod]
    #[pyo3(signature = (family, seed = None, *, drones = None, obstacles = None, size = None, radius_min = None,
                        radius_max = None, paper_weight = false, overrides = None))]
    #[expect(clippy::too_many_arguments, reason = "the generator's options, as keywords")]
    fn generate(
        py: Python<'_>,
        family: &str,
        seed: Option<&Bound<'_, PyAny>>,
        drones: Option<&Bound<'_, PyAny>>,
        obstacles: Option<&Bound<'_, PyAny>>,
        size: Option<f64>,
        radius_min: Option<f64>,
        radius_max: Option<f64>,
        paper_weight: bool,
        overrides: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let seed: u64 = seed.map_or(Ok(0), |s| unsigned(s, "seed"))?;
        let drones = drones.map(|d| unsigned(d, "drones")).transpose()?;
        let obstacles = obstacles.map(|o| unsigned(o, "obstacles")).transpose()?;
        let options = GenOptions { drones, obstacles, size, radius_min, radius_max, paper_weight };
        let overrides = parse_overrides(py, overrides)?;
        generated(py, self::family(py, family)?, seed, &options, &overrides).map(|inner| Self { inner })
    }

    /// The same scenario with `overrides` applied and validated again.
    fn with_overrides(&self, py: Python<'_>, overrides: Vec<String>) -> PyResult<Self> {
        let overrides = parse_overrides(py, Some(overrides))?;
        swarmfield::Scenario::from_file_with(&self.inner.to_file(), &self.inner.name, &overrides)
            .map(|inner| Self { inner })
            .map_err(|e| scenario_error(py, &e))
    }

    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    #[getter]
    fn method(&self) -> &'static str {
        self.inner.params.method.name()
    }

    #[getter]
    fn dt(&self) -> f64 {
        self.inner.params.dt
    }

    #[getter]
    fn planner<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.to_file().planner)
    }

    #[getter]
    fn drones<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let drones: Vec<serde_json::Value> = self
            .inner
            .drones
            .iter()
            .map(|d| {
                serde_json::json!({
                    "id": d.id,
                    "start": d.start.to_array(),
                    "goal": d.goal.to_array(),
                    "safety_radius": d.limits.safety_radius,
                    "max_speed": d.limits.max_speed,
                    "max_accel": d.limits.max_accel,
                })
            })
            .collect();
        to_python(py, &serde_json::Value::Array(drones))
    }

    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.to_file().obstacles)
    }

    /// The resolved scenario as a dict of the file format (every key written out).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.to_file())
    }

    fn __len__(&self) -> usize {
        self.inner.drones.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, {} drones, {} obstacles, method {:?}, seed {})",
            self.inner.name,
            self.inner.drones.len(),
            self.inner.obstacles.len(),
            self.inner.params.method.name(),
            self.inner.seed
        )
    }
}
