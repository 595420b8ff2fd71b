//! Reported times: step `k` happens at `t_k = k dt` seconds, printed without floating-point
//! noise.
//!
//! A scenario's `dt` is a decimal (`0.05`), stored as the nearest double
//! (`0.05000000000000000277...`). Any product with that double, even a single correctly
//! rounded `k * dt`, carries the stored error: `378 * 0.05` gives `18.900000000000002`. The
//! clock instead finds the decimal that `dt` stands for, `dt = m / 10^e` with the smallest `e`
//! (`0.05 = 5 / 10^2`: the shortest decimal, what the user wrote), and computes
//! `t_k = (k m) / 10^e`: an exact integer divided by an exact power of ten, one correctly
//! rounded division, so `t_k` is the double nearest to the exact decimal `k m 10^-e` and prints
//! as that decimal (`1890 / 100 = 18.9`). It differs from `k * dt` by at most a few ulps.
//!
//! Where that is not possible (a `dt` with more than 15 decimals, such as `1/3`, or
//! `k m >= 2^53`), the clock falls back to `k * dt`. The planner's own clock (moving obstacles,
//! a formation's leader) is unchanged: these are the times of the report, the recorded frames
//! and what is built on them.

use crate::math::Real;

/// Largest integer below which every integer is exactly representable (`2^53`).
const EXACT_INTEGERS: u64 = 1 << 53;

/// Most decimals of a `dt` the clock recognises.
const MAX_DECIMALS: i32 = 15;

/// The time of each step, as a clean decimal.
///
/// ```
/// use swarmfield::sim::StepClock;
/// let clock = StepClock::new(0.05);
/// assert_eq!(clock.time_s(378), 18.9);
/// assert_eq!(378.0 * 0.05, 18.900000000000002);
/// // No decimal behind 1/3: the plain product.
/// assert_eq!(StepClock::new(1.0 / 3.0).time_s(7), 7.0 * (1.0 / 3.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepClock {
    dt: Real,
    /// `dt = units / scale` exactly after rounding, with `scale = 10^e`.
    decimal: Option<(u64, Real)>,
}

impl StepClock {
    /// The clock of steps of `dt` seconds.
    #[must_use]
    pub fn new(dt: Real) -> Self {
        let decimal = (0..=MAX_DECIMALS).find_map(|e| {
            let scale = Real::powi(10.0, e);
            let units = (dt * scale).round();
            let exact = units > 0.0 && units < EXACT_INTEGERS as Real && units / scale == dt;
            // `units` is a positive integer below 2^53 here, so the conversion is exact.
            exact.then_some((units as u64, scale))
        });
        Self { dt, decimal }
    }

    /// The step length (s).
    #[must_use]
    pub fn dt(&self) -> Real {
        self.dt
    }

    /// The time of step `steps` (s): `steps x dt` as a clean decimal (see the module docs).
    #[must_use]
    pub fn time_s(&self, steps: usize) -> Real {
        if let Some((units, scale)) = self.decimal
            && let Some(total) = (steps as u64).checked_mul(units)
            && total < EXACT_INTEGERS
        {
            return total as Real / scale;
        }
        steps as Real * self.dt
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shortest decimal of a double, as Rust prints it.
    fn printed(x: Real) -> String {
        format!("{x}")
    }

    #[test]
    fn times_print_as_the_decimal_product() {
        // Every dt with up to 4 decimals, over many step counts: the time prints as the exact
        // decimal k * dt, computed here in integers.
        for units in 1..=2000u64 {
            for decimals in 1..=4u32 {
                let scale = 10u64.pow(decimals);
                let dt: Real =
                    format!("{}.{:0width$}", units / scale, units % scale, width = decimals as usize).parse().unwrap();
                let clock = StepClock::new(dt);
                for k in [1u64, 3, 7, 99, 378, 1001, 19_999, 1_000_003] {
                    let exact = k * units;
                    let want: Real = format!("{}.{:0width$}", exact / scale, exact % scale, width = decimals as usize)
                        .parse()
                        .unwrap();
                    let got = clock.time_s(k as usize);
                    assert_eq!(got, want, "dt {dt}, step {k}");
                    // Never far from the plain product.
                    let product = k as Real * dt;
                    assert!((got - product).abs() <= 4.0 * Real::EPSILON * product, "{got} vs {product}");
                }
            }
        }
    }

    #[test]
    fn the_paper_step_count_prints_18_9() {
        assert_eq!(printed(StepClock::new(0.05).time_s(378)), "18.9");
        assert_eq!(printed(StepClock::new(0.05).time_s(98)), "4.9");
        assert_eq!(StepClock::new(0.05).time_s(0), 0.0);
    }

    #[test]
    fn no_decimal_or_too_many_units_falls_back_to_the_product() {
        let third = 1.0 / 3.0;
        assert_eq!(StepClock::new(third).time_s(3), 3.0 * third);
        // 2^53 / 10 steps of 0.1 would need an integer beyond 2^53.
        let k = (EXACT_INTEGERS / 10 + 1) as usize;
        assert_eq!(StepClock::new(0.1).time_s(k), k as Real * 0.1);
        // A huge step count never overflows.
        assert!(StepClock::new(0.05).time_s(usize::MAX).is_finite());
    }
}
