//! Candidates kept without a branch on the test that keeps them.
//!
//! A neighbour list holds about twice the drones that a step keeps (its radius has a margin,
//! and a cube of candidates rounds a ball of reach), and which ones are kept is close to a coin
//! toss, so a branch on the distance test is often mispredicted, each time costing more than
//! the test (docs/PERFORMANCE.md, issue 14's fifth pass, has the gain). A sieve writes every
//! candidate into a small buffer on the stack and advances the buffer's length by the test's
//! outcome (0 or 1), then hands the kept ones on in their order. The candidates kept, and their
//! order, are those of the plain loop.

use crate::math::{Real, Vec3};

/// Candidates written before the kept ones are handed on.
const CHUNK: usize = 64;

/// Candidates valued before the kept ones are handed on ([`for_each_kept`]).
const KEPT_CHUNK: usize = 32;

/// A buffer of kept candidates (see the module docs).
#[derive(Clone, Debug)]
pub(crate) struct Sieve {
    kept: [u32; CHUNK],
    len: usize,
}

impl Default for Sieve {
    fn default() -> Self {
        Self { kept: [0; CHUNK], len: 0 }
    }
}

impl Sieve {
    /// Offers `k`, kept when `keep`; hands the kept candidates to `flush` once the buffer is
    /// full.
    #[inline]
    pub(crate) fn offer(&mut self, k: u32, keep: bool, flush: impl FnOnce(&[u32])) {
        // `len < CHUNK` here, so the mask only spares the bounds check.
        self.kept[self.len & (CHUNK - 1)] = k;
        self.len += usize::from(keep);
        if self.len == CHUNK {
            flush(&self.kept);
            self.len = 0;
        }
    }

    /// Hands the kept candidates not yet handed on to `flush`, and empties the buffer.
    #[inline]
    pub(crate) fn finish(&mut self, flush: impl FnOnce(&[u32])) {
        flush(&self.kept[..self.len]);
        self.len = 0;
    }
}

/// Calls `f(k, positions[k], d_sq)`, in the order of `candidates`, for every candidate `k`
/// with `d_sq = |p - positions[k]|^2 <= cut_sq` (the kept candidates of the plain loop, found
/// without a branch per candidate; `d_sq.sqrt()` is `p.distance(positions[k])` bit for bit).
#[inline]
pub(crate) fn for_each_within_sq(
    p: Vec3,
    cut_sq: Real,
    candidates: &[u32],
    positions: &[Vec3],
    mut f: impl FnMut(usize, Vec3, Real),
) {
    let distance_sq = |k: u32| p.distance_squared(positions[k as usize]);
    for_each_kept(candidates, distance_sq, |d_sq| d_sq <= cut_sq, |k, d_sq| f(k as usize, positions[k as usize], d_sq));
}

/// Calls `f(j, value(j))`, in the order of `candidates`, for every candidate `j` whose value
/// passes `keep` (the kept candidates of the plain loop, each value computed once, found
/// without a branch per candidate).
#[inline]
pub(crate) fn for_each_kept(
    candidates: &[u32],
    mut value: impl FnMut(u32) -> Real,
    keep: impl Fn(Real) -> bool,
    mut f: impl FnMut(u32, Real),
) {
    // Two plain arrays, not one of pairs: a step calls this for every drone, and zeroing an
    // array of `(u32, f64)` (padded) took a 16-round loop of scalar stores, more than the
    // sifting of a typical list (docs/PERFORMANCE.md, issue 14's ninth pass); plain arrays
    // are zeroed by a few wide stores. `KEPT_CHUNK` candidates cover most lists in one or two
    // rounds.
    let (mut index, mut kept) = ([0_u32; KEPT_CHUNK], [0.0; KEPT_CHUNK]);
    for chunk in candidates.chunks(KEPT_CHUNK) {
        let mut n = 0;
        for &j in chunk {
            let v = value(j);
            // `n` is at most the candidate's place in its chunk, so the mask only spares the
            // bounds check.
            (index[n & (KEPT_CHUNK - 1)], kept[n & (KEPT_CHUNK - 1)]) = (j, v);
            n += usize::from(keep(v));
        }
        for (&j, &v) in index[..n].iter().zip(&kept[..n]) {
            f(j, v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::DroneRng;

    #[test]
    fn the_sieve_keeps_what_the_plain_loop_keeps_in_its_order() {
        let mut rng = DroneRng::new(11, 0);
        for n in [0, 1, 31, 32, 33, 63, 64, 65, 200] {
            let points: Vec<Vec3> =
                (0..n).map(|_| Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 4.0).collect();
            let candidates: Vec<u32> = (0..n as u32).rev().collect();
            let p = Vec3::splat(2.0);
            let plain: Vec<usize> =
                candidates.iter().map(|&k| k as usize).filter(|&k| p.distance_squared(points[k]) <= 2.25).collect();
            let mut sieved = Vec::new();
            for_each_within_sq(p, 2.25, &candidates, &points, |k, q, d_sq| {
                assert_eq!(q, points[k]);
                assert_eq!(d_sq.sqrt().to_bits(), p.distance(q).to_bits());
                sieved.push(k);
            });
            assert_eq!(sieved, plain, "{n} candidates");
            let mut kept = Vec::new();
            let mut sieve = Sieve::default();
            for &k in &candidates {
                sieve.offer(k, p.distance_squared(points[k as usize]) <= 2.25, |c| {
                    kept.extend(c.iter().map(|&k| k as usize))
                });
            }
            sieve.finish(|c| kept.extend(c.iter().map(|&k| k as usize)));
            assert_eq!(kept, plain, "{n} candidates offered");
            let mut valued = Vec::new();
            let distance_sq = |k: u32| p.distance_squared(points[k as usize]);
            for_each_kept(
                &candidates,
                distance_sq,
                |d| d <= 2.25,
                |k, d| {
                    assert_eq!(d, distance_sq(k));
                    valued.push(k as usize);
                },
            );
            assert_eq!(valued, plain, "{n} candidates valued");
        }
    }

    #[test]
    fn a_not_a_number_is_never_kept() {
        let points = [Vec3::NAN, Vec3::ZERO];
        let mut near = Vec::new();
        for_each_within_sq(Vec3::ZERO, 1.0, &[0, 1], &points, |k, _, _| near.push(k));
        assert_eq!(near, [1]);
    }
}
