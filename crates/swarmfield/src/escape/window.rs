//! The stall detector's windows, kept slot-major in blocks of drones.
//!
//! A drone's window is a ring of at most `window_steps + 2` samples (position, goal distance,
//! time; 40 bytes each). Each update reads its newest and its two oldest samples and writes a
//! new one: three neighbouring slots of the ring, which a step over a swarm touches once per
//! drone. With a ring per drone (its own allocation), those slots of drone `i` and drone
//! `i + 1` are about two kilobytes apart at no regular stride, so in a swarm larger than the
//! cache every update waited for memory. A [`WindowBlock`] holds the rings of up to
//! [`LANES`] consecutive drones *slot-major*: slot `s` of drone (lane) `l` is at
//! `s * lanes + l`. A drone that pushes a sample at every update writes the slot
//! `call mod capacity` (`call` counts the swarm's steps), as every such drone of its block does,
//! so a step reads and writes each block's rings as a few sequential streams.
//!
//! Which slot a ring starts at only places it: each ring's samples, and their order, are those
//! of a double-ended queue with the same pushes and pops, so the detector's decisions do not
//! depend on the layout. A block's capacity grows by doubling, as a queue's does, and its last
//! growth stops at exactly `window_steps + 2` slots, so memory follows what the drones need.

use crate::math::{Real, Vec3};

/// Drones per block of a swarm's windows.
pub(crate) const LANES: usize = 64;

/// One sample of the stagnation window.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Sample {
    pub(crate) position: Vec3,
    pub(crate) rho_g: Real,
    /// The detector's clock when it was taken (steps of `dt`).
    pub(crate) at: Real,
}

/// Where one lane's ring lies: `len` samples from slot `head` on (modulo the capacity), oldest
/// first.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Ring {
    head: usize,
    len: usize,
}

/// The windows of up to [`LANES`] drones (a swarm's block), or of one (a detector's own).
#[derive(Clone, Debug, Default)]
pub(crate) struct WindowBlock {
    /// Slots per ring.
    capacity: usize,
    /// Slot-major samples: slot `s` of lane `l` at `s * rings.len() + l`.
    slots: Vec<Sample>,
    rings: Vec<Ring>,
}

impl WindowBlock {
    /// A block of `lanes` empty windows.
    pub(crate) fn new(lanes: usize) -> Self {
        Self { capacity: 0, slots: Vec::new(), rings: vec![Ring::default(); lanes] }
    }

    /// The number of drones (lanes) of the block.
    pub(crate) fn lanes(&self) -> usize {
        self.rings.len()
    }

    fn at(&self, lane: usize, slot: usize) -> usize {
        slot * self.rings.len() + lane
    }

    /// Samples in lane `lane`'s window.
    pub(crate) fn len(&self, lane: usize) -> usize {
        self.rings[lane].len
    }

    /// The `k`-th oldest sample of lane `lane` (0: the oldest).
    pub(crate) fn get(&self, lane: usize, k: usize) -> Option<&Sample> {
        let ring = self.rings[lane];
        (k < ring.len).then(|| &self.slots[self.at(lane, (ring.head + k) % self.capacity)])
    }

    /// The newest sample of lane `lane`.
    pub(crate) fn back(&self, lane: usize) -> Option<&Sample> {
        self.len(lane).checked_sub(1).and_then(|k| self.get(lane, k))
    }

    /// Empties lane `lane`'s window.
    pub(crate) fn clear(&mut self, lane: usize) {
        self.rings[lane].len = 0;
    }

    /// Drops lane `lane`'s oldest sample.
    pub(crate) fn pop_front(&mut self, lane: usize) {
        let ring = &mut self.rings[lane];
        if ring.len > 0 {
            ring.head = (ring.head + 1) % self.capacity;
            ring.len -= 1;
        }
    }

    /// Appends `sample` to lane `lane`'s window at update `call` of the swarm, growing the
    /// block when the ring is full: by doubling, from 4 slots, up to `full` slots a ring (and
    /// one slot at a time beyond, which the window's bound of `window_steps + 2` samples does
    /// not need). The lanes before `lane` have had their update of this call, the others not
    /// yet (only where rings are placed depends on it).
    pub(crate) fn push(&mut self, lane: usize, sample: Sample, call: u64, full: usize) {
        if self.rings[lane].len == self.capacity {
            let doubled = (2 * self.capacity).max(4).min(full);
            self.grow(doubled.max(self.capacity + 1), lane, call);
        }
        let capacity = self.capacity;
        let ring = &mut self.rings[lane];
        if ring.len == 0 {
            ring.head = slot_of(call, capacity);
        }
        let slot = (ring.head + ring.len) % capacity;
        ring.len += 1;
        let at = self.at(lane, slot);
        self.slots[at] = sample;
    }

    /// Relays every ring into `capacity` slots, oldest first as before, with each newest
    /// sample where its lane's next push at this rate will follow it: lanes before `current`
    /// pushed at `call`, the others at `call - 1`.
    fn grow(&mut self, capacity: usize, current: usize, call: u64) {
        let lanes = self.rings.len();
        let mut slots = vec![Sample::default(); capacity * lanes];
        for lane in 0..lanes {
            let Ring { head, len } = self.rings[lane];
            if len == 0 {
                continue;
            }
            let newest_call = if lane < current { call } else { call.wrapping_sub(1) };
            let new_head = (slot_of(newest_call, capacity) + capacity + 1 - len % capacity) % capacity;
            for k in 0..len {
                slots[((new_head + k) % capacity) * lanes + lane] =
                    self.slots[((head + k) % self.capacity) * lanes + lane];
            }
            self.rings[lane].head = new_head;
        }
        self.slots = slots;
        self.capacity = capacity;
    }

    /// Lane `lane`'s samples, oldest first.
    fn samples(&self, lane: usize) -> impl Iterator<Item = Sample> + '_ {
        (0..self.len(lane)).filter_map(move |k| self.get(lane, k).copied())
    }
}

/// The slot of update `call` in a ring of `capacity` slots.
fn slot_of(call: u64, capacity: usize) -> usize {
    (call % capacity as u64) as usize
}

/// A swarm's windows: drone `i` is lane `i % LANES` of block `i / LANES`.
#[derive(Clone, Debug, Default)]
pub(crate) struct StallWindows {
    pub(crate) blocks: Vec<WindowBlock>,
}

impl StallWindows {
    /// Empty windows for `n` drones.
    pub(crate) fn new(n: usize) -> Self {
        let lanes = |b: usize| (n - b * LANES).min(LANES);
        Self { blocks: (0..n.div_ceil(LANES)).map(|b| WindowBlock::new(lanes(b))).collect() }
    }

    /// Adds an empty window for one more drone, after the others.
    pub(crate) fn push_drone(&mut self) {
        match self.blocks.last_mut() {
            Some(block) if block.lanes() < LANES => {
                // A new lane: the slots are laid out again for one more lane.
                let rings: Vec<Vec<Sample>> = (0..block.lanes()).map(|l| block.samples(l).collect()).collect();
                *block = WindowBlock::new(block.lanes() + 1);
                refill(block, &rings);
            }
            _ => self.blocks.push(WindowBlock::new(1)),
        }
    }

    /// Removes drone `i`'s window; the drones after it move up one place.
    pub(crate) fn remove_drone(&mut self, i: usize) {
        let mut rings: Vec<Vec<Sample>> =
            self.blocks.iter().flat_map(|b| (0..b.lanes()).map(|l| b.samples(l).collect())).collect();
        if i < rings.len() {
            rings.remove(i);
        }
        self.blocks = rings
            .chunks(LANES)
            .map(|chunk| {
                let mut block = WindowBlock::new(chunk.len());
                refill(&mut block, chunk);
                block
            })
            .collect();
    }
}

/// Pushes each ring's samples, oldest first, into the empty `block`.
fn refill(block: &mut WindowBlock, rings: &[Vec<Sample>]) {
    let longest = rings.iter().map(Vec::len).max().unwrap_or(0);
    for (lane, samples) in rings.iter().enumerate() {
        for &s in samples {
            block.push(lane, s, 0, longest);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::DroneRng;
    use std::collections::VecDeque;

    fn sample(t: usize) -> Sample {
        Sample { position: Vec3::splat(t as Real), rho_g: t as Real, at: t as Real }
    }

    /// Every lane of a block behaves as its own double-ended queue under random pushes, pops
    /// and clears, through the block's growth (beyond `full` too) and at any call count.
    #[test]
    fn every_lane_is_a_queue() {
        let mut rng = DroneRng::new(9, 0);
        for lanes in [1, 3, LANES] {
            let full = 12;
            let mut block = WindowBlock::new(lanes);
            let mut queues = vec![VecDeque::new(); lanes];
            let (mut t, mut longest) = (0, 0);
            for call in 0..400_u64 {
                for (lane, queue) in queues.iter_mut().enumerate() {
                    t += 1;
                    let r = rng.uniform();
                    if r < 0.6 {
                        queue.push_back(sample(t));
                        block.push(lane, sample(t), call, full);
                    } else if r < 0.9 {
                        queue.pop_front();
                        block.pop_front(lane);
                    } else if r < 0.93 {
                        queue.clear();
                        block.clear(lane);
                    }
                    assert_eq!(block.samples(lane).collect::<Vec<_>>(), queue.iter().copied().collect::<Vec<_>>());
                    assert_eq!(block.back(lane), queue.back());
                    longest = longest.max(queue.len());
                }
            }
            assert!(longest > full && block.capacity == longest, "{longest} longest, {} slots", block.capacity);
        }
    }

    /// Drones that push at every call write the same slot, so a step walks each block in order.
    #[test]
    fn drones_that_push_every_call_stay_in_step() {
        let mut block = WindowBlock::new(LANES);
        for call in 0..100_u64 {
            for lane in 0..LANES {
                block.push(lane, sample(call as usize), call, 42);
                if block.len(lane) > 41 {
                    block.pop_front(lane);
                }
            }
            let heads: Vec<usize> = block.rings.iter().map(|r| r.head).collect();
            assert!(heads.iter().all(|&h| h == heads[0]), "call {call}: {heads:?}");
        }
    }

    #[test]
    fn a_swarm_has_a_lane_per_drone() {
        for n in [0, 1, LANES, LANES + 1, 3 * LANES + 5] {
            let lanes: Vec<usize> = StallWindows::new(n).blocks.iter().map(WindowBlock::lanes).collect();
            assert_eq!(lanes.iter().sum::<usize>(), n);
            assert!(lanes.iter().rev().skip(1).all(|&l| l == LANES), "{n}: {lanes:?}");
            let mut grown = StallWindows::new(0);
            (0..n).for_each(|_| grown.push_drone());
            assert_eq!(grown.blocks.iter().map(WindowBlock::lanes).collect::<Vec<_>>(), lanes);
        }
    }

    #[test]
    fn adding_and_removing_drones_keeps_every_window() {
        let mut windows = StallWindows::new(LANES + 2);
        for call in 0..10_u64 {
            for (b, block) in windows.blocks.iter_mut().enumerate() {
                for lane in 0..block.lanes() {
                    block.push(lane, sample(1000 * (b * LANES + lane) + call as usize), call, 42);
                }
            }
        }
        let window_of = |w: &StallWindows, i: usize| w.blocks[i / LANES].samples(i % LANES).collect::<Vec<_>>();
        let before: Vec<Vec<Sample>> = (0..LANES + 2).map(|i| window_of(&windows, i)).collect();
        windows.remove_drone(5);
        windows.push_drone();
        let mut expected = before;
        expected.remove(5);
        expected.push(Vec::new());
        for (i, e) in expected.iter().enumerate() {
            assert_eq!(&window_of(&windows, i), e, "drone {i}");
        }
    }
}
