//! `swarmfield.Planner`: the online planner for a control loop of one's own, numpy in and out.

use crate::convert::{point, points, points_array, to_python};
use crate::plan::configured;
use crate::scenario::Scenario;
use crate::scenario_error;
use numpy::PyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use swarmfield::geometry::{Cuboid, Cylinder, Shape, Sphere};
use swarmfield::{Command, DroneLimits, Vec3};

/// The online planner (see the stub file for the Python documentation).
#[pyclass(module = "swarmfield", name = "Planner")]
pub struct Planner {
    inner: swarmfield::Planner,
    commands: Vec<Command>,
}

impl Planner {
    /// One command at `t` for the measured `x` and `v`, with the GIL released.
    fn step(&mut self, py: Python<'_>, x: &Bound<'_, PyAny>, v: &Bound<'_, PyAny>, t: f64) -> PyResult<()> {
        let n = self.inner.len();
        let (positions, velocities) = (points(x, "x", Some(n))?, points(v, "v", Some(n))?);
        let (inner, commands) = (&mut self.inner, &mut self.commands);
        py.detach(move || inner.command(t, &positions, &velocities, commands)).map_err(|e| scenario_error(py, &e))
    }

    fn commanded<'py>(&self, py: Python<'py>, pick: fn(&Command) -> Vec3) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let out: Vec<Vec3> = self.commands.iter().map(pick).collect();
        points_array(py, &out)
    }
}

/// A shape from a dict of the scenario format: `{"shape": "sphere", "center": [...], "radius":
/// r}`, `{"shape": "box", "center": [...], "size": [...]}` or `{"shape": "cylinder", "base":
/// [...], "radius": r, "height": h}` (`shape` defaults to `"sphere"`).
fn shape_of(d: &Bound<'_, PyAny>) -> PyResult<Shape> {
    let d = d
        .cast::<PyDict>()
        .map_err(|_| PyValueError::new_err("shape: must be a dict such as {\"center\": [0, 0, 0], \"radius\": 1.0}"))?;
    let get = |key: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(key)?.ok_or_else(|| PyValueError::new_err(format!("shape.{key}: is required")))
    };
    let number = |key: &str| -> PyResult<f64> {
        get(key)?.extract().map_err(|_| PyValueError::new_err(format!("shape.{key}: must be a number")))
    };
    let kind: String = match d.get_item("shape")? {
        None => "sphere".into(),
        Some(k) => k.extract().map_err(|_| PyValueError::new_err("shape.shape: must be a string"))?,
    };
    Ok(match kind.as_str() {
        "sphere" => {
            Shape::Sphere(Sphere { center: point(&get("center")?, "shape.center")?, radius: number("radius")? })
        }
        "box" => Shape::Box(Cuboid {
            center: point(&get("center")?, "shape.center")?,
            size: point(&get("size")?, "shape.size")?,
        }),
        "cylinder" => Shape::Cylinder(Cylinder {
            base: point(&get("base")?, "shape.base")?,
            radius: number("radius")?,
            height: number("height")?,
        }),
        other => {
            return Err(PyValueError::new_err(format!(
                "shape.shape = {other:?}: must be \"sphere\", \"box\" or \"cylinder\""
            )));
        }
    })
}

#[pymethods]
impl Planner {
    #[new]
    #[pyo3(signature = (scenario, method = None, seed = None, safety = None))]
    fn new(
        py: Python<'_>,
        scenario: &Scenario,
        method: Option<&str>,
        seed: Option<&Bound<'_, PyAny>>,
        safety: Option<&str>,
    ) -> PyResult<Self> {
        let s = configured(py, scenario, method, seed, safety)?;
        Ok(Self { inner: swarmfield::Planner::new(&s), commands: Vec::new() })
    }

    /// Every drone's velocity command `(N, 3)` for the positions `x` and velocities `v`
    /// (`(N, 3)` float64) measured at time `t` (s).
    fn command<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        t: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.step(py, x, v, t)?;
        self.commanded(py, |c| c.velocity)
    }

    /// As `command`, returning `(velocity, acceleration)`: the acceleration feed-forward is
    /// `(velocity - v) / dt`.
    #[allow(clippy::type_complexity, reason = "the pair of arrays the stub names")]
    fn command_feed_forward<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        t: f64,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        self.step(py, x, v, t)?;
        Ok((self.commanded(py, |c| c.velocity)?, self.commanded(py, |c| c.acceleration)?))
    }

    /// New goals: a dict `{id: [x, y, z]}` for some drones, or an `(N, 3)` array for all.
    fn set_goals(&mut self, py: Python<'_>, goals: &Bound<'_, PyAny>) -> PyResult<()> {
        let pairs: Vec<(String, Vec3)> = if let Ok(d) = goals.cast::<PyDict>() {
            d.iter()
                .map(|(k, v)| {
                    let id: String = k.extract().map_err(|_| PyValueError::new_err("goals: keys must be drone ids"))?;
                    let p = point(&v, &format!("goals[{id:?}]"))?;
                    Ok((id, p))
                })
                .collect::<PyResult<_>>()?
        } else {
            let all = points(goals, "goals", Some(self.inner.len()))?;
            self.inner.ids().iter().cloned().zip(all).collect()
        };
        self.inner.set_goals(&pairs).map_err(|e| scenario_error(py, &e))
    }

    #[pyo3(signature = (id, goal, safety_radius = None, max_speed = None, max_accel = None))]
    fn add_drone(
        &mut self,
        py: Python<'_>,
        id: &str,
        goal: &Bound<'_, PyAny>,
        safety_radius: Option<f64>,
        max_speed: Option<f64>,
        max_accel: Option<f64>,
    ) -> PyResult<()> {
        let own = self.inner.params().drone_limits();
        let limits = DroneLimits {
            safety_radius: safety_radius.unwrap_or(own.safety_radius),
            max_speed: max_speed.unwrap_or(own.max_speed),
            max_accel: max_accel.unwrap_or(own.max_accel),
        };
        self.inner.add_drone(id, point(goal, "goal")?, limits).map_err(|e| scenario_error(py, &e))
    }

    fn remove_drone(&mut self, py: Python<'_>, id: &str) -> PyResult<()> {
        self.inner.remove_drone(id).map_err(|e| scenario_error(py, &e))
    }

    #[pyo3(signature = (id, shape, velocity, t))]
    fn track_obstacle(
        &mut self,
        py: Python<'_>,
        id: &str,
        shape: &Bound<'_, PyAny>,
        velocity: &Bound<'_, PyAny>,
        t: f64,
    ) -> PyResult<()> {
        let shape = shape_of(shape)?;
        self.inner.track_obstacle(id, shape, point(velocity, "velocity")?, t).map_err(|e| scenario_error(py, &e))
    }

    fn update_obstacle(
        &mut self,
        py: Python<'_>,
        id: &str,
        position: &Bound<'_, PyAny>,
        velocity: &Bound<'_, PyAny>,
        t: f64,
    ) -> PyResult<()> {
        let (p, v) = (point(position, "position")?, point(velocity, "velocity")?);
        self.inner.update_obstacle(id, p, v, t).map_err(|e| scenario_error(py, &e))
    }

    fn remove_obstacle(&mut self, py: Python<'_>, id: &str) -> PyResult<()> {
        self.inner.remove_obstacle(id).map_err(|e| scenario_error(py, &e))
    }

    #[getter]
    fn ids(&self) -> Vec<String> {
        self.inner.ids().to_vec()
    }

    #[getter]
    fn goals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        points_array(py, self.inner.goals())
    }

    #[getter]
    fn time_s(&self) -> f64 {
        self.inner.time_s()
    }

    #[getter]
    fn dt(&self) -> f64 {
        self.inner.params().dt
    }

    #[getter]
    fn escapes(&self) -> Vec<u32> {
        self.inner.escapes().collect()
    }

    #[getter]
    fn blocked(&self) -> Vec<bool> {
        self.inner.blocked().collect()
    }

    #[getter]
    fn stalled(&self) -> Vec<bool> {
        self.inner.stalled().collect()
    }

    #[getter]
    fn filter_interventions(&self) -> Vec<u32> {
        self.inner.filter_interventions().collect()
    }

    /// Each drone's limits: dicts of `safety_radius`, `max_speed`, `max_accel`.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, self.inner.limits())
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Planner({} drones, t = {} s, method {:?})",
            self.inner.len(),
            self.inner.time_s(),
            self.inner.params().method.name()
        )
    }
}
