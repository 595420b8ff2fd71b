//! Per-drone neighbour lists (Verlet lists) over a [`DroneGrid`], rebuilt only when the swarm has
//! moved.
//!
//! A rebuild at positions `A` stores for each drone `i` every `k != i` with
//! `|A_i - A_k| <= r + m` (found through a grid of cell `r + m`, O(N), or by testing every pair
//! in a swarm of at most 32), sorted by index. While every drone stays within `m / 2` of its
//! anchor, two drones within `r` of each other were within `r + m` at the rebuild (triangle
//! inequality), so each list is still a superset of the drones within `r` and the caller's
//! exact test gives the all-pairs result. The check is one pass over the displacements; with
//! `m = r / 4` and drones at `v_max` a rebuild happens every
//! `m / (2 v_max dt)` steps. Memory: about `K (1 + m / r)^3` indices per drone, the lists of
//! each block of 256 drones flat in one buffer, and one end offset (4 bytes) per drone.

use super::{DroneGrid, Sieve};
use crate::math::{Real, Vec3};

/// Swarms of at most this many drones build their lists by testing every pair: cheaper than
/// rebuilding the grid and visiting 27 cells per drone, and the same lists.
const BRUTE_FORCE_MAX: usize = 32;

/// Drones per block of lists: a block's lists lie one after the other in one buffer, and a
/// rebuild fills each block in one task.
const BLOCK: usize = 256;

/// The lists of [`BLOCK`] consecutive drones, flat (compressed sparse rows).
#[derive(Clone, Debug, Default)]
struct Block {
    /// Where each drone's list ends in `items` (it starts where the previous one's ends).
    ends: Vec<u32>,
    /// The lists, one after the other.
    items: Vec<u32>,
}

/// Cached candidate neighbours of every drone.
///
/// The lists are flat: the lists of each block of 256 consecutive drones lie one after the
/// other in one buffer, so a pass over the drones in index order reads them as one stream (a
/// list per drone, each its own allocation, made every first read of a list a cache miss). A
/// rebuild reuses the buffers. Below [`crate::planner::PARALLEL_MIN_DRONES`] drones (the serial
/// step, one block) the first rebuild gives the block room for every pair of drones (at most
/// 255 x 254 indices, about 250 KiB), so no later rebuild allocates, however the swarm
/// crowds. Larger swarms keep each block's own capacity, so memory stays proportional to the
/// neighbours actually met (a million drones times the densest neighbourhood would not).
///
/// ```
/// use swarmfield::spatial::NeighbourLists;
/// use swarmfield::math::Vec3;
/// let mut lists = NeighbourLists::new(1.0, 0.25);
/// let mut points = vec![Vec3::ZERO, Vec3::new(1.1, 0.0, 0.0), Vec3::new(9.0, 0.0, 0.0)];
/// lists.update(&points);
/// assert_eq!(lists.candidates(0), &[1]);
/// points[1].x = 1.0; // moved less than m / 2: the lists are kept
/// assert!(!lists.update(&points));
/// ```
#[derive(Clone, Debug)]
pub struct NeighbourLists {
    radius: Real,
    margin: Real,
    grid: DroneGrid,
    anchors: Vec<Vec3>,
    blocks: Vec<Block>,
}

impl NeighbourLists {
    /// Lists that hold every drone within `radius` of each drone while no drone has moved more
    /// than `margin / 2` since the last rebuild.
    #[must_use]
    pub fn new(radius: Real, margin: Real) -> Self {
        Self { radius, margin, grid: DroneGrid::new(radius + margin), anchors: Vec::new(), blocks: Vec::new() }
    }

    /// Brings the lists up to date for `positions`; returns whether they were rebuilt.
    pub fn update(&mut self, positions: &[Vec3]) -> bool {
        if self.is_fresh(positions) {
            return false;
        }
        let n = positions.len();
        let small = n <= BRUTE_FORCE_MAX;
        if !small {
            self.grid.rebuild(positions);
        }
        self.anchors.clear();
        self.anchors.extend_from_slice(positions);
        self.blocks.resize_with(n.div_ceil(BLOCK), Block::default);
        let reach = self.radius + self.margin;
        let reach_sq = reach * reach;
        let serial = n < crate::planner::PARALLEL_MIN_DRONES;
        let (grid, room) = (&self.grid, if serial { n.saturating_sub(1) } else { 0 });
        let fill = |(b, block): (usize, &mut Block)| {
            let drones = b * BLOCK..(n.min((b + 1) * BLOCK));
            block.ends.clear();
            block.items.clear();
            block.items.reserve(drones.len() * room);
            let items = &mut block.items;
            for i in drones {
                let p = positions[i];
                let start = items.len();
                if small {
                    // Already in index order.
                    let near = |&(k, q): &(usize, &Vec3)| k != i && p.distance_squared(*q) <= reach_sq;
                    items.extend(positions.iter().enumerate().filter(near).map(|(k, _)| k as u32));
                } else {
                    // About half the candidates of the 27 cells are kept: a sieve, not a branch.
                    let mut sieve = Sieve::default();
                    grid.for_each_candidate_within(p, reach, |k, q| {
                        let keep = (k != i) & (p.distance_squared(q) <= reach_sq);
                        sieve.offer(k as u32, keep, |kept| items.extend_from_slice(kept));
                    });
                    sieve.finish(|kept| items.extend_from_slice(kept));
                    items[start..].sort_unstable();
                }
                block.ends.push(items.len() as u32);
            }
        };
        #[cfg(feature = "parallel")]
        if !serial {
            use rayon::prelude::*;
            self.blocks.par_iter_mut().enumerate().for_each(fill);
        } else {
            self.blocks.iter_mut().enumerate().for_each(fill);
        }
        #[cfg(not(feature = "parallel"))]
        self.blocks.iter_mut().enumerate().for_each(fill);
        true
    }

    /// Whether every drone of `positions` is within `margin / 2` of its anchor, so the lists
    /// are valid for `positions` without a rebuild.
    fn is_fresh(&self, positions: &[Vec3]) -> bool {
        let half_sq = 0.25 * self.margin * self.margin;
        self.anchors.len() == positions.len()
            && positions.iter().zip(&self.anchors).all(|(p, a)| p.distance_squared(*a) <= half_sq)
    }

    /// Whether the lists, as they are, hold every drone within `radius` of each drone at
    /// `positions` (so another user with a reach up to this radius may share them).
    ///
    /// ```
    /// use swarmfield::spatial::NeighbourLists;
    /// use swarmfield::math::Vec3;
    /// let mut lists = NeighbourLists::new(1.0, 0.25);
    /// let points = [Vec3::ZERO, Vec3::X];
    /// assert!(!lists.covers(&points, 1.0));
    /// lists.update(&points);
    /// assert!(lists.covers(&points, 1.0) && !lists.covers(&points, 1.1));
    /// ```
    #[must_use]
    pub fn covers(&self, positions: &[Vec3], radius: Real) -> bool {
        radius <= self.radius && self.is_fresh(positions)
    }

    /// The candidates of drone `i` (sorted, without `i`): every drone within the radius of it,
    /// and some farther. Empty before the first [`NeighbourLists::update`].
    #[must_use]
    pub fn candidates(&self, i: usize) -> &[u32] {
        let (b, j) = (i / BLOCK, i % BLOCK);
        let Some(Block { ends, items }) = self.blocks.get(b) else { return &[] };
        let Some(&end) = ends.get(j) else { return &[] };
        let start = if j == 0 { 0 } else { ends[j - 1] };
        &items[start as usize..end as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::DroneRng;

    #[test]
    fn lists_stay_supersets_while_drones_move() {
        // Through the grid, and by testing every pair.
        for (n, side) in [(400, 12.0), (BRUTE_FORCE_MAX, 5.0)] {
            lists_stay_supersets(n, side);
        }
    }

    fn lists_stay_supersets(n: usize, side: Real) {
        let mut rng = DroneRng::new(3, 0);
        let mut points: Vec<Vec3> =
            (0..n).map(|_| Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * side).collect();
        let (r, m) = (2.0, 0.5);
        let mut lists = NeighbourLists::new(r, m);
        let mut rebuilds = 0;
        for _ in 0..60 {
            rebuilds += usize::from(lists.update(&points));
            for i in 0..points.len() {
                let expected: Vec<u32> = (0..points.len())
                    .filter(|&k| k != i && points[k].distance(points[i]) <= r)
                    .map(|k| k as u32)
                    .collect();
                let found: Vec<u32> = lists
                    .candidates(i)
                    .iter()
                    .copied()
                    .filter(|&k| points[k as usize].distance(points[i]) <= r)
                    .collect();
                assert_eq!(found, expected);
            }
            for p in &mut points {
                *p += Vec3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5) * 0.1;
            }
        }
        assert!(rebuilds > 1 && rebuilds < 60, "{rebuilds} rebuilds");
    }
}
