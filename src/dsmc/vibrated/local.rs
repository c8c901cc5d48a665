//! Local analysis of a vibrated-gas profile on plain cell values: the gas at the wall, the
//! local Knudsen numbers, and the mu* estimators at the temperature minimum with their
//! resolution-adaptive windows. Everything here works on a [`CellProfile`] (cell centres
//! z_c = (c + 1/2) dz, simulation units m = g = sigma = 1), so that the same code runs on the
//! simulated cells (block by block, for the jackknife) and on synthetic data, e.g. a
//! Navier-Stokes profile with noise (tests/dsmc_vibrated.rs).
//!
//! **Mean free path.** l = 1/(c_d n sigma^(d-1)), c_2 = 2 sqrt 2 (disks), c_3 = sqrt 2 pi
//! (spheres) ([`mfp_constant`]). Pressure balance makes p = n T the weight of the column above,
//! so with the local scale height h = T/(m g) the Knudsen number is Kn_p = l/h = m g/(c_d n T)
//! (physics notes section 15). The gradient Knudsen numbers are l/h_n = l |n'|/n,
//! l/h_T = l |T'|/T, l/h_q = l |q'|/|q|; at the temperature minimum, where T' = 0, the
//! temperature's scale is its curvature: l/h_T = l sqrt(|T''|/T).
//!
//! **The gas at the wall** ([`wall_values`]): T and q_z extrapolated to z = 0 by a least-squares
//! quadratic over the cells below one mean free path of the lowest cell's gas (at least
//! [`WALL_MIN_CELLS`] cells). The fit range is fixed in length, not in cells, so the
//! extrapolated values do not move with dz (T of the lowest cell does: the wall's Knudsen layer
//! is steep). In the steady state the energy flux through z = 0 is the power injected by the
//! wall, so q_z(0) per unit area equals it: a check the run makes on itself.
//!
//! **mu* at the minimum** ([`MinimumPlan`]): three estimators over windows of the coldest cell
//! +- w cells,
//! - *local*: z_m and T_m from a least-squares cubic in z fitted to T, q(z_m) from a cubic
//!   fitted to ln q; mu* = q(z_m)/(kappa0(T_m) m g), kappa0(T) = kappa~0 sqrt(2T/m)/sigma^(d-1);
//! - *band*: the seed's (5.2), q/(kappa0(T) m g) = mu* - (kappa* - mu*) T'/(m g), a straight line
//!   in T' (central differences) whose intercept is mu*; it uses the momentum balance
//!   n' = -n (m g + T')/T of an isotropic pressure;
//! - *gradients*: q/kappa0(T) = -kappa* T' - mu* (T/n) n' fitted with two slopes and no
//!   intercept, the law q = -kappa T' - mu n' itself with the measured n' (no pressure balance):
//!   mu* is the slope against n' at fixed T'.
//!
//! The window rule adapts to the resolution: with h = min(h_n, h_q) the shortest local scale
//! height at the coldest cell (from the log-differences of n and q over +-2 cells), the
//! half-widths are w = clamp(round(f h/dz), [`MIN_HALF`], [`MAX_HALF`]) for f in
//! [`WINDOW_FRACTIONS`]. The main estimate is the local one at f = 1; the spread of the three
//! estimators over the three windows, (max - min)/2, is the systematic error of the
//! extraction, the `estimator_spread` part of the printed bar ([`super::mu_star_bar`]:
//! spread + 2 standard errors; the statistical bar alone is kept next to it).

use super::minimum::{coldest_cell, fit_minimum, linear_fit, poly_eval, poly_fit, MinimumIssue};
use crate::error::{Result, SonineError};

/// c_d of the hard-sphere mean free path l = 1/(c_d n sigma^(d-1)): 2 sqrt 2 for disks, sqrt 2 pi
/// for spheres.
pub fn mfp_constant(d: usize) -> Result<f64> {
    match d {
        2 => Ok(2.0 * std::f64::consts::SQRT_2),
        3 => Ok(std::f64::consts::SQRT_2 * std::f64::consts::PI),
        _ => Err(SonineError::InvalidParameter(format!(
            "dimension must be 2 or 3, got {d}"
        ))),
    }
}

/// Fewest cells of the wall extrapolation.
pub const WALL_MIN_CELLS: usize = 4;

/// Window fractions f of the local scale height (module docs).
pub const WINDOW_FRACTIONS: [f64; 3] = [0.5, 1.0, 1.5];

/// Smallest window half-width (cells): a cubic needs at least 4 points, the central differences
/// one more cell on each side.
pub const MIN_HALF: usize = 3;

/// Largest window half-width (cells).
pub const MAX_HALF: usize = 60;

/// Names of the estimators, in the order of [`MuStarValues::by_estimator`].
pub const ESTIMATORS: [&str; 3] = ["local", "band", "gradients"];

/// Cell values of a profile (simulation units; cell c has its centre at (c + 1/2) dz).
#[derive(Clone, Debug, PartialEq)]
pub struct CellProfile {
    /// Cell height.
    pub dz: f64,
    /// n sigma^(d-1) per cell.
    pub n: Vec<f64>,
    /// T per cell.
    pub t: Vec<f64>,
    /// q_z per cell.
    pub q: Vec<f64>,
    /// T_zz/T_xx - 1 per cell (0 for a Navier-Stokes profile at this order).
    pub anisotropy: Vec<f64>,
    /// a2 = <V^4>/(d(d+2) T^2) - 1 per cell.
    pub a2: Vec<f64>,
}

impl CellProfile {
    fn zc(&self, c: usize) -> f64 {
        (c as f64 + 0.5) * self.dz
    }
}

/// T and q_z extrapolated to the wall (module docs); NaN when the fit is singular.
pub fn wall_values(p: &CellProfile, d: usize) -> Result<(f64, f64)> {
    let cd = mfp_constant(d)?;
    let l0 = 1.0 / (cd * p.n.first().copied().unwrap_or(0.0)).max(1e-300);
    let cells = ((l0 / p.dz).ceil() as usize)
        .max(WALL_MIN_CELLS)
        .min(p.n.len());
    let xs: Vec<f64> = (0..cells).map(|c| p.zc(c)).collect();
    let ex = |y: &[f64]| poly_fit::<3>(&xs, &y[..cells]).map_or(f64::NAN, |c| c[0]);
    Ok((ex(&p.t), ex(&p.q)))
}

/// Fixed part of the analysis at the minimum, chosen once from the full data: the coldest cell
/// and the window half-widths of [`WINDOW_FRACTIONS`].
#[derive(Clone, Debug, PartialEq)]
pub struct MinimumPlan {
    /// The coldest cell.
    pub coldest: usize,
    /// The shortest local scale height min(h_n, h_q) at the coldest cell.
    pub scale_height: f64,
    /// Cells per local scale height, h/dz.
    pub cells_per_scale: f64,
    /// Half-widths (cells), one per window fraction.
    pub halves: Vec<usize>,
}

/// mu* from every estimator and window, and the local state at the minimum.
#[derive(Clone, Debug, PartialEq)]
pub struct MuStarValues {
    /// z_m, T_m, q(z_m) of the main window's cubic fits (NaN without a minimum).
    pub z_m: f64,
    /// T_m.
    pub t_m: f64,
    /// q(z_m).
    pub q_m: f64,
    /// n(z_m) (cubic in ln n).
    pub n_m: f64,
    /// `by_estimator[e][w]`: estimator e of [`ESTIMATORS`] over window w of the plan.
    pub by_estimator: [Vec<f64>; 3],
    /// kappa* of the band and gradient fits at the main window.
    pub kappa_band: f64,
    /// kappa* of the gradient fit.
    pub kappa_gradients: f64,
    /// Kn_p = 1/(c_d n T) at z_m.
    pub kn_p: f64,
    /// l |n'|/n at z_m.
    pub kn_n: f64,
    /// l sqrt(|T''|/T) at z_m.
    pub kn_t: f64,
    /// l |q'|/q at z_m.
    pub kn_q: f64,
    /// T_zz/T_xx - 1 at z_m.
    pub anisotropy: f64,
    /// a2 at z_m.
    pub a2: f64,
}

impl MuStarValues {
    /// (max - min)/2 over every finite estimate (NaN when fewer than two).
    pub fn systematic(&self) -> f64 {
        let v: Vec<f64> = self
            .by_estimator
            .iter()
            .flatten()
            .cloned()
            .filter(|x| x.is_finite())
            .collect();
        if v.len() < 2 {
            return f64::NAN;
        }
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (hi - lo)
    }
}

/// Index of the main window (f = 1) in [`WINDOW_FRACTIONS`].
pub const MAIN_WINDOW: usize = 1;

impl MinimumPlan {
    /// The coldest cell (among cells up to `top` holding 1% of the densest cell's gas, above the
    /// two lowest) and the window half-widths from the local scale heights there.
    ///
    /// Errors: no interior minimum ([`MinimumIssue`]).
    pub fn new(p: &CellProfile, top: usize) -> std::result::Result<Self, MinimumIssue> {
        let coldest = coldest_cell(&p.n, &p.t, top, p.dz)?;
        let len = p.n.len();
        let (a, b) = (coldest.saturating_sub(2), (coldest + 2).min(len - 1));
        let span = (b - a) as f64 * p.dz;
        let dlog = |y: &[f64]| -> f64 {
            if y[a] > 0.0 && y[b] > 0.0 {
                ((y[b] / y[a]).ln() / span).abs()
            } else {
                f64::NAN
            }
        };
        let inv = dlog(&p.n).max(dlog(&p.q));
        let h = if inv.is_finite() && inv > 0.0 {
            1.0 / inv
        } else {
            f64::INFINITY
        };
        let cells_per_scale = h / p.dz;
        let halves = WINDOW_FRACTIONS
            .iter()
            .map(|f| {
                let w = (f * cells_per_scale).round();
                if w.is_finite() {
                    (w as usize).clamp(MIN_HALF, MAX_HALF)
                } else {
                    MAX_HALF
                }
            })
            .collect();
        Ok(MinimumPlan {
            coldest,
            scale_height: h,
            cells_per_scale,
            halves,
        })
    }

    /// Cells of the window of half-width w (kept inside 1..len-2 for the central differences).
    pub fn cells(&self, w: usize, len: usize) -> Vec<usize> {
        let a = self.coldest.saturating_sub(w).max(1);
        let b = (self.coldest + w).min(len.saturating_sub(2)).max(a);
        (a..=b).collect()
    }

    /// The minimum of the main window's cubic fits.
    ///
    /// Errors: [`MinimumIssue`] when the fit has no minimum inside the window.
    pub fn minimum(&self, p: &CellProfile) -> std::result::Result<(f64, f64, f64), MinimumIssue> {
        let cells = self.cells(self.halves[MAIN_WINDOW], p.n.len());
        let m = fit_on(p, &cells, self.coldest)?;
        Ok((m.z, m.t, m.q))
    }

    /// Every estimator over every window, and the local state at the minimum (module docs).
    pub fn measure(&self, p: &CellProfile, d: usize, kt0: f64) -> MuStarValues {
        let cd = mfp_constant(d).unwrap_or(f64::NAN);
        let len = p.n.len();
        let k0 = |t: f64| kt0 * (2.0 * t).sqrt();
        let mut by: [Vec<f64>; 3] = Default::default();
        let mut kappas = [[f64::NAN; 2]; 3];
        for (wi, &w) in self.halves.iter().enumerate() {
            let cells = self.cells(w, len);
            let local = fit_on(p, &cells, self.coldest)
                .map(|m| m.q / k0(m.t))
                .unwrap_or(f64::NAN);
            let (band, kb) = band_fit(p, &cells, &k0);
            let (grad, kg) = gradient_fit(p, &cells, &k0);
            by[0].push(local);
            by[1].push(band);
            by[2].push(grad);
            kappas[wi] = [kb, kg];
        }
        let cells = self.cells(self.halves[MAIN_WINDOW], len);
        let nan = MuStarValues {
            z_m: f64::NAN,
            t_m: f64::NAN,
            q_m: f64::NAN,
            n_m: f64::NAN,
            by_estimator: by.clone(),
            kappa_band: kappas[MAIN_WINDOW][0],
            kappa_gradients: kappas[MAIN_WINDOW][1],
            kn_p: f64::NAN,
            kn_n: f64::NAN,
            kn_t: f64::NAN,
            kn_q: f64::NAN,
            anisotropy: f64::NAN,
            a2: f64::NAN,
        };
        let Ok(m) = fit_on(p, &cells, self.coldest) else {
            return nan;
        };
        let centre = p.zc(self.coldest);
        let xs: Vec<f64> = cells.iter().map(|&c| p.zc(c) - centre).collect();
        let x = m.z - centre;
        let cubic = |y: &[f64], log: bool| -> Option<[f64; 4]> {
            let ys: Vec<f64> = cells
                .iter()
                .map(|&c| if log { y[c].ln() } else { y[c] })
                .collect();
            poly_fit::<4>(&xs, &ys)
        };
        let deriv = |c: &[f64; 4], x: f64| c[1] + 2.0 * c[2] * x + 3.0 * c[3] * x * x;
        let second = |c: &[f64; 4], x: f64| 2.0 * c[2] + 6.0 * c[3] * x;
        let (Some(cn), Some(ct)) = (cubic(&p.n, true), cubic(&p.t, false)) else {
            return nan;
        };
        let n_m = poly_eval(&cn, x).exp();
        let l = 1.0 / (cd * n_m);
        let kn_q = cubic(&p.q, true).map_or(f64::NAN, |c| l * deriv(&c, x).abs());
        let at = |y: &[f64]| cubic(y, false).map_or(f64::NAN, |c| poly_eval(&c, x));
        MuStarValues {
            z_m: m.z,
            t_m: m.t,
            q_m: m.q,
            n_m,
            kn_p: 1.0 / (cd * n_m * m.t),
            kn_n: l * deriv(&cn, x).abs(),
            kn_t: l * (second(&ct, x).abs() / m.t).sqrt(),
            kn_q,
            anisotropy: at(&p.anisotropy),
            a2: at(&p.a2),
            ..nan
        }
    }
}

/// Cubic fits at the minimum over `cells` (module docs of `estimators.rs`).
fn fit_on(
    p: &CellProfile,
    cells: &[usize],
    coldest: usize,
) -> std::result::Result<super::minimum::Minimum, MinimumIssue> {
    let zs: Vec<f64> = cells.iter().map(|&c| p.zc(c)).collect();
    let ts: Vec<f64> = cells.iter().map(|&c| p.t[c]).collect();
    let qs: Vec<f64> = cells.iter().map(|&c| p.q[c]).collect();
    fit_minimum(p.zc(coldest), &zs, &ts, &qs)
}

/// Central difference of y at cell c.
fn central(p: &CellProfile, y: &[f64], c: usize) -> f64 {
    (y[c + 1] - y[c - 1]) / (2.0 * p.dz)
}

/// Band estimator (5.2): intercept and kappa* of q/kappa0(T) = mu* - (kappa* - mu*) T'.
fn band_fit(p: &CellProfile, cells: &[usize], k0: &dyn Fn(f64) -> f64) -> (f64, f64) {
    let x: Vec<f64> = cells.iter().map(|&c| central(p, &p.t, c)).collect();
    let y: Vec<f64> = cells.iter().map(|&c| p.q[c] / k0(p.t[c])).collect();
    match linear_fit(&x, &y) {
        Some((a, b)) => (a, a - b),
        None => (f64::NAN, f64::NAN),
    }
}

/// Gradient estimator: q/kappa0(T) = -kappa* T' - mu* (T/n) n', two slopes, no intercept.
/// Returns (mu*, kappa*).
fn gradient_fit(p: &CellProfile, cells: &[usize], k0: &dyn Fn(f64) -> f64) -> (f64, f64) {
    let (mut s11, mut s12, mut s22, mut s1y, mut s2y) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &c in cells {
        let x1 = central(p, &p.t, c);
        let x2 = p.t[c] / p.n[c] * central(p, &p.n, c);
        let y = p.q[c] / k0(p.t[c]);
        s11 += x1 * x1;
        s12 += x1 * x2;
        s22 += x2 * x2;
        s1y += x1 * y;
        s2y += x2 * y;
    }
    let det = s11 * s22 - s12 * s12;
    if !(det.is_finite() && det.abs() > 1e-300) {
        return (f64::NAN, f64::NAN);
    }
    let b1 = (s22 * s1y - s12 * s2y) / det;
    let b2 = (s11 * s2y - s12 * s1y) / det;
    (-b2, -b1)
}

/// Local Knudsen numbers and shape of one point of a binned profile: [Kn_p, l/h_n, l/h_T,
/// l/h_q], from the values (n, T, q) and their z-derivatives (simulation units).
pub fn knudsen(d: usize, v: [f64; 3], dv: [f64; 3]) -> [f64; 4] {
    let cd = mfp_constant(d).unwrap_or(f64::NAN);
    let l = 1.0 / (cd * v[0]);
    [
        1.0 / (cd * v[0] * v[1]),
        l * (dv[0] / v[0]).abs(),
        l * (dv[1] / v[1]).abs(),
        l * (dv[2] / v[2]).abs(),
    ]
}
