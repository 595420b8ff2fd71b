//! Scenarios: the typed, validated description of one planning problem.
//!
//! A [`Scenario`] is only ever built by validating a [`ScenarioFile`], so everything downstream
//! can rely on finite numbers, positive radii and gains, and starts and goals clear of
//! obstacles, of the world's surfaces ([`World`], `[world]`) and of each other.

pub mod checks;
mod file;
mod formation;
#[cfg(feature = "io")]
mod keys;
#[cfg(feature = "io")]
mod load;
#[cfg(feature = "io")]
mod overrides;
mod shapes;
#[cfg(feature = "io")]
mod tree;
mod validate;
mod world;

pub use crate::obstacle::{Motion, Obstacle, Waypoint};
pub use file::{
    BoundsFile, DistanceOrOff, DroneFile, FormationFile, HeightOrNone, ObstacleFile, PlannerFile, ScenarioFile,
    WorldFile,
};
#[cfg(feature = "io")]
pub use load::{Format, MAX_FILE_BYTES};
#[cfg(feature = "io")]
pub use overrides::Override;
pub use validate::{
    MAX_DRONES, MAX_MAGNITUDE, MAX_OBSTACLES, MAX_RECORDED_SAMPLES, MAX_STEPS, MIN_INFLUENCE_DISTANCE,
    check_record_budget,
};
pub use world::World;

use crate::error::Result;
use crate::formation::Formation;
use crate::math::Vec3;
use crate::params::{DroneLimits, PlannerParams};
use serde::Serialize;
#[cfg(feature = "io")]
use std::path::Path;

/// One drone of the swarm.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Drone {
    /// Identifier, unique within the scenario.
    pub id: String,
    /// Start position (world units).
    pub start: Vec3,
    /// Goal position (world units); for a formation drone, its slot at the end of the route.
    pub goal: Vec3,
    /// Its own safety radius, speed and acceleration limits (the planner's unless the
    /// `[[drones]]` entry sets them).
    pub limits: DroneLimits,
}

/// A validated scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scenario {
    /// Name used in reports.
    pub name: String,
    /// Seed of every random choice.
    pub seed: u64,
    /// Planner parameters.
    pub params: PlannerParams,
    /// Obstacles, as the file gives them (the world's surfaces are in `world`).
    pub obstacles: Vec<Obstacle>,
    /// The world's surfaces (`[world]`); unbounded when the file has none.
    pub world: World,
    /// Drones.
    pub drones: Vec<Drone>,
    /// The formation, when the file has a `[formation]` table.
    pub formation: Option<Formation>,
}

impl Scenario {
    /// Reads and validates a scenario file; the format is chosen by extension
    /// (`.toml` or `.json`).
    ///
    /// # Errors
    /// [`crate::Error::Io`], [`crate::Error::UnsupportedFormat`], [`crate::Error::Parse`] or
    /// [`crate::Error::Invalid`] listing every problem.
    #[cfg(feature = "io")]
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self> {
        load::from_path(path.as_ref(), &[])
    }

    /// Reads a scenario file, applies `overrides` to it (in order) and validates the result,
    /// so an overridden value meets the rules of the file's values; its problems are reported
    /// under `--set KEY` (see [`Override`]).
    ///
    /// ```
    /// use swarmfield::Scenario;
    /// use swarmfield::scenario::Override;
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/trap.toml");
    /// let s = Scenario::from_path_with(path, &[Override::parse("planner.dt=0.02").unwrap()]).unwrap();
    /// assert_eq!(s.params.dt, 0.02);
    /// let err = Scenario::from_path_with(path, &[Override::parse("planner.dt=-1").unwrap()]).unwrap_err();
    /// assert!(err.to_string().contains("--set planner.dt = -1: must be in (0, 1] seconds"));
    /// ```
    ///
    /// # Errors
    /// As [`Scenario::from_path`].
    #[cfg(feature = "io")]
    pub fn from_path_with(path: impl AsRef<Path>, overrides: &[Override]) -> Result<Self> {
        load::from_path(path.as_ref(), overrides)
    }

    /// Parses and validates scenario text in the given format; `source_name` names it in errors.
    ///
    /// ```
    /// use swarmfield::{Scenario, scenario::Format};
    /// let text = r#"
    /// name = "one"
    /// [[drones]]
    /// start = [0.0, 0.0, 0.0]
    /// goal = [5.0, 0.0, 0.0]
    /// "#;
    /// let s = Scenario::from_str_as(text, Format::Toml, "inline.toml").unwrap();
    /// assert_eq!(s.drones[0].id, "d1");
    /// ```
    ///
    /// # Errors
    /// [`crate::Error::Parse`] or [`crate::Error::Invalid`].
    #[cfg(feature = "io")]
    pub fn from_str_as(text: &str, format: Format, source_name: &str) -> Result<Self> {
        load::from_text(text, format, source_name, &[])
    }

    /// Parses scenario text, applies `overrides` to it (in order) and validates the result, as
    /// [`Scenario::from_path_with`] does for a file.
    ///
    /// ```
    /// use swarmfield::{Scenario, scenario::{Format, Override}};
    /// let text = "[[drones]]\nstart = [0.0, 0.0, 0.0]\ngoal = [5.0, 0.0, 0.0]\n";
    /// let s = Scenario::from_str_with(text, Format::Toml, "x.toml", &[Override::parse("seed=4").unwrap()]).unwrap();
    /// assert_eq!(s.seed, 4);
    /// ```
    ///
    /// # Errors
    /// [`crate::Error::Parse`] or [`crate::Error::Invalid`].
    #[cfg(feature = "io")]
    pub fn from_str_with(text: &str, format: Format, source_name: &str, overrides: &[Override]) -> Result<Self> {
        load::from_text(text, format, source_name, overrides)
    }

    /// Validates an in-memory scenario file.
    ///
    /// # Errors
    /// [`crate::Error::Invalid`] listing every problem.
    pub fn from_file(file: &ScenarioFile, source_name: &str) -> Result<Self> {
        validate::validate(file, source_name)
    }

    /// Applies `overrides` to an in-memory scenario file and validates the result (problems have
    /// no location; those of an override are under `--set KEY`).
    ///
    /// ```
    /// use swarmfield::Scenario;
    /// use swarmfield::scenario::{DroneFile, Override, ScenarioFile};
    /// let file = ScenarioFile {
    ///     drones: vec![DroneFile { start: Some([0.0; 3]), goal: Some([5.0, 0.0, 0.0]), ..DroneFile::default() }],
    ///     ..ScenarioFile::default()
    /// };
    /// let s = Scenario::from_file_with(&file, "gen", &[Override::parse("planner.max_speed=1.5").unwrap()]).unwrap();
    /// assert_eq!(s.params.max_speed, 1.5);
    /// ```
    ///
    /// # Errors
    /// [`crate::Error::Invalid`] listing every problem.
    #[cfg(feature = "io")]
    pub fn from_file_with(file: &ScenarioFile, source_name: &str, overrides: &[Override]) -> Result<Self> {
        load::from_file(file, source_name, overrides)
    }

    /// What the planner flies among: the scenario's obstacles, in order, followed by the
    /// world's surfaces as static [`crate::geometry::Shape::Plane`] obstacles
    /// ([`World::obstacles`]). Without `[world]` this is `obstacles` itself.
    ///
    /// ```
    /// use swarmfield::{Scenario, scenario::Format};
    /// let text = "[world]\nfloor = 0.0\nceiling = 4.0\n[[obstacles]]\ncenter = [5.0, 0.0, 2.0]\nradius = 1.0\n\
    ///             [[drones]]\nstart = [0.0, 0.0, 1.5]\ngoal = [9.0, 0.0, 1.5]\n";
    /// let s = Scenario::from_str_as(text, Format::Toml, "hall.toml").unwrap();
    /// assert_eq!((s.obstacles.len(), s.obstacles_and_surfaces().len()), (1, 3));
    /// ```
    #[must_use]
    pub fn obstacles_and_surfaces(&self) -> Vec<Obstacle> {
        let mut all = self.obstacles.clone();
        all.extend(self.world.obstacles());
        all
    }

    /// The scenario as a file structure with every key written out (for saving a resolved
    /// scenario next to its results, and for generators).
    #[must_use]
    pub fn to_file(&self) -> ScenarioFile {
        validate::to_file(self)
    }
}
