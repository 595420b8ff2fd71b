//! Synthetic swarms of any size with a chosen mean number of neighbours, for benchmarks.
//!
//! A drone feels another one when their centres are within `R = rho0 + 2 r_safe`, so a swarm of
//! number density `n` has on average `K = n 4/3 pi R^3` neighbours inside it. For a requested
//! `K` the `N` starts are put on a cubic lattice of spacing `a = n^(-1/3)` (filled along x,
//! then y, then z, so indices follow space as in a real formation), each jittered uniformly by
//! up to `0.45 (a - 2 r_safe - margin)` per axis so no two starts come closer than `2 r_safe`.
//! Every goal is its start moved by `travel` along +x: the swarm crosses the scene as a block,
//! keeping its density, and nobody arrives within the benchmark.
//!
//! `M` spheres of radius 0.2 to 1.0 are scattered uniformly through the box the swarm flies
//! through (extended along x so they fill at most 5 % of it), rejecting any within
//! `r_safe + 0.2` of a start or goal. The scene is built directly (not parsed), valid by
//! construction: finite, drones clear of each other and of obstacles.

use crate::error::{Error, Result};
use crate::geometry::{Shape, Sphere};
use crate::math::{Real, Vec3};
use crate::obstacle::Obstacle;
use crate::params::{Method, PlannerParams};
use crate::rng::DroneRng;
use crate::safety::SafetyMode;
use crate::scenario::{Drone, Scenario};
use crate::spatial::DroneGrid;

/// Largest mean neighbour count a lattice of safe spacing allows with some jitter.
pub const MAX_NEIGHBOURS: Real = 200.0;

/// Obstacle radii are drawn uniformly from this range (world units).
const OBSTACLE_RADII: (Real, Real) = (0.2, 1.0);

/// Extra clearance kept between a sphere and any start or goal (world units).
const OBSTACLE_MARGIN: Real = 0.2;

/// A synthetic benchmark swarm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SyntheticSwarm {
    /// Number of drones N.
    pub drones: usize,
    /// Number of spheres M.
    pub obstacles: usize,
    /// Mean number of neighbours K within `rho0` in the swarm's interior.
    pub neighbours: Real,
    /// Seed of the jitter and of the obstacle placement.
    pub seed: u64,
    /// Distance from every start to its goal, along +x (world units).
    pub travel: Real,
    /// Method the scenario runs.
    pub method: Method,
    /// The safety layer.
    pub safety: SafetyMode,
}

impl SyntheticSwarm {
    /// A swarm with `escape` and the safety filter, seed 1 and a travel of 1000 world units.
    #[must_use]
    pub fn new(drones: usize, obstacles: usize, neighbours: Real) -> Self {
        Self {
            drones,
            obstacles,
            neighbours,
            seed: 1,
            travel: 1000.0,
            method: Method::Escape,
            safety: SafetyMode::Filter,
        }
    }

    /// The lattice spacing `a` for the requested density, with the default parameters.
    #[must_use]
    pub fn spacing(&self, params: &PlannerParams) -> Real {
        let reach = params.influence_distance + 2.0 * params.safety_radius;
        let density = self.neighbours / (4.0 / 3.0 * std::f64::consts::PI * reach.powi(3));
        density.powf(-1.0 / 3.0)
    }

    /// Builds the scenario, with the default planner parameters and `max_steps` steps.
    ///
    /// ```
    /// use swarmfield::bench::SyntheticSwarm;
    /// let s = SyntheticSwarm::new(1000, 200, 20.0).scenario(100).unwrap();
    /// assert_eq!((s.drones.len(), s.obstacles.len()), (1000, 200));
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `drones`, `obstacles`, `neighbours`, `travel` or
    /// `steps` when out of range.
    pub fn scenario(&self, max_steps: usize) -> Result<Scenario> {
        let invalid = |field: &str, value: String, rule: &str| Error::InvalidParameter {
            field: field.into(),
            value,
            rule: rule.into(),
        };
        if self.drones == 0 || self.drones > crate::scenario::MAX_DRONES {
            return Err(invalid(
                "drones",
                self.drones.to_string(),
                &format!("must be 1 to {}", crate::scenario::MAX_DRONES),
            ));
        }
        if self.obstacles > crate::scenario::MAX_OBSTACLES {
            return Err(invalid(
                "obstacles",
                self.obstacles.to_string(),
                &format!("must be at most {}", crate::scenario::MAX_OBSTACLES),
            ));
        }
        if !(self.neighbours > 0.0 && self.neighbours <= MAX_NEIGHBOURS) {
            return Err(invalid(
                "neighbours",
                self.neighbours.to_string(),
                &format!("must be > 0 and <= {MAX_NEIGHBOURS}"),
            ));
        }
        if !(self.travel.is_finite() && self.travel > 0.0) {
            return Err(invalid("travel", self.travel.to_string(), "must be finite and > 0"));
        }
        if max_steps == 0 || max_steps as u64 > crate::scenario::MAX_STEPS {
            return Err(invalid(
                "steps",
                max_steps.to_string(),
                &format!("must be 1 to {}", crate::scenario::MAX_STEPS),
            ));
        }
        let params = PlannerParams { method: self.method, safety: self.safety, max_steps, ..PlannerParams::default() };
        let r_safe = params.safety_radius;
        let a = self.spacing(&params);
        let jitter = (0.45 * (a - 2.0 * r_safe - 0.01)).max(0.0);
        let side = (self.drones as Real).cbrt().ceil() as usize;
        let travel = Vec3::X * self.travel;
        let drones: Vec<Drone> = (0..self.drones)
            .map(|i| {
                let (x, y, z) = (i % side, (i / side) % side, i / (side * side));
                let mut rng = DroneRng::new(self.seed, i);
                let mut j = || (2.0 * rng.uniform() - 1.0) * jitter;
                let start = Vec3::new(x as Real * a + j(), y as Real * a + j(), z as Real * a + j());
                Drone { id: format!("d{i}"), start, goal: start + travel, limits: params.drone_limits() }
            })
            .collect();
        let obstacles = self.place_obstacles(&drones, a, side, r_safe)?;
        Ok(Scenario {
            name: format!("synthetic-{}-{}-{}", self.drones, self.obstacles, self.neighbours),
            seed: self.seed,
            params,
            obstacles,
            world: crate::scenario::World::default(),
            drones,
            formation: None,
        })
    }

    fn place_obstacles(&self, drones: &[Drone], a: Real, side: usize, r_safe: Real) -> Result<Vec<Obstacle>> {
        if self.obstacles == 0 {
            return Ok(Vec::new());
        }
        let width = side as Real * a;
        let layers = self.drones.div_ceil(side * side) as Real * a;
        let mean_volume = 4.0 / 3.0 * std::f64::consts::PI * 0.6_f64.powi(3);
        let length = (2.0 * width).max(self.obstacles as Real * mean_volume / (0.05 * width * layers.max(a)));
        let lo = Vec3::splat(-a);
        let extent = Vec3::new(length + a, width + a, layers + a);
        let exclusion = OBSTACLE_RADII.1 + r_safe + OBSTACLE_MARGIN;
        let points: Vec<Vec3> = drones.iter().flat_map(|d| [d.start, d.goal]).collect();
        let mut grid = DroneGrid::new(exclusion);
        grid.rebuild(&points);
        let mut rng = DroneRng::new(self.seed ^ 0x6F62_7374_6163_6C65, usize::MAX);
        let mut out = Vec::with_capacity(self.obstacles);
        let max_tries = 100 * self.obstacles + 1000;
        for _ in 0..max_tries {
            if out.len() == self.obstacles {
                break;
            }
            let center = lo + Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * extent;
            let radius = OBSTACLE_RADII.0 + (OBSTACLE_RADII.1 - OBSTACLE_RADII.0) * rng.uniform();
            let mut clear = true;
            grid.for_each_candidate(center, |k, _| {
                clear &= points[k].distance(center) - radius - r_safe >= OBSTACLE_MARGIN;
            });
            if clear {
                out.push(Obstacle { shape: Shape::Sphere(Sphere { center, radius }), motion: None });
            }
        }
        if out.len() < self.obstacles {
            return Err(Error::InvalidParameter {
                field: "obstacles".into(),
                value: self.obstacles.to_string(),
                rule: format!("only {} spheres fit clear of the drones", out.len()),
            });
        }
        Ok(out)
    }
}
