//! A drone's timed trajectory: contiguous polynomial pieces ([`Piece`]), at rest at its start
//! before the first piece and at its last point after the last one.

use super::Piece;
use crate::math::{Real, Vec3};
use serde::{Deserialize, Serialize};

/// Which path a timed trajectory follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PathSource {
    /// The shortened via-points with blended corners ([`super::blend`]).
    Shortened,
    /// The flown trajectory, smoothed with the flight's own timing ([`super::smooth`]).
    Flown,
}

impl PathSource {
    /// Name used in reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Shortened => "shortened",
            Self::Flown => "flown",
        }
    }
}

/// Tolerance on the certified limits: rounding in the coefficients may put a bound a few
/// ulps above a limit that the construction meets exactly.
pub const LIMIT_TOLERANCE: Real = 1e-9;

/// One drone's time-parameterised trajectory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimedTrajectory {
    /// Which path it follows.
    pub source: PathSource,
    /// Time the drone waits at its start before moving (s): the first piece starts then.
    pub start_delay_s: Real,
    /// Where it is before the first piece (its start).
    pub start: Vec3,
    /// Pieces in time order, contiguous, each of positive duration.
    pub pieces: Vec<Piece>,
}

impl TimedTrajectory {
    /// A drone that never moves from `p`.
    #[must_use]
    pub fn at_rest(source: PathSource, p: Vec3) -> Self {
        Self { source, start_delay_s: 0.0, start: p, pieces: Vec::new() }
    }

    /// Time at which the drone is at its last point for good (s).
    #[must_use]
    pub fn end_time_s(&self) -> Real {
        self.pieces.last().map_or(self.start_delay_s, |p| p.t1)
    }

    /// Where it ends.
    #[must_use]
    pub fn end(&self) -> Vec3 {
        self.pieces.last().map_or(self.start, Piece::end_position)
    }

    /// The piece in force at time `t` (a hold before the first and after the last).
    #[must_use]
    pub fn piece_at(&self, t: Real) -> Piece {
        match self.pieces.first() {
            None => Piece::hold(self.start, Real::NEG_INFINITY, Real::INFINITY),
            Some(first) if t < first.t0 => Piece::hold(self.start, Real::NEG_INFINITY, first.t0),
            _ => {
                let i = self.pieces.partition_point(|p| p.t1 <= t);
                self.pieces
                    .get(i)
                    .copied()
                    .unwrap_or_else(|| Piece::hold(self.end(), self.end_time_s(), Real::INFINITY))
            }
        }
    }

    /// Position at time `t` (s).
    ///
    /// ```
    /// use swarmfield::timing::{TimedTrajectory, blend::{along_path, PathLimits}};
    /// use swarmfield::math::Vec3;
    /// let limits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };
    /// let t = along_path(&[Vec3::ZERO, Vec3::X * 4.0], &[None], limits, 1.0).delayed(1.0);
    /// assert_eq!(t.position(0.5), Vec3::ZERO);
    /// assert!(t.position(100.0).distance(Vec3::X * 4.0) < 1e-12);
    /// ```
    #[must_use]
    pub fn position(&self, t: Real) -> Vec3 {
        let piece = self.piece_at(t);
        if piece.t0.is_infinite() || piece.t1.is_infinite() { piece.coeffs[0] } else { piece.position(t) }
    }

    /// Velocity at time `t` (s).
    #[must_use]
    pub fn velocity(&self, t: Real) -> Vec3 {
        let piece = self.piece_at(t);
        if piece.t0.is_infinite() || piece.t1.is_infinite() { Vec3::ZERO } else { piece.velocity(t) }
    }

    /// Acceleration at time `t` (s).
    #[must_use]
    pub fn acceleration(&self, t: Real) -> Vec3 {
        let piece = self.piece_at(t);
        if piece.t0.is_infinite() || piece.t1.is_infinite() { Vec3::ZERO } else { piece.acceleration(t) }
    }

    /// The same trajectory started `delay_s` later.
    #[must_use]
    pub fn delayed(&self, delay_s: Real) -> Self {
        Self {
            start_delay_s: self.start_delay_s + delay_s,
            pieces: self.pieces.iter().map(|p| p.shifted(delay_s)).collect(),
            ..self.clone()
        }
    }

    /// The same path flown `factor` times slower (`factor >= 1`) from the same start time:
    /// speeds divide by `factor`, accelerations by `factor^2`, jerks by `factor^3`.
    #[must_use]
    pub fn stretched(&self, factor: Real) -> Self {
        let origin = self.start_delay_s;
        Self { pieces: self.pieces.iter().map(|p| p.stretched(factor, origin)).collect(), ..self.clone() }
    }

    /// Axis-aligned box `(min, max)` of every position the drone takes.
    #[must_use]
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.pieces.iter().map(Piece::bounds).fold((self.start, self.start), |(lo, hi), (a, b)| (lo.min(a), hi.max(b)))
    }

    /// Certified upper bound of the largest norm of the `order`-th derivative (1 speed,
    /// 2 acceleration, 3 jerk) over every piece, within `1e-9` of the true maximum.
    #[must_use]
    pub fn max_derivative(&self, order: usize) -> Real {
        self.pieces
            .iter()
            .map(|p| {
                let d = p.duration();
                let mut b = p.bezier();
                for _ in 0..order {
                    b = b.derivative(d);
                }
                b.max_norm_upper(LIMIT_TOLERANCE)
            })
            .fold(0.0, Real::max)
    }

    /// Certified highest speed (units/s).
    #[must_use]
    pub fn max_speed(&self) -> Real {
        self.max_derivative(1)
    }

    /// The largest jump of velocity anywhere: at the first piece's start (from rest), between
    /// consecutive pieces, and at the last piece's end (to rest). Zero up to rounding for every
    /// trajectory built here.
    #[must_use]
    pub fn max_velocity_jump(&self) -> Real {
        let (Some(first), Some(last)) = (self.pieces.first(), self.pieces.last()) else { return 0.0 };
        let mut jump: Real = first.velocity(first.t0).length().max(last.velocity(last.t1).length());
        for w in self.pieces.windows(2) {
            jump = jump.max(w[0].velocity(w[0].t1).distance(w[1].velocity(w[1].t0)));
        }
        jump
    }

    /// The largest jump of position between consecutive pieces (and from the start to the
    /// first piece). Zero up to rounding.
    #[must_use]
    pub fn max_position_gap(&self) -> Real {
        let mut gap: Real = self.pieces.first().map_or(0.0, |p| p.position(p.t0).distance(self.start));
        for w in self.pieces.windows(2) {
            gap = gap.max(w[0].end_position().distance(w[1].position(w[1].t0)));
        }
        gap
    }

    /// The trajectory's knots: `(time, position)` at its start, at every boundary between
    /// pieces and at its end (the start time is the start delay).
    #[must_use]
    pub fn knots(&self) -> Vec<(Real, Vec3)> {
        let mut out = vec![(self.start_delay_s, self.start)];
        out.extend(self.pieces.iter().map(|p| (p.t1, p.end_position())));
        out
    }

    /// Samples `(time, position, velocity)` every `1 / rate_hz` seconds from 0 to the end time
    /// (the end time itself is always the last sample).
    #[must_use]
    pub fn sample(&self, rate_hz: Real, end_time_s: Real) -> Vec<(Real, Vec3, Vec3)> {
        let dt = 1.0 / rate_hz;
        let end = end_time_s.max(0.0);
        let count = (end / dt).floor() as usize;
        let mut out: Vec<(Real, Vec3, Vec3)> =
            (0..=count).map(|k| k as Real * dt).map(|t| (t, self.position(t), self.velocity(t))).collect();
        if out.last().is_some_and(|s| end - s.0 > 1e-9 * dt) {
            out.push((end, self.position(end), self.velocity(end)));
        }
        out
    }

    /// Whether every number in it is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.start.is_finite() && self.start_delay_s.is_finite() && self.pieces.iter().all(Piece::is_finite)
    }
}
