//! The scenario file format as written by users (TOML, or the same structure in JSON).
//!
//! Every field is optional at this level so that validation can name each missing or wrong
//! key with its path; [`super::validate`] turns a [`ScenarioFile`] into a typed
//! [`super::Scenario`]. Unknown keys are rejected by serde (`deny_unknown_fields`).

use serde::{Deserialize, Serialize};

/// A scenario file: `name`, `seed`, `[planner]`, `[world]`, `[[obstacles]]`, `[[drones]]`,
/// `[formation]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Scenario name, used in reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Seed of every random choice (escape directions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Planner parameters; every key optional.
    #[serde(default)]
    pub planner: PlannerFile,
    /// The world's surfaces (floor, ceiling, geofence); absent: unbounded space.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world: Option<WorldFile>,
    /// Obstacles.
    #[serde(default)]
    pub obstacles: Vec<ObstacleFile>,
    /// Drones.
    #[serde(default)]
    pub drones: Vec<DroneFile>,
    /// A formation: drones without a `goal` get a slot in it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub formation: Option<FormationFile>,
}

/// The `[formation]` table (see the README's formation reference).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FormationFile {
    /// `"line"`, `"v"`, `"wedge"`, `"circle"`, `"grid"`, `"sphere"` or `"custom"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<String>,
    /// Distance between neighbouring slots (world units).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spacing: Option<f64>,
    /// Where the formation is (its leader starts), `[x, y, z]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 3]>,
    /// Degrees about +z (0 faces +x); with a route, added to the route's heading.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<f64>,
    /// Degrees, nose up.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch: Option<f64>,
    /// Slot offsets in the formation frame (x forward, y left, z up) for `shape = "custom"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offsets: Option<Vec<[f64; 3]>>,
    /// Points the leader flies through after `center`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub route: Option<Vec<[f64; 3]>>,
    /// Leader speed along the route (world units / s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
}

/// The `[world]` table (see the README's world reference): every key optional.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldFile {
    /// Floor height `z` (world units; free space is above it), or `"none"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<HeightOrNone>,
    /// Ceiling height `z` (free space is below it), or `"none"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ceiling: Option<HeightOrNone>,
    /// The geofence box `{ min = [x, y, z], max = [x, y, z] }`: free space is inside it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bounds: Option<BoundsFile>,
}

/// `world.bounds`: the corners of the geofence box.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsFile {
    /// Lower corner `[x, y, z]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<[f64; 3]>,
    /// Upper corner `[x, y, z]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<[f64; 3]>,
}

/// Either a height or the string `"none"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum HeightOrNone {
    /// A height `z` in world units.
    Height(f64),
    /// A keyword; only `"none"` is valid.
    Keyword(String),
}

/// Either a number (a distance, or for `reciprocal_horizon` a time) or the string `"off"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum DistanceOrOff {
    /// A distance in world units (a time in seconds for `reciprocal_horizon`).
    Distance(f64),
    /// A keyword; only `"off"` is valid.
    Keyword(String),
}

/// The `[planner]` table. See the README for every key, unit, paper symbol and default.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs, reason = "each key is documented in the README's scenario reference")]
pub struct PlannerFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attractive_gain: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_gain: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drone_gain: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_exponent: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub influence_distance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_radius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_tolerance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_speed: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_accel: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_jerk: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop_when_stalled: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_weight_saturation: Option<DistanceOrOff>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stall_step: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stall_step_count: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stall_window: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stall_window_distance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stall_window_progress: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stall_goal_distance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub escape_gain: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub escape_radius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub escape_max_steps: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shortcut_buffer: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reciprocal_horizon: Option<DistanceOrOff>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reciprocal_distance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sidestep: Option<f64>,
    pub guide_lookahead: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guide_cell: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guide_max_cells: Option<u64>,
}

/// One `[[obstacles]]` entry. Which keys are required depends on `shape`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleFile {
    /// Shape name; `"sphere"` when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<String>,
    /// Centre (sphere, box).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 3]>,
    /// Radius (sphere, cylinder), world units.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Full edge lengths `[sx, sy, sz]` (box).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<[f64; 3]>,
    /// Centre of the bottom disc (cylinder).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<[f64; 3]>,
    /// Height (cylinder), world units.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
    /// Constant velocity `[vx, vy, vz]` (world units / s) of a moving obstacle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[f64; 3]>,
    /// Timed waypoints `[[t, x, y, z], ...]` of a moving obstacle's reference point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<Vec<[f64; 4]>>,
}

/// One `[[drones]]` entry.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DroneFile {
    /// Identifier; `d1`, `d2`, ... by position when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
    /// Start position.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<[f64; 3]>,
    /// Goal position.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal: Option<[f64; 3]>,
    /// The drone's own safety radius (world units); the planner's when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_radius: Option<f64>,
    /// The drone's own speed limit (world units / s); the planner's when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_speed: Option<f64>,
    /// The drone's own acceleration limit (world units / s^2); the planner's when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_accel: Option<f64>,
}
