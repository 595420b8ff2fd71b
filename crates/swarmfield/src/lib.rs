//! # swarmfield
//!
//! Real-time, collision-free 3D path planning for drone formations with an improved
//! artificial potential field (APF), after "Improved APF for 3D drone formation path planning":
//!
//! 1. **GNRON fix** ([`field`]): repulsion weighted by the goal distance `rho_g^p` (bounded
//!    far from the goal), with its exact gradient `F_rep1 + F_rep2`;
//! 2. **local-minimum escape** ([`escape`]): stall detection and a sideways push orthogonal to
//!    the goal direction;
//! 3. **regression-search shortcutting** ([`shortcut`]) of the flown paths.
//!
//! ```
//! use swarmfield::{plan, Scenario};
//! let scenario = Scenario::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/gnron.toml")).unwrap();
//! let outcome = plan(&scenario);
//! assert!(outcome.report.success);
//! ```
//!
//! The online API is [`Planner`]; the batch executor is [`Simulation`].
//!
//! ## Features
//!
//! - `parallel` (default): drones stepped in parallel with rayon, bit-identical to serial;
//! - `scenes` (default): the scene generators ([`generate`]) and the synthetic benchmark swarm
//!   ([`mod@bench`]) used by `swarmfield gen`, `sweep` and `bench`, the benchmarks and the oracle
//!   tests. They are fixtures for studies, not part of planning, so a lean build
//!   (`default-features = false`) leaves them out;
//! - `io` (default): scenario files, TOML and JSON text with located problems and overrides
//!   (`toml`, `serde_json`, `strsim`). A lean build plans from a [`scenario::ScenarioFile`]
//!   value validated by [`Scenario::from_file`] (the same rules), or from parts with the online
//!   [`Planner`], so a flight stack embeds the planner without the file formats. The
//!   formation assignment's Hungarian algorithm (`pathfinding`) stays: it is planning, not a
//!   format.

// The core's own oracle tests build their scenes on the benchmark swarm, in every build.
#[cfg(any(test, feature = "scenes"))]
pub mod bench;
pub mod error;
pub mod escape;
pub mod field;
pub mod formation;
#[cfg(feature = "scenes")]
pub mod generate;
pub mod geometry;
pub mod kinematics;
pub mod math;
pub mod obstacle;
pub mod params;
pub mod planner;
pub mod report;
pub mod rng;
pub mod safety;
pub mod scenario;
pub mod shortcut;
pub mod sim;
pub mod spatial;
pub mod timing;

/// The vector library of the API, re-exported so that users name the very version the crate
/// uses (`swarmfield::glam::DVec3` is [`Vec3`]) without pinning it themselves.
pub use glam;

pub use error::{Error, Problem, Result};
pub use math::{Real, Vec3};
pub use params::{DroneLimits, Method, PlannerParams};
pub use planner::{Command, Planner, TrackedObstacle};
pub use report::{DroneReport, RunReport, SlotReport};
pub use scenario::Scenario;
pub use sim::{PlanOutcome, SimOptions, Simulation, TerminationReason, plan};
