//! Spatial indexes, so that a step only visits the pairs within the influence distance.
//!
//! A drone `i` at `P_i` feels a source only when the clearance `rho <= rho0`:
//! - another drone `k` when `|P_i - P_k| <= rho0 + 2 r_safe`, a fixed radius, so the drones go
//!   into a [`DroneGrid`]: a uniform grid of cubic cells of edge `h >= rho0 + 2 r_safe`, hashed
//!   into `2^b >= 2N` buckets and filled by a counting sort in O(N). A radius-`h` query visits
//!   the 27 cells around `P_i`. The grid (cell `h + m`) fills per-drone [`NeighbourLists`] that
//!   are rebuilt only once some drone has moved `m / 2`; every candidate is tested exactly.
//! - an obstacle when `d_surface(P_i) - r_safe <= rho0`; since a shape lies inside its bounding
//!   box, `dist(P_i, box) <= d_surface(P_i)`, so a query for boxes within `rho0 + r_safe` of
//!   `P_i` finds every such obstacle, whatever its size. The boxes go into an
//!   [`ObstacleIndex`], a bounding-volume hierarchy built once per plan in O(M log M). Each
//!   drone keeps the result of a slightly larger query in a [`NearList`] and only asks the
//!   hierarchy again once it has moved by the margin.
//!
//! Both indexes hand out candidates; the caller applies the exact test of the all-pairs path
//! and sorts the survivors by index, so that forces are summed in the same order as the
//! all-pairs oracle ([`IndexKind::None`]) and the two give bit-identical results.

mod drone_grid;
mod near_list;
mod neighbour_lists;
mod obstacle_index;
mod sieve;

pub use drone_grid::DroneGrid;
pub use near_list::NearList;
pub(crate) use near_list::Seen;
pub use neighbour_lists::NeighbourLists;
pub use obstacle_index::ObstacleIndex;
pub(crate) use sieve::{Sieve, for_each_kept, for_each_within_sq};

use crate::math::Real;

/// A planner's indexes, lent to another user of the same positions and static obstacles (a
/// simulation's metrics), so that the two do not each build and hold their own.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SharedIndex<'a> {
    /// The drone neighbour lists of the latest update (the user checks
    /// [`NeighbourLists::covers`] before using them).
    pub(crate) lists: &'a NeighbourLists,
    /// The hierarchy over the static obstacles.
    pub(crate) obstacles: &'a ObstacleIndex,
    /// Each drone's cached obstacle list, as the latest step left it (the user checks
    /// [`NearList::covering`] before using one).
    pub(crate) near: &'a [NearList],
    /// The planner's latest command (`None` before the first): what a list saw
    /// ([`NearList::seen_by`]) counts for a user only when that command saw it, at the
    /// positions that user observes from.
    pub(crate) call: Option<u64>,
}

/// Margin of the cached lists ([`NearList`], [`NeighbourLists`]) as a fraction of the query
/// radius.
pub const NEAR_LIST_MARGIN: Real = 0.25;

use serde::{Deserialize, Serialize};

/// How neighbours are found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IndexKind {
    /// All pairs: every drone against every drone and every obstacle (the oracle).
    None,
    /// A uniform grid over the drones (rebuilt every step) and a bounding-volume hierarchy over
    /// the obstacles (built once).
    #[default]
    Grid,
}

impl IndexKind {
    /// The name used on the command line (`none`, `grid`).
    ///
    /// ```
    /// assert_eq!(swarmfield::spatial::IndexKind::Grid.name(), "grid");
    /// ```
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Grid => "grid",
        }
    }

    /// Parses `none` or `grid`.
    ///
    /// ```
    /// use swarmfield::spatial::IndexKind;
    /// assert_eq!(IndexKind::from_name("none"), Some(IndexKind::None));
    /// assert_eq!(IndexKind::from_name("kd"), None);
    /// ```
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::None, Self::Grid].into_iter().find(|k| k.name() == name)
    }
}

#[cfg(test)]
pub(crate) mod oracle_tests;
