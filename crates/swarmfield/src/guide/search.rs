//! The search for a route on the grid: A* over the 26 neighbours of a cell, then string
//! pulling.
//!
//! **A\*.** A move to a neighbour costs its length (`h`, `h sqrt 2` or `h sqrt 3`, in integer
//! thousandths of a cell) times a factor of the cell it enters: 1 for a [`Occupancy::Buffered`]
//! cell, 1.25 for a [`Occupancy::Clear`] one ([`CLEAR_PENALTY`]), 8 for a [`Occupancy::Narrow`]
//! one or one covered by a moving obstacle in a replan ([`NARROW_PENALTY`]); solid cells are
//! never entered. The route therefore keeps the buffer where the world leaves room, comes closer
//! only where it must, and goes through cells that may be blocked only where nothing else
//! connects. The heuristic is the octile distance of the 26-neighbour grid (the cost of the
//! cheapest move sequence without obstacles), which no move sequence undercuts: it is admissible
//! and consistent, so A* returns a cheapest cell sequence. Ties in the estimate go to the larger
//! cost so far (the `pathfinding` crate's order), which keeps the search along the front.
//!
//! **String pulling.** The cell path is a staircase of cell centres. From its first point, the
//! route goes straight to the farthest later point in sight at the class of the worst cell of the
//! path between them (`sight.rs`: every point of the segment keeps the buffer, or is clear), and
//! so on from there: a pulled segment never promises less than the path it replaces.
//!
//! **Tightening.** The pulled route turns at cell centres, up to a cell away from the obstacle it
//! turns round, or past it along the last segment in sight; each corner slides back along its
//! incoming segment and forward along its outgoing one as far as the other stays in sight, then
//! moves toward the segment between its neighbours, and is dropped where they see each other.
//! Each move only replaces pieces of the route by straight segments in sight, so the length never
//! grows and every point keeps what the cell path promised. The route is then within 1.4% of the
//! shortest one on the oracle worlds (docs/ALGORITHM.md section 13; a second round of pulling
//! and tightening on the route resampled changes none of them).

use super::grid::{Coord, Occupancy, OccupancyGrid};
use super::sight::Sight;
use crate::math::{Vec3, segment_closest_t};
use pathfinding::directed::astar::astar;
use std::collections::HashSet;

/// The cost of entering a [`Occupancy::Buffered`] cell, per unit of move length (percent).
const BUFFERED_COST: u64 = 100;
/// The cost of entering a [`Occupancy::Clear`] cell (one without the buffer), in percent of a
/// buffered one's.
pub const CLEAR_PENALTY: u64 = 125;
/// The cost of entering a [`Occupancy::Narrow`] cell or one covered by a moving obstacle, in
/// percent of a buffered one's.
pub const NARROW_PENALTY: u64 = 800;

/// The length of a move across 1, 2 or 3 axes, in thousandths of a cell edge.
const STEP_COST: [u64; 4] = [0, 1000, 1414, 1732];

/// The 26 neighbour offsets and the number of axes each crosses.
const NEIGHBOURS: [([i8; 3], usize); 26] = neighbour_offsets();

const fn neighbour_offsets() -> [([i8; 3], usize); 26] {
    let mut out = [([0_i8; 3], 0_usize); 26];
    let mut n = 0;
    let mut z = -1;
    while z <= 1 {
        let mut y = -1;
        while y <= 1 {
            let mut x = -1;
            while x <= 1 {
                let axes = (x != 0) as usize + (y != 0) as usize + (z != 0) as usize;
                if axes > 0 {
                    out[n] = ([x, y, z], axes);
                    n += 1;
                }
                x += 1;
            }
            y += 1;
        }
        z += 1;
    }
    out
}

/// The octile distance between two cells: the cost of the cheapest moves without obstacles.
fn octile(a: Coord, b: Coord) -> u64 {
    let mut d = [0, 1, 2].map(|k| a[k].abs_diff(b[k]) as u64);
    d.sort_unstable();
    let [small, mid, large] = d;
    STEP_COST[3] * small + STEP_COST[2] * (mid - small) + STEP_COST[1] * (large - mid)
}

/// Cells a moving obstacle covers, searched around in a replan.
pub type Covered = HashSet<usize>;

/// The cheapest cell path from cell `from` to cell `to` (both included), or `None` when no
/// sequence of cells that are not solid joins them. `from` may itself be solid (a drone that
/// is in contact); `to` is entered whatever its class.
pub(crate) fn cell_path(grid: &OccupancyGrid, from: usize, to: usize, covered: &Covered) -> Option<Vec<usize>> {
    let goal = grid.coord(to);
    let dims = grid.dims();
    let successors = |&i: &usize| {
        let c = grid.coord(i);
        NEIGHBOURS.iter().filter_map(move |&(o, axes)| {
            let mut n = [0_usize; 3];
            for k in 0..3 {
                let v = c[k] as i64 + i64::from(o[k]);
                if v < 0 || v >= dims[k] as i64 {
                    return None;
                }
                n[k] = v as usize;
            }
            let j = grid.index(n);
            let penalty = match grid.occupancy(j) {
                _ if j == to => BUFFERED_COST,
                Occupancy::Solid => return None,
                _ if !covered.is_empty() && covered.contains(&j) => NARROW_PENALTY,
                Occupancy::Narrow => NARROW_PENALTY,
                Occupancy::Clear => CLEAR_PENALTY,
                Occupancy::Buffered => BUFFERED_COST,
            };
            Some((j, STEP_COST[axes] * penalty))
        })
    };
    astar(&from, successors, |&i| octile(grid.coord(i), goal) * BUFFERED_COST, |&i| i == to).map(|(path, _)| path)
}

/// The route through the cell path `cells` from `from` (in the first cell) to `to` (in the
/// last): string pulling, then tightening (see the module docs). Returns the route's points and,
/// per segment, the class its points keep.
pub(crate) fn smooth(sight: &Sight<'_>, from: Vec3, to: Vec3, cells: &[usize]) -> (Vec<Vec3>, Vec<Occupancy>) {
    let n = cells.len();
    let mut points: Vec<Vec3> = cells.iter().map(|&c| sight.grid.center(c)).collect();
    points[0] = from;
    points[n - 1] = to;
    // A step promises the class of its cells, but the drone's and the goal's own (given as
    // they are).
    let class = |k: usize| if k == 0 || k == n - 1 { Occupancy::Buffered } else { sight.class(cells[k]) };
    let needs: Vec<Occupancy> = (1..n).map(|k| class(k - 1).min(class(k))).collect();
    let (mut points, mut needs) = pull(sight, &points, &needs);
    tighten(sight, &mut points, &mut needs);
    (points, needs)
}

/// String pulling of a polyline whose segment `k` keeps class `needs[k]`: from each anchor, a
/// far later point in sight at the worst class of the segments between, found by galloping
/// (`anchor + 2, + 4, + 8, ...`) and then bisecting between the last point in sight and the first
/// out of it, so a route of `n` points costs `O(n log n)` sight tests rather than `O(n^2)`.
fn pull(sight: &Sight<'_>, points: &[Vec3], needs: &[Occupancy]) -> (Vec<Vec3>, Vec<Occupancy>) {
    let n = points.len();
    // The worst class of the segments from `a` to `b`.
    let worst = |a: usize, b: usize| needs[a..b].iter().copied().min().unwrap_or(Occupancy::Narrow);
    let seen = |a: usize, b: usize| sight.clear(points[a], points[b], worst(a, b), a == 0, b == n - 1);
    let mut out = vec![points[0]];
    let mut out_needs = Vec::new();
    let mut anchor = 0;
    while anchor + 1 < n {
        let (mut good, mut bad) = (anchor + 1, None);
        let mut step = 1;
        while bad.is_none() && good + 1 < n {
            let probe = (good + step).min(n - 1);
            if seen(anchor, probe) {
                good = probe;
                step *= 2;
            } else {
                bad = Some(probe);
            }
        }
        if let Some(mut bad) = bad {
            while bad - good > 1 {
                let mid = good + (bad - good) / 2;
                if seen(anchor, mid) {
                    good = mid;
                } else {
                    bad = mid;
                }
            }
        }
        out.push(points[good]);
        out_needs.push(worst(anchor, good));
        anchor = good;
    }
    (out, out_needs)
}

/// Bisection steps of [`tighten`].
const TIGHTEN_STEPS: usize = 10;

/// The largest `t` of `[0, 1]` (by bisection, `t = 0` assumed to hold) for which `holds(t)`.
fn farthest(holds: impl Fn(f64) -> bool) -> f64 {
    if holds(1.0) {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..TIGHTEN_STEPS {
        let mid = 0.5 * (lo + hi);
        if holds(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Tightens each interior corner `v` of the route (neighbours `a` and `c`), keeping both of its
/// segments in sight: it is dropped where `a` sees `c`; else it slides back along `a`-`v` and
/// then forward along `v`-`c` as far as the other segment stays in sight (each slide keeps one
/// segment on its line, and shortens the route by the triangle inequality), and last moves
/// toward the segment `a`-`c` (bisection for each). A corner a cell past the obstacle it turns
/// round slides back onto it. Two passes.
fn tighten(sight: &Sight<'_>, points: &mut Vec<Vec3>, needs: &mut Vec<Occupancy>) {
    for _ in 0..2 {
        let mut i = 1;
        while i + 1 < points.len() {
            let last = points.len() - 1;
            let (a, c) = (points[i - 1], points[i + 1]);
            let (skip_a, skip_c) = (i == 1, i + 1 == last);
            let (need_in, need_out) = (needs[i - 1], needs[i]);
            let merged = need_in.min(need_out);
            if sight.clear(a, c, merged, skip_a, skip_c) {
                points.remove(i);
                needs.remove(i);
                needs[i - 1] = merged;
                continue;
            }
            let out_clear = |w: Vec3| sight.clear(w, c, need_out, false, skip_c);
            let in_clear = |w: Vec3| sight.clear(a, w, need_in, skip_a, false);
            let mut v = points[i];
            v = v.lerp(a, farthest(|t| out_clear(v.lerp(a, t))) * 0.999);
            v = v.lerp(c, farthest(|t| in_clear(v.lerp(c, t))) * 0.999);
            let target = a.lerp(c, segment_closest_t(a, c, v));
            v = v.lerp(target, farthest(|t| in_clear(v.lerp(target, t)) && out_clear(v.lerp(target, t))));
            points[i] = v;
            i += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn there_are_26_neighbours_and_the_heuristic_is_their_distance() {
        assert_eq!(NEIGHBOURS.len(), 26);
        assert_eq!(NEIGHBOURS.iter().filter(|n| n.1 == 3).count(), 8);
        assert_eq!(octile([0, 0, 0], [3, 1, 2]), 1732 + 1414 + 1000);
        assert_eq!(octile([5, 5, 5], [5, 5, 5]), 0);
    }
}
