//! Number and table formatting shared by every subcommand: human tables get fixed-point or short
//! scientific numbers, CSV gets the shortest round-trip representation, and the two markers below
//! keep "not requested" and "no value" apart.

/// Marker for a quantity that was not requested.
pub const NOT_REQUESTED: &str = "-";
/// Marker for a requested quantity that has no value (no plateau, broken down, ...).
pub const NO_VALUE: &str = "none";

/// A number for people: `digits` significant digits, fixed-point for 1e-3 <= |x| < 1e6,
/// otherwise short scientific (`3.20e-5`); zero prints as `0`.
pub fn num(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let digits = digits.max(1);
    let ax = x.abs();
    if (1e-3..1e6).contains(&ax) {
        let mag = ax.log10().floor() as i32;
        let decimals = (digits as i32 - 1 - mag).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.prec$e}", prec = digits - 1)
    }
}

/// A value with its error bar, the value rounded to the error's second significant digit:
/// `1.61890 +- 5.7e-4`.
pub fn with_err(x: f64, err: f64) -> String {
    if !(err.is_finite() && err > 0.0 && x.is_finite()) {
        return num(x, 8);
    }
    let decimals = (1 - err.log10().floor() as i32).clamp(0, 15) as usize;
    format!("{x:.decimals$} +- {}", num(err, 2))
}

/// A statistical value with its one standard error ([`with_err`]), or the value alone (6
/// significant digits) when it has no bar.
pub fn pm(e: &sonine::uncertainty::Statistic) -> String {
    match e.error {
        Some(err) => with_err(e.value, err.get()),
        None => num(e.value, 6),
    }
}

/// [`with_err`] with at most `max_decimals` decimals in the value (for table columns: an error
/// bar far below the last printed digit then only means the digits shown are all correct).
pub fn value_err(x: f64, err: f64, max_decimals: usize) -> String {
    if !(err.is_finite() && err > 0.0 && x.is_finite()) {
        return num(x, 8);
    }
    let decimals = (1 - err.log10().floor() as i32).clamp(0, max_decimals as i32) as usize;
    format!("{x:.decimals$} +- {}", num(err, 2))
}

/// A number for CSV and machines: the shortest representation that reads back to the same f64
/// (never `1.2e0`-style exponents for ordinary magnitudes).
pub fn csv_num(x: f64) -> String {
    format!("{x}")
}

/// One verdict for people: `name: status value +- error`, the reason on the next line.
pub fn verdict_lines<Q>(name: &str, v: &sonine::verdict::Verdict<Q>) -> String {
    let val = match (v.value, v.error) {
        (Some(x), Some(e)) => with_err(x, e),
        _ => NO_VALUE.into(),
    };
    format!("{name:>6}: {:<11} {val}\n        {}", v.status, v.reason)
}

/// An optional number for CSV: empty when absent.
pub fn csv_opt(x: Option<f64>) -> String {
    x.map(csv_num).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn human_numbers() {
        assert_eq!(num(-0.2995156620361203, 7), "-0.2995157");
        assert_eq!(num(1.2656418174, 6), "1.26564");
        assert_eq!(num(3.2e-5, 2), "3.2e-5");
        assert_eq!(num(0.0, 4), "0");
        assert_eq!(with_err(1.6189123, 5.7e-4), "1.61891 +- 5.7e-4");
        assert_eq!(csv_num(1.2656418174), "1.2656418174");
        assert_eq!(
            value_err(1.0252181680, 1.7e-11, 9),
            "1.025218168 +- 1.7e-11"
        );
        assert_eq!(value_err(0.827, 1.2, 9), "0.8 +- 1.2");
    }
}
