//! Behaviour of formations and moving obstacles through the library API.

use swarmfield::math::Vec3;
use swarmfield::scenario::Format;
use swarmfield::{Planner, Scenario, plan};

fn scene(text: &str) -> Scenario {
    Scenario::from_str_as(text, Format::Toml, "inline.toml").unwrap()
}

fn bundled(name: &str) -> Scenario {
    Scenario::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/").to_owned() + name).unwrap()
}

/// A sphere sweeps straight through a drone that sits on its goal: the drone steps aside (the
/// moving obstacle's repulsion does not vanish at the goal) and no collision is recorded.
#[test]
fn a_drone_on_its_goal_steps_aside_for_a_moving_sphere() {
    let s = scene(
        "[[obstacles]]\ncenter = [0.0, -8.0, 5.0]\nradius = 1.0\nvelocity = [0.0, 0.8, 0.0]\n\
         [[drones]]\nstart = [0.0, 0.0, 5.0]\ngoal = [0.0, 0.0, 5.0]\n\
         [[drones]]\nstart = [20.0, 0.0, 5.0]\ngoal = [24.0, 0.0, 5.0]\n",
    );
    // Fly long enough for the sphere to pass the first drone: keep the plan going by stepping
    // the planner ourselves for 25 s.
    let mut planner = Planner::new(&s);
    let mut x: Vec<Vec3> = s.drones.iter().map(|d| d.start).collect();
    let mut v = vec![Vec3::ZERO; x.len()];
    let mut cmd = Vec::new();
    let mut min_clear = f64::INFINITY;
    for k in 0..500 {
        let t = f64::from(k) * s.params.dt;
        planner.command(t, &x, &v, &mut cmd).unwrap();
        for ((p, vel), c) in x.iter_mut().zip(&mut v).zip(&cmd) {
            *vel = c.velocity;
            *p += c.velocity * s.params.dt;
        }
        let shape = s.obstacles[0].shape_at(t + s.params.dt);
        min_clear = min_clear.min(shape.distance(x[0]).distance - s.params.safety_radius);
    }
    assert!(min_clear > 0.0, "drone hit the moving sphere: clearance {min_clear}");
    assert!(x[0].distance(Vec3::new(0.0, 0.0, 5.0)) < 0.2, "drone did not come back to its goal: {}", x[0]);
}

/// An obstacle faster than any drone rams one: the metrics see the contact (the exact
/// clearance against the obstacle's moving position), though the sampled positions never
/// overlap at a step boundary.
#[test]
fn metrics_catch_a_collision_with_a_fast_moving_obstacle() {
    let s = scene(
        "[planner]\nmethod = \"escape\"\nmax_steps = 200\n\
         [[obstacles]]\ncenter = [-6.0, 0.0, 5.0]\nradius = 0.3\nvelocity = [60.0, 0.0, 0.0]\n\
         [[drones]]\nstart = [1.5, 0.0, 5.0]\ngoal = [1.5, 0.0, 15.0]\n",
    );
    let outcome = plan(&s);
    // One step moves the sphere 3 units: after two steps it is 1.5 short of the drone, after
    // three 1.5 past it (never in contact at a step boundary); in between it passes through.
    assert!(outcome.report.collisions >= 1, "{:?}", outcome.report);
    assert!(outcome.report.min_clearance.unwrap() < 0.0);
}

#[test]
fn bundled_scenes_round_trip_through_to_file() {
    for name in ["formation-v.toml", "formation-route.toml", "moving.toml", "city.toml"] {
        let s = bundled(name);
        let text = toml::to_string(&s.to_file()).unwrap();
        let again = Scenario::from_str_as(&text, Format::Toml, name).unwrap();
        assert_eq!(again, s, "{name}");
    }
}

/// A moving formation: the leader waits for the drones to form up, then the goals move with
/// it; at the end every goal is the final slot and the plan succeeds.
#[test]
fn route_formation_goals_follow_the_leader() {
    let s = scene(
        "[formation]\nshape = \"line\"\nspacing = 2.0\ncenter = [0.0, 0.0, 5.0]\n\
         route = [[10.0, 0.0, 5.0], [10.0, 10.0, 5.0]]\nspeed = 1.0\n\
         [[drones]]\nstart = [-3.0, 1.0, 5.0]\n[[drones]]\nstart = [-3.0, -1.0, 5.0]\n",
    );
    let f = s.formation.as_ref().unwrap();
    assert_eq!(f.members.len(), 2);
    // Line abreast facing +x: slots at y = -1 and +1; the drone at y = +1 takes the +1 slot.
    let d0_slot = f.slot_position(f.members[0].slot, 0.0);
    assert!((d0_slot - Vec3::new(0.0, 1.0, 5.0)).length() < 1e-9, "{d0_slot}");
    // At the end of the route the line faces +y: slots at x = 10 -+ 1, y = 10.
    for d in &s.drones {
        assert!((d.goal.y - 10.0).abs() < 1e-9 && (d.goal.x - 10.0).abs() > 0.9, "{}", d.goal);
    }
    let outcome = plan(&s);
    assert!(outcome.report.success, "{:?}", outcome.report);
    let departed = outcome.report.leader_departed_s.unwrap();
    assert!(departed > 0.0);
    // The flight lasts at least the form-up time plus the route (20 units at 1 unit/s).
    assert!(outcome.report.time_s >= departed + 20.0 - 1e-9);
    assert!(outcome.report.formation_error_max.unwrap() < 1.0);
}

/// Custom offsets with more slots than drones: every drone gets a distinct slot, the cheapest.
#[test]
fn custom_formation_with_spare_slots() {
    let s = scene(
        "[formation]\nshape = \"custom\"\ncenter = [10.0, 0.0, 0.0]\n\
         offsets = [[0.0, 0.0, 0.0], [0.0, 5.0, 0.0], [0.0, -5.0, 0.0], [0.0, 10.0, 0.0]]\n\
         [[drones]]\nstart = [0.0, 9.0, 0.0]\n[[drones]]\nstart = [0.0, -4.0, 0.0]\n",
    );
    let f = s.formation.as_ref().unwrap();
    let slots: Vec<usize> = f.members.iter().map(|m| m.slot).collect();
    assert_eq!(slots, vec![3, 2]);
    assert_eq!(s.drones[0].goal, Vec3::new(10.0, 10.0, 0.0));
}

/// Same scenario, same result, bit for bit (the leader's departure, the moving obstacles and
/// the assignment are all deterministic).
#[test]
fn formation_and_moving_plans_are_reproducible() {
    for name in ["formation-route.toml", "moving.toml"] {
        let s = bundled(name);
        let (a, b) = (plan(&s), plan(&s));
        assert_eq!(serde_json::to_string(&a.report).unwrap(), serde_json::to_string(&b.report).unwrap(), "{name}");
        assert_eq!(a.trajectory, b.trajectory, "{name}");
    }
}

/// Issue 14's `stalled` stop watches progress only while the goals stand still. Drones whose top
/// speed is the formation's own trail their moving slots at a steady lag: their goal distance
/// does not fall while the leader flies, yet they are not stuck. Measuring them then stopped the
/// run `stalled` mid-route (653 steps, 2 of 6 in their slots); they arrive once the route ends.
#[test]
fn a_formation_that_trails_its_moving_slots_is_not_stopped_stalled() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/formation-route.toml");
    let text = std::fs::read_to_string(path).unwrap();
    // The formation flies at 1 unit/s; so do the drones at most.
    let text = text.replace("method = \"full\"", "method = \"modified\"\nmax_speed = 1.0");
    assert!(text.contains("max_speed = 1.0"));
    let report = plan(&scene(&text)).report;
    assert_eq!(report.termination, "all_reached", "{} after {} steps", report.termination, report.steps);
    assert!(report.success && report.drones_reached == 6);
}
