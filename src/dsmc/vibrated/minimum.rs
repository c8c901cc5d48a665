//! The temperature minimum of a binned profile: the coldest cell with enough gas
//! ([`coldest_cell`]; at the edge of that range T has no interior minimum, which is reported,
//! never fitted), the least-squares fits used there ([`linear_fit`], [`poly_fit`],
//! [`poly_eval`]), and the minimum of a cubic fit of T that must lie inside the fitted cells
//! ([`fit_minimum`]). Why no minimum was measured is a [`MinimumIssue`].

use serde::Serialize;

/// Why no temperature minimum (and so no mu*) was measured.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum MinimumIssue {
    /// No cell above the two lowest holds at least 1% of the densest cell's gas.
    NoGas,
    /// The coldest cell is the lowest or the highest of the cells searched: T has no interior
    /// minimum (it rises from the wall, or still falls where the gas ends).
    AtEdge {
        /// Centre of the coldest cell.
        z: f64,
    },
    /// The least-squares cubic is singular (too few cells, or degenerate data).
    SingularFit,
    /// The cubic has no minimum: T' = 0 has no real root with T'' > 0.
    NoStationaryPoint,
    /// The minimum of the cubic lies outside the cells it was fitted over.
    OutsideWindow {
        /// Height of the cubic's minimum.
        z: f64,
        /// Lowest fitted cell centre.
        lo: f64,
        /// Highest fitted cell centre.
        hi: f64,
    },
}

impl MinimumIssue {
    /// One sentence for a verdict.
    pub fn describe(&self) -> String {
        match self {
            MinimumIssue::NoGas => {
                "no temperature minimum: no cell above the two lowest holds 1% of the densest cell's gas".into()
            }
            MinimumIssue::AtEdge { z } => format!(
                "no interior temperature minimum: the coldest cell (z = {z:.4}) is at the edge of the gas"
            ),
            MinimumIssue::SingularFit => {
                "no temperature minimum: the cubic fit of T is singular".into()
            }
            MinimumIssue::NoStationaryPoint => {
                "no temperature minimum: the cubic fit of T has no minimum".into()
            }
            MinimumIssue::OutsideWindow { z, lo, hi } => format!(
                "no temperature minimum: the cubic fit's minimum z = {z:.4} lies outside the fitted cells [{lo:.4}, {hi:.4}]"
            ),
        }
    }
}

/// The temperature minimum of a fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Minimum {
    /// Height z_m.
    pub z: f64,
    /// T(z_m).
    pub t: f64,
    /// q_z(z_m).
    pub q: f64,
}

/// The coldest cell c in 2..top among those with at least 1% of the largest count and a finite
/// T. Errors: [`MinimumIssue::NoGas`] when there is none, [`MinimumIssue::AtEdge`] when it is the
/// first or last such cell (no interior minimum).
pub(super) fn coldest_cell(
    counts: &[f64],
    t: &[f64],
    top: usize,
    dz: f64,
) -> Result<usize, MinimumIssue> {
    let cmax = counts.iter().cloned().fold(0.0, f64::max);
    let usable: Vec<usize> = (2..top.min(counts.len()))
        .filter(|&c| counts[c] >= 0.01 * cmax && t[c].is_finite())
        .collect();
    let mut imin: Option<usize> = None;
    for &c in &usable {
        match imin {
            None => imin = Some(c),
            Some(m) if t[c] < t[m] => imin = Some(c),
            _ => {}
        }
    }
    let m = imin.ok_or(MinimumIssue::NoGas)?;
    if Some(&m) == usable.first() || Some(&m) == usable.last() {
        return Err(MinimumIssue::AtEdge {
            z: (m as f64 + 0.5) * dz,
        });
    }
    Ok(m)
}

/// Least-squares line y = a + b x.
pub(super) fn linear_fit(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    if x.len() < 2 {
        return None;
    }
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    if sxx.is_nan() || sxx <= 0.0 {
        return None;
    }
    let b = sxy / sxx;
    Some((my - b * mx, b))
}

/// Least-squares polynomial y = sum_k c_k x^k, k < K (x centred by the caller), by Gaussian
/// elimination with partial pivoting on the normal equations.
pub(super) fn poly_fit<const K: usize>(x: &[f64], y: &[f64]) -> Option<[f64; K]> {
    if x.len() < K {
        return None;
    }
    let mut m = [[0.0; 9]; K];
    for (&xi, &yi) in x.iter().zip(y) {
        let mut p = [1.0; K];
        for k in 1..K {
            p[k] = p[k - 1] * xi;
        }
        for i in 0..K {
            for j in 0..K {
                m[i][j] += p[i] * p[j];
            }
            m[i][K] += p[i] * yi;
        }
    }
    for col in 0..K {
        let piv = (col..K).max_by(|&p, &q| m[p][col].abs().total_cmp(&m[q][col].abs()))?;
        m.swap(col, piv);
        if m[col][col].is_nan() || m[col][col].abs() <= 1e-300 {
            return None;
        }
        for row in 0..K {
            if row != col {
                let f = m[row][col] / m[col][col];
                for k in col..=K {
                    m[row][k] -= f * m[col][k];
                }
            }
        }
    }
    Some(std::array::from_fn(|k| m[k][K] / m[k][k]))
}

pub(super) fn poly_eval<const K: usize>(c: &[f64; K], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, ck| acc * x + ck)
}

/// Temperature minimum from cubic fits over the cells at heights `zs` (fitted in x = z - centre):
/// the root of T'(x) = 0 nearest to the centre with T'' > 0, T there, and q from a cubic fit of
/// ln q (of q when some q <= 0).
///
/// Errors: a singular fit, no root with T'' > 0, or a root outside [min zs, max zs] (the fit
/// says nothing beyond the cells it was fitted over).
pub(super) fn fit_minimum(
    centre: f64,
    zs: &[f64],
    ts: &[f64],
    qs: &[f64],
) -> Result<Minimum, MinimumIssue> {
    let xs: Vec<f64> = zs.iter().map(|z| z - centre).collect();
    let ct = poly_fit::<4>(&xs, ts).ok_or(MinimumIssue::SingularFit)?;
    // T'(x) = c1 + 2 c2 x + 3 c3 x^2
    let (a, b, c) = (3.0 * ct[3], 2.0 * ct[2], ct[1]);
    let roots: Vec<f64> = if a.abs() < 1e-14 * b.abs().max(1e-300) {
        vec![-c / b]
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return Err(MinimumIssue::NoStationaryPoint);
        }
        let r = disc.sqrt();
        let q = -0.5 * (b + b.signum() * r);
        vec![q / a, c / q]
    };
    let x = roots
        .into_iter()
        .filter(|&x| x.is_finite() && b + 2.0 * a * x > 0.0)
        .min_by(|p, q| p.abs().total_cmp(&q.abs()))
        .ok_or(MinimumIssue::NoStationaryPoint)?;
    let lo = xs.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if !(lo..=hi).contains(&x) {
        return Err(MinimumIssue::OutsideWindow {
            z: centre + x,
            lo: centre + lo,
            hi: centre + hi,
        });
    }
    let positive = qs.iter().all(|&q| q > 0.0);
    let ly: Vec<f64> = qs
        .iter()
        .map(|&q| if positive { q.ln() } else { q })
        .collect();
    let cq = poly_fit::<4>(&xs, &ly).ok_or(MinimumIssue::SingularFit)?;
    let qf = poly_eval(&cq, x);
    Ok(Minimum {
        z: centre + x,
        t: poly_eval(&ct, x),
        q: if positive { qf.exp() } else { qf },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cubic T with its minimum inside the fitted cells is found exactly; with the same
    /// shape shifted so that the minimum of the cubic lies outside the cells, no minimum is
    /// reported (before, the root outside the window was returned as z_m).
    #[test]
    fn fit_minimum_rejects_a_root_outside_its_window() {
        let zs: Vec<f64> = (0..11).map(|i| 0.1 * i as f64).collect();
        let temperature = |zm: f64| -> Vec<f64> {
            zs.iter()
                .map(|z| 0.3 + 2.0 * (z - zm).powi(2) + 0.5 * (z - zm).powi(3))
                .collect()
        };
        let qs: Vec<f64> = zs.iter().map(|z| 0.2 * (-z).exp()).collect();
        let m = fit_minimum(0.5, &zs, &temperature(0.43), &qs).unwrap();
        assert!((m.z - 0.43).abs() < 1e-9, "{m:?}");
        assert!((m.t - 0.3).abs() < 1e-9);
        // q = 0.2 e^(-z) is fitted exactly enough in ln q by a cubic
        assert!((m.q - 0.2 * (-0.43f64).exp()).abs() < 1e-9);
        match fit_minimum(0.5, &zs, &temperature(1.6), &qs) {
            Err(MinimumIssue::OutsideWindow { z, lo, hi }) => {
                assert!((z - 1.6).abs() < 1e-6 && lo == 0.0 && (hi - 1.0).abs() < 1e-12)
            }
            other => panic!("a minimum outside the fitted cells was accepted: {other:?}"),
        }
        // monotonic T: no stationary point with T'' > 0
        let falling: Vec<f64> = zs.iter().map(|z| 1.0 - 0.5 * z).collect();
        assert!(fit_minimum(0.5, &zs, &falling, &qs).is_err());
    }

    /// A temperature that falls all the way to the top of the gas has no interior minimum:
    /// reported as such, not fitted at the top; a profile with all its gas in the two lowest
    /// cells has no candidate cell: reported, not fitted at the wall (before, the cell index
    /// defaulted to 0).
    #[test]
    fn a_profile_without_interior_minimum_is_reported() {
        let counts = vec![100.0; 30];
        let falling: Vec<f64> = (0..30).map(|c| 1.0 - 0.02 * c as f64).collect();
        assert_eq!(
            coldest_cell(&counts, &falling, 30, 0.1),
            Err(MinimumIssue::AtEdge { z: 2.95 })
        );
        let rising: Vec<f64> = (0..30).map(|c| 0.5 + 0.02 * c as f64).collect();
        assert!(matches!(
            coldest_cell(&counts, &rising, 30, 0.1),
            Err(MinimumIssue::AtEdge { .. })
        ));
        let mut bottom = vec![0.0; 30];
        bottom[0] = 500.0;
        bottom[1] = 400.0;
        assert_eq!(
            coldest_cell(&bottom, &falling, 2, 0.1),
            Err(MinimumIssue::NoGas)
        );
        let dip: Vec<f64> = (0..30).map(|c| (c as f64 - 12.0).powi(2)).collect();
        assert_eq!(coldest_cell(&counts, &dip, 30, 0.1), Ok(12));
    }
}
