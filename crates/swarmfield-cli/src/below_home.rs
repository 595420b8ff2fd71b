//! Flights below `z = 0` in a scene without a floor.
//!
//! A scene whose `[world]` has no floor (neither `floor` nor `bounds`) has no ground: its
//! drones may fly anywhere, also below `z = 0`. Exports that fly the plan take `z = 0` as the
//! ground (QGroundControl's altitudes are relative to a home on it), so such a flight would go
//! underground there. `run` warns about it ([`LowestZ`], [`warn`]) and `export --format
//! qgc-plan` refuses it unless `--allow-below-home` is given. A scene with a floor has its
//! ground declared: its plans' homes are on the floor.

use crate::table::MAX_NAMED;
use swarmfield::Scenario;
use swarmfield::sim::{Observer, StepView};

/// Each drone's lowest `z` over the flight: an observer of the simulation, which sees every
/// step's positions (the flight is linear between them, so its lowest point is one of them).
#[derive(Debug, Default)]
pub struct LowestZ {
    lowest: Vec<f64>,
}

impl Observer for LowestZ {
    fn observe(&mut self, view: &StepView<'_>) {
        self.lowest.resize(view.positions.len(), f64::INFINITY);
        for (low, p) in self.lowest.iter_mut().zip(view.positions) {
            *low = low.min(p.z);
        }
    }
}

impl LowestZ {
    /// The lowest `z` of each drone, in drone order.
    #[must_use]
    pub fn lowest(&self) -> &[f64] {
        &self.lowest
    }
}

/// The drones of `scenario` (id, lowest z) whose lowest `z` is below 0, in drone order; empty
/// when the scene has a floor (its ground is declared).
#[must_use]
pub fn below_home(scenario: &Scenario, lowest: impl IntoIterator<Item = f64>) -> Vec<(&str, f64)> {
    if scenario.world.effective_floor().is_some() {
        return Vec::new();
    }
    scenario.drones.iter().zip(lowest).filter(|&(_, z)| z < 0.0).map(|(d, z)| (d.id.as_str(), z)).collect()
}

/// The words for one drone below home: `drone d3 flies below z = 0 (lowest z -1.234)`.
#[must_use]
pub fn describe(id: &str, z: f64) -> String {
    format!("drone {id} flies below z = 0 (lowest z {z:.3})")
}

/// Warns on stderr about every drone of a floorless scene that flew below `z = 0`.
pub fn warn(scenario: &Scenario, lowest: &LowestZ) {
    let below = below_home(scenario, lowest.lowest().iter().copied());
    for &(id, z) in below.iter().take(MAX_NAMED) {
        eprintln!("warning: {}; the scene has no floor", describe(id, z));
    }
    if below.len() > MAX_NAMED {
        eprintln!("warning: {} more drones fly below z = 0; the scene has no floor", below.len() - MAX_NAMED);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarmfield::math::Vec3;
    use swarmfield::scenario::Format;

    fn scene(world: &str) -> Scenario {
        let text = format!(
            "{world}\n[[drones]]\nstart = [0.0, 0.0, 1.0]\ngoal = [5.0, 0.0, 1.0]\n\
             [[drones]]\nstart = [0.0, 3.0, 1.0]\ngoal = [5.0, 3.0, 1.0]\n"
        );
        Scenario::from_str_as(&text, Format::Toml, "below.toml").unwrap()
    }

    #[test]
    fn the_lowest_point_of_every_step_is_kept() {
        let mut low = LowestZ::default();
        for heights in [[1.0, 2.0], [-0.5, 3.0], [0.2, 0.1]] {
            let positions = heights.map(|z| Vec3::new(0.0, 0.0, z));
            low.observe(&StepView {
                step: 0,
                max_steps: 9,
                time_s: 0.0,
                positions: &positions,
                velocities: &positions,
            });
        }
        assert_eq!(low.lowest(), &[-0.5, 0.1]);
    }

    #[test]
    fn only_a_floorless_scene_is_below_home() {
        let free = scene("");
        assert_eq!(below_home(&free, [-1.25, 0.5]), vec![("d1", -1.25)]);
        assert!(below_home(&free, [0.0, 0.5]).is_empty(), "z = 0 itself is not below");
        // A floor (or a geofence box, whose bottom is a floor) declares the ground.
        assert!(below_home(&scene("[world]\nfloor = -3.0"), [-1.25, 0.5]).is_empty());
        let fenced = "[world]\nbounds = { min = [-9.0, -9.0, -2.0], max = [9.0, 9.0, 9.0] }";
        assert!(below_home(&scene(fenced), [-1.25, 0.5]).is_empty());
        // A ceiling alone is no ground.
        assert_eq!(below_home(&scene("[world]\nceiling = 8.0"), [0.5, -0.25]), vec![("d2", -0.25)]);
        assert_eq!(describe("d3", -1.2344), "drone d3 flies below z = 0 (lowest z -1.234)");
    }
}
