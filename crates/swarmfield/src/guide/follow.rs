//! Following a route: each drone's route, its place on it, the sub-goal the field aims at, and
//! when to plan again.
//!
//! The drone's place is the arc length `s` of the nearest route point within `[s - L, s + 2L]`
//! of its last place (a window, so a route that folds back on itself is followed in order). The
//! sub-goal is `route(s + a)` for the first `a` of `L, L/2, L/4, L/8` whose segment from the
//! drone keeps clear of every static obstacle (the caller's `visible`); when none does,
//! `route(s + L)` all the same, and a replan is due. After a stall among static obstacles
//! ([`Follower::narrow`]) those candidates start from `L/2`, and from half that again after each
//! further one (down to `L/32`), until the drone has made `L` of progress since the latest: a
//! sub-goal nearer the drone lowers the weight `|P - g_sub|^p` of every repulsion, so a drone
//! whose route squeezes between obstacles inches through the gap instead of stalling in front
//! of it (docs/ALGORITHM.md section 13.3).
//!
//! The route is planned again from the drone's position when its goal changes (a formation that
//! has settled), when the stall detector fired ([`Follower::request_replan`]), when the drone is
//! farther than `L` from the route or sees none of those points, or when a moving obstacle is
//! within `r + b` of the route's next `horizon` units; the last three at most once per
//! `cooldown` steps.

use super::{Guide, Plan, Route};
use crate::geometry::Shape;
use crate::math::{Real, Vec3};

/// The step's inputs a follower needs, shared by all drones.
#[derive(Clone, Copy, Debug)]
pub struct FollowContext<'a> {
    /// The scene's guide.
    pub guide: &'a Guide,
    /// Lookahead `L` (world units).
    pub lookahead: Real,
    /// Length of route ahead checked against the moving obstacles (world units).
    pub horizon: Real,
    /// The planner's step.
    pub step: usize,
    /// Fewest steps between two replans for the same reason.
    pub cooldown: usize,
    /// The moving obstacles now.
    pub moving: &'a [Shape],
    /// Safety radius `r` (world units).
    pub safety_radius: Real,
    /// Whether the goals have stopped moving (a moving formation's have not).
    pub goals_settled: bool,
}

/// One drone's route and its place on it.
#[derive(Clone, Debug, Default)]
pub struct Follower {
    /// The route in force.
    route: Option<Route>,
    /// The first route planned (what the report gives).
    first: Option<Route>,
    /// The goal of the last plan.
    planned_for: Option<Vec3>,
    /// The drone's place on the route (arc length).
    progress: Real,
    /// Plans after the first.
    replans: u32,
    /// Whether the last plan proved the goal unreachable.
    unreachable: bool,
    /// Whether a replan is due once the cooldown allows.
    replan_wanted: bool,
    /// The first step at which a wanted replan may run.
    next_replan: usize,
    /// Stalls on the way since the drone last made a lookahead of progress: each halves the
    /// lookahead the sub-goal starts from (at most [`MAX_NARROWING`] times).
    narrowed: u8,
    /// The place on the route at the latest stall.
    narrowed_at: Real,
}

/// The most halvings of the lookahead after stalls (down to `L / 32`: in a square window in a
/// wall, 1.2 wide for a drone of radius 0.5, the fifth gets it through; docs/ALGORITHM.md
/// section 13.3).
const MAX_NARROWING: u8 = 5;

impl Follower {
    /// Plans the route from `from` to `goal` (see [`Guide::plan`]); a plan after the first counts
    /// as a replan.
    ///
    /// ```
    /// use swarmfield::guide::{Follower, Guide};
    /// use swarmfield::math::Vec3;
    /// use swarmfield::PlannerParams;
    /// let (from, goal) = (Vec3::ZERO, Vec3::X * 6.0);
    /// let guide = Guide::new(&[], &[from, goal], &PlannerParams::default());
    /// let mut follower = Follower::default();
    /// follower.plan(&guide, from, goal, &[]);
    /// assert_eq!(follower.first_route().map(|r| r.length()), Some(6.0));
    /// assert_eq!(follower.replans(), 0);
    /// ```
    pub fn plan(&mut self, guide: &Guide, from: Vec3, goal: Vec3, moving: &[Shape]) {
        if self.planned_for.is_some() {
            self.replans += 1;
        }
        if self.planned_for != Some(goal) {
            self.narrowed = 0;
        }
        self.narrowed_at = 0.0;
        self.planned_for = Some(goal);
        self.replan_wanted = false;
        self.progress = 0.0;
        self.unreachable = false;
        self.route = None;
        match guide.plan(from, goal, moving) {
            Plan::Route(route) => {
                self.first.get_or_insert_with(|| route.clone());
                self.route = Some(route);
            }
            Plan::Unreachable => self.unreachable = true,
            // In contact: try again once the cooldown has passed.
            Plan::Unplanned => self.replan_wanted = true,
        }
    }

    /// Asks for a replan from the drone's position (the stall detector fired).
    pub fn request_replan(&mut self) {
        self.replan_wanted = true;
    }

    /// Halves the lookahead the sub-goal starts from (down to `L / 32`), until the drone has made
    /// a full lookahead of progress along its route: for a drone stalled among static obstacles,
    /// whose route squeezes between them.
    ///
    /// ```
    /// use swarmfield::guide::{FollowContext, Follower, Guide};
    /// use swarmfield::math::Vec3;
    /// use swarmfield::PlannerParams;
    /// let (from, goal) = (Vec3::ZERO, Vec3::X * 10.0);
    /// let guide = Guide::new(&[], &[from, goal], &PlannerParams::default());
    /// let ctx = FollowContext {
    ///     guide: &guide, lookahead: 2.0, horizon: 5.0, step: 0, cooldown: 40, moving: &[],
    ///     safety_radius: 0.5, goals_settled: true,
    /// };
    /// let mut follower = Follower::default();
    /// follower.plan(&guide, from, goal, &[]);
    /// assert_eq!(follower.sub_goal(from, goal, &ctx, |_, _| true), Vec3::X * 2.0);
    /// follower.narrow();
    /// assert_eq!(follower.sub_goal(from, goal, &ctx, |_, _| true), Vec3::X * 1.0);
    /// ```
    pub fn narrow(&mut self) {
        self.narrowed = (self.narrowed + 1).min(MAX_NARROWING);
        self.narrowed_at = self.progress;
    }

    /// The route in force.
    #[must_use]
    pub fn route(&self) -> Option<&Route> {
        self.route.as_ref()
    }

    /// The first route planned.
    #[must_use]
    pub fn first_route(&self) -> Option<&Route> {
        self.first.as_ref()
    }

    /// Plans after the first.
    #[must_use]
    pub fn replans(&self) -> u32 {
        self.replans
    }

    /// Whether the last plan proved the goal unreachable.
    #[must_use]
    pub fn is_unreachable(&self) -> bool {
        self.unreachable
    }

    /// Whether a plan has been made for `goal`.
    #[must_use]
    pub fn planned_for(&self, goal: Vec3) -> bool {
        self.planned_for == Some(goal)
    }

    /// The sub-goal of a drone at `p` with goal `goal`, replanning first when due; `visible(a, b)`
    /// tells whether the segment `a`-`b` keeps the drone clear of every static obstacle. Without a
    /// route (unreachable, in contact, or while a formation's goals move) it is `goal`.
    pub fn sub_goal(
        &mut self,
        p: Vec3,
        goal: Vec3,
        ctx: &FollowContext<'_>,
        visible: impl Fn(Vec3, Vec3) -> bool,
    ) -> Vec3 {
        if !ctx.goals_settled {
            return goal;
        }
        self.replan_if_due(p, goal, ctx);
        let target = self.follow(p, ctx, &visible);
        if self.replan_wanted && ctx.step >= self.next_replan {
            self.replan_if_due(p, goal, ctx);
            return self.follow(p, ctx, &visible).unwrap_or(goal);
        }
        target.unwrap_or(goal)
    }

    fn replan_if_due(&mut self, p: Vec3, goal: Vec3, ctx: &FollowContext<'_>) {
        let changed = self.planned_for != Some(goal);
        let due = self.replan_wanted && ctx.step >= self.next_replan;
        if changed || due {
            self.plan(ctx.guide, p, goal, ctx.moving);
            self.next_replan = ctx.step + ctx.cooldown;
        }
    }

    /// Moves the drone's place along the route and picks the sub-goal; marks a replan as wanted
    /// when the drone has lost the route or a moving obstacle sits on it.
    fn follow(&mut self, p: Vec3, ctx: &FollowContext<'_>, visible: &impl Fn(Vec3, Vec3) -> bool) -> Option<Vec3> {
        let route = self.route.as_ref()?;
        let l = ctx.lookahead;
        let (s, off) = route.project(p, self.progress - l, self.progress + 2.0 * l);
        self.progress = s;
        if s > self.narrowed_at + l {
            self.narrowed = 0;
        }
        let reach = ctx.safety_radius + ctx.guide.buffer();
        let blocked = || {
            route
                .pieces(s, s + ctx.horizon)
                .any(|(a, b, _, _)| ctx.moving.iter().any(|m| m.segment_distance(a, b) < reach))
        };
        if off > l || (!ctx.moving.is_empty() && blocked()) {
            self.replan_wanted = true;
        }
        let mut ahead = l * 0.5_f64.powi(i32::from(self.narrowed));
        for _ in 0..4 {
            let c = route.point_at(s + ahead);
            if visible(p, c) {
                return Some(c);
            }
            ahead *= 0.5;
        }
        // Nothing in sight (the drone is pressed against an obstacle, or pushed off its route):
        // the point a lookahead ahead all the same, which keeps the drone pulled along the route
        // (the field and the filter keep it clear), and a replan.
        self.replan_wanted = true;
        Some(route.point_at(s + l))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::PlannerParams;

    fn context<'a>(guide: &'a Guide, step: usize) -> FollowContext<'a> {
        FollowContext {
            guide,
            lookahead: 2.0,
            horizon: 5.0,
            step,
            cooldown: 40,
            moving: &[],
            safety_radius: 0.5,
            goals_settled: true,
        }
    }

    /// An empty world's guide over `[0, 10]` along x, and a follower planned from the origin.
    fn along_x() -> (Guide, Follower, Vec3) {
        let (from, goal) = (Vec3::ZERO, Vec3::X * 10.0);
        let guide = Guide::new(&[], &[from, goal], &PlannerParams::default());
        let mut f = Follower::default();
        f.plan(&guide, from, goal, &[]);
        (guide, f, goal)
    }

    #[test]
    fn the_sub_goal_runs_ahead_on_the_route_and_comes_back_when_out_of_sight() {
        let (guide, mut f, goal) = along_x();
        let at = Vec3::new(3.0, 0.4, 0.0);
        assert_eq!(f.sub_goal(at, goal, &context(&guide, 1), |_, _| true), Vec3::X * 5.0);
        // Only nearer points in sight: the first of L/2, L/4, L/8 that is.
        let near = |_: Vec3, b: Vec3| b.x <= 4.0;
        assert_eq!(f.sub_goal(at, goal, &context(&guide, 2), near), Vec3::X * 4.0);
        // Nothing in sight: a lookahead ahead all the same, and a replan from the drone.
        let blind = f.sub_goal(at, goal, &context(&guide, 3), |_, _| false);
        assert_eq!(f.replans(), 1);
        assert!(blind.distance(at + (goal - at).normalize() * 2.0) < 1e-9, "{blind}");
        // Near the end it is the goal itself.
        let mut fresh = Follower::default();
        fresh.plan(&guide, Vec3::X * 8.5, goal, &[]);
        assert_eq!(fresh.sub_goal(Vec3::X * 9.0, goal, &context(&guide, 4), |_, _| true), goal);
        // While a formation's goals move, the goal itself, and no plan.
        let moving = FollowContext { goals_settled: false, ..context(&guide, 5) };
        assert_eq!(f.sub_goal(at, Vec3::Y * 7.0, &moving, |_, _| true), Vec3::Y * 7.0);
        assert_eq!(f.replans(), 1);
    }

    #[test]
    fn each_stall_among_obstacles_halves_the_lookahead_until_the_drone_has_made_one() {
        let (guide, mut f, goal) = along_x();
        let all = |_: Vec3, _: Vec3| true;
        let at = Vec3::new(1.0, 0.0, 0.0);
        assert_eq!(f.sub_goal(at, goal, &context(&guide, 1), all), Vec3::X * 3.0);
        // Five stalls: L/2 to L/32 ahead; a sixth keeps L/32.
        for (k, ahead) in [(1, 1.0), (2, 0.5), (3, 0.25), (4, 0.125), (5, 0.0625), (6, 0.0625)] {
            f.narrow();
            assert_eq!(f.sub_goal(at, goal, &context(&guide, 1 + k), all), at + Vec3::X * ahead, "stall {k}");
        }
        // Out of sight at L/32, the shorter points are tried as before.
        let near = |_: Vec3, b: Vec3| b.x <= 1.02;
        assert!(f.sub_goal(at, goal, &context(&guide, 8), near).distance(at + Vec3::X * 0.015625) < 1e-12);
        // Progress of less than L since the last stall keeps the narrowed lookahead, a full L ends it.
        let on = Vec3::new(2.9, 0.0, 0.0);
        assert!(f.sub_goal(on, goal, &context(&guide, 9), all).distance(on + Vec3::X * 0.0625) < 1e-12);
        let past = Vec3::new(3.1, 0.0, 0.0);
        assert_eq!(f.sub_goal(past, goal, &context(&guide, 10), all), past + Vec3::X * 2.0);
        // A new goal starts from the full lookahead.
        f.narrow();
        let other = Vec3::new(3.1, 8.0, 0.0);
        let sub = f.sub_goal(past, other, &context(&guide, 11), all);
        assert!((sub.distance(past) - 2.0).abs() < 1e-9, "{sub}");
    }

    #[test]
    fn a_stall_replans_from_where_the_drone_is_at_most_once_per_cooldown() {
        let (guide, mut f, goal) = along_x();
        let drone = Vec3::new(2.0, 1.5, 0.0);
        f.request_replan();
        let _ = f.sub_goal(drone, goal, &context(&guide, 3), |_, _| true);
        assert_eq!(f.replans(), 1);
        assert_eq!(f.route().map(|r| r.points()[0]), Some(drone), "the new route starts at the drone");
        assert_eq!(f.first_route().map(Route::length), Some(10.0), "the report keeps the first route");
        f.request_replan();
        let _ = f.sub_goal(drone, goal, &context(&guide, 10), |_, _| true);
        assert_eq!(f.replans(), 1, "within the cooldown");
        let _ = f.sub_goal(drone, goal, &context(&guide, 43), |_, _| true);
        assert_eq!(f.replans(), 2, "once it has passed");
        // A new goal is planned at once.
        let _ = f.sub_goal(drone, Vec3::Y * 6.0, &context(&guide, 44), |_, _| true);
        assert_eq!((f.replans(), f.route().map(Route::end)), (3, Some(Vec3::Y * 6.0)));
    }
}
