//! The result of a plan in the shape of `swarmfield run --json`.
//!
//! Keys are part of the public interface. Distances are world units, times seconds. A value
//! that was never within reach (no obstacle near a drone, no pair of drones near each other) is
//! `null`.
//!
//! These are plain result types: they know nothing of the simulation, which fills them
//! ([`crate::sim`]), so a saved `metrics.json` reads back into them without the planner.

use crate::math::Real;
use serde::{Deserialize, Serialize};

/// Per-drone results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DroneReport {
    /// Drone id.
    pub id: String,
    /// Within the goal tolerance at the end.
    pub reached: bool,
    /// Distance to the goal at the end.
    pub final_distance: Real,
    /// Flown length.
    pub path_length: Real,
    /// Shortened length (`full`), else equal to `path_length`.
    pub optimized_length: Real,
    /// Distance from start to goal.
    pub straight_line_length: Real,
    /// Escapes started.
    pub escapes: u32,
    /// Steps at which the safety filter changed the field's command (0 with `safety = "off"`).
    #[serde(default)]
    pub filter_interventions: u32,
    /// Length of the first route the guide planned for the drone (`guided`; `null` for the
    /// other methods, and for a drone without a route).
    #[serde(default)]
    pub guide_length: Option<Real>,
    /// Routes the guide planned again during the flight (0 for the other methods).
    #[serde(default)]
    pub guide_replans: u32,
    /// Minimum clearance to obstacles: surface distance minus safety radius (negative: collision).
    pub min_clearance: Option<Real>,
    /// Direction reversals (see the oscillation measure).
    pub reversals: u32,
    /// Time at which the drone first came within its goal tolerance.
    pub reached_time_s: Option<Real>,
    /// Path its timed trajectory follows: `shortened` or `flown` (`null`: none computed).
    #[serde(default)]
    pub trajectory_source: Option<String>,
    /// Start delay of its timed trajectory, added to resolve a conflict (s).
    #[serde(default)]
    pub trajectory_start_delay_s: Option<Real>,
}

/// Swarm results: the object `run --json` prints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// Scenario name.
    pub scenario: String,
    /// Method run.
    pub method: String,
    /// The safety layer: `filter` or `off`.
    #[serde(default)]
    pub safety: String,
    /// Seed used.
    pub seed: u64,
    /// Every drone reached its goal and there was no collision.
    pub success: bool,
    /// Why the simulation stopped (`all_reached`, `max_steps`, `blocked` or `unreachable`).
    pub termination: String,
    /// The drones that ended the run early: with `blocked`, every drone the safety filter held
    /// away from its goal; with `unreachable`, every drone whose goal the guide found cannot be
    /// reached (empty otherwise).
    #[serde(default)]
    pub stopped_drones: Vec<String>,
    /// Steps simulated.
    pub steps: usize,
    /// Simulated time.
    pub time_s: Real,
    /// Minimum distance between drone centres over the flight (`null`: no pair ever in reach).
    pub min_separation: Option<Real>,
    /// Minimum obstacle clearance over all drones (`null`: no obstacle ever in reach).
    pub min_clearance: Option<Real>,
    /// Collision episodes (drone-drone below twice the safety radius, or clearance below 0).
    pub collisions: usize,
    /// Drones that reached their goal.
    pub drones_reached: usize,
    /// Total escapes.
    pub escapes: u32,
    /// Oscillation measure: mean direction reversals per drone.
    pub oscillation: Real,
    /// Total flown length.
    pub path_length: Real,
    /// Total shortened length.
    pub optimized_length: Real,
    /// Total straight-line length.
    pub straight_line_length: Real,
    /// Whether every shortened segment keeps the shortcut buffer (flown steps are kept as
    /// flown); `null` when no shortcut ran (methods other than `full`, or nothing recorded to
    /// shorten). Older files with `true` for those runs read back as `Some(true)`.
    #[serde(default)]
    pub shortcut_keeps_buffer: Option<bool>,
    /// Minimum distance between drone centres over the timed trajectories, exact over
    /// continuous time, over pairs that come within reach (`null`: no pair in reach, or no
    /// timed trajectory computed). At least twice the safety radius unless the flight collided.
    #[serde(default)]
    pub trajectory_min_separation: Option<Real>,
    /// Time until the last drone is at rest at the end of its timed trajectory (s).
    #[serde(default)]
    pub trajectory_duration_s: Option<Real>,
    /// Conflicting pairs found among the undelayed timed shortened paths, before resolution.
    #[serde(default)]
    pub trajectory_conflicts: Option<usize>,
    /// Conflicting pairs left after resolution (`null`: no timed trajectory computed): pairs
    /// of timed trajectories that come closer than the sum of their safety radii.
    #[serde(default)]
    pub trajectory_conflicts_left: Option<usize>,
    /// The drones whose timed trajectory has no certificate of clearance from every obstacle
    /// and world surface, by id (empty when every one has; `null`: no timed trajectory
    /// computed). Such a trajectory may cut into an obstacle, a moving one above all (a flown
    /// path trails its flight, and the obstacle does not wait).
    #[serde(default)]
    pub trajectory_uncertified: Option<Vec<String>>,
    /// Per-drone results.
    pub drones: Vec<DroneReport>,
    /// Formation slots: per formation drone, its slot index and goal (only with a formation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub assignment: Option<Vec<SlotReport>>,
    /// RMS distance of the formation drones from their slots once the leader has left the start
    /// (at the end of the flight for a formation without a route).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub formation_error_rms: Option<Real>,
    /// Maximum distance of a formation drone from its slot, over the same samples.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub formation_error_max: Option<Real>,
    /// When a moving formation's leader set off (after the drones formed up), s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub leader_departed_s: Option<Real>,
}

/// One formation drone's slot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SlotReport {
    /// Drone id.
    pub id: String,
    /// Slot index (in the order the formation generates them, or of `offsets`).
    pub slot: usize,
    /// Its goal: the slot at the end of the route.
    pub goal: [Real; 3],
    /// When the drone first came within its goal tolerance of its (moving) slot.
    pub reached_time_s: Option<Real>,
}
