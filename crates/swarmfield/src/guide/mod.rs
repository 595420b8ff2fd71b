//! The global guide of the `guided` method: a coarse collision-free route through the static
//! world for every drone, and a sub-goal that moves along it for the paper's field.
//!
//! APF is local: where the way to the goal leads first away from it (one gap in a wall, a window,
//! a cup or U open toward the drones) the field's minimum is in front of the obstacle, and no
//! sideways escape finds the way reliably. The guide adds the global layer the paper does not
//! have; the field, the stall detector, the escape and the safety filter stay the local one.
//!
//! 1. **The world as a grid** ([`OccupancyGrid`], built once per scene and shared by all drones):
//!    cubic cells of edge `h` over the search box, each classified by the clearance of its centre
//!    against the static obstacles inflated by the safety radius `r` and the buffer `b` (the
//!    shortcut buffer `l0`), world surfaces included. A route through cells of class
//!    [`Occupancy::Clear`] or better is collision-free at every point, through
//!    [`Occupancy::Buffered`] ones it keeps the buffer; and a goal whose cell is in another
//!    face-connected component of the non-solid cells than the start's cannot be reached at all.
//! 2. **A route per drone** ([`Guide::plan`]): A* over the 26 neighbours of a cell, with moves
//!    into tighter cells penalised, then string pulling through the cells in sight
//!    ([`search`]). Its ends are the drone's position and its goal.
//! 3. **The sub-goal** ([`Follower`]): the field's goal is the point of the route a lookahead `L`
//!    ahead of the drone's place on it, `g_sub = route(s + L)`, pulled back toward `s` until the
//!    segment from the drone to it keeps clear of every static obstacle. The goal weight of the
//!    modified field is then `min(|P - g_sub|, R)^p <= L^p`: near a gap's rim the repulsion is
//!    that of an obstacle near the goal, which the weighted field lets a drone approach (GNRON),
//!    instead of the `R^p` of a goal far behind the wall.
//! 4. **Replanning**: when the stall detector fires, when the drone is farther than `L` from its
//!    route, or when a moving obstacle comes within `r + b` of the route ahead, the route is
//!    planned again from where the drone is, with the cells the moving obstacles cover now
//!    penalised like narrow ones (at most once per stall window).
//!
//! The success, the metrics and the reports measure the real goal; the sub-goal only steers the
//! field. Units are world units throughout.

mod follow;
mod grid;
mod route;
pub mod search;
mod sight;
#[cfg(test)]
mod tests;

pub use follow::{FollowContext, Follower};
pub use grid::{Crossing, GridConfig, Occupancy, OccupancyGrid, Traversal};
pub use route::Route;

use crate::geometry::Shape;
use crate::math::{Real, Vec3};
use crate::params::PlannerParams;

/// What the guide found for one drone.
#[derive(Clone, Debug, PartialEq)]
pub enum Plan {
    /// A route from the drone to its goal.
    Route(Route),
    /// No collision-free path joins the drone and its goal (its goal is enclosed, or in another
    /// free region): a proof, not a search that gave up.
    Unreachable,
    /// No route and no proof: the drone or its goal is in contact with an obstacle.
    Unplanned,
}

/// The grid of one scene and the rules to plan on it.
#[derive(Clone, Debug)]
pub struct Guide {
    grid: OccupancyGrid,
    config: GridConfig,
    solids: sight::Solids,
}

impl Guide {
    /// The guide of a scene: the grid over `points` (the drones' positions and goals) among the
    /// static `obstacles` (world surfaces as [`Shape::Plane`]s), for the safety radius, shortcut
    /// buffer and guide parameters of `params`.
    ///
    /// ```
    /// use swarmfield::geometry::{Cuboid, Shape};
    /// use swarmfield::guide::{Guide, Plan};
    /// use swarmfield::math::Vec3;
    /// use swarmfield::PlannerParams;
    /// // A wall across the way: the route goes round it.
    /// let wall = Shape::Box(Cuboid { center: Vec3::new(5.0, 0.0, 0.0), size: Vec3::new(1.0, 8.0, 8.0) });
    /// let (start, goal) = (Vec3::ZERO, Vec3::new(10.0, 0.0, 0.0));
    /// let guide = Guide::new(&[wall], &[start, goal], &PlannerParams::default());
    /// let Plan::Route(route) = guide.plan(start, goal, &[]) else { panic!() };
    /// assert!(route.length() > 14.0 && route.length() < 16.0);
    /// ```
    #[must_use]
    pub fn new(obstacles: &[Shape], points: &[Vec3], params: &PlannerParams) -> Self {
        let config = GridConfig {
            safety_radius: params.safety_radius,
            buffer: params.shortcut_buffer,
            cell: params.guide.cell,
            max_cells: params.guide.max_cells,
        };
        Self {
            grid: OccupancyGrid::new(obstacles, points, config),
            config,
            solids: sight::Solids::new(obstacles, params.safety_radius, params.shortcut_buffer),
        }
    }

    /// The grid.
    #[must_use]
    pub fn grid(&self) -> &OccupancyGrid {
        &self.grid
    }

    /// Plans a route from `from` to `to`; the cells within reach of the `moving` obstacles'
    /// shapes (where they are now) are penalised like narrow cells.
    #[must_use]
    pub fn plan(&self, from: Vec3, to: Vec3, moving: &[Shape]) -> Plan {
        let g = &self.grid;
        let (start, goal) = (g.cell_of(from), g.cell_of(to));
        match (g.component(start), g.component(goal)) {
            (Some(a), Some(b)) if a != b => return Plan::Unreachable,
            (Some(_), Some(_)) => {}
            _ => return Plan::Unplanned,
        }
        let covered = self.covered(moving);
        let Some(cells) = search::cell_path(g, start, goal, &covered) else { return Plan::Unplanned };
        let mut cells = cells;
        if cells.len() == 1 {
            cells.push(goal);
        }
        let sight = sight::Sight { grid: g, solids: &self.solids, covered: &covered };
        let (points, _) = search::smooth(&sight, from, to, &cells);
        Plan::Route(Route::new(points))
    }

    /// The cells whose centres are within `r + b + e` of a moving obstacle's surface.
    fn covered(&self, moving: &[Shape]) -> search::Covered {
        let g = &self.grid;
        let reach = self.config.safety_radius + self.config.buffer + g.half_diagonal();
        let mut covered = search::Covered::new();
        for shape in moving.iter().filter(|s| !s.is_unbounded()) {
            let b = shape.aabb().inflated(reach);
            let (lo, hi) = (g.coord_of(b.min), g.coord_of(b.max));
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        let i = g.index([x, y, z]);
                        if shape.distance(g.center(i)).distance < reach {
                            covered.insert(i);
                        }
                    }
                }
            }
        }
        covered
    }

    /// The buffer `b` the routes keep where there is room (world units).
    #[must_use]
    pub fn buffer(&self) -> Real {
        self.config.buffer
    }

    /// The safety radius `r` the grid was built for (world units): every static obstacle is
    /// grown by it.
    #[must_use]
    pub fn safety_radius(&self) -> Real {
        self.config.safety_radius
    }
}
