//! Local-minimum detection and the "90 degree" escape of section 2.2, as implemented.
//!
//! **Detection.** A drone farther than `stall_goal_distance` from its goal is stalled when
//! either test fires:
//! - the paper's test, debounced: for `step_count` consecutive steps, its step has been shorter
//!   than `epsilon` *and* shorter than `window_progress` times its free step (a single short
//!   step also happens at every turnaround);
//! - a window test the paper lacks: over the last `window_steps` steps its net displacement is
//!   below `window_distance` times its free-flight distance *and* its distance to the goal fell
//!   by less than `window_progress` times the free-flight distance. This catches a drone that
//!   chatters in front of an obstacle at a speed well above epsilon.
//!
//! **Time, not calls.** The detector is fed once per planner command, and the commands of a
//! real control loop do not come exactly `dt` apart, so every count above is a time measured in
//! steps of `dt`: each update carries the time since the previous one, `u = h / dt` (1 at the
//! nominal rate). The short-step test compares the step with `epsilon u` and `window_progress`
//! times the free step over `u`, and fires once the short steps add up to `step_count` steps
//! of time; the window spans `window_steps dt` seconds (its oldest sample is the newest one
//! at least that old, samples are kept at least one `dt` apart, so the memory stays
//! `O(window_steps)` at any rate); an escape lasts at most `escape_max_steps dt` seconds. At
//! the nominal rate (`u = 1`, exactly, see [`crate::Planner::command`]) every sum is an exact
//! integer and the detector is the step-counting one, bit for bit.
//!
//! The *free speed* is the speed the attraction alone would command at the current goal
//! distance, `min(v_max, eta rho_g, sqrt(2 a_max rho_g))`; the free step is that times `dt`
//! and the free-flight distance that times the window's duration. Measuring stagnation against
//! what the drone would do unopposed keeps the detector quiet on a drone that converges slowly
//! because its gains or limits are small (a slow approach is still all progress), and makes the
//! thresholds independent of the world scale, the speed limit and the step length.
//!
//! **Escape.** The paper's added potential `1/2 s (|P - P_local|^2 - rho_a^2)` is an attractor
//! at the stall point `P_local`; its force `-s (P - P_local)` is zero exactly there, so the
//! projected push onto the random direction `n` would be zero when it is needed. We use the
//! linear potential `U_add = -s n . (P - P_local)`, whose force `F_add = s n` is a constant
//! sideways push of magnitude `s` along a random unit `n` orthogonal to the goal direction,
//! drawn from the drone's own random stream. The push is added to the APF force until the drone
//! is `rho_a` from `P_local`, or for at most `escape_max_steps` steps, so an escape always ends.
//! After an escape the window is cleared, so a new one needs a full window of evidence.
//!
//! **Surfaces.** A push into a world surface (a floor, ceiling or wall within the influence
//! distance, [`crate::geometry::Plane`]) would drive the drone into what it must keep clear of,
//! so when an escape starts its direction `n` is turned along every such surface it points into
//! ([`turn_along_surfaces`]): with the surface's normal `m` taken orthogonal to the goal
//! direction `g`, `m' = (m - (m . g) g) / |m - (m . g) g|`, the inward part `(n . m') m'` is
//! removed and the rest renormalised, so `n` stays a unit vector orthogonal to `g` that no longer
//! points into the surface (for a goal level with a floor, `m' = m`: the vertical part of the push
//! is dropped). When nothing is left (`n = -m'`), `n` becomes `g x m / |g x m|`, orthogonal to both.
//! The random draw is the same, so a scene without surfaces escapes exactly as before.

mod window;

pub(crate) use window::{LANES, StallWindows, WindowBlock};

use crate::math::{Real, Vec3, unit_or};
use crate::params::{EscapeParams, StallParams};
use crate::rng::DroneRng;
use window::Sample;

/// An escape manoeuvre in progress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActiveEscape {
    /// Where the stall was detected (`P_local`).
    pub origin: Vec3,
    /// The push direction `n`, a unit vector orthogonal to the goal direction at `origin`.
    pub direction: Vec3,
    /// Time spent in this escape so far, in steps of `dt`.
    pub steps: Real,
}

/// Why a stall was declared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StallKind {
    /// The paper's short-step test.
    ShortSteps,
    /// The window stagnation test.
    Window,
}

/// Per-drone detector and escape state.
#[derive(Clone, Debug)]
pub struct EscapeMemory {
    /// Its own window (for [`EscapeMemory::update`]; a planner keeps its drones' windows
    /// together, [`EscapeMemory::update_in`]), made on first use. Samples are oldest first,
    /// at least one step of `dt` apart.
    own: Option<Box<WindowBlock>>,
    /// Whether the window must be emptied at the next update ([`EscapeMemory::restart`]).
    window_stale: bool,
    /// The position at the previous update (the short-step test's step starts there).
    last: Option<Vec3>,
    /// Time of the current run of short steps (steps of `dt`).
    short_steps: Real,
    /// Time fed so far (steps of `dt`).
    clock: Real,
    /// The escape in progress, if any.
    pub active: Option<ActiveEscape>,
    /// Escapes started so far.
    pub escapes: u32,
    rng: DroneRng,
}

impl EscapeMemory {
    /// Fresh memory for drone `index` under `seed`.
    #[must_use]
    pub fn new(seed: u64, index: usize) -> Self {
        Self {
            own: None,
            window_stale: false,
            last: None,
            short_steps: 0.0,
            clock: 0.0,
            active: None,
            escapes: 0,
            rng: DroneRng::new(seed, index),
        }
    }

    /// Forgets the stall evidence and ends any escape in progress (the escape count and the
    /// random stream are kept): for a drone whose goal changed, whose old progress says nothing.
    ///
    /// ```
    /// use swarmfield::escape::EscapeMemory;
    /// use swarmfield::math::Vec3;
    /// use swarmfield::PlannerParams;
    /// let p = PlannerParams::default();
    /// let mut m = EscapeMemory::new(1, 0);
    /// while !m.update(Vec3::ZERO, Vec3::X * 20.0, 0.1, 1.0, &p.stall, &p.escape, []).1 {}
    /// m.restart();
    /// assert!(m.active.is_none() && m.escapes == 1);
    /// ```
    pub fn restart(&mut self) {
        self.active = None;
        self.forget();
        self.window_stale = true;
    }

    /// Forgets the short steps (the window is emptied by the caller, or at the next update).
    fn forget(&mut self) {
        self.last = None;
        self.short_steps = 0.0;
    }

    /// Feeds the current position; returns the escape push `F_add` to add to the APF force,
    /// and whether a new escape started at this update. `free_step` is the distance the
    /// attraction alone would move the drone in one step of `dt` (see the module docs),
    /// `steps` the time since the previous update in steps of `dt` (1 at the nominal rate;
    /// ignored at the first); `surfaces` are the outward normals of the world surfaces within
    /// the influence distance, read only when an escape starts (its direction is turned along
    /// them, [`turn_along_surfaces`]).
    #[expect(clippy::too_many_arguments, reason = "the step's inputs and the two parameter groups")]
    pub fn update(
        &mut self,
        position: Vec3,
        goal: Vec3,
        free_step: Real,
        steps: Real,
        stall: &StallParams,
        escape: &EscapeParams,
        surfaces: impl IntoIterator<Item = Vec3>,
    ) -> (Vec3, bool) {
        let mut own = self.own.take().unwrap_or_else(|| Box::new(WindowBlock::new(1)));
        let out = self.update_in(&mut own, 0, 0, position, goal, free_step, steps, stall, escape, surfaces);
        self.own = Some(own);
        out
    }

    /// [`EscapeMemory::update`] with the window kept in lane `lane` of `block` (a swarm's
    /// windows, kept together so that a step walks them in order, [`WindowBlock`]); `call`
    /// counts the swarm's updates and only places the samples. The same updates give the same
    /// results whatever the block, the lane and the calls.
    #[expect(clippy::too_many_arguments, reason = "update's inputs and the window's place")]
    pub(crate) fn update_in(
        &mut self,
        block: &mut WindowBlock,
        lane: usize,
        call: u64,
        position: Vec3,
        goal: Vec3,
        free_step: Real,
        steps: Real,
        stall: &StallParams,
        escape: &EscapeParams,
        surfaces: impl IntoIterator<Item = Vec3>,
    ) -> (Vec3, bool) {
        if std::mem::take(&mut self.window_stale) {
            block.clear(lane);
        }
        let rho_g = position.distance(goal);
        self.clock += steps;
        if let Some(active) = &mut self.active {
            active.steps += steps;
            if position.distance(active.origin) < escape.radius && active.steps < escape.max_steps as Real {
                return (active.direction * escape.gain, false);
            }
            self.active = None;
            self.forget();
            block.clear(lane);
        }
        if let Some(last) = self.last {
            let step = position.distance(last);
            if step < stall.step_epsilon * steps && step < stall.window_progress * free_step * steps {
                self.short_steps += steps;
            } else {
                self.short_steps = 0.0;
            }
        }
        self.last = Some(position);
        // The window holds `window_steps + 1` samples at the nominal rate, one more between the
        // push and the pop below: `(window_steps + 2) x 40` bytes per drone once full.
        if block.back(lane).is_none_or(|s| self.clock - s.at >= 1.0) {
            block.push(lane, Sample { position, rho_g, at: self.clock }, call, stall.window_steps + 2);
        }
        let window = stall.window_steps as Real;
        while block.len(lane) > 1 && block.get(lane, 1).is_some_and(|s| self.clock - s.at >= window) {
            block.pop_front(lane);
        }
        if rho_g <= stall.goal_distance
            || self.stall_kind(block.get(lane, 0), position, rho_g, free_step, stall).is_none()
        {
            return (Vec3::ZERO, false);
        }
        let to_goal = unit_or(goal - position, Vec3::X);
        let direction = turn_along_surfaces(self.rng.orthogonal_unit(to_goal), to_goal, surfaces);
        self.active = Some(ActiveEscape { origin: position, direction, steps: 0.0 });
        self.escapes += 1;
        (direction * escape.gain, true)
    }

    fn stall_kind(
        &self,
        oldest: Option<&Sample>,
        position: Vec3,
        rho_g: Real,
        free_step: Real,
        stall: &StallParams,
    ) -> Option<StallKind> {
        if self.short_steps >= stall.step_count as Real {
            return Some(StallKind::ShortSteps);
        }
        let old = oldest?;
        let age = self.clock - old.at;
        let free_flight = free_step * age;
        if age >= stall.window_steps as Real
            && position.distance(old.position) < stall.window_distance * free_flight
            && old.rho_g - rho_g < stall.window_progress * free_flight
        {
            return Some(StallKind::Window);
        }
        None
    }
}

/// The escape direction `direction` (a unit vector orthogonal to the unit goal direction
/// `to_goal`) turned along every surface of outward unit normal in `normals` that it points into
/// (see the module docs); unchanged when it points into none.
///
/// ```
/// use swarmfield::escape::turn_along_surfaces;
/// use swarmfield::math::Vec3;
/// // Flying along +x over a floor (normal +z), a push down and to the left keeps only its left.
/// let n = turn_along_surfaces(Vec3::new(0.0, 0.6, -0.8), Vec3::X, [Vec3::Z]);
/// assert!((n - Vec3::Y).length() < 1e-12);
/// // A push that does not point into the floor is kept as it is.
/// assert_eq!(turn_along_surfaces(Vec3::new(0.0, 0.6, 0.8), Vec3::X, [Vec3::Z]), Vec3::new(0.0, 0.6, 0.8));
/// ```
#[must_use]
pub fn turn_along_surfaces(direction: Vec3, to_goal: Vec3, normals: impl IntoIterator<Item = Vec3>) -> Vec3 {
    let mut n = direction;
    for m in normals {
        // The surface's normal within the plane orthogonal to the goal direction: removing it
        // keeps the push orthogonal to the goal. A surface square to the goal direction has none
        // (the push, orthogonal to the goal, cannot point into it).
        let across = m - m.dot(to_goal) * to_goal;
        let len = across.length();
        if len <= 1e-12 {
            continue;
        }
        let across = across / len;
        let inward = n.dot(across);
        if inward >= 0.0 {
            continue;
        }
        let along = n - inward * across;
        n = if along.length() > 1e-9 {
            along.normalize()
        } else {
            unit_or(to_goal.cross(m), across.any_orthonormal_vector())
        };
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::PlannerParams;

    fn params() -> (StallParams, EscapeParams) {
        let p = PlannerParams::default();
        (p.stall, p.escape)
    }

    #[test]
    fn an_escape_over_a_floor_is_turned_along_it_and_is_otherwise_the_same_draw() {
        let (stall, escape) = params();
        let goal = Vec3::new(20.0, 0.0, 1.5);
        // The same seeds with and without the floor: each first escape's draw is the same, and
        // only those pointing down are turned.
        let mut turned = 0;
        for seed in 0..40 {
            let first = |surfaces: &[Vec3]| {
                let mut m = EscapeMemory::new(seed, 0);
                (0..500).find_map(|_| {
                    let (push, new) =
                        m.update(Vec3::new(0.0, 0.0, 1.5), goal, 0.1, 1.0, &stall, &escape, surfaces.iter().copied());
                    new.then_some(push / escape.gain)
                })
            };
            let (free, floored) = (first(&[]).unwrap(), first(&[Vec3::Z]).unwrap());
            assert!((floored.length() - 1.0).abs() < 1e-12 && floored.dot(Vec3::X).abs() < 1e-12);
            assert!(floored.z >= 0.0, "seed {seed}: pushes into the floor: {floored}");
            if free.z >= 0.0 {
                assert_eq!(free, floored, "seed {seed}: a push away from the floor is kept");
            } else {
                turned += 1;
                assert!(floored.z.abs() < 1e-12 && floored.y * free.y > 0.0, "seed {seed}: {free} -> {floored}");
            }
        }
        assert!(turned > 5, "only {turned} of 40 draws pointed down");
    }

    #[test]
    fn the_turn_keeps_the_push_orthogonal_to_the_goal_between_floor_and_ceiling() {
        // A goal below and ahead, a floor and a ceiling: the turned push is a unit vector
        // orthogonal to the goal direction that points into neither.
        let to_goal = Vec3::new(1.0, 0.0, -0.5).normalize();
        let mut rng = DroneRng::new(3, 0);
        for _ in 0..200 {
            let n = turn_along_surfaces(rng.orthogonal_unit(to_goal), to_goal, [Vec3::Z, -Vec3::Z]);
            assert!((n.length() - 1.0).abs() < 1e-12 && n.dot(to_goal).abs() < 1e-12, "{n}");
            // Orthogonal to the goal and into neither surface (within the plane orthogonal to
            // the goal direction): the horizontal direction across the goal, either way.
            assert!(n.x.abs() < 1e-9 && n.z.abs() < 1e-9, "{n}");
        }
    }

    #[test]
    fn a_push_straight_into_a_surface_becomes_one_along_it() {
        let n = turn_along_surfaces(-Vec3::Z, Vec3::X, [Vec3::Z]);
        assert!((n.length() - 1.0).abs() < 1e-12 && n.dot(Vec3::X).abs() < 1e-12 && n.z.abs() < 1e-12, "{n}");
        // A wall square to the goal direction cannot be pointed into: nothing changes.
        assert_eq!(turn_along_surfaces(Vec3::Y, Vec3::X, [-Vec3::X]), Vec3::Y);
    }

    #[test]
    fn a_drone_that_never_moves_escapes_and_every_escape_ends() {
        let (stall, escape) = params();
        let mut m = EscapeMemory::new(1, 0);
        let goal = Vec3::new(20.0, 0.0, 0.0);
        let mut pushes = 0;
        let mut started = 0;
        for _ in 0..1000 {
            let (push, new) = m.update(Vec3::ZERO, goal, 0.1, 1.0, &stall, &escape, []);
            started += usize::from(new);
            if push != Vec3::ZERO {
                pushes += 1;
                assert!(push.normalize().dot(goal.normalize()).abs() < 1e-12, "push orthogonal to the goal");
            }
        }
        assert!(started >= 2, "a stuck drone keeps trying: {started}");
        // Pushes last at most escape_max_steps each, so some steps are push-free detection time.
        assert!(pushes <= started * escape.max_steps);
        assert!(pushes < 1000);
    }

    #[test]
    fn no_stall_near_the_goal() {
        let (stall, escape) = params();
        let mut m = EscapeMemory::new(1, 0);
        let goal = Vec3::new(0.5, 0.0, 0.0);
        for _ in 0..500 {
            let (push, new) = m.update(Vec3::ZERO, goal, 0.1, 1.0, &stall, &escape, []);
            assert!(!new && push == Vec3::ZERO);
        }
    }

    #[test]
    fn steady_progress_is_not_a_stall() {
        let (stall, escape) = params();
        let mut m = EscapeMemory::new(1, 0);
        let goal = Vec3::new(100.0, 0.0, 0.0);
        for k in 0..2000 {
            // Slow but steady: a tenth of the free step, all of it toward the goal.
            let p = Vec3::new(f64::from(k) * 0.01, 0.0, 0.0);
            let (_, new) = m.update(p, goal, 0.1, 1.0, &stall, &escape, []);
            assert!(!new, "fired at step {k}");
        }
    }

    /// Issue 16: the detector's windows are times, so a loop that calls it four times as often
    /// (each update a quarter of `dt` after the last) declares the same stalls after the same
    /// time, not after the same number of calls.
    #[test]
    fn stall_windows_are_times_whatever_the_call_rate() {
        let (stall, escape) = params();
        let goal = Vec3::new(100.0, 0.0, 0.0);
        // The time (steps of dt) of the first escape of a drone held still, and of one that
        // chatters with steps far above epsilon (only the window test can fire), at `rate`
        // updates per dt.
        let first_escape = |rate: u32, chatter: bool| {
            let mut m = EscapeMemory::new(1, 0);
            let steps = 1.0 / f64::from(rate);
            (0..100_000u32)
                .find(|&k| {
                    let side = if chatter && (k / rate).is_multiple_of(2) { 0.05 } else { -0.05 };
                    let p = Vec3::new(if chatter { side } else { 0.0 }, 0.0, 0.0);
                    m.update(p, goal, 0.1, steps, &stall, &escape, []).1
                })
                .map(|k| f64::from(k) * steps)
                .unwrap()
        };
        for chatter in [false, true] {
            let (nominal, fast) = (first_escape(1, chatter), first_escape(4, chatter));
            assert!((fast - nominal).abs() <= 1.0, "chatter {chatter}: {nominal} steps of time vs {fast}");
        }
        assert_eq!(first_escape(1, false), stall.step_count as f64, "the short-step test, at the nominal rate");
        assert_eq!(first_escape(1, true), stall.window_steps as f64, "the window test, at the nominal rate");
    }

    #[test]
    fn chattering_in_place_is_a_stall() {
        let (stall, escape) = params();
        let mut m = EscapeMemory::new(1, 0);
        let goal = Vec3::new(100.0, 0.0, 0.0);
        let fired = (0..200).any(|k| {
            let p = Vec3::new(if k % 2 == 0 { 0.05 } else { -0.05 }, 0.0, 0.0);
            m.update(p, goal, 0.1, 1.0, &stall, &escape, []).1
        });
        assert!(fired);
    }
}
