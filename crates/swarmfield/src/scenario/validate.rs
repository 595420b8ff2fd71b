//! Validation of a [`ScenarioFile`] into a [`Scenario`], collecting every problem.
//!
//! Beyond the rules of each key (finite, positive, in range), two bounds keep every value the
//! planner computes finite: every number is at most [`MAX_MAGNITUDE`] in absolute value, and the
//! influence distance `rho0` is at least [`MIN_INFLUENCE_DISTANCE`]. The repulsive force is
//! `k (1/rho - 1/rho0) w / rho^2` with `rho >= 1e-4 rho0` (the field's clamp), so it stays below
//! `k (1e4 / rho0)^3 w <= 1e9 * 1e30 * (4e9)^8 ~ 1e113`, far from `f64::MAX ~ 1.8e308`.

use super::file::{DistanceOrOff, DroneFile, ObstacleFile, PlannerFile};
use super::{Drone, Obstacle, Scenario, ScenarioFile};
use crate::error::{Error, Problem, Result};
use crate::geometry::{Shape, Sphere};
use crate::math::{Real, Vec3};
use crate::params::{DroneLimits, GuideParams, Method, PlannerParams};
use crate::safety::SafetyMode;
use std::collections::HashMap;

/// At most this many drones per scenario (checked before anything is allocated per drone).
pub const MAX_DRONES: usize = 1_000_000;
/// At most this many obstacles per scenario.
pub const MAX_OBSTACLES: usize = 1_000_000;
/// At most this many steps per plan.
pub const MAX_STEPS: u64 = 100_000_000;
/// Every number in a scenario (coordinates, radii, gains, distances) is at most this in absolute
/// value.
pub const MAX_MAGNITUDE: Real = 1e9;
/// The influence distance is at least this (world units); see the module docs.
pub const MIN_INFLUENCE_DISTANCE: Real = 1e-6;
/// A plan that records every step keeps `drones x (max_steps + 1)` samples of 48 bytes (position
/// and velocity) in memory; more than this (about 2.4 GB) is refused before planning by
/// [`check_record_budget`].
pub const MAX_RECORDED_SAMPLES: u64 = 50_000_000;
/// At most this many cells in the guide's grid (`guide_max_cells`; 8 bytes each).
pub const MAX_GUIDE_CELLS: u64 = 50_000_000;

/// Refuses a plan whose recorded trajectory would exceed [`MAX_RECORDED_SAMPLES`] when every
/// `every`-th step of `drones` drones is kept for up to `max_steps` steps. Checked before the
/// simulation allocates anything, by callers that record (the CLI's `run`).
///
/// ```
/// use swarmfield::scenario::check_record_budget;
/// assert!(check_record_budget(5, 20_000, 1).is_ok());
/// let err = check_record_budget(100_000, 10_000, 1).unwrap_err();
/// assert!(err.to_string().contains("50000000 a run may hold"));
/// assert!(check_record_budget(100_000, 10_000, 1000).is_ok());
/// ```
///
/// # Errors
/// [`Error::InvalidParameter`] naming `planner.max_steps`, the sample count and the limit.
pub fn check_record_budget(drones: usize, max_steps: usize, every: usize) -> Result<()> {
    let frames = (max_steps as u64) / (every.max(1) as u64) + 2;
    let samples = frames.saturating_mul(drones as u64);
    if samples > MAX_RECORDED_SAMPLES {
        return Err(Error::InvalidParameter {
            field: "planner.max_steps".into(),
            value: max_steps.to_string(),
            rule: format!(
                "recording {drones} drone(s) for up to {max_steps} steps keeps {samples} samples, more than \
                 the {MAX_RECORDED_SAMPLES} a run may hold in memory (about 2.4 GB); lower planner.max_steps or \
                 record fewer of the steps"
            ),
        });
    }
    Ok(())
}

pub(super) struct Checker {
    pub(super) problems: Vec<Problem>,
}

impl Checker {
    /// Whether a problem was already found at `path`.
    pub(super) fn has_problem(&self, path: &str) -> bool {
        self.problems.iter().any(|p| p.path == path)
    }

    pub(super) fn push(&mut self, path: impl Into<String>, value: impl Into<String>, rule: impl Into<String>) {
        self.problems.push(Problem { path: path.into(), value: value.into(), rule: rule.into(), location: None });
    }

    /// A finite number satisfying `ok`, else a problem; returns the default when absent.
    pub(super) fn number(
        &mut self,
        path: &str,
        value: Option<f64>,
        default: Real,
        ok: fn(Real) -> bool,
        rule: &str,
    ) -> Real {
        let Some(v) = value else { return default };
        if !v.is_finite() {
            self.push(path, fmt_num(v), "must be a finite number");
            default
        } else if v.abs() > MAX_MAGNITUDE {
            self.push(path, fmt_num(v), format!("must be at most {MAX_MAGNITUDE:e} in magnitude"));
            default
        } else if ok(v) {
            v
        } else {
            self.push(path, fmt_num(v), rule);
            default
        }
    }

    fn count(&mut self, path: &str, value: Option<u64>, default: usize, min: u64, max: u64) -> usize {
        let Some(v) = value else { return default };
        if v < min || v > max {
            self.push(path, v.to_string(), format!("must be an integer in [{min}, {max}]"));
            return default;
        }
        usize::try_from(v).unwrap_or(default)
    }

    pub(super) fn point(&mut self, path: &str, value: Option<[f64; 3]>) -> Option<Vec3> {
        let Some(v) = value else {
            self.push(path, "(missing)", "is required: a list of three numbers [x, y, z]");
            return None;
        };
        if !v.iter().all(|c| c.is_finite()) {
            self.push(path, fmt_point(v), "every coordinate must be a finite number");
            None
        } else if v.iter().any(|c| c.abs() > MAX_MAGNITUDE) {
            self.push(path, fmt_point(v), format!("every coordinate must be at most {MAX_MAGNITUDE:e} in magnitude"));
            None
        } else {
            Some(Vec3::from_array(v))
        }
    }
}

/// A number as a message shows it: plain, or in exponent form when it is very large or small
/// (`1e300`, not three hundred digits).
pub(super) fn fmt_num(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-5..1e16).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}

pub(super) fn fmt_point(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", fmt_num(v[0]), fmt_num(v[1]), fmt_num(v[2]))
}

pub(super) fn positive(v: Real) -> bool {
    v > 0.0
}

fn non_negative(v: Real) -> bool {
    v >= 0.0
}

pub(super) fn validate(file: &ScenarioFile, source_name: &str) -> Result<Scenario> {
    let mut c = Checker { problems: Vec::new() };
    let params = planner_params(&mut c, &file.planner);

    if file.obstacles.len() > MAX_OBSTACLES {
        c.push("obstacles", file.obstacles.len().to_string(), format!("at most {MAX_OBSTACLES} obstacles"));
    }
    if file.drones.len() > MAX_DRONES {
        c.push("drones", file.drones.len().to_string(), format!("at most {MAX_DRONES} drones"));
    }
    if file.drones.is_empty() {
        c.push("drones", "[]", "at least one [[drones]] entry is required");
    }
    if !c.problems.is_empty() && (file.obstacles.len() > MAX_OBSTACLES || file.drones.len() > MAX_DRONES) {
        return Err(Error::Invalid { source_name: source_name.to_owned(), problems: c.problems });
    }

    // Each valid obstacle keeps its index in the file, so that a problem found against it names
    // the right `obstacles[j]` even when an earlier entry was invalid and left out.
    let numbered: Vec<(usize, Obstacle)> =
        file.obstacles.iter().enumerate().filter_map(|(j, o)| obstacle(&mut c, j, o).map(|o| (j, o))).collect();
    let world = super::world::resolve(&mut c, file.world.as_ref());
    let has_formation = file.formation.is_some();
    let defaults = params.drone_limits();
    let mut drones: Vec<Option<Drone>> =
        file.drones.iter().enumerate().map(|(i, d)| drone(&mut c, i, d, has_formation, &defaults)).collect();
    let formation =
        file.formation.as_ref().and_then(|f| super::formation::resolve(&mut c, f, &params, &file.drones, &mut drones));

    check_ids(&mut c, &file.drones);
    let complete: Vec<(usize, &Drone)> =
        drones.iter().enumerate().filter_map(|(i, d)| d.as_ref().map(|d| (i, d))).collect();
    check_clear_of_obstacles(&mut c, &complete, &numbered);
    super::shapes::check_goals_clear_of_resting(&mut c, &complete, &numbered);
    if let Some(w) = &world {
        super::world::check_inside(&mut c, w, &complete, formation.as_ref(), params.safety_radius);
    }
    check_separation(&mut c, &complete, "start", |d| d.start);
    check_separation(&mut c, &complete, "goal", |d| d.goal);

    if let Some(name) = &file.name
        && name.len() > 1024
    {
        c.push("name", format!("{} characters", name.len()), "at most 1024 characters");
    }

    if c.problems.is_empty() {
        Ok(Scenario {
            name: file.name.clone().unwrap_or_else(|| "unnamed".to_owned()),
            seed: file.seed.unwrap_or(0),
            params,
            obstacles: numbered.into_iter().map(|(_, o)| o).collect(),
            world: world.unwrap_or_default(),
            drones: drones.into_iter().flatten().collect(),
            formation,
        })
    } else {
        Err(Error::Invalid { source_name: source_name.to_owned(), problems: c.problems })
    }
}

pub(super) fn planner_params(c: &mut Checker, p: &PlannerFile) -> PlannerParams {
    let d = PlannerParams::default();
    let method = match &p.method {
        None => d.method,
        Some(name) => Method::from_name(name).unwrap_or_else(|| {
            c.push(
                "planner.method",
                format!("{name:?}"),
                "must be one of \"classical\", \"modified\", \"escape\", \"full\", \"guided\"",
            );
            d.method
        }),
    };
    let safety = match &p.safety {
        None => d.safety,
        Some(name) => SafetyMode::from_name(name).unwrap_or_else(|| {
            c.push("planner.safety", format!("{name:?}"), "must be one of \"filter\", \"off\"");
            d.safety
        }),
    };
    let gt0 = "must be > 0";
    let mut out = PlannerParams {
        method,
        safety,
        attractive_gain: c.number("planner.attractive_gain", p.attractive_gain, d.attractive_gain, positive, gt0),
        obstacle_gain: c.number("planner.obstacle_gain", p.obstacle_gain, d.obstacle_gain, positive, gt0),
        drone_gain: c.number("planner.drone_gain", p.drone_gain, d.drone_gain, positive, gt0),
        goal_exponent: c.number(
            "planner.goal_exponent",
            p.goal_exponent,
            d.goal_exponent,
            |v| (1.0..=8.0).contains(&v),
            "must be in [1, 8]: below 1 the weight's gradient is singular at the goal, above 8 it overflows at world scale",
        ),
        influence_distance: c.number(
            "planner.influence_distance",
            p.influence_distance,
            d.influence_distance,
            |v| v >= MIN_INFLUENCE_DISTANCE,
            "must be >= 1e-6: the repulsion grows as 1/rho0^3",
        ),
        safety_radius: c.number("planner.safety_radius", p.safety_radius, d.safety_radius, positive, gt0),
        goal_tolerance: c.number("planner.goal_tolerance", p.goal_tolerance, d.goal_tolerance, positive, gt0),
        dt: c.number("planner.dt", p.dt, d.dt, |v| v > 0.0 && v <= 1.0, "must be in (0, 1] seconds"),
        max_speed: c.number("planner.max_speed", p.max_speed, d.max_speed, positive, gt0),
        max_accel: c.number("planner.max_accel", p.max_accel, d.max_accel, positive, gt0),
        max_jerk: p.max_jerk.map(|j| c.number("planner.max_jerk", Some(j), 1.0, positive, gt0)),
        max_steps: c.count("planner.max_steps", p.max_steps, d.max_steps, 1, MAX_STEPS),
        stop_when_stalled: p.stop_when_stalled.unwrap_or(d.stop_when_stalled),
        goal_weight_saturation: match &p.goal_weight_saturation {
            None => d.goal_weight_saturation,
            Some(DistanceOrOff::Keyword(k)) if k == "off" => None,
            Some(DistanceOrOff::Keyword(k)) => {
                c.push("planner.goal_weight_saturation", format!("{k:?}"), "must be a distance > 0 or \"off\"");
                d.goal_weight_saturation
            }
            Some(DistanceOrOff::Distance(v)) => Some(c.number(
                "planner.goal_weight_saturation",
                Some(*v),
                5.0,
                positive,
                "must be a distance > 0 or \"off\"",
            )),
        },
        stall: d.stall,
        escape: d.escape,
        shortcut_buffer: c.number("planner.shortcut_buffer", p.shortcut_buffer, d.shortcut_buffer, non_negative, "must be >= 0"),
        reciprocal: d.reciprocal,
        guide: GuideParams {
            lookahead: c.number("planner.guide_lookahead", p.guide_lookahead, d.guide.lookahead, positive, gt0),
            cell: c.number("planner.guide_cell", p.guide_cell, d.guide.cell, positive, gt0),
            max_cells: c.count("planner.guide_max_cells", p.guide_max_cells, d.guide.max_cells, 1_000, MAX_GUIDE_CELLS),
        },
    };
    let horizon_rule = "must be a time > 0 (seconds) or \"off\"";
    out.reciprocal.horizon_s = match &p.reciprocal_horizon {
        None => d.reciprocal.horizon_s,
        Some(DistanceOrOff::Keyword(k)) if k == "off" => None,
        Some(DistanceOrOff::Keyword(k)) => {
            c.push("planner.reciprocal_horizon", format!("{k:?}"), horizon_rule);
            d.reciprocal.horizon_s
        }
        Some(DistanceOrOff::Distance(v)) => {
            let default = d.reciprocal.horizon_s.unwrap_or(1.0);
            Some(c.number("planner.reciprocal_horizon", Some(*v), default, positive, horizon_rule))
        }
    };
    out.reciprocal.distance = c.number(
        "planner.reciprocal_distance",
        p.reciprocal_distance,
        d.reciprocal.distance,
        non_negative,
        "must be >= 0",
    );
    out.reciprocal.sidestep =
        c.number("planner.sidestep", p.sidestep, d.reciprocal.sidestep, non_negative, "must be >= 0");
    out.stall.step_epsilon = c.number("planner.stall_step", p.stall_step, d.stall.step_epsilon, positive, gt0);
    out.stall.step_count = c.count("planner.stall_step_count", p.stall_step_count, d.stall.step_count, 1, 1_000_000);
    out.stall.window_steps = c.count("planner.stall_window", p.stall_window, d.stall.window_steps, 2, 1_000_000);
    let fraction = |v: Real| v > 0.0 && v <= 1.0;
    out.stall.window_distance = c.number(
        "planner.stall_window_distance",
        p.stall_window_distance,
        d.stall.window_distance,
        fraction,
        "must be a fraction in (0, 1]",
    );
    out.stall.window_progress = c.number(
        "planner.stall_window_progress",
        p.stall_window_progress,
        d.stall.window_progress,
        fraction,
        "must be a fraction in (0, 1]",
    );
    out.stall.goal_distance =
        c.number("planner.stall_goal_distance", p.stall_goal_distance, d.stall.goal_distance, positive, gt0);
    out.escape.gain = c.number("planner.escape_gain", p.escape_gain, d.escape.gain, positive, gt0);
    out.escape.radius = c.number("planner.escape_radius", p.escape_radius, d.escape.radius, positive, gt0);
    out.escape.max_steps = c.count("planner.escape_max_steps", p.escape_max_steps, d.escape.max_steps, 1, 1_000_000);
    relations(c, p, &mut out);
    out
}

/// Rules between planner keys, checked once each key is valid on its own.
///
/// - `stall_goal_distance >= 2 goal_tolerance`: no stall is declared within it of the goal, and
///   a drone that converges slowly just outside the tolerance must not be pushed away as
///   stalled. When it is not given, its default is raised to twice the tolerance.
/// - `goal_weight_saturation` `R > influence_distance` (`rho0`): within `R` of its goal a
///   drone's repulsion carries the paper's weight `rho_g^p` and its exact gradient, so the
///   weight is the paper's at least within `rho0` of the goal, where obstacles that sit near a
///   goal (GNRON) act (docs/ALGORITHM.md section 2). The problem is put on the key the file
///   sets: `R` when it is given, else `rho0` (against the default `R`).
/// - `guide_lookahead <= influence_distance`: the sub-goal is checked to be in sight against the
///   obstacles the step gathers, those within `rho0` at least. When it is not given, its default
///   is lowered to `rho0`.
fn relations(c: &mut Checker, p: &PlannerFile, out: &mut PlannerParams) {
    // A rule between two keys is only checked when both are valid on their own: compared with a
    // default standing in for an invalid value, it would only add noise.
    let valid = |c: &Checker, keys: &[&str]| keys.iter().all(|k| !c.has_problem(k));
    let tolerance = out.goal_tolerance;
    if p.stall_goal_distance.is_none() {
        out.stall.goal_distance = out.stall.goal_distance.max(2.0 * tolerance);
    } else if valid(c, &["planner.goal_tolerance", "planner.stall_goal_distance"])
        && out.stall.goal_distance < 2.0 * tolerance
    {
        c.push(
            "planner.stall_goal_distance",
            fmt_num(out.stall.goal_distance),
            format!(
                "must be at least twice planner.goal_tolerance (2 x {} = {}): no stall is declared this close \
                 to the goal, and a drone converging just outside the tolerance is not stalled",
                fmt_num(tolerance),
                fmt_num(2.0 * tolerance)
            ),
        );
    }
    if p.guide_lookahead.is_none() {
        out.guide.lookahead = out.guide.lookahead.min(out.influence_distance);
    } else if valid(c, &["planner.guide_lookahead", "planner.influence_distance"])
        && out.guide.lookahead > out.influence_distance
    {
        c.push(
            "planner.guide_lookahead",
            fmt_num(out.guide.lookahead),
            format!(
                "must be at most planner.influence_distance ({}): the sub-goal is checked to be in sight \
                 against the obstacles within it",
                fmt_num(out.influence_distance)
            ),
        );
    }
    let (saturation, rho0) = ("planner.goal_weight_saturation", "planner.influence_distance");
    if let Some(r) = out.goal_weight_saturation
        && r <= out.influence_distance
        && valid(c, &[saturation, rho0])
    {
        let why = "so that the goal weight is the paper's exact rho_g^p at least within rho0 of the goal";
        if p.goal_weight_saturation.is_some() {
            c.push(
                saturation,
                fmt_num(r),
                format!("must exceed {rho0} ({}), {why}; or \"off\"", fmt_num(out.influence_distance)),
            );
        } else {
            c.push(
                rho0,
                fmt_num(out.influence_distance),
                format!(
                    "must be below {saturation} ({}, its default), {why}; set {saturation} above it, or to \"off\"",
                    fmt_num(r)
                ),
            );
        }
    }
}

fn obstacle(c: &mut Checker, j: usize, o: &ObstacleFile) -> Option<Obstacle> {
    let base = format!("obstacles[{j}]");
    let motion = super::shapes::motion(c, &base, o);
    let shape = match o.shape.as_deref().unwrap_or("sphere") {
        "sphere" => {
            let center =
                super::shapes::reference_point(c, &base, "center", o.center, motion.as_ref(), o.waypoints.is_some());
            let radius = match o.radius {
                None => {
                    c.push(format!("{base}.radius"), "(missing)", "is required for a sphere");
                    None
                }
                Some(r) if r.is_finite() && r > 0.0 && r <= MAX_MAGNITUDE => Some(r),
                Some(r) => {
                    c.push(format!("{base}.radius"), fmt_num(r), "must be a finite number > 0 and at most 1e9");
                    None
                }
            };
            Some(Shape::Sphere(Sphere { center: center?, radius: radius? }))
        }
        "box" => super::shapes::cuboid(c, &base, o, motion.as_ref()),
        "cylinder" => super::shapes::cylinder(c, &base, o, motion.as_ref()),
        other => {
            c.push(format!("{base}.shape"), format!("{other:?}"), "must be \"sphere\", \"box\" or \"cylinder\"");
            None
        }
    };
    super::shapes::unused_keys(c, &base, o);
    Some(Obstacle { shape: shape?, motion: motion? })
}

fn drone(c: &mut Checker, i: usize, d: &DroneFile, has_formation: bool, defaults: &DroneLimits) -> Option<Drone> {
    let start = c.point(&format!("drones[{i}].start"), d.start);
    // A drone without a goal gets a formation slot (filled in by `formation::resolve`).
    let goal = if has_formation && d.goal.is_none() {
        Some(Vec3::ZERO)
    } else {
        c.point(&format!("drones[{i}].goal"), d.goal)
    };
    let id = d.id.clone().unwrap_or_else(|| format!("d{}", i + 1));
    if let Some(rule) = id_rule(&id) {
        c.push(format!("drones[{i}].id"), format!("{id:?}"), rule);
    }
    let limits = drone_limits(c, &format!("drones[{i}]"), [d.safety_radius, d.max_speed, d.max_accel], defaults);
    Some(Drone { id, start: start?, goal: goal?, limits })
}

/// Why `id` is not a drone id, if it is not. The csv outputs write ids as they are, so an id
/// holds none of the characters that a csv field would have to quote.
pub(super) fn id_rule(id: &str) -> Option<&'static str> {
    (id.is_empty() || id.len() > 64 || id.chars().any(|ch| ch.is_control() || ch == ',' || ch == '"'))
        .then_some("must be 1 to 64 characters with no comma, double quote or control character")
}

/// A drone's own limits under `base` (`drones[i]`): `safety_radius`, `max_speed` and
/// `max_accel`, each a finite number `> 0` when given, else the planner's.
pub(super) fn drone_limits(
    c: &mut Checker,
    base: &str,
    given: [Option<f64>; 3],
    defaults: &DroneLimits,
) -> DroneLimits {
    let [safety_radius, max_speed, max_accel] = given;
    let gt0 = "must be > 0";
    DroneLimits {
        safety_radius: c.number(&format!("{base}.safety_radius"), safety_radius, defaults.safety_radius, positive, gt0),
        max_speed: c.number(&format!("{base}.max_speed"), max_speed, defaults.max_speed, positive, gt0),
        max_accel: c.number(&format!("{base}.max_accel"), max_accel, defaults.max_accel, positive, gt0),
    }
}

fn check_ids(c: &mut Checker, drones: &[DroneFile]) {
    let mut seen: HashMap<String, usize> = HashMap::new();
    for (i, d) in drones.iter().enumerate() {
        let id = d.id.clone().unwrap_or_else(|| format!("d{}", i + 1));
        if let Some(first) = seen.get(&id) {
            c.push(
                format!("drones[{i}].id"),
                format!("{id:?}"),
                format!("must be unique: drones[{first}] has the same id"),
            );
        } else {
            seen.insert(id, i);
        }
    }
}

/// Starts and goals closer to an obstacle than the drone's safety radius. `obstacles` are the
/// valid ones, each with its index in the file. They are sorted by the low x of their bounding
/// box, so each point only looks at those whose box can reach it: near linear for spread-out
/// scenes, exact for any shape (the test is the shape's own distance).
fn check_clear_of_obstacles(c: &mut Checker, drones: &[(usize, &Drone)], obstacles: &[(usize, Obstacle)]) {
    let mut order: Vec<(Real, Real, usize, &Obstacle)> = obstacles
        .iter()
        .map(|(j, o)| {
            let b = o.shape.aabb();
            (b.min.x, b.max.x, *j, o)
        })
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
    let widest = order.iter().map(|&(lo, hi, _, _)| hi - lo).fold(0.0, Real::max);
    for &(i, d) in drones {
        let safety_radius = d.limits.safety_radius;
        for (key, p) in [("start", d.start), ("goal", d.goal)] {
            // Candidates: boxes with min.x in [p.x - r - widest, p.x + r]. A moving obstacle may
            // pass a goal (the drone steps aside); it must not hold a start.
            let first = order.partition_point(|&(lo, _, _, _)| lo < p.x - safety_radius - widest);
            let hit = order[first..]
                .iter()
                .take_while(|&&(lo, _, _, _)| lo <= p.x + safety_radius)
                .filter(|&&(_, _, _, o)| key == "start" || !o.is_moving())
                .map(|&(_, _, j, o)| (j, o.shape.distance(p).distance))
                .filter(|&(_, dist)| dist < safety_radius)
                .min_by_key(|&(j, _)| j);
            if let Some((j, dist)) = hit {
                let rule = if dist < 0.0 {
                    format!("lies inside obstacles[{j}]")
                } else {
                    format!(
                        "is {dist:.3} from the surface of obstacles[{j}], closer than the safety radius {safety_radius}"
                    )
                };
                c.push(format!("drones[{i}].{key}"), fmt_point(p.to_array()), rule);
            }
        }
    }
}

/// Pairs of drones closer than the sum of their safety radii (twice the safety radius when
/// they share it) at start (or at goal). Sorting along x keeps this near-linear for spread-out
/// swarms.
fn check_separation(c: &mut Checker, drones: &[(usize, &Drone)], key: &str, at: fn(&Drone) -> Vec3) {
    let largest = drones.iter().map(|(_, d)| d.limits.safety_radius).fold(0.0, Real::max);
    let mut order: Vec<(Real, usize, Vec3, Real)> =
        drones.iter().map(|&(i, d)| (at(d).x, i, at(d), d.limits.safety_radius)).collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut reported = 0usize;
    for (n, &(x, i, p, r_i)) in order.iter().enumerate() {
        for &(x2, k, q, r_k) in &order[n + 1..] {
            if x2 - x >= r_i + largest {
                break;
            }
            let (dist, min_sep) = (p.distance(q), r_i + r_k);
            if dist < min_sep && reported < 100 {
                reported += 1;
                let (a, b) = (i.min(k), i.max(k));
                let what = if r_i == r_k { "twice the safety radius" } else { "the sum of their safety radii" };
                c.push(
                    format!("drones[{b}].{key}"),
                    fmt_point(if b == i { p } else { q }.to_array()),
                    format!("is {dist:.3} from drones[{a}].{key}, closer than {what} ({min_sep})"),
                );
            }
        }
    }
}

pub(super) fn to_file(s: &Scenario) -> ScenarioFile {
    let p = &s.params;
    let own = |v: Real, planner: Real| (v != planner).then_some(v);
    ScenarioFile {
        name: Some(s.name.clone()),
        seed: Some(s.seed),
        planner: planner_file(p),
        world: super::world::to_file(&s.world),
        obstacles: s.obstacles.iter().map(super::shapes::to_file).collect(),
        drones: s
            .drones
            .iter()
            .enumerate()
            .map(|(i, d)| DroneFile {
                id: Some(d.id.clone()),
                start: Some(d.start.to_array()),
                goal: if s.formation.as_ref().is_some_and(|f| f.members.iter().any(|m| m.drone == i)) {
                    None
                } else {
                    Some(d.goal.to_array())
                },
                safety_radius: own(d.limits.safety_radius, p.safety_radius),
                max_speed: own(d.limits.max_speed, p.max_speed),
                max_accel: own(d.limits.max_accel, p.max_accel),
            })
            .collect(),
        formation: s.formation.as_ref().map(super::formation::to_file),
    }
}

/// The `[planner]` table with every key written out.
pub(super) fn planner_file(p: &PlannerParams) -> PlannerFile {
    PlannerFile {
        method: Some(p.method.name().to_owned()),
        safety: Some(p.safety.name().to_owned()),
        attractive_gain: Some(p.attractive_gain),
        obstacle_gain: Some(p.obstacle_gain),
        drone_gain: Some(p.drone_gain),
        goal_exponent: Some(p.goal_exponent),
        influence_distance: Some(p.influence_distance),
        safety_radius: Some(p.safety_radius),
        goal_tolerance: Some(p.goal_tolerance),
        dt: Some(p.dt),
        max_speed: Some(p.max_speed),
        max_accel: Some(p.max_accel),
        max_jerk: p.max_jerk,
        max_steps: Some(p.max_steps as u64),
        stop_when_stalled: Some(p.stop_when_stalled),
        goal_weight_saturation: Some(
            p.goal_weight_saturation.map_or_else(|| DistanceOrOff::Keyword("off".into()), DistanceOrOff::Distance),
        ),
        stall_step: Some(p.stall.step_epsilon),
        stall_step_count: Some(p.stall.step_count as u64),
        stall_window: Some(p.stall.window_steps as u64),
        stall_window_distance: Some(p.stall.window_distance),
        stall_window_progress: Some(p.stall.window_progress),
        stall_goal_distance: Some(p.stall.goal_distance),
        escape_gain: Some(p.escape.gain),
        escape_radius: Some(p.escape.radius),
        escape_max_steps: Some(p.escape.max_steps as u64),
        shortcut_buffer: Some(p.shortcut_buffer),
        reciprocal_horizon: Some(
            p.reciprocal.horizon_s.map_or_else(|| DistanceOrOff::Keyword("off".into()), DistanceOrOff::Distance),
        ),
        reciprocal_distance: Some(p.reciprocal.distance),
        sidestep: Some(p.reciprocal.sidestep),
        guide_lookahead: Some(p.guide.lookahead),
        guide_cell: Some(p.guide.cell),
        guide_max_cells: Some(p.guide.max_cells as u64),
    }
}
