//! One planner step for one drone, as a pipeline of passes over read-only step inputs:
//!
//! 1. **sources**: the obstacles, then the drones, whose clearance is within `rho0`, each in
//!    index order ([`StepContext::gather_sources`]);
//! 2. **field**: the APF force of those sources, plus the moving obstacles' repulsion;
//! 3. **escape**: the stall detector's sideways push (`escape` and `full`), turned along the
//!    world surfaces among the sources;
//! 4. **kinematics**: the force read as a desired velocity under the speed, acceleration and
//!    arrival limits ([`crate::kinematics`]): the drone's velocity command.
//!
//! A further pass (a velocity filter, say) goes between 4 and the caller's integrator, reading
//! the same [`StepContext`]. Each drone's passes read only the step's inputs and write only
//! that drone's [`DroneMemory`], so the drones are processed in any order, on any number of
//! threads, with identical results.

use crate::escape::EscapeMemory;
use crate::field::{FieldParams, RepulsiveSource};
use crate::kinematics::Kinematics;
use crate::math::Vec3;
use crate::obstacle::{MovingSnapshot, Obstacle};
use crate::params::PlannerParams;
use crate::spatial::{NEAR_LIST_MARGIN, NearList, NeighbourLists, ObstacleIndex};

/// Below this many drones a step runs on the calling thread (rayon's overhead would dominate).
pub const PARALLEL_MIN_DRONES: usize = 256;

/// How many repulsive sources a drone had in a step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) struct SourceCounts {
    /// Obstacles within `rho0`.
    pub(super) obstacles: u32,
    /// Other drones within `rho0`.
    pub(super) drones: u32,
}

/// What one drone carries from step to step.
#[derive(Clone, Debug)]
pub(super) struct DroneMemory {
    /// The stall detector and any escape in progress.
    pub(super) escape: EscapeMemory,
    /// Cached obstacle candidates.
    pub(super) near: NearList,
    /// Its sources in the last step.
    pub(super) sources: SourceCounts,
    /// Whether an escape started in the last step.
    pub(super) escape_started: bool,
}

impl DroneMemory {
    /// Fresh memory for drone `index` under `seed`.
    pub(super) fn new(seed: u64, index: usize) -> Self {
        Self {
            escape: EscapeMemory::new(seed, index),
            near: NearList::default(),
            sources: SourceCounts::default(),
            escape_started: false,
        }
    }
}

/// How a step finds each drone's neighbours.
#[derive(Clone, Copy)]
pub(super) enum Neighbours<'a> {
    /// Every obstacle and every drone (the oracle).
    AllPairs,
    /// Candidates from the indexes, tested exactly.
    Indexed { lists: &'a NeighbourLists, obstacles: &'a ObstacleIndex },
}

/// Read-only inputs of one step, shared by all drones.
pub(super) struct StepContext<'a> {
    pub(super) params: &'a PlannerParams,
    pub(super) field: &'a FieldParams,
    pub(super) kinematics: &'a Kinematics,
    /// The static obstacles.
    pub(super) obstacles: &'a [Obstacle],
    pub(super) neighbours: Neighbours<'a>,
    pub(super) goals: &'a [Vec3],
    /// Moving obstacles at the current time.
    pub(super) moving: &'a MovingSnapshot,
    pub(super) positions: &'a [Vec3],
    pub(super) velocities: &'a [Vec3],
}

/// A drone's repulsive sources, each tagged with its obstacle or drone index.
pub(super) type Sources = Vec<(u32, RepulsiveSource)>;

impl StepContext<'_> {
    /// Fills `sources` with drone `i`'s repulsive sources within `rho0`: obstacles in index
    /// order, then drones in index order (the tag is the obstacle or drone index); returns the
    /// number of obstacle sources.
    pub(super) fn gather_sources(&self, i: usize, near: &mut NearList, sources: &mut Sources) -> usize {
        let p = self.positions[i];
        let rho0 = self.field.influence_distance;
        sources.clear();
        let obstacle = |j: usize, sources: &mut Sources| {
            let s = self.field.obstacle_source(&self.obstacles[j].shape, p);
            if s.clearance <= rho0 {
                sources.push((j as u32, s));
            }
        };
        // Centre distance beyond which a drone is surely outside rho0 (a relative margin far
        // above rounding), tested on the squared distance before the source is computed.
        let cut = (rho0 + 2.0 * self.field.safety_radius) * (1.0 + 1e-9);
        let cut_sq = cut * cut;
        let drone = |k: usize, q: Vec3, sources: &mut Sources| {
            if k != i && p.distance_squared(q) <= cut_sq {
                let s = self.field.drone_source(i, p, k, q);
                if s.clearance <= rho0 {
                    sources.push((k as u32, s));
                }
            }
        };
        match self.neighbours {
            Neighbours::AllPairs => {
                (0..self.obstacles.len()).for_each(|j| obstacle(j, sources));
                let first_drone = sources.len();
                self.positions.iter().enumerate().for_each(|(k, &q)| drone(k, q, sources));
                first_drone
            }
            Neighbours::Indexed { lists, obstacles } => {
                // Box distance <= surface distance, so every clearance <= rho0 is within
                // rho0 + r_safe of the box.
                let radius = rho0 + self.field.safety_radius;
                for &j in near.get(obstacles, p, radius, NEAR_LIST_MARGIN * radius) {
                    obstacle(j as usize, sources);
                }
                let first_drone = sources.len();
                for &k in lists.candidates(i) {
                    drone(k as usize, self.positions[k as usize], sources);
                }
                first_drone
            }
        }
    }

    /// Runs drone `i`'s passes: its velocity command, with `memory` updated (`scratch` holds
    /// its sources afterwards).
    pub(super) fn drone_command(&self, i: usize, memory: &mut DroneMemory, scratch: &mut Sources) -> Vec3 {
        let p = self.positions[i];
        let goal = self.goals[i];
        let obstacle_sources = self.gather_sources(i, &mut memory.near, scratch);
        memory.sources =
            SourceCounts { obstacles: obstacle_sources as u32, drones: (scratch.len() - obstacle_sources) as u32 };
        let mut force = self.field.total_force(p, goal, scratch.iter().map(|&(_, s)| s));
        force += self.field.moving_force(p, goal, self.moving);
        memory.escape_started = false;
        if self.params.method.escapes() {
            let rho_g = p.distance(goal);
            let k = self.kinematics;
            let free_speed =
                k.max_speed.min(self.field.attractive_gain * rho_g).min((2.0 * k.max_accel * rho_g).sqrt());
            // The world surfaces within rho0 (plane sources), which the escape is turned along.
            let surfaces = scratch[..obstacle_sources]
                .iter()
                .filter(|&&(j, _)| self.obstacles[j as usize].shape.is_unbounded())
                .map(|&(_, s)| s.normal);
            let (push, started) =
                memory.escape.update(p, goal, free_speed * k.dt, &self.params.stall, &self.params.escape, surfaces);
            force += push;
            memory.escape_started = started;
        }
        self.kinematics.velocity_command(force, self.velocities[i], goal - p)
    }

    /// Every drone's command into `commands`, its memory in `drones` updated: in parallel from
    /// [`PARALLEL_MIN_DRONES`] drones on (with the `parallel` feature), in index order below.
    pub(super) fn command_all(&self, commands: &mut [Vec3], drones: &mut [DroneMemory]) {
        let work = |scratch: &mut Sources, (i, (cmd, memory)): (usize, (&mut Vec3, &mut DroneMemory))| {
            *cmd = self.drone_command(i, memory, scratch);
        };
        #[cfg(feature = "parallel")]
        if commands.len() >= PARALLEL_MIN_DRONES {
            use rayon::prelude::*;
            commands
                .par_iter_mut()
                .zip(drones.par_iter_mut())
                .enumerate()
                .with_min_len(64)
                .for_each_init(Vec::new, work);
            return;
        }
        let mut scratch = Vec::new();
        commands.iter_mut().zip(drones.iter_mut()).enumerate().for_each(|item| work(&mut scratch, item));
    }
}
