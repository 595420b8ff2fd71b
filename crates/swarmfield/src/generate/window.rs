//! `window`: a wall with one window, off every line of sight. The world is fenced:
//! `[world]` bounds `x` in `[-2, L + 2]`, `y` in `[-L/2, L/2]`, `z` in `[0, 0.6 L]` (default
//! `L = 20`), on the ground `z = 0`. The wall is the slab `|x - L/2| <= T/2` (thickness `T` drawn
//! in `[0.6, 1.5]`), built of four boxes round a rectangular window of `w_y x w_z` (each drawn in
//! `[2.2, 3.2]`, so a drone of radius `r = 0.5` passes with `0.6` to `1.1` to spare on each side);
//! the boxes reach one unit past the fence, the floor and the ceiling, so the wall fills the world
//! from fence to fence and floor to ceiling. `K` drones (default 2) start on `x = 0` and end on
//! `x = L` at `y, z` uniform in the fenced cross-section (kept `r + 0.6` from the fence, floor and
//! ceiling); the window (its centre uniform with one unit of wall round it) is drawn again until
//! every line of sight crosses the wall at least `r + 1` outside the window, so every drone must
//! first fly sideways, up or down to find it. `--obstacles M` (default 0) adds `M` random spheres
//! (radii `--radius-min` to `--radius-max`, default 0.5 to 1.5) on either side of the wall.

use super::{GenOptions, Resolved, Scene, SceneRng};
use crate::error::Result;
use crate::math::{Real, Vec3};

/// Room kept between a drone's start or goal and the fence, floor and ceiling, beyond `r`.
const ROOM: Real = 0.6;

pub(super) fn generate(rng: &mut SceneRng, options: &GenOptions) -> Result<Scene> {
    let o = options.resolve(Resolved { drones: 2, obstacles: 0, size: 20.0, radius_min: 0.5, radius_max: 1.5 })?;
    let l = o.size;
    let (half_width, height) = (0.5 * l, 0.6 * l);
    let mut scene = Scene::new();
    scene.bounds = Some((Vec3::new(-2.0, -half_width, 0.0), Vec3::new(l + 2.0, half_width, height)));
    let keep = scene.safety_radius + ROOM;
    let across = |rng: &mut SceneRng| {
        Vec3::new(0.0, rng.range(-half_width + keep, half_width - keep), rng.range(keep, height - keep))
    };
    for _ in 0..o.drones {
        scene.place_drone("window drone", || (across(rng), across(rng) + Vec3::X * l))?;
    }
    let thickness = rng.range(0.6, 1.5);
    let size = (rng.range(2.2, 3.2), rng.range(2.2, 3.2));
    let margin = scene.safety_radius + 1.0;
    let mut window = None;
    for _ in 0..super::MAX_TRIES {
        let y = rng.range(-half_width + 1.0 + 0.5 * size.0, half_width - 1.0 - 0.5 * size.0);
        let z = rng.range(1.0 + 0.5 * size.1, height - 1.0 - 0.5 * size.1);
        // Where each line of sight crosses the wall's middle plane, against the window grown by
        // the margin: every one must miss it.
        let off_every_line = scene.starts.iter().zip(&scene.goals).all(|(s, g)| {
            let at = s.lerp(*g, (0.5 * l - s.x) / (g.x - s.x));
            (at.y - y).abs() > 0.5 * size.0 + margin || (at.z - z).abs() > 0.5 * size.1 + margin
        });
        if off_every_line {
            window = Some((y, z));
            break;
        }
    }
    let Some((y, z)) = window else { return Err(super::failed("window off every line of sight", 0)) };
    let x = 0.5 * l;
    let (lo_y, hi_y) = (-half_width - 1.0, half_width + 1.0);
    let (lo_z, hi_z) = (-1.0, height + 1.0);
    let (win_lo, win_hi) =
        (Vec3::new(x, y - 0.5 * size.0, z - 0.5 * size.1), Vec3::new(x, y + 0.5 * size.0, z + 0.5 * size.1));
    let slab = |y0: Real, y1: Real, z0: Real, z1: Real| {
        (Vec3::new(x, 0.5 * (y0 + y1), 0.5 * (z0 + z1)), Vec3::new(thickness, y1 - y0, z1 - z0))
    };
    scene.boxes.push(slab(lo_y, win_lo.y, lo_z, hi_z));
    scene.boxes.push(slab(win_hi.y, hi_y, lo_z, hi_z));
    scene.boxes.push(slab(win_lo.y, win_hi.y, lo_z, win_lo.z));
    scene.boxes.push(slab(win_lo.y, win_hi.y, win_hi.z, hi_z));
    for _ in 0..o.obstacles {
        scene.place_sphere("window sphere", || {
            let x = if rng.index(2) == 0 { rng.range(0.1 * l, 0.4 * l) } else { rng.range(0.6 * l, 0.9 * l) };
            let center = Vec3::new(x, rng.range(-half_width, half_width), rng.range(0.0, height));
            (center, rng.range(o.radius_min, o.radius_max))
        })?;
    }
    Ok(scene)
}
