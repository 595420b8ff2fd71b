//! The guide's occupancy grid: the static world as cubic cells of edge `h`, each classified by
//! the clearance of its centre.
//!
//! For a cell of centre `c`, let `k(c) = min_j d_j(c) - r` be the clearance a drone of safety
//! radius `r` would have there (`d_j` the signed surface distance of static obstacle `j`, world
//! surfaces included) and `e = h sqrt(3) / 2` the half diagonal of a cell. Every point `x` of the
//! cell is within `e` of `c` and `k` is 1-Lipschitz, so `k(x) >= k(c) - e`. The classes:
//!
//! | class | rule | meaning for every point of the cell |
//! |---|---|---|
//! | [`Occupancy::Solid`] | `k(c) < -e` | no point is clear (`k < 0` everywhere) |
//! | [`Occupancy::Narrow`] | `-e <= k(c) < e` | some point may be clear |
//! | [`Occupancy::Clear`] | `e <= k(c) < b + e` | every point is clear (`k >= 0`) |
//! | [`Occupancy::Buffered`] | `k(c) >= b + e` | every point keeps the buffer `b` (`k >= b`) |
//!
//! Two consequences carry the guide:
//!
//! - **Routes through good cells are collision-free.** A segment whose every cell is at least
//!   `Clear` (found by [`OccupancyGrid::line_of_sight`], a voxel traversal that visits every cell
//!   the segment passes through) has clearance `>= 0` at every point; through `Buffered` cells,
//!   `>= b`.
//! - **Disconnection is a proof.** A continuous collision-free path passes only through cells
//!   that contain a clear point, which are not `Solid`; and where it crosses from one cell to
//!   another through an edge or a corner, that edge or corner point is clear and within `e` of
//!   the centre of every cell around it, so none of those is `Solid` either: the path's cells are
//!   linked through faces. So when the start's and the goal's cells lie in different
//!   face-connected components of the cells that are not `Solid` ([`OccupancyGrid::component`]),
//!   no collision-free path joins them, at any resolution.
//!
//! The search box covers the starts, the goals and every bounded static obstacle, plus a margin of
//! `r + b + 2h` on every side that no world surface closes (a scene without `[world]` is
//! unbounded: this margin leaves a free layer of cells around everything, so a path that would
//! leave the box can follow that layer instead, and the proof above holds for the whole space).
//! A side is clipped at an axis-aligned world surface (floor, ceiling, geofence wall): beyond it
//! everything is solid. The cell edge `h` is the finest at least `cell` whose box holds at most
//! `max_cells` cells: about `(V / max_cells)^(1/3)` for a box of volume `V` when the box is
//! wide on every axis, and found by bisection otherwise (a box long on one axis and a few cells
//! across, where the margin keeps the thin axes from shrinking).

use crate::geometry::{Aabb, Shape};
use crate::math::{Real, Vec3};

/// The class of a cell, ordered from worst to best (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u8)]
pub enum Occupancy {
    /// No point of the cell is clear.
    Solid = 0,
    /// Some point of the cell may be clear.
    Narrow = 1,
    /// Every point of the cell is clear.
    Clear = 2,
    /// Every point of the cell keeps the buffer.
    Buffered = 3,
}

/// What a grid is built for: the drone's safety radius and the buffer, and the resolution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridConfig {
    /// Safety radius `r` (world units).
    pub safety_radius: Real,
    /// Buffer `b` kept beyond it where there is room (world units).
    pub buffer: Real,
    /// The finest cell edge (world units).
    pub cell: Real,
    /// Most cells.
    pub max_cells: usize,
}

/// Marks a cell of no component (a solid one).
const NO_COMPONENT: u32 = u32::MAX;

/// The classified cells of the search box, and their face-connected components.
#[derive(Clone)]
pub struct OccupancyGrid {
    /// The box's lower corner.
    min: Vec3,
    /// Cell edge `h`.
    cell: Real,
    /// Cells along x, y, z.
    dims: [usize; 3],
    /// The buffer `b`.
    buffer: Real,
    /// The clearance `k(c)` of each cell's centre (surface distance minus `r`), exact within the
    /// reach `r + b + e` of an obstacle and [`FAR`] beyond it.
    clearance: Vec<f32>,
    /// Component of each cell that is not solid ([`NO_COMPONENT`] for solid ones).
    components: Vec<u32>,
}

/// The clearance stored for a cell beyond every obstacle's reach.
const FAR: f32 = f32::MAX;

/// A cell is solid only below `-e` by this factor: the rounding of a centre and of its clearance
/// (stored as `f32`, relative error 6e-8) must never make a cell that holds a clear point solid.
const SOLID_TOLERANCE: Real = 1.0 + 1e-6;

impl std::fmt::Debug for OccupancyGrid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OccupancyGrid")
            .field("min", &self.min)
            .field("cell", &self.cell)
            .field("dims", &self.dims)
            .finish_non_exhaustive()
    }
}

/// A cell's integer coordinates.
pub(crate) type Coord = [usize; 3];

impl OccupancyGrid {
    /// Classifies the search box around `points` (starts and goals) and `obstacles` (static; world
    /// surfaces as [`Shape::Plane`]s).
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::guide::{GridConfig, Occupancy, OccupancyGrid};
    /// use swarmfield::math::Vec3;
    /// let ball = Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 });
    /// let config = GridConfig { safety_radius: 0.5, buffer: 0.2, cell: 0.25, max_cells: 100_000 };
    /// let grid = OccupancyGrid::new(&[ball], &[Vec3::new(-4.0, 0.0, 0.0), Vec3::new(4.0, 0.0, 0.0)], config);
    /// assert_eq!(grid.occupancy(grid.cell_of(Vec3::ZERO)), Occupancy::Solid);
    /// assert_eq!(grid.occupancy(grid.cell_of(Vec3::new(-4.0, 0.0, 0.0))), Occupancy::Buffered);
    /// ```
    #[must_use]
    pub fn new(obstacles: &[Shape], points: &[Vec3], config: GridConfig) -> Self {
        let (min, max, cell) = search_box(obstacles, points, config);
        let dims = [0, 1, 2].map(|k| (((max[k] - min[k]) / cell).ceil() as usize).max(1));
        let mut grid = Self {
            min,
            cell,
            dims,
            buffer: config.buffer,
            clearance: vec![FAR; dims[0] * dims[1] * dims[2]],
            components: Vec::new(),
        };
        for shape in obstacles {
            grid.rasterise(shape, config);
        }
        grid.components = grid.label_components();
        grid
    }

    /// The cell edge `h` (world units).
    #[must_use]
    pub fn cell_size(&self) -> Real {
        self.cell
    }

    /// Cells along x, y and z.
    #[must_use]
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Number of cells.
    #[must_use]
    pub fn len(&self) -> usize {
        self.clearance.len()
    }

    /// Whether the grid has no cell (never: every axis has at least one).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.clearance.is_empty()
    }

    /// Half the diagonal of a cell, `e = h sqrt(3) / 2`.
    #[must_use]
    pub fn half_diagonal(&self) -> Real {
        0.5 * 3.0_f64.sqrt() * self.cell
    }

    /// The search box.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        let extent = Vec3::new(self.dims[0] as Real, self.dims[1] as Real, self.dims[2] as Real) * self.cell;
        Aabb { min: self.min, max: self.min + extent }
    }

    /// The index of the cell holding `p` (a point outside the box: the nearest cell).
    #[must_use]
    pub fn cell_of(&self, p: Vec3) -> usize {
        self.index(self.coord_of(p))
    }

    pub(crate) fn coord_of(&self, p: Vec3) -> Coord {
        let u = (p - self.min) / self.cell;
        let clamp = |v: Real, n: usize| if v.is_finite() && v > 0.0 { (v as usize).min(n - 1) } else { 0 };
        [clamp(u.x, self.dims[0]), clamp(u.y, self.dims[1]), clamp(u.z, self.dims[2])]
    }

    pub(crate) fn index(&self, c: Coord) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    pub(crate) fn coord(&self, index: usize) -> Coord {
        let (x, rest) = (index % self.dims[0], index / self.dims[0]);
        [x, rest % self.dims[1], rest / self.dims[1]]
    }

    /// The centre of cell `index`.
    #[must_use]
    pub fn center(&self, index: usize) -> Vec3 {
        self.center_of(self.coord(index))
    }

    fn center_of(&self, c: Coord) -> Vec3 {
        self.min + (Vec3::new(c[0] as Real, c[1] as Real, c[2] as Real) + 0.5) * self.cell
    }

    /// The class of cell `index`.
    #[must_use]
    pub fn occupancy(&self, index: usize) -> Occupancy {
        let k = Real::from(self.clearance[index]);
        let e = self.half_diagonal();
        if k < -e * SOLID_TOLERANCE {
            Occupancy::Solid
        } else if k < e {
            Occupancy::Narrow
        } else if k < self.buffer + e {
            Occupancy::Clear
        } else {
            Occupancy::Buffered
        }
    }

    /// The clearance of the centre of cell `index` (world units; `f32::MAX` beyond the reach
    /// `r + b + e` of every obstacle).
    #[must_use]
    pub fn clearance(&self, index: usize) -> Real {
        Real::from(self.clearance[index])
    }

    /// The face-connected component of cell `index` among the cells that are not solid (`None`
    /// for a solid cell): two cells of different components have no collision-free path between
    /// them (see the module docs).
    #[must_use]
    pub fn component(&self, index: usize) -> Option<u32> {
        Some(self.components[index]).filter(|&c| c != NO_COMPONENT)
    }

    /// Lowers every cell within reach of `shape` to its clearance for that shape.
    fn rasterise(&mut self, shape: &Shape, config: GridConfig) {
        let reach = config.safety_radius + config.buffer + self.half_diagonal();
        let bounds = self.bounds();
        let reach_box = if shape.is_unbounded() { slab(shape, &bounds, reach) } else { shape.aabb().inflated(reach) };
        let Some((lo, hi)) = self.cell_range(&reach_box) else { return };
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    let index = self.index([x, y, z]);
                    let k = shape.distance(self.center_of([x, y, z])).distance - config.safety_radius;
                    // Rounded toward the obstacle only where that cannot make a cell solid: the
                    // class boundaries carry their own tolerance.
                    let stored = if k >= Real::from(f32::MAX) { FAR } else { k as f32 };
                    if stored < self.clearance[index] {
                        self.clearance[index] = stored;
                    }
                }
            }
        }
    }

    /// The cells whose centres may lie in `b` (`None` when none do).
    fn cell_range(&self, b: &Aabb) -> Option<(Coord, Coord)> {
        let mut lo = [0; 3];
        let mut hi = [0; 3];
        for k in 0..3 {
            let from = ((b.min[k] - self.min[k]) / self.cell - 0.5).floor();
            let to = ((b.max[k] - self.min[k]) / self.cell - 0.5).ceil();
            let last = (self.dims[k] - 1) as Real;
            if from.is_nan() || to.is_nan() || to < 0.0 || from > last {
                return None;
            }
            lo[k] = from.max(0.0) as usize;
            hi[k] = to.min(last) as usize;
        }
        Some((lo, hi))
    }

    /// Labels the face-connected components of the cells that are not solid (flood fill).
    fn label_components(&self) -> Vec<u32> {
        let solid: Vec<bool> = (0..self.len()).map(|i| self.occupancy(i) == Occupancy::Solid).collect();
        let mut labels = vec![NO_COMPONENT; self.len()];
        let mut next = 0_u32;
        let mut stack = Vec::new();
        let [nx, ny, nz] = self.dims;
        for seed in 0..self.len() {
            if labels[seed] != NO_COMPONENT || solid[seed] {
                continue;
            }
            labels[seed] = next;
            stack.push(seed);
            while let Some(i) = stack.pop() {
                let [x, y, z] = self.coord(i);
                let mut visit = |j: usize| {
                    if labels[j] == NO_COMPONENT && !solid[j] {
                        labels[j] = next;
                        stack.push(j);
                    }
                };
                if x > 0 {
                    visit(i - 1);
                }
                if x + 1 < nx {
                    visit(i + 1);
                }
                if y > 0 {
                    visit(i - nx);
                }
                if y + 1 < ny {
                    visit(i + nx);
                }
                if z > 0 {
                    visit(i - nx * ny);
                }
                if z + 1 < nz {
                    visit(i + nx * ny);
                }
            }
            next += 1;
        }
        labels
    }

    /// The cells the segment `a`-`b` passes through, in order from `a`'s to `b`'s, each with the
    /// points where the segment enters and leaves it (a voxel traversal, Amanatides and Woo).
    /// Ends outside the box count from the nearest cell.
    ///
    /// ```
    /// use swarmfield::guide::{GridConfig, OccupancyGrid};
    /// use swarmfield::math::Vec3;
    /// let config = GridConfig { safety_radius: 0.5, buffer: 0.2, cell: 1.0, max_cells: 100_000 };
    /// let grid = OccupancyGrid::new(&[], &[Vec3::ZERO, Vec3::splat(10.0)], config);
    /// let (a, b) = (Vec3::new(0.5, 0.5, 0.5), Vec3::new(3.5, 0.5, 0.5));
    /// assert_eq!(grid.traverse(a, b).count(), 4);
    /// ```
    pub fn traverse(&self, a: Vec3, b: Vec3) -> Traversal<'_> {
        let (at, end) = (self.coord_of(a), self.coord_of(b));
        let d = b - a;
        let mut step = [0_i64; 3];
        let mut t_max = [Real::INFINITY; 3];
        let mut t_delta = [Real::INFINITY; 3];
        for k in 0..3 {
            if d[k] > 0.0 {
                step[k] = 1;
                t_max[k] = (self.min[k] + (at[k] + 1) as Real * self.cell - a[k]) / d[k];
                t_delta[k] = self.cell / d[k];
            } else if d[k] < 0.0 {
                step[k] = -1;
                t_max[k] = (self.min[k] + at[k] as Real * self.cell - a[k]) / d[k];
                t_delta[k] = -self.cell / d[k];
            }
        }
        // Every cell between the two ends is visited once; the bound only guards rounding.
        let left = (0..3).map(|k| at[k].abs_diff(end[k])).sum::<usize>() + 1;
        Traversal { grid: self, a, d, at: Some(at), end, step, t_max, t_delta, t_in: 0.0, left }
    }
}

/// The cells a segment passes through ([`OccupancyGrid::traverse`]).
#[derive(Clone, Debug)]
pub struct Traversal<'a> {
    grid: &'a OccupancyGrid,
    a: Vec3,
    d: Vec3,
    /// The cell to yield next (`None`: done).
    at: Option<Coord>,
    end: Coord,
    step: [i64; 3],
    t_max: [Real; 3],
    t_delta: [Real; 3],
    t_in: Real,
    /// Cells still allowed (a guard against rounding).
    left: usize,
}

/// One cell of a traversal: its index and centre, and the segment's entry and exit points in it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// The cell.
    pub cell: usize,
    /// Its centre.
    pub center: Vec3,
    /// Where the segment enters it.
    pub enter: Vec3,
    /// Where it leaves it.
    pub leave: Vec3,
}

impl Iterator for Traversal<'_> {
    type Item = Crossing;

    fn next(&mut self) -> Option<Crossing> {
        let at = self.at?;
        let g = self.grid;
        let cell = g.index(at);
        let k = if self.t_max[0] <= self.t_max[1] && self.t_max[0] <= self.t_max[2] {
            0
        } else if self.t_max[1] <= self.t_max[2] {
            1
        } else {
            2
        };
        let last = at == self.end || self.left <= 1;
        let t_out = if last { 1.0 } else { self.t_max[k].clamp(self.t_in, 1.0) };
        let crossing = Crossing {
            cell,
            center: g.center_of(at),
            enter: self.a + self.d * self.t_in,
            leave: self.a + self.d * t_out,
        };
        self.left = self.left.saturating_sub(1);
        self.at = None;
        if !last {
            let next = at[k] as i64 + self.step[k];
            if (0..g.dims[k] as i64).contains(&next) {
                let mut to = at;
                to[k] = next as usize;
                self.at = Some(to);
                self.t_in = t_out;
                self.t_max[k] += self.t_delta[k];
            }
        }
        Some(crossing)
    }
}

/// The cells within `reach` of a plane: a slab across its normal's axis for an axis-aligned
/// plane, the whole box otherwise.
fn slab(shape: &Shape, bounds: &Aabb, reach: Real) -> Aabb {
    let Shape::Plane(plane) = shape else { return *bounds };
    let n = plane.normal;
    let Some(k) = (0..3).find(|&k| n[k].abs() == 1.0) else { return *bounds };
    let at = plane.offset * n[k];
    let mut b = *bounds;
    if n[k] > 0.0 {
        // Free beyond `at` upwards: the solid lies below it.
        b.max[k] = b.max[k].min(at + reach);
    } else {
        b.min[k] = b.min[k].max(at - reach);
    }
    b
}

/// The search box `(min, max)` and its cell edge (see the module docs).
fn search_box(obstacles: &[Shape], points: &[Vec3], config: GridConfig) -> (Vec3, Vec3, Real) {
    let mut lo = Vec3::splat(Real::INFINITY);
    let mut hi = Vec3::splat(Real::NEG_INFINITY);
    for p in points.iter().filter(|p| p.is_finite()) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    for shape in obstacles.iter().filter(|s| !s.is_unbounded()) {
        let b = shape.aabb();
        if b.min.is_finite() && b.max.is_finite() {
            lo = lo.min(b.min);
            hi = hi.max(b.max);
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = (Vec3::ZERO, Vec3::ZERO);
    }
    let (r, b) = (config.safety_radius, config.buffer);
    // The floor, ceiling and walls that close a side: beyond them everything is solid.
    let mut closed_lo = [None::<Real>; 3];
    let mut closed_hi = [None::<Real>; 3];
    for shape in obstacles {
        let Shape::Plane(plane) = shape else { continue };
        let n = plane.normal;
        if let Some(k) = (0..3).find(|&k| n[k].abs() == 1.0) {
            let at = plane.offset * n[k];
            if n[k] > 0.0 {
                closed_lo[k] = Some(closed_lo[k].map_or(at, |v: Real| v.max(at)));
            } else {
                closed_hi[k] = Some(closed_hi[k].map_or(at, |v: Real| v.min(at)));
            }
        }
    }
    let side = |h: Real| {
        let margin = r + b + 2.0 * h;
        let mut min = lo - margin;
        let mut max = hi + margin;
        for k in 0..3 {
            if let Some(at) = closed_lo[k].filter(|&at| at > min[k]) {
                min[k] = at;
            }
            if let Some(at) = closed_hi[k].filter(|&at| at < max[k]) {
                max[k] = at;
            }
            // Never a flat box: at least one cell across.
            if max[k] - min[k] < h {
                max[k] = min[k] + h;
            }
        }
        (min, max)
    };
    let count = |h: Real| {
        let (min, max) = side(h);
        let cells = ((max - min) / h).ceil().max(Vec3::ONE);
        cells.x * cells.y * cells.z
    };
    let budget = config.max_cells.max(1) as Real;
    let mut h = config.cell.max(Real::MIN_POSITIVE);
    // The margin grows with the cell: a few rounds settle the edge within the budget when the
    // box is not much longer along one axis than across.
    for _ in 0..4 {
        let n = count(h);
        if n <= budget {
            break;
        }
        h *= (n / budget).cbrt() * (1.0 + 1e-6);
    }
    if h.is_finite() && count(h) > budget {
        h = finest_within_budget(h, budget, count);
    }
    let (min, max) = side(h);
    // Only a budget below the fewest cells any edge gives (five a side on an open axis) is left
    // exceeded; the edge is kept finite.
    (min, max, if h.is_finite() { h } else { 1.0 })
}

/// The finest cell edge at least `h` whose box has at most `budget` cells, to a relative 1e-6, for
/// a `count` that does not grow with the edge (each axis holds `ceil(extent(h) / h)` cells, whose
/// extent grows by at most `4h`).
///
/// The cube-root rounds above assume all three axes shrink as the edge grows. A box far longer on
/// one axis than across (a goal kilometres away along a line) has only that axis to shrink: each
/// round then leaves it over budget, and the grid too large to build in time. Here the edge is
/// doubled until the budget holds and then bisected, so the result is the budget's finest edge
/// whatever the box's shape; it is `h`'s last doubling where no edge meets the budget.
fn finest_within_budget(h: Real, budget: Real, count: impl Fn(Real) -> Real) -> Real {
    let (mut lo, mut hi) = (h, h);
    for _ in 0..2_100 {
        if count(hi) <= budget || !(2.0 * hi).is_finite() {
            break;
        }
        (lo, hi) = (hi, 2.0 * hi);
    }
    if count(hi) > budget {
        return hi;
    }
    while hi - lo > 1e-6 * hi {
        let mid = 0.5 * (lo + hi);
        if count(mid) <= budget {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Cuboid, Plane, Sphere};

    fn config() -> GridConfig {
        GridConfig { safety_radius: 0.5, buffer: 0.2, cell: 0.25, max_cells: 200_000 }
    }

    #[test]
    fn classes_follow_the_clearance_of_the_centre() {
        let ball = Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 2.0 });
        let grid = OccupancyGrid::new(&[ball], &[Vec3::splat(-6.0), Vec3::splat(6.0)], config());
        let e = grid.half_diagonal();
        for i in 0..grid.len() {
            let k = grid.center(i).length() - 2.0 - 0.5;
            let expected = if k < -e - 1e-6 {
                Occupancy::Solid
            } else if k < e {
                Occupancy::Narrow
            } else if k < 0.2 + e {
                Occupancy::Clear
            } else {
                Occupancy::Buffered
            };
            // Away from the boundaries (rounding decides exactly on them).
            if [-e, e, 0.2 + e].iter().all(|t| (k - t).abs() > 1e-5) {
                assert_eq!(grid.occupancy(i), expected, "cell {i} at {}", grid.center(i));
            }
        }
    }

    #[test]
    fn the_box_respects_the_budget_and_is_clipped_by_the_floor() {
        let floor = Shape::Plane(Plane::floor(0.0));
        let grid = OccupancyGrid::new(
            &[floor],
            &[Vec3::new(0.0, 0.0, 1.0), Vec3::new(100.0, 50.0, 20.0)],
            GridConfig { max_cells: 50_000, ..config() },
        );
        assert!(grid.len() <= 51_000, "{} cells", grid.len());
        assert!(grid.cell_size() > 0.25);
        let b = grid.bounds();
        assert_eq!(b.min.z, 0.0, "no cell below the floor");
        assert!(b.min.x < -0.7 && b.max.x > 100.7, "a free margin on open sides: {b:?}");
        // The lowest layer lies within the safety radius of the floor: never buffered.
        assert!(grid.occupancy(grid.cell_of(Vec3::new(50.0, 25.0, 0.01))) < Occupancy::Buffered);
    }

    #[test]
    fn a_box_long_on_one_axis_respects_the_budget_at_its_finest_edge() {
        // A goal 65,000 km away along y, nothing across: only one axis shrinks as the edge grows,
        // which the cube-root rounds alone left at several times the budget (a fuzzer's timeout).
        let budget = 200_000;
        let config = GridConfig { max_cells: budget, ..config() };
        for far in [6.5e7, 1e4, 3e12] {
            let points = [Vec3::new(-4.0, -far, 5.0), Vec3::new(4.0, 6.9, 5.0)];
            let grid = OccupancyGrid::new(&[], &points, config);
            assert!(grid.len() <= budget, "{} cells for {far}", grid.len());
            // The finest such edge: a coarser one would give visibly fewer cells.
            assert!(grid.len() as Real > 0.9 * budget as Real, "{far}: {} cells", grid.len());
        }
    }

    #[test]
    fn a_closed_box_is_a_component_of_its_own() {
        // A hollow cube: six slabs around an inner room.
        let mut walls = Vec::new();
        for k in 0..3 {
            for side in [-1.0, 1.0] {
                let mut center = Vec3::ZERO;
                center[k] = side * 2.5;
                let mut size = Vec3::splat(6.0);
                size[k] = 1.0;
                walls.push(Shape::Box(Cuboid { center, size }));
            }
        }
        let (inside, outside) = (Vec3::ZERO, Vec3::new(8.0, 0.0, 0.0));
        let grid = OccupancyGrid::new(&walls, &[inside, outside], config());
        let (a, b) = (grid.component(grid.cell_of(inside)), grid.component(grid.cell_of(outside)));
        assert!(a.is_some() && b.is_some());
        assert_ne!(a, b);
        // Cut a window in one wall and the two meet.
        walls[1] = Shape::Box(Cuboid { center: Vec3::new(2.5, 0.0, 2.0), size: Vec3::new(1.0, 6.0, 2.0) });
        walls.push(Shape::Box(Cuboid { center: Vec3::new(2.5, 0.0, -2.0), size: Vec3::new(1.0, 6.0, 2.0) }));
        walls.push(Shape::Box(Cuboid { center: Vec3::new(2.5, 2.0, 0.0), size: Vec3::new(1.0, 2.0, 6.0) }));
        walls.push(Shape::Box(Cuboid { center: Vec3::new(2.5, -2.0, 0.0), size: Vec3::new(1.0, 2.0, 6.0) }));
        let grid = OccupancyGrid::new(&walls, &[inside, outside], config());
        assert_eq!(grid.component(grid.cell_of(inside)), grid.component(grid.cell_of(outside)));
    }

    #[test]
    fn a_traversal_visits_every_cell_a_fine_walk_meets_in_order() {
        let grid = OccupancyGrid::new(&[], &[Vec3::splat(-6.0), Vec3::splat(6.0)], config());
        let mut rng = crate::rng::DroneRng::new(5, 1);
        let mut point = || Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 12.0 - 6.0;
        for _ in 0..300 {
            let (a, b) = (point(), point());
            let cells: Vec<usize> = grid.traverse(a, b).map(|c| c.cell).collect();
            assert_eq!(cells.first(), Some(&grid.cell_of(a)));
            assert_eq!(cells.last(), Some(&grid.cell_of(b)));
            let mut walked: Vec<usize> = (0..=5000).map(|s| grid.cell_of(a.lerp(b, f64::from(s) / 5000.0))).collect();
            walked.dedup();
            // Every cell a fine walk meets is visited, in the same order (the traversal may add a
            // cell the walk steps over at a corner).
            let mut it = cells.iter();
            assert!(walked.iter().all(|w| it.any(|c| c == w)), "{a} -> {b}: {walked:?} not in {cells:?}");
            for c in grid.traverse(a, b) {
                let centre = grid.center(c.cell);
                let half = grid.cell_size() * 0.5 + 1e-9;
                assert!(
                    (c.enter - centre).abs().max_element() <= half && (c.leave - centre).abs().max_element() <= half
                );
            }
        }
    }
}
