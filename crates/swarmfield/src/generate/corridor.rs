//! `corridor`: a wall with one gap. The wall is the plane `x = L / 2` (default `L = 20`),
//! tiled over `|y|, |z| <= 0.4 L` by spheres of one radius `R` (drawn in `[1, 1.5]`) on a
//! square grid of pitch `1.2 R`, so neighbours overlap and the wall has no holes (the hole
//! between four neighbours has clearance `0.85 R - R < 0`). One round gap, centred at a random
//! point within `0.15 L` of the axis, is cut by leaving out every sphere whose surface comes
//! within `g` of the gap centre, `g = r + MARGIN + m` with the margin `m` uniform in `[0.3, 1)`:
//! a drone fits through with margin `m` at least. `K` drones (default 2) start near the axis on
//! `x = 0` and end near it on `x = L` (`y, z` uniform in `[-0.2 L, 0.2 L)`). `--obstacles M`
//! (default 0) adds `M` random spheres on either side of the wall. The wall stands on the
//! ground: the scene is built about `z = 0` as above, then lifted by
//! `h = max(ceil(0.4 L / 1.2 R) 1.2 R, 0.2 L + r + MARGIN)`, so its lowest row of spheres is
//! centred on the floor `z = 0` (no drone passes under it) and every start and goal is at least
//! `r + MARGIN` above the floor.

use super::{GenOptions, Resolved, Scene, SceneRng};
use crate::error::Result;
use crate::math::Vec3;

pub(super) fn generate(rng: &mut SceneRng, options: &GenOptions) -> Result<Scene> {
    let o = options.resolve(Resolved { drones: 2, obstacles: 0, size: 20.0, radius_min: 1.0, radius_max: 1.5 })?;
    let l = o.size;
    let mut scene = Scene::new();
    // Built about z = 0, then lifted onto the ground.
    let ground = scene.floor.take();
    let spread = 0.2 * l;
    for _ in 0..o.drones {
        scene.place_drone("corridor drone", || {
            let start = Vec3::new(0.0, rng.range(-spread, spread), rng.range(-spread, spread));
            let goal = Vec3::new(l, rng.range(-spread, spread), rng.range(-spread, spread));
            (start, goal)
        })?;
    }
    let radius = rng.range(o.radius_min, o.radius_max);
    let pitch = 1.2 * radius;
    let half = 0.4 * l;
    let gap_center = Vec3::new(l / 2.0, rng.range(-0.15 * l, 0.15 * l), rng.range(-0.15 * l, 0.15 * l));
    let gap = scene.safety_radius + super::MARGIN + rng.range(0.3, 1.0);
    let cells = (half / pitch).ceil() as i64;
    for iy in -cells..=cells {
        for iz in -cells..=cells {
            let center = Vec3::new(l / 2.0, iy as f64 * pitch, iz as f64 * pitch);
            if center.distance(gap_center) - radius >= gap {
                scene.place_sphere("wall sphere", || (center, radius))?;
            }
        }
    }
    for _ in 0..o.obstacles {
        scene.place_sphere("corridor sphere", || {
            let x = if rng.index(2) == 0 { rng.range(0.1 * l, 0.4 * l) } else { rng.range(0.6 * l, 0.9 * l) };
            let center = Vec3::new(x, rng.range(-half, half), rng.range(-half, half));
            (center, rng.range(o.radius_min, o.radius_max))
        })?;
    }
    let lift = (cells as f64 * pitch).max(spread + scene.safety_radius + super::MARGIN);
    scene.lift(lift);
    scene.floor = ground;
    Ok(scene)
}
