//! The filter's guarantee, flown: random commands through random surfaces and random swarms,
//! checked on the exact continuous motion of every step.

use super::*;
use crate::math::{closest_approach, segment_closest_t};
use crate::rng::DroneRng;

const LIMITS: SafetyLimits = SafetyLimits { dt: 0.05, max_speed: 2.0, max_accel: 6.0, safety_radius: 0.5, margin: 0.0 };

fn random_unit(rng: &mut DroneRng) -> Vec3 {
    unit_or(Vec3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5), Vec3::Z)
}

/// A command that changes every few steps: any direction, any speed up to the limit, within the
/// acceleration limit of the current velocity (as the field's commands are).
struct Wilful {
    rng: DroneRng,
    want: Vec3,
}

impl Wilful {
    fn new(seed: u64, index: usize) -> Self {
        Self { rng: DroneRng::new(seed, index), want: Vec3::ZERO }
    }

    fn next(&mut self, current: Vec3, toward: Vec3) -> Vec3 {
        if self.rng.uniform() < 0.15 {
            let aim = if self.rng.uniform() < 0.6 { unit_or(toward, Vec3::X) } else { random_unit(&mut self.rng) };
            self.want = aim * (LIMITS.max_speed * self.rng.uniform().sqrt());
        }
        current + clamp_length(self.want - current, LIMITS.accel_step())
    }
}

#[derive(Clone, Copy)]
enum Surface {
    Ball { centre: Vec3, radius: Real },
    Wall { normal: Vec3, offset: Real },
}

impl Surface {
    fn distance(&self, p: Vec3) -> (Real, Vec3) {
        match *self {
            Self::Ball { centre, radius } => ((p - centre).length() - radius, unit_or(p - centre, Vec3::Z)),
            Self::Wall { normal, offset } => (normal.dot(p) - offset, normal),
        }
    }

    fn segment_distance(&self, a: Vec3, b: Vec3) -> Real {
        match *self {
            Self::Ball { centre, radius } => a.lerp(b, segment_closest_t(a, b, centre)).distance(centre) - radius,
            Self::Wall { .. } => self.distance(a).0.min(self.distance(b).0),
        }
    }
}

fn surface_barriers(surfaces: &[Surface], p: Vec3) -> impl Iterator<Item = Barrier> + '_ {
    surfaces.iter().map(move |s| {
        let (d, n) = s.distance(p);
        Barrier::surface(d - LIMITS.safety_radius, n)
    })
}

/// A closed room of walls with balls in it, and a start clear of all.
fn random_room(rng: &mut DroneRng) -> (Vec<Surface>, Vec3) {
    let half = 3.0 + 4.0 * rng.uniform();
    let mut surfaces: Vec<Surface> = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z]
        .into_iter()
        .map(|normal| Surface::Wall { normal, offset: -half })
        .collect();
    for _ in 0..(rng.uniform() * 8.0) as usize {
        let centre = Vec3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5) * (2.0 * half);
        surfaces.push(Surface::Ball { centre, radius: 0.2 + 1.5 * rng.uniform() });
    }
    let clear = |p: Vec3, s: &[Surface]| s.iter().all(|x| x.distance(p).0 >= LIMITS.safety_radius);
    let start = (0..1000)
        .map(|_| Vec3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5) * (2.0 * half - 1.2))
        .find(|&p| clear(p, &surfaces))
        .unwrap_or(Vec3::ZERO);
    if !clear(start, &surfaces) {
        surfaces.truncate(6);
    }
    (surfaces, start)
}

#[test]
fn one_drone_never_touches_a_static_surface_whatever_it_is_told() {
    let mut rng = DroneRng::new(21, 0);
    let (mut strained, mut changed, mut steps) = (0, 0, 0);
    for trial in 0..150 {
        let (surfaces, start) = random_room(&mut rng);
        let mut will = Wilful::new(trial, 1);
        let (mut x, mut v) = (start, Vec3::ZERO);
        let mut scratch = Vec::new();
        for step in 0..400 {
            let desired = will.next(v, -x);
            let f = filter_command(desired, v, surface_barriers(&surfaces, x), &LIMITS, &mut scratch);
            assert!(f.velocity.length() <= LIMITS.max_speed * (1.0 + 1e-12));
            assert!((f.velocity - v).length() <= LIMITS.accel_step() * (1.0 + 1e-9) + 1e-12);
            let next = x + f.velocity * LIMITS.dt;
            for s in &surfaces {
                let clearance = s.segment_distance(x, next) - LIMITS.safety_radius;
                assert!(clearance >= -1e-9, "trial {trial} step {step}: clearance {clearance}");
            }
            strained += usize::from(f.strained);
            changed += usize::from(f.changed);
            steps += 1;
            (x, v) = (next, f.velocity);
        }
    }
    // The commands often run into surfaces, and some of those need the stop.
    eprintln!("changed {changed}, strained {strained} of {steps}");
    assert!(changed > steps / 20 && strained > 0, "changed {changed}, strained {strained} of {steps}");
}

#[test]
fn a_drone_can_always_come_to_rest_before_a_wall_it_flies_at() {
    let floor = Barrier::surface(0.43, Vec3::Z);
    let (mut z, mut v) = (0.43 + LIMITS.safety_radius, -Vec3::Z * LIMITS.max_speed);
    for _ in 0..100 {
        let f = filter_command(
            -Vec3::Z * LIMITS.max_speed,
            v,
            [Barrier { clearance: z - 0.5, ..floor }],
            &LIMITS,
            &mut Vec::new(),
        );
        v = f.velocity;
        z += v.z * LIMITS.dt;
        assert!(z >= LIMITS.safety_radius - 1e-12, "z {z}");
    }
    assert!(v.length() < 1e-9 || v.z >= -1e-9, "still diving: {v}");
}

/// A swarm step as the planner does it: every drone's problem, then the strained rounds.
fn swarm_step(x: &[Vec3], v: &[Vec3], desired: &[Vec3], surfaces: &[Surface], reach: Real) -> (Vec<Filtered>, Settled) {
    let n = x.len();
    let barriers = |i: usize, results: Option<&[Filtered]>| {
        let mut out: Vec<Barrier> = surface_barriers(surfaces, x[i]).collect();
        for k in (0..n).filter(|&k| k != i && x[k].distance(x[i]) <= reach) {
            match results {
                Some(r) if r[k].strained => out.push(Barrier::committed(x[i], x[k], r[k].velocity, &LIMITS)),
                _ => {
                    let d = x[i] - x[k];
                    let fallback = if i < k { -Vec3::Z } else { Vec3::Z };
                    out.push(Barrier::drone(d.length() - 2.0 * LIMITS.safety_radius, unit_or(d, fallback)));
                }
            }
        }
        out
    };
    let mut scratch = Vec::new();
    let mut results: Vec<Filtered> =
        (0..n).map(|i| filter_command(desired[i], v[i], barriers(i, None), &LIMITS, &mut scratch)).collect();
    let settled = settle_strained(
        &mut results,
        |i, out| out.extend((0..n).filter(|&k| x[k].distance(x[i]) <= reach)),
        |k, r| filter_command(desired[k], v[k], barriers(k, Some(r)), &LIMITS, &mut Vec::new()),
    );
    (results, settled)
}

#[test]
fn a_swarm_never_collides_with_itself_or_its_room() {
    let mut rng = DroneRng::new(8, 3);
    let contact = 2.0 * LIMITS.safety_radius;
    // Every barrier that can bind is within this centre distance.
    let reach = contact + 2.0 * (LIMITS.reach() + LIMITS.committed_length(Vec3::X * LIMITS.max_speed));
    let (mut strained, mut rounds, mut close) = (0, 0, 0);
    for trial in 0..40 {
        let (surfaces, _) = random_room(&mut rng);
        let walls = &surfaces[..6];
        let n = 4 + (rng.uniform() * 10.0) as usize;
        let mut x: Vec<Vec3> = Vec::new();
        while x.len() < n {
            let p = Vec3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5) * 5.0;
            if x.iter().all(|q| q.distance(p) >= contact) {
                x.push(p);
            }
        }
        let goals: Vec<Vec3> = x.iter().map(|p| -*p).collect();
        let mut v = vec![Vec3::ZERO; n];
        let mut wills: Vec<Wilful> = (0..n).map(|i| Wilful::new(100 + trial, i)).collect();
        for step in 0..300 {
            let desired: Vec<Vec3> = (0..n).map(|i| wills[i].next(v[i], goals[i] - x[i])).collect();
            let (results, settled) = swarm_step(&x, &v, &desired, walls, reach);
            rounds += settled.rounds;
            let next: Vec<Vec3> = (0..n).map(|i| x[i] + results[i].velocity * LIMITS.dt).collect();
            for i in 0..n {
                strained += usize::from(results[i].strained);
                for w in walls {
                    assert!(
                        w.segment_distance(x[i], next[i]) >= LIMITS.safety_radius - 1e-9,
                        "trial {trial} step {step}"
                    );
                }
                for k in i + 1..n {
                    let sep = closest_approach(x[k] - x[i], next[k] - next[i]);
                    assert!(sep >= contact - 1e-9, "trial {trial} step {step}: drones {i} and {k} at {sep}");
                    close += usize::from(sep < contact + 0.2);
                }
            }
            x = next;
            v = results.iter().map(|r| r.velocity).collect();
        }
    }
    eprintln!("close {close}, strained {strained}, rounds {rounds}");
    assert!(close > 1000 && strained > 0 && rounds > 0, "close {close}, strained {strained}, rounds {rounds}");
}

#[test]
fn a_drone_that_cannot_stop_in_its_half_is_given_way() {
    // Drone 0 is measured flying at drone 1 at full speed, 0.3 of clearance apart: no command
    // keeps it in its half (its stop needs 0.43), so it is strained and brakes. Drone 1, which
    // wants to hover, must make room for that stop: it sees drone 0's committed motion.
    let mut x = vec![Vec3::ZERO, Vec3::X * 1.3];
    let mut v = vec![Vec3::X * LIMITS.max_speed, Vec3::ZERO];
    let reach = 10.0;
    let mut min_sep = Real::INFINITY;
    let mut first = None;
    for _ in 0..40 {
        let desired = [v[0], Vec3::ZERO];
        let (results, settled) = swarm_step(&x, &v, &desired, &[], reach);
        first.get_or_insert((results.clone(), settled));
        let next: Vec<Vec3> = (0..2).map(|i| x[i] + results[i].velocity * LIMITS.dt).collect();
        min_sep = min_sep.min(closest_approach(x[1] - x[0], next[1] - next[0]));
        x = next;
        v = results.iter().map(|r| r.velocity).collect();
    }
    let (results, settled) = first.unwrap();
    assert!(results[0].strained && settled.resolved == 1);
    assert!(results[1].velocity.x > 0.0, "drone 1 gives way: {}", results[1].velocity);
    assert!(min_sep >= 2.0 * LIMITS.safety_radius - 1e-9, "{min_sep}");
}
