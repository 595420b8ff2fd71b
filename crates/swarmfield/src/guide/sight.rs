//! Whether a segment keeps a required clearance: the grid decides most cells, the exact
//! geometry the rest.
//!
//! The segment's cells come from a voxel traversal ([`OccupancyGrid::traverse`]). In a cell of
//! centre `c` the chord's points are within `m = max(|x_in - c|, |x_out - c|)` of `c` (the
//! distance to `c` is convex along the chord), so their clearance is at least `k(c) - m`: where
//! that reaches the requirement the cell is decided at once. Where it does not (near an
//! obstacle), the chord is measured exactly ([`Shape::segment_distance`]) against every static
//! obstacle within reach of the cell, found through a bounding-volume hierarchy. So a segment is
//! in sight exactly when every point of it keeps the clearance, at any grid resolution.
//!
//! Requirements, as the class a path's cells share: [`Occupancy::Buffered`] (clearance `>= b`),
//! [`Occupancy::Clear`] (`>= 0`), [`Occupancy::Narrow`] (cells that are not solid: no promise).
//! A cell that a moving obstacle covers in a replan meets only the last.

use super::grid::{Occupancy, OccupancyGrid};
use super::search::Covered;
use crate::geometry::Shape;
use crate::math::{Real, Vec3};
use crate::spatial::ObstacleIndex;

/// The static obstacles as the exact test needs them.
#[derive(Clone, Debug)]
pub(crate) struct Solids {
    pub(crate) shapes: Vec<Shape>,
    pub(crate) index: ObstacleIndex,
    pub(crate) safety_radius: Real,
    pub(crate) buffer: Real,
}

impl Solids {
    pub(crate) fn new(shapes: &[Shape], safety_radius: Real, buffer: Real) -> Self {
        let index = ObstacleIndex::new(shapes.iter().enumerate().map(|(j, s)| (j, s.aabb())));
        Self { shapes: shapes.to_vec(), index, safety_radius, buffer }
    }

    /// The clearance `need` stands for (world units; `None`: no promise).
    fn required(&self, need: Occupancy) -> Option<Real> {
        match need {
            Occupancy::Buffered => Some(self.buffer),
            Occupancy::Clear => Some(0.0),
            Occupancy::Narrow | Occupancy::Solid => None,
        }
    }
}

/// A sight test on one grid, with the cells a replan goes round.
pub(crate) struct Sight<'a> {
    pub(crate) grid: &'a OccupancyGrid,
    pub(crate) solids: &'a Solids,
    pub(crate) covered: &'a Covered,
}

impl Sight<'_> {
    /// The class a path through cell `index` can promise: its own, or narrow where a moving
    /// obstacle covers it.
    pub(crate) fn class(&self, index: usize) -> Occupancy {
        let own = self.grid.occupancy(index);
        if self.is_covered(index) { own.min(Occupancy::Narrow) } else { own }
    }

    /// Whether a moving obstacle covers cell `index` (never outside a replan).
    fn is_covered(&self, index: usize) -> bool {
        !self.covered.is_empty() && self.covered.contains(&index)
    }

    /// Whether every point of the segment `a`-`b` meets `need`, leaving out the cell of `a` when
    /// `skip_a` and that of `b` when `skip_b` (a drone's or a goal's own cell, given as it is).
    pub(crate) fn clear(&self, a: Vec3, b: Vec3, need: Occupancy, skip_a: bool, skip_b: bool) -> bool {
        let (first, last) = (self.grid.cell_of(a), self.grid.cell_of(b));
        let required = self.solids.required(need);
        self.grid.traverse(a, b).all(|x| {
            if (skip_a && x.cell == first) || (skip_b && x.cell == last) {
                return true;
            }
            let Some(required) = required else { return self.class(x.cell) != Occupancy::Solid };
            if self.is_covered(x.cell) {
                return false;
            }
            let c = x.center;
            let reach = x.enter.distance(c).max(x.leave.distance(c));
            let k = self.grid.clearance(x.cell);
            k - reach >= required || self.exact(x.enter, x.leave, c, reach, required)
        })
    }

    /// Whether the chord `p`-`q` (within `reach` of `c`) keeps `required` from every static
    /// obstacle that could come that close.
    fn exact(&self, p: Vec3, q: Vec3, c: Vec3, reach: Real, required: Real) -> bool {
        let s = self.solids;
        let need = s.safety_radius + required;
        let mut ok = true;
        s.index.for_each_within(c, reach + need, |j| {
            ok = ok && s.shapes[j].segment_distance(p, q) >= need;
        });
        ok
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Sphere;
    use crate::guide::GridConfig;

    #[test]
    fn a_segment_in_sight_keeps_its_clearance_everywhere_and_every_such_segment_is_seen() {
        let balls: Vec<Shape> = (0..6)
            .map(|k| {
                let c = Vec3::new(f64::from(k) * 1.7 - 4.0, (f64::from(k) * 1.3).sin() * 2.0, 0.3 * f64::from(k));
                Shape::Sphere(Sphere { center: c, radius: 0.6 })
            })
            .collect();
        let config = GridConfig { safety_radius: 0.5, buffer: 0.2, cell: 0.25, max_cells: 200_000 };
        let grid = OccupancyGrid::new(&balls, &[Vec3::splat(-6.0), Vec3::splat(6.0)], config);
        let solids = Solids::new(&balls, 0.5, 0.2);
        let covered = Covered::new();
        let sight = Sight { grid: &grid, solids: &solids, covered: &covered };
        let clearance = |p: Vec3| balls.iter().map(|b| b.distance(p).distance).fold(f64::INFINITY, f64::min) - 0.5;
        let mut rng = crate::rng::DroneRng::new(5, 1);
        let mut point = || Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 12.0 - 6.0;
        let (mut seen, mut hidden) = (0, 0);
        for _ in 0..300 {
            let (a, b) = (point(), point());
            let least = (0..=4000).map(|s| clearance(a.lerp(b, f64::from(s) / 4000.0))).fold(f64::INFINITY, f64::min);
            for (need, bound) in [(Occupancy::Clear, 0.0), (Occupancy::Buffered, 0.2)] {
                let sight = sight.clear(a, b, need, false, false);
                // Exact up to the sampling of `least` (a segment's true minimum is at most it).
                if least > bound + 1e-3 {
                    assert!(sight, "{a} -> {b} at {need:?}: least clearance {least} but not in sight");
                } else if least < bound - 1e-9 {
                    assert!(!sight, "{a} -> {b} at {need:?}: least clearance {least} but in sight");
                }
                seen += usize::from(sight);
                hidden += usize::from(!sight);
            }
        }
        assert!(seen > 50 && hidden > 50, "{seen} seen, {hidden} hidden");
    }
}
