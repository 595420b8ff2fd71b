//! `swap`: `K` drones (default 6) on a circle of diameter `L` (default 16) in a horizontal
//! plane, evenly spaced with a random phase, fly to the antipodal points, so every path
//! crosses the centre at the same time; the circle is at height 5 above the ground. One scene
//! in three uses a sphere of diameter `L` instead (Fibonacci points under a random rotation),
//! lifted so that its lowest point is at height 5 too. `--obstacles M` (default 0) adds `M`
//! random spheres (radii in `[0.5, 1.5]`) inside the ball of diameter `L / 2` about the centre.

use super::{GenOptions, Resolved, Scene, SceneRng};
use crate::error::Result;
use crate::math::Vec3;

pub(super) fn generate(rng: &mut SceneRng, options: &GenOptions) -> Result<Scene> {
    let o = options.resolve(Resolved { drones: 6, obstacles: 0, size: 16.0, radius_min: 0.5, radius_max: 1.5 })?;
    let radius = o.size / 2.0;
    let mut scene = Scene::new();
    let on_sphere = rng.index(3) == 0;
    let lowest = 5.0;
    let center = Vec3::new(0.0, 0.0, if on_sphere { lowest + radius } else { lowest });
    let phase = std::f64::consts::TAU * rng.uniform();
    let (axis, angle) = (rng.unit(), std::f64::consts::TAU * rng.uniform());
    let rotation = glam::DQuat::from_axis_angle(axis, angle);
    let n = o.drones as f64;
    for i in 0..o.drones {
        let k = i as f64;
        let dir = if on_sphere {
            // Fibonacci lattice: z evenly spaced, longitude by the golden angle.
            let z = 1.0 - (2.0 * k + 1.0) / n;
            let phi = k * std::f64::consts::PI * (3.0 - 5f64.sqrt()) + phase;
            let s = (1.0 - z * z).max(0.0).sqrt();
            rotation * Vec3::new(s * phi.cos(), s * phi.sin(), z)
        } else {
            let phi = phase + std::f64::consts::TAU * k / n;
            Vec3::new(phi.cos(), phi.sin(), 0.0)
        };
        let start = center + dir * radius;
        scene.place_drone("swap drone (too many for the circle: raise --size)", || (start, center - dir * radius))?;
    }
    for _ in 0..o.obstacles {
        scene.place_sphere("swap sphere", || {
            (center + rng.unit() * rng.range(0.0, radius / 2.0), rng.range(o.radius_min, o.radius_max))
        })?;
    }
    Ok(scene)
}
