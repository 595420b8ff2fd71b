//! Issue 14: no step allocates. After a warm-up that brings every buffer the planner keeps to
//! its working size, [`Planner::command`] makes no heap allocation: the field, the stall
//! detector and its escapes, the safety filter (its reciprocal guidance and the second pass of
//! strained drones), the moving and tracked obstacles and the neighbour lists' rebuilds all work
//! in memory the planner already holds.
//!
//! Allocations are counted on the test's own thread (`allocation_counter::measure`, a counting
//! global allocator with a per-thread flag), so tests running beside it do not disturb the
//! count. Every scene has fewer drones than [`PARALLEL_MIN_DRONES`], so the whole step runs on
//! the calling thread (the parallel path hands work to rayon's threads, which are not counted
//! and keep per-task scratch of their own). A `guided` planner is left out: a replan builds a
//! new route.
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
