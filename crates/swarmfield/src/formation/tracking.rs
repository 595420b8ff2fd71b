//! Formation error: how far the formation drones are from their slots.
//!
//! For a moving formation, every step after the leader has set off contributes the distance
//! `|P_i - S_i(t)|` of each member from its slot; the report gives the RMS over all those
//! samples and their maximum. A formation without a route never leaves; its error is taken at
//! the end of the flight (the members' final distances from their slots).

use super::Formation;
use crate::math::{Real, Vec3};

/// Accumulated formation error.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FormationError {
    /// Sum of squared slot distances.
    pub sum_sq: Real,
    /// Number of samples.
    pub samples: usize,
    /// Largest slot distance.
    pub max: Real,
    members: Vec<usize>,
}

impl FormationError {
    fn add(&mut self, d: Real) {
        self.sum_sq += d * d;
        self.samples += 1;
        self.max = self.max.max(d);
    }

    /// Samples the members' distances from their slots (`goals`) after a step, once the
    /// leader has `departed`.
    pub fn observe(&mut self, departed: bool, goals: &[Vec3], positions: &[Vec3]) {
        if !departed {
            return;
        }
        let members = std::mem::take(&mut self.members);
        for &i in &members {
            self.add(positions[i].distance(goals[i]));
        }
        self.members = members;
    }

    /// Takes the final sample of a formation that never left (no route, or it never formed up).
    pub fn finish(&mut self, formation: &Formation, goals: &[Vec3], positions: &[Vec3]) {
        if self.members.is_empty() && self.samples == 0 {
            self.members = formation.members.iter().map(|m| m.drone).collect();
        }
        if self.samples == 0 {
            for m in &formation.members {
                self.add(positions[m.drone].distance(goals[m.drone]));
            }
        }
    }

    /// Prepares for the formation's members.
    #[must_use]
    pub fn for_formation(formation: Option<&Formation>) -> Self {
        Self {
            members: formation.map_or_else(Vec::new, |f| f.members.iter().map(|m| m.drone).collect()),
            ..Self::default()
        }
    }

    /// RMS of the samples (0 without samples).
    #[must_use]
    pub fn rms(&self) -> Real {
        if self.samples == 0 { 0.0 } else { (self.sum_sq / self.samples as Real).sqrt() }
    }
}
