//! `forest`: `K` drones (default 8) cross a cube of side `L` (default 30) filled with `M`
//! random spheres (default 30, radii in `[1, 2.5]`). Starts are uniform on the face `x = 0`,
//! goals uniform on the face `x = L` (each `y, z` in `[0, L)`, redrawn below `r + MARGIN` above
//! the ground `z = 0`, the cube's bottom face); sphere centres are uniform in `x` in
//! `[0.15 L, 0.85 L)` and `y, z` in `[0, L)`. Spheres may overlap one another and the ground.

use super::{GenOptions, Resolved, Scene, SceneRng};
use crate::error::Result;
use crate::math::Vec3;

pub(super) fn generate(rng: &mut SceneRng, options: &GenOptions) -> Result<Scene> {
    let o = options.resolve(Resolved { drones: 8, obstacles: 30, size: 30.0, radius_min: 1.0, radius_max: 2.5 })?;
    let l = o.size;
    let mut scene = Scene::new();
    for _ in 0..o.drones {
        scene.place_drone("forest drone", || {
            let start = Vec3::new(0.0, rng.range(0.0, l), rng.range(0.0, l));
            let goal = Vec3::new(l, rng.range(0.0, l), rng.range(0.0, l));
            (start, goal)
        })?;
    }
    let (lo, hi) = (Vec3::new(0.15 * l, 0.0, 0.0), Vec3::new(0.85 * l, l, l));
    for _ in 0..o.obstacles {
        scene.place_sphere("forest sphere", || (rng.in_box(lo, hi), rng.range(o.radius_min, o.radius_max)))?;
    }
    Ok(scene)
}
