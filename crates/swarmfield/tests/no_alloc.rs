//! Issue 14: no step allocates. After a warm-up that brings every buffer the planner keeps to
//! its working size, [`Planner::command`] makes no heap allocation: the field, the stall
//! detector and its escapes, the safety filter (its reciprocal guidance and the second pass of
//! strained drones), the moving and tracked obstacles and the neighbour lists' rebuilds all work
//! in memory the planner already holds.
//!
//! Allocations are counted on the test's own thread (`allocation_counter::measure`, a counting
//! global allocator with a per-thread flag), so tests running beside it do not disturb the
//! count. Most scenes have fewer drones than [`PARALLEL_MIN_DRONES`], so the whole step runs on
//! the calling thread; the parallel path is counted inside a one-thread rayon pool, whose
//! thread runs every task (each works in its thread's kept scratch). `Simulation::step` with no
//! trajectory kept is counted too, its moving-obstacle metrics included. A `guided` planner is
//! left out: a replan builds a new route.
//!
//! The one allocation a step may make is the growth of the escape log
//! ([`Planner::escape_events`], a record of every escape so far): a step that appends to it may
//! grow it, at most once, as any growing `Vec` does (amortised; the log's length doubles
//! between two growths).

use allocation_counter::measure;
use swarmfield::geometry::{Plane, Shape, Sphere};
use swarmfield::obstacle::{Motion, Obstacle};
use swarmfield::planner::PARALLEL_MIN_DRONES;
use swarmfield::safety::SafetyMode;
use swarmfield::{Command, Method, Planner, PlannerParams, Vec3};

fn ball(center: Vec3, radius: f64) -> Obstacle {
    Obstacle { shape: Shape::Sphere(Sphere { center, radius }), motion: None }
}

/// Drones on a circle of radius 9 at height 5, each bound for the opposite point: they all meet
/// at the centre, where a ball blocks every line of sight (a symmetric trap: the stall detector
/// fires and escapes push them round it), among four more balls and over a floor.
fn crossing(n: usize) -> (Vec<Vec3>, Vec<Vec3>, Vec<Obstacle>) {
    let centre = Vec3::new(0.0, 0.0, 5.0);
    let on_circle = |a: f64| centre + Vec3::new(a.cos(), a.sin(), 0.0) * 9.0;
    let angle = |i: usize| std::f64::consts::TAU * i as f64 / n as f64;
    let starts = (0..n).map(|i| on_circle(angle(i))).collect();
    let goals = (0..n).map(|i| on_circle(angle(i) + std::f64::consts::PI)).collect();
    let mut obstacles = vec![ball(centre, 1.5)];
    for (x, y) in [(4.0, 4.0), (-4.0, 4.0), (4.0, -4.0), (-4.0, -4.0)] {
        obstacles.push(ball(centre + Vec3::new(x, y, 0.0), 0.8));
    }
    obstacles.push(Obstacle { shape: Shape::Plane(Plane::floor(0.0)), motion: None });
    (starts, goals, obstacles)
}

/// How the field repels.
#[derive(Clone, Copy, Debug)]
enum Gains {
    /// The defaults: the field keeps the drones apart, and the ball at the centre traps them
    /// (escapes fire).
    Trap,
    /// Weak repulsion, so that the safety filter has work: it holds drones off each other and
    /// the balls, and strained drones make their neighbours filter again.
    Crowd,
}

fn params(method: Method, safety: SafetyMode, gains: Gains) -> PlannerParams {
    let p = PlannerParams { method, safety, ..PlannerParams::default() };
    match gains {
        Gains::Trap => p,
        Gains::Crowd => PlannerParams { drone_gain: 0.05, obstacle_gain: 0.5, ..p },
    }
}

/// A control loop over a planner: each command's velocity is flown for one `dt`.
struct Flight {
    planner: Planner,
    x: Vec<Vec3>,
    v: Vec<Vec3>,
    commands: Vec<Command>,
    k: usize,
}

/// What the measured steps did.
#[derive(Debug, Default)]
struct Measured {
    /// Steps that allocated, with their allocation count, beyond the escape log's growth.
    allocating: Vec<(usize, u64)>,
    /// Allocations in steps that appended to the escape log.
    log_growths: u64,
    escapes: usize,
    interventions: u64,
    strained: u64,
    /// The farthest any drone flew over the measured steps.
    flown: f64,
}

impl Flight {
    fn new(planner: Planner, starts: Vec<Vec3>) -> Self {
        assert!(starts.len() < PARALLEL_MIN_DRONES, "the step must run on this thread");
        Self::any(planner, starts)
    }

    fn any(planner: Planner, starts: Vec<Vec3>) -> Self {
        let n = starts.len();
        Self { planner, x: starts, v: vec![Vec3::ZERO; n], commands: Vec::with_capacity(n), k: 0 }
    }

    /// One step: the command at `t = k dt`, flown for `dt`. No allocation here but the
    /// planner's.
    fn step(&mut self) {
        let dt = self.planner.params().dt;
        self.planner.command(self.k as f64 * dt, &self.x, &self.v, &mut self.commands).unwrap();
        for ((x, v), c) in self.x.iter_mut().zip(&mut self.v).zip(&self.commands) {
            *v = c.velocity;
            *x += c.velocity * dt;
        }
        self.k += 1;
    }

    /// Flies `steps` steps, counting each one's allocations.
    fn measure(&mut self, steps: usize) -> Measured {
        let (start, events, interventions, strained) = (
            self.x.clone(),
            self.planner.escape_events().len(),
            self.planner.filter_interventions().map(u64::from).sum::<u64>(),
            self.planner.filter_stats().strained,
        );
        let mut m = Measured::default();
        for _ in 0..steps {
            let before = self.planner.escape_events().len();
            let count = measure(|| self.step()).count_total;
            let logged = self.planner.escape_events().len() > before;
            if logged && count <= 1 {
                m.log_growths += count;
            } else if count > 0 {
                m.allocating.push((self.k - 1, count));
            }
        }
        m.escapes = self.planner.escape_events().len() - events;
        m.interventions = self.planner.filter_interventions().map(u64::from).sum::<u64>() - interventions;
        m.strained = self.planner.filter_stats().strained - strained;
        m.flown = self.x.iter().zip(&start).map(|(a, b)| a.distance(*b)).fold(0.0, f64::max);
        m
    }
}

/// Flies the crossing with `method` and `safety` there and back: the way there is the warm-up
/// (every buffer grows to what such a crossing needs: the most sources, neighbours and
/// constraints any drone meets), the way back (the goals set to the starts) is measured, 500
/// steps (25 s). Checks that no measured step allocated.
fn crossing_flight(method: Method, safety: SafetyMode, gains: Gains, extra: impl FnOnce(&mut Planner)) -> Measured {
    let (starts, goals, obstacles) = crossing(12);
    let mut planner = Planner::from_parts(goals, obstacles, params(method, safety, gains), 11).unwrap();
    extra(&mut planner);
    let back: Vec<(String, Vec3)> = planner.ids().iter().cloned().zip(starts.iter().copied()).collect();
    let mut flight = Flight::new(planner, starts);
    for _ in 0..500 {
        flight.step();
    }
    flight.planner.set_goals(&back).unwrap();
    let m = flight.measure(500);
    assert!(m.allocating.is_empty(), "{method:?}/{safety:?}/{gains:?}: steps that allocated (step, count): {m:?}");
    // The drones flew far beyond the neighbour lists' margin: the lists were rebuilt many times.
    assert!(m.flown > 5.0, "{m:?}");
    m
}

#[test]
fn an_escape_step_with_the_safety_filter_allocates_nothing() {
    for method in [Method::Escape, Method::Full] {
        let m = crossing_flight(method, SafetyMode::Filter, Gains::Trap, |_| {});
        assert!(m.escapes > 0, "{method:?}: the measured steps escaped: {m:?}");
    }
}

#[test]
fn a_step_in_which_the_filter_holds_drones_allocates_nothing() {
    for method in [Method::Modified, Method::Escape] {
        let m = crossing_flight(method, SafetyMode::Filter, Gains::Crowd, |_| {});
        assert!(m.interventions > 0, "{method:?}: the filter held drones: {m:?}");
    }
}

#[test]
fn a_step_without_the_safety_filter_allocates_nothing() {
    for method in [Method::Classical, Method::Modified, Method::Escape, Method::Full] {
        for gains in [Gains::Trap, Gains::Crowd] {
            let m = crossing_flight(method, SafetyMode::Off, gains, |_| {});
            if method.escapes() && matches!(gains, Gains::Trap) {
                assert!(m.escapes > 0, "{method:?}: the measured steps escaped: {m:?}");
            }
        }
    }
}

#[test]
fn a_step_among_moving_and_tracked_obstacles_and_strained_drones_allocates_nothing() {
    for safety in SafetyMode::ALL {
        for gains in [Gains::Trap, Gains::Crowd] {
            let m = crossing_flight(Method::Escape, safety, gains, |p| {
                let walker = Shape::Sphere(Sphere { center: Vec3::new(-2.0, -8.0, 5.0), radius: 0.7 });
                p.track_obstacle("walker", walker, Vec3::new(0.0, 0.8, 0.0), 0.0).unwrap();
                // A scenario's moving ball (through `set_obstacles`, which keeps motions).
                let mut obstacles = p.all_obstacles().to_vec();
                let mover = Sphere { center: Vec3::new(3.0, 8.0, 5.0), radius: 0.8 };
                let motion = Some(Motion::Velocity(Vec3::new(0.0, -0.7, 0.0)));
                obstacles.push(Obstacle { shape: Shape::Sphere(mover), motion });
                p.set_obstacles(obstacles).unwrap();
            });
            match (safety, gains) {
                (_, Gains::Trap) => assert!(m.escapes > 0, "{safety:?}: {m:?}"),
                // Drones held between the crowd and the moving balls find no safe command: their
                // neighbours filter again (the strained rounds), and that allocates nothing
                // either.
                (SafetyMode::Filter, Gains::Crowd) => assert!(m.strained > 0 && m.interventions > 0, "{m:?}"),
                (SafetyMode::Off, Gains::Crowd) => {}
            }
        }
    }
}

/// The parallel path, counted: inside a one-thread rayon pool the tasks of a step run on the
/// pool's thread, which is the one `measure` counts on. A 400-drone block (the bench's synthetic
/// swarm) flies 20 units as a crowd; after a warm-up every task works in its thread's kept
/// scratch, so no measured step allocates. Without obstacles: a drone's cached obstacle list
/// (`NearList`) grows, amortised, whenever the drone meets more obstacles than ever before, on
/// either path (among 200 spheres, 38 of 200 measured steps grew one; reserving room in every
/// list makes them all allocation-free, at a memory cost a million drones cannot pay).
#[cfg(all(feature = "parallel", feature = "scenes"))]
#[test]
fn a_parallel_step_allocates_nothing_once_its_threads_scratch_has_grown() {
    let scenario = swarmfield::bench::SyntheticSwarm::new(400, 0, 20.0).scenario(1000).unwrap();
    assert!(scenario.drones.len() >= PARALLEL_MIN_DRONES);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    pool.install(|| {
        let starts = scenario.drones.iter().map(|d| d.start).collect();
        let mut flight = Flight::any(Planner::new(&scenario), starts);
        for _ in 0..200 {
            flight.step();
        }
        let m = flight.measure(200);
        assert!(m.allocating.is_empty(), "steps that allocated (step, count): {m:?}");
        assert!(m.flown > 5.0, "{m:?}");
    });
}

/// `Simulation::step` with no trajectory kept: the planner's step, the integrator and every
/// metric, the moving obstacles' swept clearances included, in kept memory. `moving.toml` has
/// two moving obstacles (waypoints and a velocity) among static ones.
#[cfg(feature = "io")]
#[test]
fn a_simulation_step_among_moving_obstacles_allocates_nothing() {
    use swarmfield::sim::{Record, SimOptions, Simulation};
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/moving.toml");
    let scenario = swarmfield::Scenario::from_path(path).unwrap();
    assert!(scenario.obstacles.iter().filter(|o| o.motion.is_some()).count() >= 2);
    let mut sim = Simulation::new(&scenario, SimOptions { record: Record::None, ..SimOptions::default() });
    for _ in 0..100 {
        assert!(sim.step().is_none(), "the warm-up must not end the run");
    }
    let mut allocating = Vec::new();
    for k in 0..150 {
        let before = sim.planner().escape_events().len();
        let mut ended = None;
        let count = measure(|| ended = sim.step()).count_total;
        let logged = sim.planner().escape_events().len() > before;
        if count > u64::from(logged) {
            allocating.push((k, count));
        }
        if ended.is_some() {
            break;
        }
    }
    assert!(allocating.is_empty(), "steps that allocated (step, count): {allocating:?}");
    assert!(sim.steps() > 150, "{} steps: the measured ones must have run", sim.steps());
}
