//! The uncertainty of a reported coefficient, by kind, and the one rule that combines the kinds
//! into the printed `+-` (docs/verdicts.md, "The printed bar").
//!
//! A value's error has up to five parts, each of one kind:
//!
//! - truncation: the basis-size study's bar ([`Bound`]: a half-width the rules of
//!   [`crate::verdict`] present as a bound);
//! - reference: how far the reference state chi the operator is linearised around is from the
//!   true cooling state ([`Bound`]: the spread against neighbouring references);
//! - rounding: the solves' condition number times the measured rounding per condition ([`Bound`]);
//! - statistical: one standard error of a mean over independent samples ([`StdError`]; for the
//!   full operator, the measured moments' bars of a `moments:` reference propagated);
//! - finite size: the simulation's measured O(1/n) bias ([`Bound`]);
//! - estimator spread: how far different estimators of the same quantity from the same data
//!   disagree, (max - min)/2 over the estimators and fit windows ([`Bound`]; the vibrated gas's
//!   mu* at the temperature minimum, [`crate::dsmc::vibrated`]).
//!
//! The total is
//!
//!   total = truncation + reference + rounding + finite_size + estimator_spread
//!           + [`COVERAGE_FACTOR`] x statistical,
//!
//! the bounds added (each is meant to hold on its own, so their sum holds whatever their signs) and
//! the standard error widened to a two-sided 95 % interval of a normal mean. The total is what every
//! consumer of a coefficient uses (profile, vibrated gas, DSMC comparisons). [`Bound`] and
//! [`StdError`] are different types: a bound cannot be compared with or added to a standard error
//! except through [`Uncertainty::total`].

use serde::Serialize;

/// The factor that turns one standard error into the half-width of a two-sided 95 % interval of
/// a normal mean (1.96, rounded up).
pub const COVERAGE_FACTOR: f64 = 2.0;

/// A deterministic half-width (same units as its value): the rules that made it present the
/// value as lying within +- this bound. Non-negative and finite.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize)]
#[serde(transparent)]
pub struct Bound(f64);

impl Bound {
    /// A bound of half-width `x`; None unless x is finite and >= 0.
    pub fn new(x: f64) -> Option<Self> {
        (x.is_finite() && x >= 0.0).then_some(Bound(x))
    }

    /// The half-width.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl std::ops::Add for Bound {
    type Output = Bound;
    fn add(self, o: Bound) -> Bound {
        Bound(self.0 + o.0)
    }
}

/// One standard error of a statistical estimate (same units as its value). Non-negative and
/// finite.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize)]
#[serde(transparent)]
pub struct StdError(f64);

impl StdError {
    /// A standard error `x`; None unless x is finite and >= 0.
    pub fn new(x: f64) -> Option<Self> {
        (x.is_finite() && x >= 0.0).then_some(StdError(x))
    }

    /// The standard error.
    pub fn get(self) -> f64 {
        self.0
    }

    /// Independent standard errors combined in quadrature.
    pub fn quadrature(parts: impl IntoIterator<Item = StdError>) -> Option<StdError> {
        let mut any = false;
        let s2: f64 = parts
            .into_iter()
            .inspect(|_| any = true)
            .map(|s| s.0 * s.0)
            .sum();
        any.then(|| StdError(s2.sqrt()))
    }
}

/// The parts of a value's error by kind (module docs). A part that does not apply is None; a
/// part that applies but could not be measured is named in `missing` (the total then does not
/// cover it, and says so).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Uncertainty {
    /// The basis-size study's bar.
    pub truncation: Option<Bound>,
    /// The reference state's part.
    pub reference: Option<Bound>,
    /// The solves' rounding part.
    pub rounding: Option<Bound>,
    /// One standard error of the statistical part.
    pub statistical: Option<StdError>,
    /// A simulation's finite-size part.
    pub finite_size: Option<Bound>,
    /// Spread of different estimators of the same quantity from the same data (omitted from the
    /// JSON where it does not apply).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimator_spread: Option<Bound>,
    /// Parts that apply but are not known (for example "reference": the neighbouring reference
    /// states could not be built); empty when the total covers every part.
    pub missing: Vec<String>,
}

impl Uncertainty {
    /// Only a truncation bound.
    pub fn truncation(b: Bound) -> Self {
        Uncertainty {
            truncation: Some(b),
            ..Default::default()
        }
    }

    /// Only a standard error.
    pub fn statistical(s: StdError) -> Self {
        Uncertainty {
            statistical: Some(s),
            ..Default::default()
        }
    }

    /// The printed `+-` (module docs): the bounds added, plus [`COVERAGE_FACTOR`] standard
    /// errors. None when no part is known.
    pub fn total(&self) -> Option<f64> {
        let bounds = [
            self.truncation,
            self.reference,
            self.rounding,
            self.finite_size,
            self.estimator_spread,
        ];
        let any = bounds.iter().any(Option::is_some) || self.statistical.is_some();
        any.then(|| {
            bounds.iter().flatten().map(|b| b.0).sum::<f64>()
                + self.statistical.map_or(0.0, |s| COVERAGE_FACTOR * s.0)
        })
    }

    /// Whether every part that applies is known (nothing in `missing`).
    pub fn complete(&self) -> bool {
        self.missing.is_empty()
    }
}

/// A statistical estimate: a mean over independent samples (replicas, blocks) with one standard
/// error. `error: None` says there is no bar (fewer than two independent samples), never "zero
/// error". It is the one statistical value type of the crate (simulations, measured tables); a
/// deterministic bar is a [`Bound`], and the two meet only in [`Uncertainty`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Statistic {
    /// The value.
    pub value: f64,
    /// One standard error (same units as the value); None when there is none.
    pub error: Option<StdError>,
}

impl Statistic {
    /// A value with a standard error `e`; the bar is None unless e is finite and >= 0.
    pub fn new(value: f64, e: f64) -> Self {
        Self {
            value,
            error: StdError::new(e),
        }
    }

    /// A value without a bar (a single sample).
    pub fn without_bar(value: f64) -> Self {
        Self { value, error: None }
    }

    /// The standard error as a number (None without a bar).
    pub fn stderr(&self) -> Option<f64> {
        self.error.map(StdError::get)
    }

    /// |value - x| <= k standard errors (false without a bar).
    pub fn covers(&self, x: f64, k: f64) -> bool {
        self.error
            .is_some_and(|e| (self.value - x).abs() <= k * e.get())
    }

    /// Relative standard error error/|value| (None without a bar or at value 0).
    pub fn relative(&self) -> Option<f64> {
        self.stderr()
            .filter(|_| self.value != 0.0)
            .map(|e| e / self.value.abs())
    }

    /// As an [`Uncertainty`] with only its statistical part (None without a bar).
    pub fn uncertainty(&self) -> Option<Uncertainty> {
        self.error.map(Uncertainty::statistical)
    }
}

/// A reported value with its uncertainty and the total bar ([`Uncertainty::total`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Measured {
    /// The value.
    pub value: f64,
    /// The printed `+-`: [`Uncertainty::total`] of `parts`.
    pub total: f64,
    /// The parts by kind.
    pub parts: Uncertainty,
}

impl Measured {
    /// A value with its parts; None when no part is known (a value without any bar is not a
    /// measurement) or the value is not finite.
    pub fn new(value: f64, parts: Uncertainty) -> Option<Self> {
        let total = parts.total()?;
        value.is_finite().then_some(Measured {
            value,
            total,
            parts,
        })
    }

    /// |value - x| <= total.
    pub fn contains(&self, x: f64) -> bool {
        (self.value - x).abs() <= self.total
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_statistic_covers_only_with_a_bar() {
        assert!(Statistic::new(1.0, 0.1).covers(1.05, 1.0));
        assert!(!Statistic::new(1.0, 0.1).covers(1.2, 1.0));
        assert!(!Statistic::without_bar(1.0).covers(1.0, 1.0));
        assert!(Statistic::new(1.0, f64::NAN).error.is_none());
        assert_eq!(Statistic::new(-2.0, 0.1).relative(), Some(0.05));
        assert_eq!(Statistic::new(0.0, 0.1).relative(), None);
    }

    #[test]
    fn total_adds_bounds_and_two_standard_errors() {
        let u = Uncertainty {
            truncation: Bound::new(1e-3),
            reference: Bound::new(2e-3),
            rounding: Bound::new(1e-12),
            statistical: StdError::new(5e-4),
            finite_size: None,
            estimator_spread: Bound::new(3e-4),
            missing: vec![],
        };
        let t = u.total().unwrap();
        assert!((t - (1e-3 + 2e-3 + 1e-12 + 3e-4 + 2.0 * 5e-4)).abs() < 1e-15);
        assert!(u.complete());
        assert_eq!(Uncertainty::default().total(), None);
        assert!(Measured::new(1.0, Uncertainty::default()).is_none());
        let m = Measured::new(1.0, u).unwrap();
        assert!(m.contains(1.0 + 0.99 * t) && !m.contains(1.0 + 1.01 * t));
    }

    #[test]
    fn parts_are_validated_and_combined() {
        assert!(Bound::new(-1.0).is_none() && Bound::new(f64::NAN).is_none());
        assert!(StdError::new(f64::INFINITY).is_none());
        let q = StdError::quadrature([StdError::new(3.0).unwrap(), StdError::new(4.0).unwrap()]);
        assert_eq!(q.unwrap().get(), 5.0);
        assert_eq!(StdError::quadrature([]), None);
        assert_eq!(
            (Bound::new(1.0).unwrap() + Bound::new(2.0).unwrap()).get(),
            3.0
        );
    }
}
