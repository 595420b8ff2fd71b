//! `cup`: a concave box cup open toward the drones, goals behind it. The cup's cavity is
//! `D x W_y x W_z` (depth `D` drawn in `[0.2 L, 0.3 L]`, width and height each in `[0.25 L, 0.4 L]`,
//! default `L = 20`) behind a mouth facing `-x` at `x = 0.4 L`; five boxes of thickness `t = 0.5`
//! (a back wall and four sides) close it everywhere else. It floats above the ground: its outer
//! bottom is `1.5` to `3` above the floor `z = 0`, its axis at `y = 0`. `K` drones (default 2)
//! start on `x = 0` and end on `x = L`, drawn until every line of sight enters the mouth and meets
//! the back wall at least `r + 0.5` inside its rim: each drone flies into the cup, whose bottom is
//! the field's local minimum, and the way out leads first away from the goal. `--obstacles M`
//! (default 0) adds `M` random spheres (radii `--radius-min` to `--radius-max`, default 0.5 to
//! 1.5) in front of the mouth or behind the cup, off the lines of sight by their construction
//! only where they fall so.

use super::{GenOptions, Resolved, Scene, SceneRng};
use crate::error::Result;
use crate::math::{Real, Vec3};

/// Wall thickness of the cup (world units).
const WALL: Real = 0.5;

pub(super) fn generate(rng: &mut SceneRng, options: &GenOptions) -> Result<Scene> {
    let o = options.resolve(Resolved { drones: 2, obstacles: 0, size: 20.0, radius_min: 0.5, radius_max: 1.5 })?;
    let l = o.size;
    let mut scene = Scene::new();
    let depth = rng.range(0.2 * l, 0.3 * l);
    let (width, height) = (rng.range(0.25 * l, 0.4 * l), rng.range(0.25 * l, 0.4 * l));
    let lift = rng.range(1.5, 3.0);
    let mouth = 0.4 * l;
    let back = mouth + depth;
    let axis = Vec3::new(0.0, 0.0, lift + WALL + 0.5 * height);
    // Every line of sight must meet the back wall this far inside the cavity's rim.
    let inside = scene.safety_radius + 0.5;
    let (half_y, half_z) = (0.5 * width - inside, 0.5 * height - inside);
    let hits_the_back = |s: Vec3, g: Vec3| {
        let at = |x: Real| s.lerp(g, (x - s.x) / (g.x - s.x));
        [at(mouth), at(back)].iter().all(|p| (p.y - axis.y).abs() <= half_y && (p.z - axis.z).abs() <= half_z)
    };
    let spread = (0.5 * width, 0.5 * height);
    for _ in 0..o.drones {
        scene.place_drone("cup drone", || {
            let mut end = |x: Real| {
                Vec3::new(x, axis.y + rng.range(-spread.0, spread.0), axis.z + rng.range(-spread.1, spread.1))
            };
            let mut pair = (end(0.0), end(l));
            for _ in 0..super::MAX_TRIES {
                if hits_the_back(pair.0, pair.1) {
                    break;
                }
                pair = (end(0.0), end(l));
            }
            pair
        })?;
        let (s, g) = (scene.starts[scene.starts.len() - 1], scene.goals[scene.goals.len() - 1]);
        if !hits_the_back(s, g) {
            return Err(super::failed("cup drone on a line into the cup", scene.starts.len() - 1));
        }
    }
    let (outer_y, outer_z) = (0.5 * width + WALL, 0.5 * height + WALL);
    let block = |x0: Real, x1: Real, y0: Real, y1: Real, z0: Real, z1: Real| {
        (axis + Vec3::new(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1)), Vec3::new(x1 - x0, y1 - y0, z1 - z0))
    };
    let (w, h) = (0.5 * width, 0.5 * height);
    scene.boxes.push(block(back, back + WALL, -outer_y, outer_y, -outer_z, outer_z));
    scene.boxes.push(block(mouth, back, -outer_y, -w, -outer_z, outer_z));
    scene.boxes.push(block(mouth, back, w, outer_y, -outer_z, outer_z));
    scene.boxes.push(block(mouth, back, -w, w, -outer_z, -h));
    scene.boxes.push(block(mouth, back, -w, w, h, outer_z));
    for _ in 0..o.obstacles {
        scene.place_sphere("cup sphere", || {
            let x = if rng.index(2) == 0 { rng.range(0.1 * l, 0.3 * l) } else { rng.range(back + 1.5, 0.95 * l) };
            let center = Vec3::new(x, rng.range(-0.5 * l, 0.5 * l), rng.range(0.0, 0.6 * l));
            (center, rng.range(o.radius_min, o.radius_max))
        })?;
    }
    Ok(scene)
}
