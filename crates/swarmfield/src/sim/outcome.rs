//! The end of a simulation: the shortcut of the flown paths, the timed trajectories, and the
//! [`RunReport`] filled from the metrics.

use super::{Record, Simulation, TerminationReason, Trajectory};
use crate::math::{Real, Vec3};
use crate::planner::EscapeEvent;
use crate::report::{DroneReport, RunReport, SlotReport};
use crate::shortcut::{Shortcut, ShortcutObstacles};
use crate::spatial::IndexKind;
use crate::timing::{SwarmPaths, TimedSwarm, TimingLimits, time_swarm};
use serde::Serialize;

/// Everything a plan produced.
#[derive(Clone, Debug, Serialize)]
pub struct PlanOutcome {
    /// The metrics, in the shape of `run --json`.
    pub report: RunReport,
    /// The recorded trajectory.
    pub trajectory: Trajectory,
    /// The shortened path of each drone (`full` only; empty otherwise).
    pub shortened: Vec<Shortcut>,
    /// Every escape that started.
    pub escapes: Vec<EscapeEvent>,
    /// The first route the guide planned for each drone (`guided` only; empty otherwise, and
    /// for a drone without a route).
    pub guides: Vec<Vec<Vec3>>,
    /// The timed trajectories (shortened where conflict-free, flown otherwise); `None` unless
    /// every step was recorded (`Record::Every(1)`, the default).
    pub timed: Option<TimedSwarm>,
}

impl Simulation {
    /// Ends the simulation (at whatever step it is) and builds the outcome.
    #[must_use]
    pub fn finish(mut self) -> PlanOutcome {
        let termination = self.termination.unwrap_or(TerminationReason::MaxSteps);
        self.record(Some(termination));
        let trajectory = self.recorder.trajectory();
        let params = *self.planner.params();
        let goals = self.planner.goals();
        let shortcut_ran = params.method.shortcuts() && self.options.record != Record::None;
        let shortened: Vec<Shortcut> = if shortcut_ran {
            // Indexed once for every drone's path; the all-pairs oracle visits every obstacle
            // per segment (both give the same paths, bit for bit).
            let obstacles = self.planner.all_obstacles();
            let obstacles = match self.planner.index() {
                IndexKind::Grid => ShortcutObstacles::new(obstacles),
                IndexKind::None => ShortcutObstacles::all_pairs(obstacles),
            };
            // Recorded every k-th step (k > 1), a path's points are samples: the chord between
            // two of them was never flown, so it counts as a shortcut segment.
            let every_step = self.options.record == Record::Every(1);
            (0..self.positions.len())
                .map(|i| {
                    let (path, r) = (trajectory.path(i), self.planner.limits()[i].safety_radius);
                    if every_step {
                        obstacles.shortcut(&path, r, params.shortcut_buffer)
                    } else {
                        obstacles.shortcut_samples(&path, r, params.shortcut_buffer)
                    }
                })
                .collect()
        } else {
            Vec::new()
        };
        let escapes: Vec<u32> = self.planner.escapes().collect();
        let interventions: Vec<u32> = self.planner.filter_interventions().collect();
        let guide_lengths: Vec<Option<Real>> = self.planner.guide_lengths().collect();
        let guide_replans: Vec<u32> = self.planner.guide_replans().collect();
        let m = &self.metrics;
        let drones: Vec<DroneReport> = (0..self.positions.len())
            .map(|i| {
                let final_distance = self.positions[i].distance(goals[i]);
                let metrics = m.drone(i);
                DroneReport {
                    id: self.ids[i].clone(),
                    reached: final_distance <= params.goal_tolerance,
                    final_distance,
                    path_length: metrics.path_length,
                    optimized_length: shortened.get(i).map_or(metrics.path_length, |s| s.length),
                    straight_line_length: self.straight[i],
                    escapes: escapes[i],
                    filter_interventions: interventions[i],
                    guide_length: guide_lengths[i],
                    guide_replans: guide_replans[i],
                    min_clearance: metrics.min_clearance,
                    reversals: metrics.reversals,
                    reached_time_s: metrics.first_reached.map(|s| self.clock.time_s(s)),
                    trajectory_source: None,
                    trajectory_start_delay_s: None,
                }
            })
            .collect();
        // Without a shortcut there is nothing whose buffer could be kept or lost.
        let keeps_buffer = shortcut_ran.then(|| shortened.iter().all(|s| s.keeps_buffer));
        let mut report = self.swarm_report(termination, drones, keeps_buffer);
        if let Some(f) = &self.formation {
            self.formation_error.finish(f, goals, &self.positions);
            report.success &= self.planner.goals_settled();
            report.assignment = Some(
                f.members
                    .iter()
                    .map(|mb| SlotReport {
                        id: self.ids[mb.drone].clone(),
                        slot: mb.slot,
                        goal: goals[mb.drone].to_array(),
                        reached_time_s: m.drone(mb.drone).first_reached.map(|s| self.clock.time_s(s)),
                    })
                    .collect(),
            );
            report.formation_error_rms = Some(self.formation_error.rms());
            report.formation_error_max = Some(self.formation_error.max);
            report.leader_departed_s = self.departed_step.map(|s| self.clock.time_s(s));
        }
        // The flown fallback must be the flight itself, which the metrics checked: only a
        // trajectory recorded at every step is.
        let timed = (self.options.record == Record::Every(1)).then(|| self.time_trajectories(&shortened));
        if let Some(t) = &timed {
            report.trajectory_min_separation = t.min_separation;
            report.trajectory_duration_s = Some(t.duration_s);
            report.trajectory_conflicts = Some(t.conflicts_found);
            report.trajectory_conflicts_left = Some(t.conflicts_left);
            report.trajectory_uncertified = Some(t.uncertified.iter().map(|&i| self.ids[i].clone()).collect());
            for (d, tr) in report.drones.iter_mut().zip(&t.trajectories) {
                d.trajectory_source = Some(tr.source.name().to_owned());
                d.trajectory_start_delay_s = Some(tr.start_delay_s);
            }
        }
        let guides = if params.method.guides() {
            self.planner.guide_routes().map(|r| r.map(|r| r.points().to_vec()).unwrap_or_default()).collect()
        } else {
            Vec::new()
        };
        PlanOutcome {
            report,
            trajectory: self.recorder.into_trajectory(),
            shortened,
            escapes: self.planner.escape_events().to_vec(),
            guides,
            timed,
        }
    }

    /// Times the shortened paths and the flown ones, and resolves conflicts between drones
    /// ([`crate::timing`]). A drone that follows a moving formation keeps its flown path: its
    /// timing is the formation's.
    fn time_trajectories(&self, shortened: &[Shortcut]) -> TimedSwarm {
        let params = self.planner.params();
        let trajectory = self.recorder.trajectory();
        let flown: Vec<Vec<Vec3>> = (0..self.positions.len()).map(|i| trajectory.path(i)).collect();
        let via_points: Vec<Option<Vec<Vec3>>> = (0..self.positions.len())
            .map(|i| {
                shortened
                    .get(i)
                    .filter(|_| !self.formation.as_ref().is_some_and(|f| f.moves_drone(i)))
                    .map(|s| s.points.clone())
            })
            .collect();
        // Each drone keeps its own limits; a pair keeps the sum of its radii apart.
        let limits = self.planner.limits();
        let largest_radius = limits.iter().map(|l| l.safety_radius).fold(params.safety_radius, Real::max);
        let timing =
            TimingLimits { max_jerk: params.max_jerk, reach: params.influence_distance + 2.0 * largest_radius };
        let paths = SwarmPaths {
            shortened: &via_points,
            flown: &flown,
            limits,
            dt_s: params.dt,
            obstacles: self.planner.all_obstacles(),
            goals: self.planner.goals(),
            goal_tolerance: params.goal_tolerance,
        };
        time_swarm(&paths, timing)
    }

    /// The swarm-wide figures: sums and extremes over the drones' reports, and the metrics'
    /// pair figures. The timed-trajectory and formation keys are filled by the caller.
    fn swarm_report(
        &self,
        termination: TerminationReason,
        drones: Vec<DroneReport>,
        keeps_buffer: Option<bool>,
    ) -> RunReport {
        let params = self.planner.params();
        let metrics = &self.metrics;
        let reached = drones.iter().filter(|d| d.reached).count();
        let n = drones.len().max(1) as Real;
        let min_clearance = drones.iter().filter_map(|d| d.min_clearance).reduce(Real::min);
        RunReport {
            scenario: self.scenario_name.clone(),
            method: params.method.name().to_owned(),
            safety: params.safety.name().to_owned(),
            seed: self.seed,
            success: reached == drones.len() && metrics.collisions == 0,
            termination: termination.name().to_owned(),
            stopped_drones: self.stopped_drones(termination),
            steps: self.step,
            time_s: self.clock.time_s(self.step),
            min_separation: metrics.min_separation,
            min_clearance,
            collisions: metrics.collisions,
            drones_reached: reached,
            escapes: drones.iter().map(|d| d.escapes).sum(),
            oscillation: drones.iter().map(|d| Real::from(d.reversals)).sum::<Real>() / n,
            path_length: drones.iter().map(|d| d.path_length).sum(),
            optimized_length: drones.iter().map(|d| d.optimized_length).sum(),
            straight_line_length: drones.iter().map(|d| d.straight_line_length).sum(),
            shortcut_keeps_buffer: keeps_buffer,
            trajectory_min_separation: None,
            trajectory_duration_s: None,
            trajectory_conflicts: None,
            trajectory_conflicts_left: None,
            trajectory_uncertified: None,
            drones,
            assignment: None,
            formation_error_rms: None,
            formation_error_max: None,
            leader_departed_s: None,
        }
    }
}
