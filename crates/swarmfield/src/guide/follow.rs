//! Following a route: each drone's route, its place on it, the sub-goal the field aims at, and
//! when to plan again.
//!
//! The drone's place is the arc length `s` of the nearest route point within `[s - L, s + 2L]`
//! of its last place (a window, so a route that folds back on itself is followed in order). The
//! sub-goal is `route(s + a)` for the first `a` of `L, L/2, L/4, L/8` whose segment from the
//! drone keeps clear of every static obstacle (the caller's `visible`), else `route(s)`.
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
}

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
        let reach = ctx.safety_radius + ctx.guide.buffer();
        let blocked = || {
            route
                .pieces(s, s + ctx.horizon)
                .any(|(a, b, _, _)| ctx.moving.iter().any(|m| m.segment_distance(a, b) < reach))
        };
        if off > l || (!ctx.moving.is_empty() && blocked()) {
            self.replan_wanted = true;
        }
        let mut ahead = l;
        for _ in 0..4 {
            let c = route.point_at(s + ahead);
            if visible(p, c) {
                return Some(c);
            }
            ahead *= 0.5;
        }
        let here = route.point_at(s);
        if !visible(p, here) {
            self.replan_wanted = true;
        }
        Some(here)
    }
}
