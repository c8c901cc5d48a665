//! A number with its error bar: the one value-and-uncertainty type of the crate.
//!
//! Deterministic results (a convergence study's window, a closed form) and statistical ones
//! (a simulation's block or replica mean) are both an [`Estimate`]: the value and an absolute
//! error bar. What the bar means (a bound from the spread of a study, one standard error of a
//! mean) is stated by whoever makes it; `error: None` says there is no bar (a closed form, or
//! a statistic from fewer than two independent samples), never "zero error".

use serde::Serialize;

/// A value with its absolute error bar (same units as the value).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Estimate {
    /// The value.
    pub value: f64,
    /// Absolute error bar; None when there is none (module docs).
    pub error: Option<f64>,
}

impl Estimate {
    /// A value with an error bar.
    pub fn new(value: f64, error: f64) -> Self {
        Self {
            value,
            error: Some(error),
        }
    }

    /// A value without an error bar (a closed form).
    pub fn exact(value: f64) -> Self {
        Self { value, error: None }
    }

    /// |value - x| <= k * error (false without an error bar).
    pub fn covers(&self, x: f64, k: f64) -> bool {
        self.error.is_some_and(|e| (self.value - x).abs() <= k * e)
    }

    /// Relative error bar error/|value| (None without a bar or at value 0).
    pub fn relative(&self) -> Option<f64> {
        self.error
            .filter(|_| self.value != 0.0)
            .map(|e| e / self.value.abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn covers_needs_a_bar() {
        assert!(Estimate::new(1.0, 0.1).covers(1.05, 1.0));
        assert!(!Estimate::new(1.0, 0.1).covers(1.2, 1.0));
        assert!(!Estimate::exact(1.0).covers(1.0, 1.0));
        assert_eq!(Estimate::new(-2.0, 0.1).relative(), Some(0.05));
        assert_eq!(Estimate::new(0.0, 0.1).relative(), None);
    }
}
