//! The batch simulation: an executor that loops the online [`Planner`] with the point-mass
//! integrator `x' = x + v' dt`, accumulates metrics, records the trajectory, and for the
//! `full` method shortens the flown paths.
//!
//! Step `k` is planned at `t_k` (`t_0 = 0`, `t_(k+1) = t_k + dt`, summed): a control loop of
//! one's own that calls [`Planner::command`] at those times with the positions and velocities
//! it integrated (`v = command.velocity`, `x += v dt`) reproduces the simulation bit for bit.
//!
//! ```
//! use swarmfield::{Scenario, Simulation, SimOptions, scenario::Format};
//! let scenario = Scenario::from_str_as(
//!     "[[drones]]\nstart = [0.0, 0.0, 0.0]\ngoal = [5.0, 0.0, 0.0]\n",
//!     Format::Toml,
//!     "inline.toml",
//! )
//! .unwrap();
//! let outcome = Simulation::new(&scenario, SimOptions::default()).run();
//! assert!(outcome.report.success);
//! ```

mod clock;
mod metrics;
mod observer;
mod outcome;
// The tests read the bundled scenario files.
#[cfg(all(test, feature = "io"))]
mod tests;
mod trajectory;

pub use clock::StepClock;
pub use metrics::{DroneMetrics, MetricsAccumulator, MetricsConfig};
pub use observer::{Observer, StepView};
pub use outcome::PlanOutcome;
pub use trajectory::{Frame, Record, Recorder, Trajectory};

use crate::formation::{Formation, FormationError};
use crate::math::{Real, Vec3};
use crate::planner::{Command, Planner};
use crate::scenario::Scenario;
use crate::spatial::IndexKind;
use serde::Serialize;

/// Why a simulation stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TerminationReason {
    /// Every drone is within its goal tolerance.
    AllReached,
    /// The step budget ran out.
    MaxSteps,
    /// Every drone still short of its goal is held in place by the safety filter
    /// ([`crate::Planner::blocked`]): the scene is boxed in or infeasible.
    Blocked,
    /// The planner refused a step ([`Simulation::planner_error`] says why): a state outside the
    /// validated ranges, which a validated scenario does not reach.
    PlannerError,
    /// The guide proved before the flight that some drone's goal cannot be reached
    /// ([`crate::Planner::unreachable`]; `guided` only): no step is flown.
    Unreachable,
    /// Every drone still short of its goal is stalled with no escape to free it
    /// ([`crate::Planner::stalled`]; methods without escapes only): no drone can make
    /// progress, so the rest of the budget would be spent in place.
    Stalled,
}

impl TerminationReason {
    /// Name used in reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::AllReached => "all_reached",
            Self::MaxSteps => "max_steps",
            Self::Blocked => "blocked",
            Self::PlannerError => "planner_error",
            Self::Unreachable => "unreachable",
            Self::Stalled => "stalled",
        }
    }
}

/// Options of a simulation that are not part of the scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SimOptions {
    /// What to keep of the trajectory. The `full` method shortens the recorded via-points, so
    /// recording less makes its shortcut coarser; metrics are exact either way.
    pub record: Record,
    /// How neighbours are found (planner and metrics); every choice gives the same results.
    pub index: IndexKind,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self { record: Record::Every(1), index: IndexKind::default() }
    }
}

/// A running simulation.
#[derive(Clone, Debug)]
pub struct Simulation {
    scenario_name: String,
    seed: u64,
    planner: Planner,
    options: SimOptions,
    positions: Vec<Vec3>,
    velocities: Vec<Vec3>,
    previous: Vec<Vec3>,
    commands: Vec<Command>,
    /// The time of the next step's command (s): `t_k`, summed.
    time_s: Real,
    /// Why the planner refused a step, if it did.
    planner_error: Option<String>,
    metrics: MetricsAccumulator,
    recorder: Recorder,
    step: usize,
    /// The time of each step, for everything reported.
    clock: StepClock,
    /// The step at which a moving formation's leader set off.
    departed_step: Option<usize>,
    termination: Option<TerminationReason>,
    straight: Vec<f64>,
    ids: Vec<String>,
    formation: Option<Formation>,
    formation_error: FormationError,
}

impl Simulation {
    /// A simulation of the scenario at time zero, drones at rest at their starts. Under
    /// `guided` every drone's route is planned here; when a goal cannot be reached the
    /// simulation has already stopped ([`TerminationReason::Unreachable`]).
    #[must_use]
    pub fn new(scenario: &Scenario, options: SimOptions) -> Self {
        let mut planner = Planner::with_index(scenario, options.index);
        let p = scenario.params;
        let positions: Vec<Vec3> = scenario.drones.iter().map(|d| d.start).collect();
        // Starts are validated, finite and one per drone: the planner cannot refuse them.
        let _ = planner.plan_routes(&positions);
        let n = positions.len();
        let mut metrics = MetricsAccumulator::new(n, MetricsConfig::for_drones(&p, planner.limits()))
            .with_index(options.index)
            .with_radii(planner.limits().iter().map(|l| l.safety_radius).collect());
        // The metrics share the planner's indexes: its lists, brought up to date at the starts
        // (which its first command finds fresh), its obstacle hierarchy, and each drone's
        // cached obstacle list, made to cover the metrics' reach too.
        planner.lend_obstacle_lists(metrics.obstacle_reach());
        planner.update_lists(&positions);
        metrics.observe_start_sharing(&positions, planner.goals(), planner.obstacles(), planner.shared_index());
        metrics.observe_moving(&positions, &positions, 0.0, 0.0, planner.moving_obstacles());
        let mut sim = Self {
            scenario_name: scenario.name.clone(),
            seed: scenario.seed,
            options,
            velocities: vec![Vec3::ZERO; n],
            previous: positions.clone(),
            commands: Vec::with_capacity(n),
            time_s: 0.0,
            planner_error: None,
            metrics,
            recorder: Recorder::new(options.record),
            step: 0,
            clock: StepClock::new(p.dt),
            departed_step: None,
            termination: None,
            straight: scenario.drones.iter().map(|d| d.start.distance(d.goal)).collect(),
            ids: scenario.drones.iter().map(|d| d.id.clone()).collect(),
            formation: scenario.formation.clone(),
            formation_error: FormationError::for_formation(scenario.formation.as_ref()),
            positions,
            planner,
        };
        sim.record(None);
        sim.termination = sim.check_termination();
        sim
    }

    /// Current positions.
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Current velocities.
    #[must_use]
    pub fn velocities(&self) -> &[Vec3] {
        &self.velocities
    }

    /// Steps taken.
    #[must_use]
    pub fn steps(&self) -> usize {
        self.step
    }

    /// The online planner inside.
    #[must_use]
    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    /// Why the planner refused a step (the run then ended with
    /// [`TerminationReason::PlannerError`]); `None` when it never did.
    #[must_use]
    pub fn planner_error(&self) -> Option<&str> {
        self.planner_error.as_deref()
    }

    /// Advances one step; returns the termination reason once the simulation has stopped.
    pub fn step(&mut self) -> Option<TerminationReason> {
        if let Some(reason) = self.termination {
            return Some(reason);
        }
        let dt = self.planner.params().dt;
        let t0 = self.time_s;
        // Inputs are ours and finite, so the planner does not refuse them; should it, the run
        // ends saying so.
        if let Err(e) = self.planner.command(t0, &self.positions, &self.velocities, &mut self.commands) {
            self.planner_error = Some(e.to_string());
            self.termination = Some(TerminationReason::PlannerError);
            return self.termination;
        }
        // The leader sets off at the time of the positions that command received.
        if self.departed_step.is_none() && self.planner.departed_s().is_some() {
            self.departed_step = Some(self.step);
        }
        self.previous.copy_from_slice(&self.positions);
        for ((x, v), cmd) in self.positions.iter_mut().zip(&mut self.velocities).zip(&self.commands) {
            *v = cmd.velocity;
            *x += cmd.velocity * dt;
        }
        self.step += 1;
        let t1 = t0 + dt;
        self.time_s = t1;
        // The goals and moving obstacles at the time of the new positions.
        self.planner.set_time(t1);
        // The planner's neighbour lists were just brought up to date at `previous`.
        self.metrics.observe_sharing(
            self.step,
            &self.previous,
            &self.positions,
            self.planner.goals(),
            self.planner.obstacles(),
            self.planner.shared_index(),
            false,
        );
        self.metrics.observe_moving(&self.previous, &self.positions, t0, t1, self.planner.moving_obstacles());
        self.formation_error.observe(self.planner.departed_s().is_some(), self.planner.goals(), &self.positions);
        self.record(None);
        self.termination = self.check_termination();
        self.termination
    }

    /// Runs to termination.
    #[must_use]
    pub fn run(self) -> PlanOutcome {
        self.run_with(&mut ())
    }

    /// Runs to termination, showing `observer` the current state, the state after every step
    /// and the end.
    #[must_use]
    pub fn run_with(mut self, observer: &mut dyn Observer) -> PlanOutcome {
        observer.observe(&self.view());
        let reason = loop {
            let stopped = self.step();
            observer.observe(&self.view());
            if let Some(reason) = stopped {
                break reason;
            }
        };
        observer.finished(&self.view(), reason);
        self.finish()
    }

    /// The current state, as observers see it.
    #[must_use]
    pub fn view(&self) -> StepView<'_> {
        StepView {
            step: self.step,
            max_steps: self.planner.params().max_steps,
            time_s: self.clock.time_s(self.step),
            positions: &self.positions,
            velocities: &self.velocities,
        }
    }

    /// Shows the recorder the current state (taken out for the call: the view borrows the
    /// whole simulation).
    fn record(&mut self, end: Option<TerminationReason>) {
        let mut recorder = std::mem::replace(&mut self.recorder, Recorder::new(Record::None));
        match end {
            None => recorder.observe(&self.view()),
            Some(reason) => recorder.finished(&self.view(), reason),
        }
        self.recorder = recorder;
    }

    /// Whether some drone is short of its goal and every such drone has its flag in `flags`
    /// (one per drone, in order).
    fn all_unfinished(&self, flags: impl Iterator<Item = bool>) -> bool {
        let tol = self.planner.params().goal_tolerance;
        let mut unfinished = self
            .positions
            .iter()
            .zip(self.planner.goals())
            .zip(flags)
            .filter(|((p, g), _)| p.distance(**g) > tol)
            .peekable();
        unfinished.peek().is_some() && unfinished.all(|(_, flag)| flag)
    }

    /// The drones that ended the run early (with [`TerminationReason::Blocked`]: the blocked;
    /// with [`TerminationReason::Stalled`]: the stalled;
    /// with [`TerminationReason::Unreachable`]: those whose goals cannot be reached).
    fn stopped_drones(&self, termination: TerminationReason) -> Vec<String> {
        let marked = |flags: &mut dyn Iterator<Item = bool>| -> Vec<String> {
            flags.zip(&self.ids).filter(|(b, _)| *b).map(|(_, id)| id.clone()).collect()
        };
        match termination {
            TerminationReason::Blocked => marked(&mut self.planner.blocked()),
            TerminationReason::Stalled => marked(&mut self.planner.stalled()),
            TerminationReason::Unreachable => marked(&mut self.planner.unreachable()),
            TerminationReason::AllReached | TerminationReason::MaxSteps | TerminationReason::PlannerError => Vec::new(),
        }
    }

    fn check_termination(&self) -> Option<TerminationReason> {
        let params = self.planner.params();
        let tol = params.goal_tolerance;
        if self.step == 0 && self.planner.unreachable().any(|u| u) {
            Some(TerminationReason::Unreachable)
        } else if self.planner.goals_settled()
            && self.positions.iter().zip(self.planner.goals()).all(|(p, g)| p.distance(*g) <= tol)
        {
            Some(TerminationReason::AllReached)
        } else if self.all_unfinished(self.planner.blocked()) {
            Some(TerminationReason::Blocked)
        } else if params.stop_when_stalled && self.all_unfinished(self.planner.stalled()) {
            Some(TerminationReason::Stalled)
        } else if self.step >= params.max_steps {
            Some(TerminationReason::MaxSteps)
        } else {
            None
        }
    }
}

/// Plans the scenario with its own method, recording every step.
///
/// ```
/// use swarmfield::{plan, Scenario, scenario::Format};
/// let s = Scenario::from_str_as("[[drones]]\nstart=[0.0,0.0,0.0]\ngoal=[3.0,0.0,0.0]\n", Format::Toml, "x.toml").unwrap();
/// assert!(plan(&s).report.success);
/// ```
#[must_use]
pub fn plan(scenario: &Scenario) -> PlanOutcome {
    Simulation::new(scenario, SimOptions::default()).run()
}
