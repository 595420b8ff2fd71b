//! `forest`: `K` drones (default 8) cross a cube of side `L` (default 30) filled with `M`
//! random spheres (default 30, radii in `[1, 2.5]`). Starts are uniform on the face `x = 0`,
//! goals uniform on the face `x = L` (each `y` in `[0, L)`, `z` in `[h, L + h)`); sphere centres
//! are uniform in `x` in `[0.15 L, 0.85 L)`, `y` in `[0, L)` and `z` in `[h, L + h)`. Spheres may
//! overlap one another and the ground. The cube floats `h = rho0 + r = 3.5` above the ground
//! `z = 0` (the default influence distance plus the safety radius): a forest is a volume of
//! obstacles, not a scene on the ground, so no start or goal is within the field's reach of the
//! floor, while a drone that dives still meets it. (Lifted thus, the scenes are those of the
//! family before it had a floor, raised by `h`.)

use super::{GenOptions, Resolved, Scene, SceneRng};
use crate::error::Result;
use crate::math::Vec3;

/// Height of the cube's bottom face above the ground: the default influence distance plus the
/// default safety radius.
const LIFT: crate::math::Real = 3.5;

pub(super) fn generate(rng: &mut SceneRng, options: &GenOptions) -> Result<Scene> {
    let o = options.resolve(Resolved { drones: 8, obstacles: 30, size: 30.0, radius_min: 1.0, radius_max: 2.5 })?;
    let l = o.size;
    let mut scene = Scene::new();
    for _ in 0..o.drones {
        scene.place_drone("forest drone", || {
            let start = Vec3::new(0.0, rng.range(0.0, l), rng.range(0.0, l) + LIFT);
            let goal = Vec3::new(l, rng.range(0.0, l), rng.range(0.0, l) + LIFT);
            (start, goal)
        })?;
    }
    let (lo, hi) = (Vec3::new(0.15 * l, 0.0, LIFT), Vec3::new(0.85 * l, l, l + LIFT));
    for _ in 0..o.obstacles {
        scene.place_sphere("forest sphere", || (rng.in_box(lo, hi), rng.range(o.radius_min, o.radius_max)))?;
    }
    Ok(scene)
}
