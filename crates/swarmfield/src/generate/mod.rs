//! Scenario generators: families of random scenes for studies at scale (`swarmfield gen`,
//! `swarmfield sweep`).
//!
//! Behind the `scenes` feature (on by default): a study fixture, not part of planning, so the
//! lean core (`default-features = false`) leaves it out. A feature rather than a crate of its
//! own because the core's oracle tests build their scenes on [`crate::bench`] (a crate that
//! depends on the core cannot serve the core's unit tests: they would see a second copy of its
//! types), and because the generators are a thin layer over the scenario model; they use only
//! the core's public API, so moving them to a crate later is a matter of moving the files.
//!
//! Every family is a function of a seed and a few [`GenOptions`] and returns a
//! [`ScenarioFile`] that is then validated by [`crate::Scenario::from_file`]. A scene depends
//! only on `(family, seed, options)`: the random stream is a PCG generator seeded from those
//! (via [`crate::rng::DroneRng`]), never from time or threads.
//!
//! **Placement rules** (all distances in world units, clearances measured to sphere surfaces):
//! every start and goal keeps a clearance of at least `r + MARGIN` from every obstacle surface
//! and from the ground, and a centre distance of at least `2 r + MARGIN` from every other start
//! (respectively goal), where `r` is the safety radius (0.5, the planner default) and
//! [`MARGIN`] = 0.1. Every family stands on the ground: its scenes declare `[world]`
//! `floor = 0.0` ([`GROUND`]); spheres may reach below it (a building stands on the ground). Random
//! placements are drawn by rejection sampling with at most [`MAX_TRIES`] tries each; a scene
//! that cannot be built (too many drones or obstacles for the volume) is an
//! [`Error::GenerationFailed`] naming what could not be placed.
//!
//! | family | scene |
//! |--------|-------|
//! | `paper` | 5 drones from a line to a V formation through a handful of spheres; two goals within rho0 of a sphere |
//! | `gnron` | parallel lanes; every goal has spheres whose surface is between `r + MARGIN` and rho0 from it |
//! | `trap` | a sphere on each line of sight: exactly centred on it (one scene in three) or offset by less than half its radius |
//! | `forest` | K drones cross a cube of side L (on the ground) filled with M random spheres |
//! | `swap` | K drones on a circle (or sphere, lifted to clear the ground) of diameter L fly to the antipodal points |
//! | `corridor` | a closed wall of overlapping spheres, standing on the ground, with one round gap a drone fits through with margin |

mod corridor;
mod forest;
mod gnron;
mod paper;
mod swap;
mod trap;

use crate::error::{Error, Result};
use crate::math::{Real, Vec3};
use crate::params::PlannerParams;
use crate::rng::DroneRng;
use crate::scenario::{DistanceOrOff, DroneFile, HeightOrNone, ObstacleFile, PlannerFile, ScenarioFile, WorldFile};

/// Extra clearance (world units) every generated start and goal keeps beyond the validator's
/// minimum, so that rounding never puts a drone on the boundary of a safety ball.
pub const MARGIN: Real = 0.1;
/// Rejection-sampling tries per random placement before the scene is declared impossible.
pub const MAX_TRIES: usize = 10_000;
/// At most this many drones or obstacles in one generated scene.
pub const MAX_COUNT: usize = 100_000;
/// Height of the ground every family stands on: the scenes' `[world]` floor.
pub const GROUND: Real = 0.0;

/// The named scene families.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// The paper's study scene, randomised.
    Paper,
    /// Goals within the influence distance of obstacles (goals non-reachable with obstacles nearby).
    Gnron,
    /// Spheres on or near the line of sight (local-minimum traps).
    Trap,
    /// Drones crossing a volume of random spheres.
    Forest,
    /// Antipodal swaps on a circle or sphere.
    Swap,
    /// A wall of spheres with one gap.
    Corridor,
}

impl Family {
    /// Every family, in documentation order.
    pub const ALL: [Self; 6] = [Self::Paper, Self::Gnron, Self::Trap, Self::Forest, Self::Swap, Self::Corridor];

    /// The family's name on the command line and in sweep output.
    ///
    /// ```
    /// assert_eq!(swarmfield::generate::Family::Gnron.name(), "gnron");
    /// ```
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Gnron => "gnron",
            Self::Trap => "trap",
            Self::Forest => "forest",
            Self::Swap => "swap",
            Self::Corridor => "corridor",
        }
    }

    /// Parses a family name.
    ///
    /// ```
    /// use swarmfield::generate::Family;
    /// assert_eq!(Family::from_name("swap"), Some(Family::Swap));
    /// assert_eq!(Family::from_name("maze"), None);
    /// ```
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }

    fn stream(self) -> usize {
        // Distinct random streams per family, so `paper 3` and `trap 3` share nothing.
        0x5EED_0000 + self as usize
    }
}

impl std::fmt::Display for Family {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Options of a generator. `None` means the family's default (see the README's `gen` table).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GenOptions {
    /// Number of drones.
    pub drones: Option<usize>,
    /// Number of obstacles (for `trap`, `swap` and `corridor`: extra random spheres).
    pub obstacles: Option<usize>,
    /// Volume size L (world units): flight length, cube side or circle diameter.
    pub size: Option<Real>,
    /// Smallest obstacle radius (world units).
    pub radius_min: Option<Real>,
    /// Largest obstacle radius (world units).
    pub radius_max: Option<Real>,
    /// Use the paper's exact goal weight `rho_g^p` (`goal_weight_saturation = "off"`).
    pub paper_weight: bool,
}

/// Options resolved against a family's defaults and checked.
#[derive(Clone, Copy, Debug)]
struct Resolved {
    drones: usize,
    obstacles: usize,
    size: Real,
    radius_min: Real,
    radius_max: Real,
}

impl GenOptions {
    fn resolve(&self, defaults: Resolved) -> Result<Resolved> {
        let r = Resolved {
            drones: self.drones.unwrap_or(defaults.drones),
            obstacles: self.obstacles.unwrap_or(defaults.obstacles),
            size: self.size.unwrap_or(defaults.size),
            radius_min: self.radius_min.unwrap_or(defaults.radius_min),
            radius_max: self.radius_max.unwrap_or(defaults.radius_max.max(self.radius_min.unwrap_or(0.0))),
        };
        let bad = |field: &str, value: String, rule: &str| Error::InvalidParameter {
            field: field.into(),
            value,
            rule: rule.into(),
        };
        if r.drones == 0 || r.drones > MAX_COUNT {
            return Err(bad("drones", r.drones.to_string(), &format!("must be in [1, {MAX_COUNT}]")));
        }
        if r.obstacles > MAX_COUNT {
            return Err(bad("obstacles", r.obstacles.to_string(), &format!("must be at most {MAX_COUNT}")));
        }
        if !(r.size.is_finite() && r.size > 0.0 && r.size <= 1e6) {
            return Err(bad("size", r.size.to_string(), "must be a finite number in (0, 1e6]"));
        }
        if !(r.radius_min.is_finite() && r.radius_min > 0.0) {
            return Err(bad("radius-min", r.radius_min.to_string(), "must be a finite number > 0"));
        }
        if !(r.radius_max.is_finite() && r.radius_max >= r.radius_min) {
            return Err(bad("radius-max", r.radius_max.to_string(), "must be a finite number >= radius-min"));
        }
        Ok(r)
    }
}

/// Generates the scene of `family` for `seed` as a scenario file (not yet validated).
///
/// ```
/// use swarmfield::generate::{generate, Family, GenOptions};
/// use swarmfield::Scenario;
/// let file = generate(Family::Trap, 3, &GenOptions::default()).unwrap();
/// let scenario = Scenario::from_file(&file, "trap-3").unwrap();
/// assert_eq!(scenario.seed, 3);
/// assert_eq!(file, generate(Family::Trap, 3, &GenOptions::default()).unwrap());
/// ```
///
/// # Errors
/// [`Error::InvalidParameter`] for an option out of range, [`Error::GenerationFailed`] when
/// the drones or obstacles cannot be placed under the rules above.
pub fn generate(family: Family, seed: u64, options: &GenOptions) -> Result<ScenarioFile> {
    let mut rng = SceneRng(DroneRng::new(seed, family.stream()));
    let mut scene = match family {
        Family::Paper => paper::generate(&mut rng, options)?,
        Family::Gnron => gnron::generate(&mut rng, options)?,
        Family::Trap => trap::generate(&mut rng, options)?,
        Family::Forest => forest::generate(&mut rng, options)?,
        Family::Swap => swap::generate(&mut rng, options)?,
        Family::Corridor => corridor::generate(&mut rng, options)?,
    };
    scene.name = format!("{}-{seed}", family.name());
    Ok(scene.into_file(seed, options.paper_weight, family == Family::Paper))
}

/// The random stream of one scene.
struct SceneRng(DroneRng);

impl SceneRng {
    fn uniform(&mut self) -> Real {
        self.0.uniform()
    }

    /// Uniform in `[lo, hi)`.
    fn range(&mut self, lo: Real, hi: Real) -> Real {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform integer in `[0, n)` (`n >= 1`).
    fn index(&mut self, n: usize) -> usize {
        ((self.uniform() * n as Real) as usize).min(n.saturating_sub(1))
    }

    /// Uniform in the box `[lo, hi)`.
    fn in_box(&mut self, lo: Vec3, hi: Vec3) -> Vec3 {
        Vec3::new(self.range(lo.x, hi.x), self.range(lo.y, hi.y), self.range(lo.z, hi.z))
    }

    /// Uniform unit vector.
    fn unit(&mut self) -> Vec3 {
        let z = self.range(-1.0, 1.0);
        let phi = std::f64::consts::TAU * self.uniform();
        let s = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(s * phi.cos(), s * phi.sin(), z)
    }

    /// Uniform unit vector orthogonal to the unit vector `axis`.
    fn orthogonal_unit(&mut self, axis: Vec3) -> Vec3 {
        self.0.orthogonal_unit(axis)
    }
}

/// A scene under construction, with the placement checks every family shares.
#[derive(Debug, Default)]
struct Scene {
    name: String,
    safety_radius: Real,
    /// The floor height (`[world]` floor), if the scene has a ground.
    floor: Option<Real>,
    spheres: Vec<(Vec3, Real)>,
    starts: Vec<Vec3>,
    goals: Vec<Vec3>,
}

impl Scene {
    fn new() -> Self {
        Self { safety_radius: PlannerParams::default().safety_radius, floor: Some(GROUND), ..Self::default() }
    }

    /// Smallest clearance (surface distance) from `p` to the spheres placed so far.
    fn clearance(&self, p: Vec3) -> Real {
        self.spheres.iter().map(|&(c, r)| p.distance(c) - r).fold(Real::INFINITY, Real::min)
    }

    /// Whether a drone may start or end at `p` among the spheres and the points `others`, above
    /// the floor.
    fn drone_fits(&self, p: Vec3, others: &[Vec3]) -> bool {
        let min_sep = 2.0 * self.safety_radius + MARGIN;
        let clear = self.safety_radius + MARGIN;
        p.is_finite()
            && self.floor.is_none_or(|f| p.z - f >= clear)
            && self.clearance(p) >= clear
            && others.iter().all(|q| p.distance(*q) >= min_sep)
    }

    /// Whether a sphere may be placed without covering any start or goal.
    fn sphere_fits(&self, center: Vec3, radius: Real) -> bool {
        let min = radius + self.safety_radius + MARGIN;
        center.is_finite() && self.starts.iter().chain(&self.goals).all(|p| p.distance(center) >= min)
    }

    /// Moves everything placed so far up by `height` (placement is invariant under it, but for
    /// the floor, which the caller sets afterwards).
    fn lift(&mut self, height: Real) {
        let up = Vec3::Z * height;
        self.spheres.iter_mut().for_each(|(c, _)| *c += up);
        self.starts.iter_mut().chain(&mut self.goals).for_each(|p| *p += up);
    }

    /// Adds a start and goal pair drawn by `draw` until both fit.
    fn place_drone(&mut self, what: &str, mut draw: impl FnMut() -> (Vec3, Vec3)) -> Result<()> {
        for _ in 0..MAX_TRIES {
            let (start, goal) = draw();
            if self.drone_fits(start, &self.starts) && self.drone_fits(goal, &self.goals) {
                self.starts.push(start);
                self.goals.push(goal);
                return Ok(());
            }
        }
        Err(failed(what, self.starts.len()))
    }

    /// Adds a sphere drawn by `draw` until it covers no start or goal.
    fn place_sphere(&mut self, what: &str, mut draw: impl FnMut() -> (Vec3, Real)) -> Result<()> {
        for _ in 0..MAX_TRIES {
            let (center, radius) = draw();
            if self.sphere_fits(center, radius) {
                self.spheres.push((center, radius));
                return Ok(());
            }
        }
        Err(failed(what, self.spheres.len()))
    }

    /// Adds a sphere whose surface lies at a clearance uniform in `[r + MARGIN, rho0)` from the
    /// goal of drone `index`, in a random direction on the half-space beyond the goal (away
    /// from the start): the GNRON placement shared by the `gnron` and `paper` families.
    fn place_sphere_near_goal(
        &mut self,
        rng: &mut SceneRng,
        index: usize,
        radii: (Real, Real),
        rho0: Real,
    ) -> Result<()> {
        let (goal, start) = (self.goals[index], self.starts[index]);
        let away = (goal - start).normalize_or(Vec3::X);
        let r_safe = self.safety_radius;
        self.place_sphere("sphere within rho0 of a goal", || {
            let radius = rng.range(radii.0, radii.1);
            let mut dir = rng.unit();
            if dir.dot(away) < 0.0 {
                dir -= 2.0 * dir.dot(away) * away;
            }
            let clearance = rng.range(r_safe + MARGIN, rho0);
            (goal + dir * (radius + clearance), radius)
        })
    }

    fn into_file(self, seed: u64, paper_weight: bool, paper_gains: bool) -> ScenarioFile {
        let d = PlannerParams::default();
        let mut planner = PlannerFile::default();
        if paper_gains {
            planner.attractive_gain = Some(d.attractive_gain);
            planner.obstacle_gain = Some(d.obstacle_gain);
            planner.drone_gain = Some(d.drone_gain);
            planner.goal_exponent = Some(d.goal_exponent);
            planner.influence_distance = Some(d.influence_distance);
            planner.safety_radius = Some(d.safety_radius);
        }
        if paper_weight {
            planner.goal_weight_saturation = Some(DistanceOrOff::Keyword("off".into()));
        }
        let round = |v: Vec3| v.to_array().map(round6);
        ScenarioFile {
            name: Some(self.name),
            seed: Some(seed),
            planner,
            world: self.floor.map(|f| WorldFile { floor: Some(HeightOrNone::Height(f)), ..WorldFile::default() }),
            obstacles: self
                .spheres
                .iter()
                .map(|&(c, r)| ObstacleFile {
                    center: Some(round(c)),
                    radius: Some(round6(r)),
                    ..ObstacleFile::default()
                })
                .collect(),
            drones: self
                .starts
                .iter()
                .zip(&self.goals)
                .enumerate()
                .map(|(i, (s, g))| DroneFile {
                    id: Some(format!("d{}", i + 1)),
                    start: Some(round(*s)),
                    goal: Some(round(*g)),
                    ..DroneFile::default()
                })
                .collect(),
            ..ScenarioFile::default()
        }
    }
}

/// Rounds to 6 decimals so files stay readable; the placement margin (0.1) covers the change.
fn round6(v: Real) -> Real {
    (v * 1e6).round() / 1e6
}

fn failed(what: &str, placed: usize) -> Error {
    Error::GenerationFailed { what: what.to_owned(), placed, tries: MAX_TRIES }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;

    #[test]
    fn every_family_validates_and_is_deterministic() {
        for family in Family::ALL {
            for seed in 0..20 {
                let file = generate(family, seed, &GenOptions::default()).unwrap();
                Scenario::from_file(&file, family.name()).unwrap();
                assert_eq!(file, generate(family, seed, &GenOptions::default()).unwrap());
            }
        }
    }

    #[test]
    fn every_family_stands_on_the_ground_with_room_to_spare() {
        let options =
            [GenOptions::default(), GenOptions { drones: Some(30), size: Some(40.0), ..GenOptions::default() }];
        for family in Family::ALL {
            for seed in 0..20 {
                for o in &options {
                    let file = generate(family, seed, o).unwrap();
                    let s = Scenario::from_file(&file, family.name()).unwrap();
                    assert_eq!(s.world.floor, Some(GROUND), "{family} {seed}");
                    let r = s.params.safety_radius;
                    for d in &s.drones {
                        for p in [d.start, d.goal] {
                            assert!(p.z - GROUND >= r + MARGIN - 1e-6, "{family} {seed}: {} at z {}", d.id, p.z);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn seeds_differ() {
        for family in Family::ALL {
            let a = generate(family, 1, &GenOptions::default()).unwrap();
            let b = generate(family, 2, &GenOptions::default()).unwrap();
            assert_ne!((a.drones, a.obstacles), (b.drones, b.obstacles), "{family}");
        }
    }

    #[test]
    fn impossible_density_is_a_clear_error() {
        let options = GenOptions { drones: Some(500), size: Some(4.0), ..GenOptions::default() };
        let err = generate(Family::Forest, 0, &options).unwrap_err();
        assert!(matches!(err, Error::GenerationFailed { .. }), "{err}");
    }

    #[test]
    fn bad_options_are_rejected() {
        let options = GenOptions { radius_min: Some(2.0), radius_max: Some(1.0), ..GenOptions::default() };
        assert!(matches!(generate(Family::Forest, 0, &options), Err(Error::InvalidParameter { .. })));
        let options = GenOptions { size: Some(Real::NAN), ..GenOptions::default() };
        assert!(matches!(generate(Family::Swap, 0, &options), Err(Error::InvalidParameter { .. })));
    }

    #[test]
    fn paper_weight_turns_saturation_off() {
        let options = GenOptions { paper_weight: true, ..GenOptions::default() };
        let s = Scenario::from_file(&generate(Family::Forest, 4, &options).unwrap(), "f").unwrap();
        assert_eq!(s.params.goal_weight_saturation, None);
    }
}
