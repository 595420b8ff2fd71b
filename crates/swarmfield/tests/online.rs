//! Issue 16: the online planner as a real control loop uses it. Measurement times come at
//! varying intervals, goals change in flight, drones join and leave, each drone has its own
//! limits, measured obstacles are tracked by id, and every constructor applies the scenario
//! rules.

use swarmfield::geometry::{Shape, Sphere};
use swarmfield::math::closest_approach;
use swarmfield::rng::DroneRng;
use swarmfield::scenario::{Format, Obstacle};
use swarmfield::{Command, DroneLimits, Planner, PlannerParams, Scenario, Vec3, plan};

fn bundled(name: &str) -> Scenario {
    Scenario::from_path(format!("{}/../../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn inline(text: &str) -> Scenario {
    Scenario::from_str_as(text, Format::Toml, "inline.toml").unwrap()
}

/// A control loop over a planner: the vehicles fly each command's velocity for the interval
/// until the next command, and every step is checked exactly (closest approach of each pair of
/// segments, segment clearance to each static obstacle).
struct Loop {
    planner: Planner,
    x: Vec<Vec3>,
    v: Vec<Vec3>,
    t: f64,
    commands: Vec<Command>,
    /// The smallest `|x_i - x_k| - r_i - r_k` over every step, and the smallest obstacle
    /// clearance `d - r_i`.
    min_gap: f64,
    min_clearance: f64,
    /// Every command's speed over the drone's own limit, and its change over `a_max dt`
    /// (largest ratios seen).
    speed_ratio: f64,
    accel_ratio: f64,
}

impl Loop {
    fn new(planner: Planner, starts: Vec<Vec3>) -> Self {
        let v = vec![Vec3::ZERO; starts.len()];
        Self {
            planner,
            x: starts,
            v,
            t: 0.0,
            commands: Vec::new(),
            min_gap: f64::INFINITY,
            min_clearance: f64::INFINITY,
            speed_ratio: 0.0,
            accel_ratio: 0.0,
        }
    }

    /// One command at the loop's time, flown for `interval` seconds.
    fn tick(&mut self, interval: f64, obstacles: &[Obstacle]) {
        self.planner.command(self.t, &self.x, &self.v, &mut self.commands).unwrap();
        let dt = self.planner.params().dt;
        let old = self.x.clone();
        for (i, c) in self.commands.iter().enumerate() {
            let l = self.planner.limits()[i];
            self.speed_ratio = self.speed_ratio.max(c.velocity.length() / l.max_speed);
            self.accel_ratio = self.accel_ratio.max((c.velocity - self.v[i]).length() / (l.max_accel * dt));
            assert!((c.acceleration - (c.velocity - self.v[i]) / dt).length() < 1e-9, "feed-forward");
            self.v[i] = c.velocity;
            self.x[i] += c.velocity * interval;
        }
        let limits = self.planner.limits();
        for i in 0..self.x.len() {
            for k in i + 1..self.x.len() {
                let gap = closest_approach(old[k] - old[i], self.x[k] - self.x[i])
                    - limits[i].safety_radius
                    - limits[k].safety_radius;
                self.min_gap = self.min_gap.min(gap);
            }
            for o in obstacles {
                let c = o.shape.segment_distance(old[i], self.x[i]) - limits[i].safety_radius;
                self.min_clearance = self.min_clearance.min(c);
            }
        }
        self.t += interval;
    }

    fn all_home(&self) -> bool {
        let tol = self.planner.params().goal_tolerance;
        self.x.iter().zip(self.planner.goals()).all(|(x, g)| x.distance(*g) <= tol)
    }

    /// Ticks with intervals from `interval` until every drone is home or `max_ticks`.
    fn fly(&mut self, max_ticks: usize, obstacles: &[Obstacle], mut interval: impl FnMut() -> f64) -> usize {
        let mut ticks = 0;
        while !self.all_home() && ticks < max_ticks {
            self.tick(interval(), obstacles);
            ticks += 1;
        }
        ticks
    }
}

fn starts(s: &Scenario) -> Vec<Vec3> {
    s.drones.iter().map(|d| d.start).collect()
}

#[test]
fn loops_at_varying_intervals_fly_the_bundled_scenes_home_without_contact() {
    for name in ["paper", "swap", "trap", "hall"] {
        let s = bundled(name);
        let dt = s.params.dt;
        let mut rng = DroneRng::new(16, 0);
        let mut flight = Loop::new(Planner::new(&s), starts(&s));
        let obstacles = s.obstacles_and_surfaces();
        // A loop that is often early: every interval between 0.5 dt and dt.
        let ticks = flight.fly(4 * s.params.max_steps, &obstacles, || dt * (0.5 + 0.5 * rng.uniform()));
        assert!(flight.all_home(), "{name}: not home after {ticks} ticks ({:.1} s)", flight.t);
        assert!(flight.min_gap >= 0.0, "{name}: drones in contact: {}", flight.min_gap);
        assert!(flight.min_clearance >= 0.0, "{name}: obstacle contact: {}", flight.min_clearance);
        assert!(flight.speed_ratio <= 1.0 + 1e-12 && flight.accel_ratio <= 1.0 + 1e-9, "{name}: limits");
        if name == "trap" {
            assert!(flight.planner.escapes().sum::<u32>() > 0, "the trap needs an escape at any rate");
        }
    }
}

#[test]
fn a_loop_at_the_nominal_rate_is_the_batch_run_whatever_its_clock() {
    // The clock summed (t += dt) or multiplied (k dt): intervals differ from dt by rounding
    // only, so both are the batch run exactly.
    let s = bundled("swap");
    let batch = plan(&s);
    let dt = s.params.dt;
    for summed in [true, false] {
        let mut flight = Loop::new(Planner::new(&s), starts(&s));
        for k in 0..batch.report.steps {
            flight.t = if summed { flight.t } else { k as f64 * dt };
            flight.tick(dt, &[]);
        }
        let last = batch.trajectory.frames.last().unwrap();
        assert_eq!(flight.x, last.positions, "summed clock: {summed}");
    }
}

#[test]
fn goals_changed_in_flight_are_flown_to() {
    let s = inline(
        "seed = 3\n[[drones]]\nid = \"a\"\nstart = [0.0, 0.0, 5.0]\ngoal = [12.0, 0.0, 5.0]\n\
         [[drones]]\nid = \"b\"\nstart = [0.0, 4.0, 5.0]\ngoal = [12.0, 4.0, 5.0]\n",
    );
    let dt = s.params.dt;
    let mut flight = Loop::new(Planner::new(&s), starts(&s));
    for _ in 0..60 {
        flight.tick(dt, &[]);
    }
    assert!(flight.x[0].x > 1.0, "under way");
    // Both turn back, swapping sides: they must pass each other.
    flight.planner.set_goals(&[("a", Vec3::new(-4.0, 4.0, 5.0)), ("b", Vec3::new(-4.0, 0.0, 5.0))]).unwrap();
    assert!(flight.planner.set_goals(&[("a", Vec3::splat(f64::NAN))]).is_err());
    assert_eq!(flight.planner.goals()[0], Vec3::new(-4.0, 4.0, 5.0), "a refused update changes nothing");
    flight.fly(4000, &[], || dt);
    assert!(flight.all_home(), "not at the new goals: {:?}", flight.x);
    assert!(flight.min_gap >= 0.0, "{}", flight.min_gap);
}

#[test]
fn drones_join_and_leave_in_flight() {
    let params = PlannerParams::default();
    let goals = vec![Vec3::new(10.0, 0.0, 5.0), Vec3::new(10.0, 3.0, 5.0)];
    let planner = Planner::from_parts(goals, Vec::new(), params, 5).unwrap();
    let mut flight = Loop::new(planner, vec![Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 3.0, 5.0)]);
    let dt = params.dt;
    for _ in 0..40 {
        flight.tick(dt, &[]);
    }
    // A slow drone with a wide safety ball joins from the far side, crossing both.
    let wide = DroneLimits { safety_radius: 1.0, max_speed: 1.0, max_accel: 3.0 };
    flight.planner.add_drone("late", Vec3::new(0.0, 1.5, 5.0), wide).unwrap();
    assert_eq!(flight.planner.ids(), ["d1", "d2", "late"]);
    let err = flight.planner.command(flight.t, &flight.x, &flight.v, &mut flight.commands).unwrap_err();
    assert!(err.to_string().contains("one entry per drone (3)"), "{err}");
    flight.x.push(Vec3::new(12.0, 1.5, 5.0));
    flight.v.push(Vec3::ZERO);
    for _ in 0..60 {
        flight.tick(dt, &[]);
    }
    // The first leaves; the others move up one place.
    flight.planner.remove_drone("d1").unwrap();
    flight.x.remove(0);
    flight.v.remove(0);
    assert_eq!(flight.planner.ids(), ["d2", "late"]);
    assert!(flight.planner.remove_drone("d1").is_err(), "gone");
    flight.fly(6000, &[], || dt);
    assert!(flight.all_home(), "{:?}", flight.x);
    assert!(flight.min_gap >= 0.0, "r_i + r_k kept: {}", flight.min_gap);
    assert!(flight.speed_ratio <= 1.0 + 1e-12, "the late drone keeps to 1 unit/s");
}

/// Four drones swap places; two have their own limits: one slow and gentle, one with a wide
/// safety ball. Online and in the batch run, every drone keeps its own speed and acceleration
/// limits and every pair keeps `r_i + r_k`.
#[test]
fn each_drone_keeps_its_own_limits() {
    let s = inline(
        "seed = 2\n[planner]\nmethod = \"escape\"\n\
         [[drones]]\nstart = [8.0, 0.0, 5.0]\ngoal = [-8.0, 0.0, 5.0]\nmax_speed = 0.8\nmax_accel = 1.5\n\
         [[drones]]\nstart = [0.0, 8.0, 5.0]\ngoal = [0.0, -8.0, 5.0]\nsafety_radius = 1.4\n\
         [[drones]]\nstart = [-8.0, 0.0, 5.0]\ngoal = [8.0, 0.0, 5.0]\n\
         [[drones]]\nstart = [0.0, -8.0, 5.0]\ngoal = [0.0, 8.0, 5.0]\n",
    );
    assert_eq!(s.drones[0].limits.max_speed, 0.8);
    assert_eq!(s.drones[1].limits.safety_radius, 1.4);
    assert_eq!(s.drones[2].limits, s.params.drone_limits());
    let mut flight = Loop::new(Planner::new(&s), starts(&s));
    flight.fly(s.params.max_steps, &[], || s.params.dt);
    assert!(flight.all_home());
    assert!(flight.min_gap >= 0.0, "{}", flight.min_gap);
    assert!(flight.speed_ratio <= 1.0 + 1e-12 && flight.speed_ratio > 0.99, "{}", flight.speed_ratio);
    assert!(flight.accel_ratio <= 1.0 + 1e-9, "{}", flight.accel_ratio);
    // The batch run measures with the drones' own radii.
    let out = plan(&s);
    assert!(out.report.success && out.report.collisions == 0);
    let slowest = out.trajectory.frames.iter().map(|f| f.velocities[0].length()).fold(0.0, f64::max);
    assert!(slowest <= 0.8 * (1.0 + 1e-12), "{slowest}");
    // The wide drone's separation from the others is at least 1.4 + 0.5 over the whole flight.
    let min_centre = out.report.min_separation.unwrap();
    assert!(min_centre >= 1.0, "{min_centre}");
    // The keys survive the resolved scenario written next to the results.
    let file = s.to_file();
    assert_eq!((file.drones[0].max_speed, file.drones[0].safety_radius), (Some(0.8), None));
    assert_eq!(Scenario::from_file(&file, "again").unwrap().drones, s.drones);
}

#[test]
fn a_tracked_obstacle_crossing_the_path_is_avoided() {
    let params = PlannerParams::default();
    let mut planner = Planner::from_parts(vec![Vec3::new(16.0, 0.0, 5.0)], Vec::new(), params, 9).unwrap();
    // A ball walks across the drone's line at 0.6 units/s, measured every 0.25 s.
    let ball = |t: f64| Vec3::new(8.0, -6.0 + 0.6 * t, 5.0);
    let velocity = Vec3::Y * 0.6;
    let shape = Shape::Sphere(Sphere { center: ball(0.0), radius: 1.0 });
    planner.track_obstacle("walker", shape, velocity, 0.0).unwrap();
    assert!(
        planner.track_obstacle("floor", Shape::Plane(swarmfield::geometry::Plane::floor(0.0)), velocity, 0.0).is_err()
    );
    let mut flight = Loop::new(planner, vec![Vec3::new(0.0, 0.0, 5.0)]);
    let dt = params.dt;
    let mut min_clear = f64::INFINITY;
    while !flight.all_home() && flight.t < 60.0 {
        if (flight.t / 0.25).fract() < dt / 0.25 {
            flight.planner.update_obstacle("walker", ball(flight.t), velocity, flight.t).unwrap();
        }
        let old = flight.x[0];
        let t0 = flight.t;
        flight.tick(dt, &[]);
        // Exact clearance over the step, relative to the ball's own motion.
        let rel = |p: Vec3, t: f64| p - ball(t);
        let d = closest_approach(rel(old, t0), rel(flight.x[0], flight.t)) - 1.0 - params.safety_radius;
        min_clear = min_clear.min(d);
    }
    assert!(flight.all_home(), "{:?}", flight.x);
    assert!(min_clear >= 0.0, "the walker was hit: {min_clear}");
    assert!(min_clear < params.influence_distance, "the walker must come near: {min_clear}");
    flight.planner.remove_obstacle("walker").unwrap();
    assert!(flight.planner.remove_obstacle("walker").is_err());
}

#[test]
fn from_parts_refuses_each_bad_parameter_by_its_scenario_key() {
    let d = PlannerParams::default();
    type Bad = (&'static str, fn(&mut PlannerParams));
    let cases: [Bad; 22] = [
        ("planner.attractive_gain", |p| p.attractive_gain = f64::NAN),
        ("planner.obstacle_gain", |p| p.obstacle_gain = -9.0),
        ("planner.drone_gain", |p| p.drone_gain = 0.0),
        ("planner.goal_exponent", |p| p.goal_exponent = 0.5),
        ("planner.influence_distance", |p| p.influence_distance = 1e-9),
        ("planner.safety_radius", |p| p.safety_radius = -0.5),
        ("planner.goal_tolerance", |p| p.goal_tolerance = 0.0),
        ("planner.dt", |p| p.dt = 2.0),
        ("planner.max_speed", |p| p.max_speed = f64::INFINITY),
        ("planner.max_accel", |p| p.max_accel = -6.0),
        ("planner.max_steps", |p| p.max_steps = 0),
        ("planner.goal_weight_saturation", |p| p.goal_weight_saturation = Some(-5.0)),
        ("planner.stall_step", |p| p.stall.step_epsilon = 0.0),
        ("planner.stall_step_count", |p| p.stall.step_count = 0),
        ("planner.stall_window", |p| p.stall.window_steps = 1),
        ("planner.stall_window_distance", |p| p.stall.window_distance = 2.0),
        ("planner.stall_window_progress", |p| p.stall.window_progress = f64::NAN),
        ("planner.stall_goal_distance", |p| p.stall.goal_distance = 0.1),
        ("planner.escape_gain", |p| p.escape.gain = -40.0),
        ("planner.escape_radius", |p| p.escape.radius = 0.0),
        ("planner.escape_max_steps", |p| p.escape.max_steps = 0),
        ("planner.shortcut_buffer", |p| p.shortcut_buffer = -0.2),
    ];
    assert!(Planner::from_parts(vec![Vec3::X], Vec::new(), d, 1).is_ok());
    for (key, spoil) in cases {
        let mut p = d;
        spoil(&mut p);
        let err = Planner::from_parts(vec![Vec3::X], Vec::new(), p, 1).unwrap_err();
        let swarmfield::Error::Invalid { problems, .. } = &err else { panic!("{key}: {err}") };
        assert_eq!(problems.iter().map(|p| p.path.as_str()).collect::<Vec<_>>(), [key], "{err}");
    }
    // Goals and obstacles, every problem at once.
    let hollow = Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::ZERO, radius: -1.0 }), motion: None };
    let err = Planner::from_parts(vec![Vec3::X, Vec3::X * 2e9], vec![hollow], d, 1).unwrap_err().to_string();
    assert!(err.contains("goals[1]") && err.contains("obstacles[0] = not positive"), "{err}");
}
