//! The filter over a whole swarm in one step: every drone's own problem first, then the
//! neighbours of the strained drones again.
//!
//! Two drones that both solve their problem keep to their halves of the plane between them, and
//! their straight-line stops are then on the two sides of one plane. A strained drone does not
//! keep to its half: it flies its stop. Its neighbours therefore solve again, each taking the
//! whole of the strained drone's committed motion as a one-sided barrier
//! ([`super::Barrier::committed`]); a neighbour that is strained in turn makes its own
//! neighbours solve again, round by round, until no drone is newly strained. Each round reads
//! only the results of the rounds before it, so the outcome does not depend on the order in which
//! a round visits its drones (or on the number of threads that would visit them).

use super::Filtered;

/// What the strained rounds of one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Settled {
    /// Rounds after the first pass.
    pub rounds: usize,
    /// Problems solved again, over all rounds.
    pub resolved: usize,
}

/// Solves again, round by round, the problems of every drone that is not strained but has a
/// strained neighbour, until no drone is newly strained.
///
/// `results` holds every drone's first result and is updated in place. `neighbours(i, out)`
/// fills `out` with the drones that drone `i`'s problem may involve (a superset is fine; the
/// relation must be symmetric). `resolve(k, results)` solves drone `k`'s problem again, with
/// every strained drone `j` of `results` seen through its committed motion
/// (`results[j].velocity`).
///
/// ```
/// use swarmfield::safety::{Filtered, settle_strained};
/// use swarmfield::math::Vec3;
/// let ok = Filtered { velocity: Vec3::X, changed: false, strained: false };
/// let mut results = vec![Filtered { strained: true, ..ok }, ok, ok];
/// // A chain 0 - 1 - 2: drone 1 solves again and is strained in turn, then drone 2.
/// let stats = settle_strained(
///     &mut results,
///     |i, out| out.extend([i.wrapping_sub(1), i + 1].into_iter().filter(|&k| k < 3)),
///     |_, _| Filtered { strained: true, ..ok },
/// );
/// assert!(results.iter().all(|r| r.strained));
/// assert_eq!((stats.rounds, stats.resolved), (2, 2));
/// ```
pub fn settle_strained(
    results: &mut [Filtered],
    neighbours: impl FnMut(usize, &mut Vec<usize>),
    resolve: impl FnMut(usize, &[Filtered]) -> Filtered,
) -> Settled {
    settle_strained_in(&mut SettleBuffers::default(), results, neighbours, resolve)
}

/// The working lists of [`settle_strained_in`], kept between steps for their allocations.
///
/// Each list holds at most one entry per drone, except what `neighbours` writes for one drone:
/// after [`SettleBuffers::reserve`] for `n` drones, settling `n` drones allocates nothing while
/// `neighbours` writes at most `n` (each drone at most once, as a neighbour list does).
#[derive(Clone, Debug, Default)]
pub struct SettleBuffers {
    frontier: Vec<usize>,
    affected: Vec<usize>,
    /// Whether a drone is in `affected` (one flag per drone).
    marked: Vec<bool>,
    found: Vec<usize>,
    solved: Vec<(usize, Filtered)>,
}

impl SettleBuffers {
    /// Room for a swarm of `n` drones.
    pub fn reserve(&mut self, n: usize) {
        self.frontier.reserve(n.saturating_sub(self.frontier.len()));
        self.affected.reserve(n.saturating_sub(self.affected.len()));
        self.marked.reserve(n.saturating_sub(self.marked.len()));
        self.found.reserve(n.saturating_sub(self.found.len()));
        self.solved.reserve(n.saturating_sub(self.solved.len()));
    }
}

/// [`settle_strained`] in the lists of `buffers` (cleared first; the result does not depend on
/// what they held): a caller that keeps them from step to step allocates only while they grow.
///
/// ```
/// use swarmfield::safety::{Filtered, SettleBuffers, settle_strained_in};
/// use swarmfield::math::Vec3;
/// let ok = Filtered { velocity: Vec3::X, changed: false, strained: false };
/// let mut buffers = SettleBuffers::default();
/// let mut results = vec![Filtered { strained: true, ..ok }, ok];
/// let stats = settle_strained_in(&mut buffers, &mut results, |_, out| out.extend([0, 1]), |_, _| ok);
/// assert_eq!((stats.rounds, stats.resolved), (1, 1));
/// ```
pub fn settle_strained_in(
    buffers: &mut SettleBuffers,
    results: &mut [Filtered],
    mut neighbours: impl FnMut(usize, &mut Vec<usize>),
    mut resolve: impl FnMut(usize, &[Filtered]) -> Filtered,
) -> Settled {
    let mut stats = Settled::default();
    buffers.reserve(results.len());
    let SettleBuffers { frontier, affected, marked, found, solved } = buffers;
    frontier.clear();
    frontier.extend((0..results.len()).filter(|&i| results[i].strained));
    marked.clear();
    marked.resize(results.len(), false);
    while !frontier.is_empty() {
        affected.clear();
        for &i in frontier.iter() {
            found.clear();
            neighbours(i, found);
            // Each drone once (the flag), so `affected` never holds more than the swarm.
            for &k in found.iter() {
                if k != i && !results[k].strained && !marked[k] {
                    marked[k] = true;
                    affected.push(k);
                }
            }
        }
        affected.sort_unstable();
        affected.iter().for_each(|&k| marked[k] = false);
        if affected.is_empty() {
            break;
        }
        stats.rounds += 1;
        stats.resolved += affected.len();
        solved.clear();
        solved.extend(affected.iter().map(|&k| (k, resolve(k, results))));
        frontier.clear();
        for &(k, result) in solved.iter() {
            results[k] = result;
            if result.strained {
                frontier.push(k);
            }
        }
    }
    stats
}
