//! A uniform grid over points, rebuilt in O(N) by a counting sort, for fixed-radius queries.
//!
//! Space is cut into cubic cells of edge `h`; the cell of `P` is `c = floor(P / h)` (per axis).
//! Two points at most `h` apart (in every coordinate) lie in cells whose coordinates differ by at
//! most one, so a query of radius `<= h` only visits the 27 cells around the query's cell.
//! Cells are hashed into `B = 2^b >= 2N` buckets, so the grid needs no bounds and its memory is
//! O(N) however far apart the drones are; two cells sharing a bucket only cost extra candidates,
//! never a missed one. A rebuild counts the points per bucket, takes the prefix sum and scatters
//! the indices in increasing order (a stable counting sort), so each bucket lists its points in
//! index order.

use crate::math::{Real, Vec3};

/// Grid cells are made this much larger than asked, so rounding in `P / h` never hides a point
/// exactly at the query radius.
const CELL_SLACK: Real = 1e-9;

/// Bits per axis of a packed cell key (cells wrap every `2^21 h`, far beyond a query's reach,
/// so the 27 cells around a query always have distinct keys).
const KEY_BITS: u32 = 21;

/// One indexed point: its packed cell key, position and index.
#[derive(Clone, Copy, Debug)]
struct Entry {
    key: u64,
    point: Vec3,
    index: u32,
}

/// A uniform hashed grid over points.
///
/// ```
/// use swarmfield::spatial::DroneGrid;
/// use swarmfield::math::Vec3;
/// let points = [Vec3::ZERO, Vec3::new(0.9, 0.0, 0.0), Vec3::new(5.0, 0.0, 0.0)];
/// let mut grid = DroneGrid::new(1.0);
/// grid.rebuild(&points);
/// let mut near = Vec::new();
/// grid.for_each_candidate(Vec3::ZERO, |k, _| near.push(k));
/// near.sort_unstable();
/// // Candidates are a superset of the points within 1.0; 2 is too far to share a cell block.
/// assert_eq!(near, vec![0, 1]);
/// ```
#[derive(Clone, Debug)]
pub struct DroneGrid {
    inv_cell: Real,
    mask: u64,
    /// `starts[b]..starts[b + 1]` is the range of `entries` in bucket `b`.
    starts: Vec<u32>,
    /// Points, grouped by bucket, in index order within a bucket.
    entries: Vec<Entry>,
    /// Scratch: the key and bucket of each point.
    keyed: Vec<(u64, u32)>,
}

impl DroneGrid {
    /// An empty grid whose queries find every point within `radius` (world units, > 0).
    #[must_use]
    pub fn new(radius: Real) -> Self {
        let cell = if radius.is_finite() && radius > 0.0 { radius * (1.0 + CELL_SLACK) } else { 1.0 };
        Self { inv_cell: 1.0 / cell, mask: 0, starts: vec![0, 0], entries: Vec::new(), keyed: Vec::new() }
    }

    /// Number of points indexed.
    #[must_use]
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether no point is indexed.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    fn cell_of(&self, p: Vec3) -> [i64; 3] {
        // `as` saturates (and maps NaN to 0), so any input gives some cell.
        let c = (p * self.inv_cell).floor();
        [c.x as i64, c.y as i64, c.z as i64]
    }

    fn key_of(cell: [i64; 3]) -> u64 {
        let m = (1u64 << KEY_BITS) - 1;
        let [x, y, z] = cell.map(|v| v as u64 & m);
        x | (y << KEY_BITS) | (z << (2 * KEY_BITS))
    }

    fn bucket_of(&self, key: u64) -> usize {
        let h = key.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        ((h >> 32) & self.mask) as usize
    }

    /// Re-indexes the points (O(N), reusing the allocations).
    pub fn rebuild(&mut self, points: &[Vec3]) {
        let n = points.len();
        let bucket_count = (2 * n).next_power_of_two().max(2);
        self.mask = bucket_count as u64 - 1;
        self.starts.clear();
        self.starts.resize(bucket_count + 1, 0);
        self.keyed.clear();
        for &p in points {
            let key = Self::key_of(self.cell_of(p));
            let b = self.bucket_of(key);
            self.keyed.push((key, b as u32));
            self.starts[b + 1] += 1;
        }
        for b in 0..bucket_count {
            self.starts[b + 1] += self.starts[b];
        }
        self.entries.clear();
        self.entries.resize(n, Entry { key: 0, point: Vec3::ZERO, index: 0 });
        // `starts[b]` runs ahead as bucket b fills; it ends at the start of bucket b + 1.
        for (i, (&(key, b), &point)) in self.keyed.iter().zip(points).enumerate() {
            let slot = &mut self.starts[b as usize];
            self.entries[*slot as usize] = Entry { key, point, index: i as u32 };
            *slot += 1;
        }
        // Shift back: bucket b now starts where bucket b - 1 ended.
        for b in (1..=bucket_count).rev() {
            self.starts[b] = self.starts[b - 1];
        }
        self.starts[0] = 0;
    }

    /// Calls `f(k, P_k)` once for every indexed point `k` in the 27 cells around `p`: every
    /// point within the grid's radius of `p`, and some farther (the caller tests the exact
    /// distance). The order is unspecified.
    pub fn for_each_candidate(&self, p: Vec3, mut f: impl FnMut(usize, Vec3)) {
        if self.entries.is_empty() {
            return;
        }
        let [cx, cy, cz] = self.cell_of(p);
        for dz in -1..=1_i64 {
            for dy in -1..=1_i64 {
                for dx in -1..=1_i64 {
                    let key = Self::key_of([cx.wrapping_add(dx), cy.wrapping_add(dy), cz.wrapping_add(dz)]);
                    let b = self.bucket_of(key);
                    let (lo, hi) = (self.starts[b] as usize, self.starts[b + 1] as usize);
                    for e in &self.entries[lo..hi] {
                        if e.key == key {
                            f(e.index as usize, e.point);
                        }
                    }
                }
            }
        }
    }

    /// Like [`DroneGrid::for_each_candidate`] for a query of `radius` (at most the grid's):
    /// every point within `radius` of `p`, and some farther, but the cells around `p`'s whose
    /// box lies beyond `radius` (by a margin far above rounding) are skipped, about a quarter
    /// of the 27 for a point anywhere in its cell. The order is unspecified.
    ///
    /// ```
    /// use swarmfield::spatial::DroneGrid;
    /// use swarmfield::math::Vec3;
    /// let points = [Vec3::new(0.9, 0.5, 0.5), Vec3::new(1.1, 0.5, 0.5), Vec3::new(1.1, 1.1, 1.1)];
    /// let mut grid = DroneGrid::new(1.0);
    /// grid.rebuild(&points);
    /// let mut near = Vec::new();
    /// // From (0.95, 0.5, 0.5) with radius 0.2: the cell across the near face (holding point 1)
    /// // is visited, the corner cell holding point 2 (its box 0.7 away) is not.
    /// grid.for_each_candidate_within(Vec3::new(0.95, 0.5, 0.5), 0.2, |k, _| near.push(k));
    /// near.sort_unstable();
    /// assert_eq!(near, vec![0, 1]);
    /// ```
    pub fn for_each_candidate_within(&self, p: Vec3, radius: Real, mut f: impl FnMut(usize, Vec3)) {
        if self.entries.is_empty() {
            return;
        }
        let cell = self.cell_of(p);
        let h = 1.0 / self.inv_cell;
        // Per axis, the distance from `p` to the cells below and above its own (its cell's faces).
        let gap = |axis: usize, c: i64| {
            let lo = c as Real * h;
            [(p[axis] - lo).max(0.0), 0.0, (lo + h - p[axis]).max(0.0)]
        };
        let gaps = [gap(0, cell[0]), gap(1, cell[1]), gap(2, cell[2])];
        let reach = radius + CELL_SLACK * (1.0 + radius + p.abs().max_element());
        let reach_sq = reach * reach;
        for dz in -1..=1_i64 {
            let gz = gaps[2][(dz + 1) as usize];
            for dy in -1..=1_i64 {
                let gy = gaps[1][(dy + 1) as usize];
                for dx in -1..=1_i64 {
                    let gx = gaps[0][(dx + 1) as usize];
                    if gx * gx + gy * gy + gz * gz > reach_sq {
                        continue;
                    }
                    let key =
                        Self::key_of([cell[0].wrapping_add(dx), cell[1].wrapping_add(dy), cell[2].wrapping_add(dz)]);
                    let b = self.bucket_of(key);
                    let (lo, hi) = (self.starts[b] as usize, self.starts[b + 1] as usize);
                    for e in &self.entries[lo..hi] {
                        if e.key == key {
                            f(e.index as usize, e.point);
                        }
                    }
                }
            }
        }
    }

    /// Bytes held by the grid's buffers.
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        4 * self.starts.capacity()
            + self.entries.capacity() * size_of::<Entry>()
            + self.keyed.capacity() * size_of::<(u64, u32)>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute(points: &[Vec3], p: Vec3, r: Real) -> Vec<usize> {
        (0..points.len()).filter(|&k| points[k].distance(p) <= r).collect()
    }

    proptest! {
        #[test]
        fn finds_every_point_within_radius(
            raw in proptest::collection::vec((-20.0..20.0f64, -20.0..20.0f64, -5.0..5.0f64), 0..300),
            r in 0.1..6.0f64,
        ) {
            let points: Vec<Vec3> = raw.iter().map(|&(x, y, z)| Vec3::new(x, y, z)).collect();
            let mut grid = DroneGrid::new(r);
            grid.rebuild(&points);
            for &p in &points {
                let mut found = Vec::new();
                grid.for_each_candidate(p, |k, _| found.push(k));
                let mut sorted = found.clone();
                sorted.sort_unstable();
                sorted.dedup();
                prop_assert_eq!(sorted.len(), found.len(), "a candidate was reported twice");
                let within: Vec<usize> = sorted.into_iter().filter(|&k| points[k].distance(p) <= r).collect();
                prop_assert_eq!(within, brute(&points, p, r));
            }
        }
    }

    proptest! {
        #[test]
        fn the_pruned_query_finds_every_point_within_its_radius(
            raw in proptest::collection::vec((-20.0..20.0f64, -20.0..20.0f64, -5.0..5.0f64), 0..300),
            r in 0.1..6.0f64,
            share in 0.2..1.0f64,
        ) {
            let points: Vec<Vec3> = raw.iter().map(|&(x, y, z)| Vec3::new(x, y, z)).collect();
            let mut grid = DroneGrid::new(r);
            grid.rebuild(&points);
            let radius = r * share;
            for &p in &points {
                let (mut all, mut pruned) = (Vec::new(), Vec::new());
                grid.for_each_candidate(p, |k, _| all.push(k));
                grid.for_each_candidate_within(p, radius, |k, _| pruned.push(k));
                // A subset of the 27 cells' candidates, in their order, holding every point
                // within the radius.
                let mut rest = all.iter();
                prop_assert!(pruned.iter().all(|k| rest.any(|a| a == k)), "not a subsequence");
                pruned.sort_unstable();
                let within: Vec<usize> = pruned.into_iter().filter(|&k| points[k].distance(p) <= radius).collect();
                prop_assert_eq!(within, brute(&points, p, radius));
            }
        }
    }

    #[test]
    fn the_pruned_query_skips_far_cells() {
        // A point at a cell's centre reaches none of the 20 edge and corner cells within half
        // a cell.
        let points: Vec<Vec3> = (-1..=1)
            .flat_map(|x| {
                (-1..=1).flat_map(move |y| (-1..=1).map(move |z| Vec3::new(x as f64, y as f64, z as f64) + 0.5))
            })
            .collect();
        let mut grid = DroneGrid::new(1.0);
        grid.rebuild(&points);
        let mut found = Vec::new();
        grid.for_each_candidate_within(Vec3::splat(0.5), 0.5, |k, _| found.push(k));
        assert_eq!(found.len(), 7, "own cell and its 6 face neighbours: {found:?}");
    }

    #[test]
    fn far_apart_and_huge_coordinates_are_handled() {
        let points = [Vec3::splat(1e300), Vec3::splat(-1e300), Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)];
        let mut grid = DroneGrid::new(1.5);
        grid.rebuild(&points);
        let mut found = Vec::new();
        grid.for_each_candidate(Vec3::ZERO, |k, _| found.push(k));
        assert!(found.contains(&2) && found.contains(&3));
    }

    #[test]
    fn buckets_list_points_in_index_order() {
        let points: Vec<Vec3> = (0..50).map(|i| Vec3::new(f64::from(i % 3) * 0.1, 0.0, 0.0)).collect();
        let mut grid = DroneGrid::new(1.0);
        grid.rebuild(&points);
        assert!(grid.entries.windows(2).all(|w| w[0].index < w[1].index), "all in one cell, so all in index order");
        assert_eq!(grid.len(), 50);
    }
}
