//! Scalar and vector types used everywhere in the crate, and a few small helpers.
//!
//! All geometry is in `f64` ([`Real`]) with [`Vec3`] = [`glam::DVec3`]; no other module names a
//! float type directly. World units are whatever the scenario uses (metres in our examples);
//! times are seconds.

/// The scalar type of the crate.
pub type Real = f64;

/// A 3D vector or point, in world units.
pub type Vec3 = glam::DVec3;

/// Returns `v` scaled down so that its length is at most `max_len` (`max_len >= 0`).
///
/// Vectors shorter than `max_len` are returned unchanged; a non-finite `v` becomes zero so
/// that nothing non-finite ever leaves a limiter.
///
/// ```
/// use swarmfield::math::{clamp_length, Vec3};
/// let v = clamp_length(Vec3::new(3.0, 4.0, 0.0), 1.0);
/// assert!((v.length() - 1.0).abs() < 1e-12);
/// ```
#[must_use]
pub fn clamp_length(v: Vec3, max_len: Real) -> Vec3 {
    if !v.is_finite() {
        return Vec3::ZERO;
    }
    let len_sq = v.length_squared();
    if len_sq > max_len * max_len { v * (max_len / len_sq.sqrt()) } else { v }
}

/// Unit vector along `v`, or `fallback` when `v` is (nearly) zero or not finite.
///
/// ```
/// use swarmfield::math::{unit_or, Vec3};
/// assert_eq!(unit_or(Vec3::ZERO, Vec3::Z), Vec3::Z);
/// assert_eq!(unit_or(Vec3::new(0.0, 2.0, 0.0), Vec3::Z), Vec3::Y);
/// ```
#[must_use]
pub fn unit_or(v: Vec3, fallback: Vec3) -> Vec3 {
    unit_of_length_or_else(v, v.length(), || fallback)
}

/// [`unit_or`] for a caller that has already taken `len = v.length()` (bit for bit the same),
/// the fallback made only when it is needed.
///
/// ```
/// use swarmfield::math::{unit_or, unit_of_length_or_else, Vec3};
/// let v = Vec3::new(0.3, -2.0, 1.1);
/// assert_eq!(unit_of_length_or_else(v, v.length(), || Vec3::Z), unit_or(v, Vec3::Z));
/// ```
#[must_use]
#[inline]
pub fn unit_of_length_or_else(v: Vec3, len: Real, fallback: impl FnOnce() -> Vec3) -> Vec3 {
    if len > 1e-300 && len.is_finite() { v / len } else { fallback() }
}

/// Any unit vector orthogonal to the unit vector `n`.
///
/// ```
/// use swarmfield::math::{any_orthogonal, Vec3};
/// let n = Vec3::new(1.0, 2.0, 3.0).normalize();
/// assert!(any_orthogonal(n).dot(n).abs() < 1e-12);
/// ```
#[must_use]
pub fn any_orthogonal(n: Vec3) -> Vec3 {
    n.any_orthonormal_vector()
}

/// Closest point parameter `t` in `[0, 1]` on the segment `a + t (b - a)` to the point `p`.
///
/// ```
/// use swarmfield::math::{segment_closest_t, Vec3};
/// let t = segment_closest_t(Vec3::ZERO, Vec3::X * 2.0, Vec3::new(1.0, 1.0, 0.0));
/// assert!((t - 0.5).abs() < 1e-12);
/// ```
#[must_use]
pub fn segment_closest_t(a: Vec3, b: Vec3, p: Vec3) -> Real {
    let ab = b - a;
    let len_sq = ab.length_squared();
    if len_sq <= 0.0 {
        return 0.0;
    }
    ((p - a).dot(ab) / len_sq).clamp(0.0, 1.0)
}

/// Minimum over `s` in `[0, 1]` of `|d0 + s (d1 - d0)|`: the closest approach of two points that
/// move linearly during one step, given their offsets `d0` at its start and `d1` at its end.
///
/// ```
/// use swarmfield::math::{closest_approach, Vec3};
/// // Two drones swapping places along x pass through each other half-way.
/// let d = closest_approach(Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0));
/// assert!(d.abs() < 1e-12);
/// ```
#[must_use]
pub fn closest_approach(d0: Vec3, d1: Vec3) -> Real {
    let t = segment_closest_t(d0, d1, Vec3::ZERO);
    d0.lerp(d1, t).length()
}
