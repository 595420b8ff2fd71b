//! The goal-distance weight of the modified repulsion (section 2.1), with its gradient.
//!
//! The paper multiplies every repulsive potential by `rho_g^p`. Far from the goal that factor
//! is huge (35 units away with `p = 3` it is about 4e4), which turns the edge of a dense
//! obstacle field into a wall. We bound it: `w = min(rho_g, R)^p`. Below `R` the weight and its
//! gradient `p rho_g^(p-2) (P - G)` are the paper's; beyond `R` the weight is frozen at `R^p` and
//! its gradient is zero, so `F_rep2` vanishes there. The goal stays the global minimum
//! (`U >= 0` everywhere and `U(G) = 0`), and the GNRON fix near the goal is unchanged when `R`
//! exceeds the influence distance. `saturation = None` is the paper's formula exactly.

use crate::math::{Real, Vec3};

/// The goal-distance weight `w(rho_g)` that multiplies the repulsive potentials.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GoalWeight {
    /// `w = 1`: the classical field.
    Unit,
    /// `w = min(rho_g, saturation)^exponent` (`saturation = None`: no bound).
    Power {
        /// The exponent p (>= 1).
        exponent: Real,
        /// The saturation distance R (world units), or `None`.
        saturation: Option<Real>,
    },
}

impl GoalWeight {
    /// Whether this is the classical unit weight.
    #[must_use]
    pub fn is_unit(&self) -> bool {
        matches!(self, Self::Unit)
    }

    /// Weight and its gradient with respect to `P`, given `to_goal = P - G`.
    ///
    /// ```
    /// use swarmfield::field::GoalWeight;
    /// use swarmfield::math::Vec3;
    /// let w = GoalWeight::Power { exponent: 3.0, saturation: Some(5.0) };
    /// let (near, grad) = w.eval(Vec3::new(2.0, 0.0, 0.0));
    /// assert_eq!(near, 8.0);
    /// assert_eq!(grad, Vec3::new(12.0, 0.0, 0.0));
    /// let (far, grad) = w.eval(Vec3::new(10.0, 0.0, 0.0));
    /// assert_eq!((far, grad), (125.0, Vec3::ZERO));
    /// ```
    #[must_use]
    pub fn eval(&self, to_goal: Vec3) -> (Real, Vec3) {
        self.prepared().eval(to_goal)
    }

    /// This weight with its constant part taken once: the weight beyond the saturation, which
    /// a step would otherwise take for every drone that far from its goal.
    pub(crate) fn prepared(self) -> PreparedWeight {
        match self {
            Self::Unit => PreparedWeight::Unit,
            Self::Power { exponent, saturation } => {
                PreparedWeight::Power { exponent, saturation: saturation.map(|cap| (cap, cap.powf(exponent))) }
            }
        }
    }
}

/// A [`GoalWeight`] ready to evaluate: [`GoalWeight::eval`]'s values, bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum PreparedWeight {
    /// `w = 1`.
    Unit,
    /// `w = min(rho_g, R)^p`, with `R` and `R^p` (`None`: no bound).
    Power { exponent: Real, saturation: Option<(Real, Real)> },
}

impl PreparedWeight {
    /// Weight and its gradient with respect to `P`, given `to_goal = P - G`.
    pub(crate) fn eval(&self, to_goal: Vec3) -> (Real, Vec3) {
        match *self {
            Self::Unit => (1.0, Vec3::ZERO),
            Self::Power { exponent, saturation } => {
                let rho_g = to_goal.length();
                if let Some((cap, cap_weight)) = saturation
                    && rho_g >= cap
                {
                    return (cap_weight, Vec3::ZERO);
                }
                if rho_g <= 0.0 {
                    return (0.0, Vec3::ZERO);
                }
                // d/dP rho_g^p = p rho_g^(p-1) (P - G) / rho_g.
                let w = rho_g.powf(exponent);
                let grad = to_goal * (exponent * power_of(rho_g, exponent - 2.0));
                (w, grad)
            }
        }
    }
}

/// `x^e` for `x > 0`: `x.powf(e)`, without the call where its value is known exactly (`x^1 = x`,
/// `x^0 = 1`; the paper's `p = 3` takes `rho_g^1` for the gradient). `powf` returns these
/// exactly too (`pow(x, 0) = 1` by definition, and glibc's `pow`, within 0.52 ulp, has no other
/// double to return for `pow(x, 1)`), so the values are `powf`'s bit for bit.
fn power_of(x: Real, e: Real) -> Real {
    if e == 1.0 {
        x
    } else if e == 0.0 {
        1.0
    } else {
        x.powf(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::DroneRng;

    #[test]
    fn the_exact_powers_are_powfs_bit_for_bit() {
        let mut rng = DroneRng::new(5, 0);
        let mut xs: Vec<Real> = (0..20_000).map(|_| 10f64.powf(-8.0 + 16.0 * rng.uniform())).collect();
        xs.extend((-60..=60).map(|k| 2f64.powi(k)));
        xs.extend([Real::MIN_POSITIVE, 5e-324, Real::MAX, 1.0, 3.0, 5.0]);
        for x in xs {
            for e in [0.0, 1.0, 2.0, 0.5, -1.0] {
                assert_eq!(power_of(x, e).to_bits(), x.powf(e).to_bits(), "{x:e} ^ {e}");
            }
        }
    }

    #[test]
    fn the_prepared_weight_is_the_formula_bit_for_bit() {
        // The formula written out, as `eval` had it before the weight was prepared.
        let formula = |exponent: Real, saturation: Option<Real>, to_goal: Vec3| {
            let rho_g = to_goal.length();
            if let Some(cap) = saturation
                && rho_g >= cap
            {
                return (cap.powf(exponent), Vec3::ZERO);
            }
            if rho_g <= 0.0 {
                return (0.0, Vec3::ZERO);
            }
            (rho_g.powf(exponent), to_goal * (exponent * rho_g.powf(exponent - 2.0)))
        };
        let mut rng = DroneRng::new(9, 0);
        let bits = |(w, g): (Real, Vec3)| (w.to_bits(), g.to_array().map(Real::to_bits));
        for exponent in [1.0, 2.0, 2.5, 3.0, 4.0] {
            for saturation in [None, Some(5.0), Some(0.3)] {
                let weight = GoalWeight::Power { exponent, saturation };
                let prepared = weight.prepared();
                for _ in 0..2_000 {
                    let to_goal =
                        Vec3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5) * 20.0 * rng.uniform();
                    let expected = bits(formula(exponent, saturation, to_goal));
                    assert_eq!(bits(prepared.eval(to_goal)), expected, "p = {exponent}, {saturation:?}, {to_goal}");
                    assert_eq!(bits(weight.eval(to_goal)), expected);
                }
                assert_eq!(bits(prepared.eval(Vec3::ZERO)), bits(formula(exponent, saturation, Vec3::ZERO)));
            }
        }
        assert_eq!(GoalWeight::Unit.prepared().eval(Vec3::X), (1.0, Vec3::ZERO));
    }
}
