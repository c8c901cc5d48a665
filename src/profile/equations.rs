//! The equations of the open vibrated gas: the transport coefficients entering them
//! ([`Parameters`]), where the boundary data are given ([`Boundary`]), a point of a profile
//! ([`Point`]), and the two right-hand sides integrated (`Eq`).
//!
//! In the scaled variables of the module documentation (tildes dropped),
//!
//!   T' = (mu* - q/sqrt(T))/(kappa* - mu*),   q' = -c n^2 T^(3/2),   (n T)' = -n,
//!
//! c = d zeta0/(2 kappa~0). With x = ln m (m the mass above, p = n T = m) and
//! y = ln T + s x, s = mu*/(kappa* - mu*):
//!
//!   dy/dx = q/((kappa* - mu*) sqrt(T)),   dq/dx = c m^2 sqrt(T),   dz/dx = -T,
//!
//! integrated together with the variational equations for d/dq0 of (y, q).

use crate::error::{Result, SonineError};
use crate::model::check_dim;
use crate::ode::Options;
use crate::references::kappa_tilde_0;
use serde::Serialize;

use super::NEGLIGIBLE_MU;

/// Transport coefficients and cooling rate entering the scaled equations (all dimensionless).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Parameters {
    /// Dimension (2 or 3).
    pub d: usize,
    /// Reduced thermal conductivity kappa* = kappa/kappa0.
    pub kappa_star: f64,
    /// Reduced diffusive heat conductivity mu* = n mu/(T kappa0).
    pub mu_star: f64,
    /// Reduced cooling rate zeta0 = zeta_H l/v0 (seed (2.7), or the self-consistent HCS).
    pub zeta0: f64,
}

impl Parameters {
    /// Validated parameters: d in {2, 3}, finite values, zeta0 >= 0, kappa* > mu* >= 0 (mu*
    /// down to -1e-12 kappa* is taken as rounding), s = mu*/(kappa* - mu*) < 4.
    ///
    /// Errors: [`SonineError::InvalidDimension`], [`SonineError::InvalidParameter`] for
    /// non-finite or negative values, [`SonineError::NoSteadyProfile`] when kappa* <= mu* or
    /// s >= 4.
    pub fn new(d: usize, kappa_star: f64, mu_star: f64, zeta0: f64) -> Result<Self> {
        check_dim(d)?;
        if !(kappa_star.is_finite() && mu_star.is_finite() && zeta0.is_finite()) {
            return Err(SonineError::InvalidParameter(format!(
                "profile coefficients must be finite (kappa* = {kappa_star}, mu* = {mu_star}, zeta0 = {zeta0})"
            )));
        }
        if zeta0 < 0.0 || kappa_star <= 0.0 || mu_star < -1e-12 * kappa_star {
            return Err(SonineError::InvalidParameter(format!(
                "profile needs kappa* > 0, mu* >= 0, zeta0 >= 0 (got kappa* = {kappa_star}, mu* = {mu_star}, zeta0 = {zeta0})"
            )));
        }
        if kappa_star <= mu_star {
            return Err(SonineError::NoSteadyProfile(format!(
                "kappa* = {kappa_star} <= mu* = {mu_star}: the effective conductivity kappa* - mu* is not positive"
            )));
        }
        let p = Self {
            d,
            kappa_star,
            mu_star,
            zeta0,
        };
        let s = p.asymptotic_slope();
        if s >= 4.0 {
            return Err(SonineError::NoSteadyProfile(format!(
                "mu*/(kappa* - mu*) = {s:.4} >= 4 (kappa* = {kappa_star}, mu* = {mu_star}): the dissipation above any height diverges, no profile with q -> 0"
            )));
        }
        Ok(p)
    }

    /// Dissipation constant c = d zeta0/(2 kappa~0) of q~' = -c n~^2 T~^(3/2).
    pub fn dissipation(&self) -> f64 {
        let k0 = kappa_tilde_0(self.d).expect("dimension validated");
        self.d as f64 * self.zeta0 / (2.0 * k0)
    }

    /// Slope s = mu*/(kappa* - mu*) of T~(z~) far above the minimum.
    pub fn asymptotic_slope(&self) -> f64 {
        self.mu_star / (self.kappa_star - self.mu_star)
    }

    /// Exponent kappa*/mu* of the density's power-law decay n~ ~ z~^(-kappa*/mu*) far above the
    /// minimum (None when mu* <= [`NEGLIGIBLE_MU`] kappa*: then the power law sets in only at
    /// heights of order kappa*/mu*, and the decay that matters is exponential).
    pub fn density_exponent(&self) -> Option<f64> {
        (self.mu_star > NEGLIGIBLE_MU * self.kappa_star).then(|| self.kappa_star / self.mu_star)
    }
}

/// Where the boundary data are given (scaled units of the wall).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Boundary {
    /// The vibrating wall at z~ = 0: T~ = 1 and n~ = Nz (the column mass).
    Wall {
        /// Column mass Nz = int n sigma^(d-1) dz (particles per unit transverse length or area).
        nz: f64,
    },
    /// An interior height z~ with T~ and n~ given there; q~ -> 0 above (the gas below is not
    /// modelled, e.g. a wall's Knudsen layer).
    Interior {
        /// Height z~.
        z: f64,
        /// T~ at z~.
        temperature: f64,
        /// n~ at z~.
        density: f64,
    },
}

impl Boundary {
    /// (z, T, n) at the lowest point, validated.
    ///
    /// Errors: [`SonineError::InvalidParameter`] for Nz <= 0, T <= 0, n <= 0, z < 0 or
    /// non-finite values.
    pub fn start(&self) -> Result<(f64, f64, f64)> {
        match *self {
            Boundary::Wall { nz } => {
                if !(nz.is_finite() && nz > 0.0) {
                    return Err(SonineError::InvalidParameter(format!(
                        "column mass Nz must be finite and > 0, got {nz}"
                    )));
                }
                Ok((0.0, 1.0, nz))
            }
            Boundary::Interior {
                z,
                temperature,
                density,
            } => {
                if !(z.is_finite() && z >= 0.0) {
                    return Err(SonineError::InvalidParameter(format!(
                        "interior height must be finite and >= 0, got {z}"
                    )));
                }
                if !(temperature.is_finite() && temperature > 0.0) {
                    return Err(SonineError::InvalidParameter(format!(
                        "interior temperature must be finite and > 0, got {temperature}"
                    )));
                }
                if !(density.is_finite() && density > 0.0) {
                    return Err(SonineError::InvalidParameter(format!(
                        "interior density must be finite and > 0, got {density}"
                    )));
                }
                Ok((z, temperature, density))
            }
        }
    }
}

/// One point of a profile (scaled units: z~, T~, n~, q~).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Point {
    /// Height z~ = z m g/T0.
    pub z: f64,
    /// T~ = T/T0.
    pub temperature: f64,
    /// n~ = n sigma^(d-1) T0/(m g).
    pub density: f64,
    /// q~ = q/(kappa0(T0) m g).
    pub heat_flux: f64,
}

/// Constants of the equations, precomputed.
#[derive(Clone, Copy, Debug)]
pub(super) struct Eq {
    pub(super) kappa: f64,
    pub(super) mu: f64,
    /// kappa* - mu*
    pub(super) eff: f64,
    /// c = d zeta0/(2 kappa~0)
    pub(super) c: f64,
    /// s = mu*/(kappa* - mu*)
    pub(super) s: f64,
}

impl Eq {
    pub(super) fn new(p: &Parameters) -> Self {
        Self {
            kappa: p.kappa_star,
            mu: p.mu_star,
            eff: p.kappa_star - p.mu_star,
            c: p.dissipation(),
            s: p.asymptotic_slope(),
        }
    }

    /// Mass-coordinate system in x = ln m, state [y = ln T + s x, q, z, dy/dq0, dq/dq0].
    pub(super) fn mass(&self, x: f64, v: &[f64; 5]) -> [f64; 5] {
        let sq = (0.5 * (v[0] - self.s * x)).exp(); // sqrt(T)
        let e = 1.0 / sq;
        let w = v[1] * e / self.eff;
        let src = self.c * (2.0 * x).exp() * sq;
        [
            w,
            src,
            -sq * sq,
            e * (v[4] - 0.5 * v[1] * v[3]) / self.eff,
            0.5 * src * v[3],
        ]
    }

    /// Height system in z, the original equations T' = (mu* - q/sqrt(T))/(kappa* - mu*),
    /// q' = -c n^2 T^(3/2), n' = -n (1 + T')/T with the quadratures int n dz and
    /// c int n^2 T^(3/2) dz, in the state [ln T, ln n, q/qs, int n dz/ms, c int n^2 T^(3/2)
    /// dz/qs]: logarithms and the scales qs (of q) and ms (of the mass) make the absolute
    /// tolerance of the integrator a relative one, however small n and T become.
    pub(super) fn height(&self, w: &[f64; 5], qs: f64, ms: f64) -> [f64; 5] {
        let (t, n, q) = (w[0].exp(), w[1].exp(), qs * w[2]);
        let sq = t.sqrt();
        let tp = (self.mu - q / sq) / self.eff;
        let e = self.c * n * n * t * sq / qs;
        [tp / t, -(1.0 + tp) / t, -e, n / ms, e]
    }

    /// Whether the state at depth x proves the bottom flux tried too large (the collapse of
    /// the temperature).
    ///
    /// Above x (x' < x) q falls by c int m'^2 sqrt(T) dx', which is at most c m^2 sqrt(T(x))/2
    /// as long as T stays below T(x). So with q_low = q - c m^2 sqrt(T)/2, if
    /// q_low > mu* sqrt(T) = s (kappa* - mu*) sqrt(T), then d ln T/dx = q/((kappa* - mu*)
    /// sqrt(T)) - s stays positive, T keeps falling going up (it reaches 0 at a finite height,
    /// the singularity ahead of the integration), and q(-inf) >= q_low > 0: either way no
    /// solution with q -> 0, and the true q0 is smaller. The condition never holds on a
    /// solution with q(-inf) = 0, so it is a proof, not a floor on T.
    pub(super) fn too_large(&self, x: f64, v: &[f64; 5]) -> bool {
        let sq = (0.5 * (v[0] - self.s * x)).exp();
        v[1] - 0.5 * self.c * (2.0 * x).exp() * sq > self.mu * sq
    }

    /// q(-inf) and its derivative with respect to q0, from the state at depth x.
    pub(super) fn far_flux(&self, x: f64, v: &[f64; 5]) -> (f64, f64) {
        let sq = (0.5 * (v[0] - self.s * x)).exp();
        let tail = self.c * (2.0 * x).exp() * sq / (2.0 - 0.5 * self.s);
        (v[1] - tail, v[4] - 0.5 * tail * v[3])
    }
}

/// Integration options with relative tolerance `rtol` and absolute tolerance 1e-2 rtol.
pub(super) fn options(rtol: f64) -> Options {
    Options {
        rtol,
        atol: rtol * 1e-2,
        ..Options::default()
    }
}
