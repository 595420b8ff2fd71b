//! The end of a simulation: the shortcut of the flown paths, the timed trajectories, and the
//! [`RunReport`] filled from the metrics.

use super::{Record, Simulation, TerminationReason, Trajectory};
use crate::math::{Real, Vec3};
use crate::obstacle::path_clear_of_sweeps;
use crate::planner::EscapeEvent;
use crate::report::{DroneReport, RunReport, SlotReport};
use crate::shortcut::{Shortcut, ShortcutObstacles};
use crate::spatial::IndexKind;
use crate::timing::{TimedSwarm, TimedTrajectory, TimingLimits, time_swarm};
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
            (0..self.positions.len())
                .map(|i| {
                    obstacles.shortcut(
                        &trajectory.path(i),
                        self.planner.limits()[i].safety_radius,
                        params.shortcut_buffer,
                    )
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

    /// Times the shortened paths (those that keep their buffer) and the flown ones, and
    /// resolves conflicts between drones ([`crate::timing`]).
    fn time_trajectories(&self, shortened: &[Shortcut]) -> TimedSwarm {
        let params = self.planner.params();
        let trajectory = self.recorder.trajectory();
        let times: Vec<f64> = trajectory.frames.iter().map(|f| f.time_s).collect();
        let flown: Vec<TimedTrajectory> =
            (0..self.positions.len()).map(|i| TimedTrajectory::flown(&times, &trajectory.path(i))).collect();
        let via_points: Vec<Option<Vec<Vec3>>> = (0..self.positions.len())
            .map(|i| {
                shortened
                    .get(i)
                    .filter(|s| {
                        s.keeps_buffer
                            && self.clear_of_moving_obstacles(i, &s.points)
                            && !self.formation.as_ref().is_some_and(|f| f.moves_drone(i))
                    })
                    .map(|s| s.points.clone())
            })
            .collect();
        // One set of limits for the swarm: with drones of their own limits, the most cautious
        // (the largest radius, the lowest speed and acceleration), which every drone can fly
        // and which keeps every pair apart.
        let limits = self.planner.limits();
        let fold = |f: fn(&crate::DroneLimits) -> Real, pick: fn(Real, Real) -> Real| {
            limits.iter().map(f).reduce(pick).unwrap_or_else(|| f(&params.drone_limits()))
        };
        let safety_radius = fold(|l| l.safety_radius, Real::max);
        let limits = TimingLimits {
            safety_radius,
            max_speed: fold(|l| l.max_speed, Real::min),
            max_accel: fold(|l| l.max_accel, Real::min),
            reach: params.influence_distance + 2.0 * safety_radius,
        };
        time_swarm(&via_points, &flown, self.metrics.min_separation, limits)
    }

    /// Whether a shortened path keeps the shortcut buffer from everything the moving obstacles
    /// sweep. Its new segments always do; a flown step inside a swept region was clear only at
    /// the time it was flown, so such a path is not retimed: the drone keeps its flown timing.
    fn clear_of_moving_obstacles(&self, drone: usize, points: &[Vec3]) -> bool {
        let params = self.planner.params();
        let need = self.planner.limits()[drone].safety_radius + params.shortcut_buffer;
        path_clear_of_sweeps(self.planner.moving_obstacles().map(|(_, o)| o), points, need)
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
            drones,
            assignment: None,
            formation_error_rms: None,
            formation_error_max: None,
            leader_departed_s: None,
        }
    }
}
