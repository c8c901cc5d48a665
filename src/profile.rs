//! Steady Navier-Stokes profile of an open granular gas fluidized by a vibrating bottom wall
//! under gravity (Brey & Ruiz-Montero, "Heat flux in a granular gas", section 5; `docs/profile.md`).
//!
//! Gradients along z only, gravity g along -z. Momentum and energy balance
//! dp/dz = -n m g (p = nT), (2/(n d)) dq/dz + T zeta = 0, with the heat flux of the seed's (4.1)
//! q = -kappa dT/dz - mu dn/dz, kappa = kappa0(T) kappa*, mu = (T kappa0(T)/n) mu*,
//! zeta = zeta0 n sigma^(d-1) v0(T). In the scaled variables z~ = z m g/T0, T~ = T/T0,
//! n~ = n sigma^(d-1) T0/(m g), q~ = q/(kappa0(T0) m g) (T0 the wall temperature):
//!
//!   T~' = (mu* - q~/sqrt(T~))/(kappa* - mu*),   q~' = -c n~^2 T~^(3/2),   (n~ T~)' = -n~,
//!
//! with c = d zeta0/(2 kappa~0), T~(0) = 1, n~(0) = Nz (the column mass int n~ dz~) and
//! q~ -> 0 as z~ -> infinity. (Tildes are dropped below.)
//!
//! Mass coordinate. With m(z) = int_z^inf n dz' the momentum balance integrates to p = nT = m
//! exactly, so n = m/T, and with x = ln m as the independent variable (x decreasing upward):
//!
//!   d ln T/dx = q/((kappa* - mu*) sqrt(T)) - s,   dq/dx = c m^2 sqrt(T),   dz/dx = -T,
//!
//! s = mu*/(kappa* - mu*). The integration runs from the lowest point (x = ln Nz) to a depth
//! x_end where the remaining mass is tiny; y = ln T + s x stays bounded (T grows like m^(-s)
//! above the temperature minimum) and is what is integrated. Below x_end the solution is the
//! asymptotic one (y constant, q -> q(-inf)): q(-inf) = q(x_end) - c m^2 sqrt(T)/(2 - s/2)
//! at x_end, with a relative error of order c m^2/((kappa* - mu*)(2 - s/2)) (made < 1e-15).
//! The condition q(-inf) = 0 fixes q at the bottom; it is found by a bracketed Newton iteration
//! with dq(-inf)/dq(0) from the variational equations. The profile exists only for
//! kappa* > mu* and s < 4 (otherwise the dissipation above any height diverges).
//!
//! Far above the minimum T grows linearly with slope s and n = m/T decays like T^(-kappa*/mu*),
//! i.e. like z^(-kappa*/mu*). At the temperature minimum T' = 0, so q = mu* sqrt(T);
//! the density maximum (n' = 0, i.e. T' = -1) is where q = kappa* sqrt(T).
//!
//! The result is checked against a second, independent integration of the equations in z
//! (T, q, n and the quadratures int n dz, int n^2 T^(3/2) dz), see [`Checks`].

use crate::coefficients::{coefficients, CoefficientSource, Coefficients};
use crate::error::{Result, SonineError};
use crate::model::check_dim;
use crate::model::reference::ReferenceSpec;
use crate::ode::{self, Options, Termination, Trajectory};
use crate::references::kappa_tilde_0;
use serde::Serialize;

/// Relative and absolute tolerance of both integrations.
pub const RTOL: f64 = 1e-12;
/// mu*/kappa* at or below which no density exponent is reported (rounding level of the
/// full-operator mu* in the elastic limit).
pub const NEGLIGIBLE_MU: f64 = 1e-12;
/// Relative tolerance of the independent check integration in z (forward in z the problem is
/// unstable, errors in q grow, so it is run tighter than the mass-coordinate solution).
pub const CHECK_RTOL: f64 = 1e-13;
/// The default profile ends where the mass above has fallen to this fraction of the column mass
/// above the lowest point.
pub const DEFAULT_MASS_FRACTION: f64 = 1e-3;
/// Default number of profile points.
pub const DEFAULT_POINTS: usize = 101;
/// Temperature (in units of the wall temperature) below which an integration is declared
/// collapsed: the bottom heat flux tried is too large.
const COLLAPSE_TEMPERATURE: f64 = 1e-24;
/// Largest depth ln(m_start/m) integrated (m underflows far beyond).
const MAX_DEPTH: f64 = 700.0;
/// The final integration goes on until T has grown to this multiple of its value at the lowest
/// point (or MAX_DEPTH), so that the asymptotic residuals of [`Checks`] are taken far above the
/// minimum.
const TAIL_GROWTH: f64 = 1e8;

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
struct Eq {
    kappa: f64,
    mu: f64,
    /// kappa* - mu*
    eff: f64,
    /// c = d zeta0/(2 kappa~0)
    c: f64,
    /// s = mu*/(kappa* - mu*)
    s: f64,
}

impl Eq {
    fn new(p: &Parameters) -> Self {
        Self {
            kappa: p.kappa_star,
            mu: p.mu_star,
            eff: p.kappa_star - p.mu_star,
            c: p.dissipation(),
            s: p.asymptotic_slope(),
        }
    }

    /// Mass-coordinate system in x = ln m, state [y = ln T + s x, q, z, dy/dq0, dq/dq0].
    fn mass(&self, x: f64, v: &[f64; 5]) -> [f64; 5] {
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

    /// Height system in z, state [T, q, n, int n dz, int n^2 T^(3/2) dz].
    fn height(&self, _z: f64, w: &[f64; 5]) -> [f64; 5] {
        let (t, q, n) = (w[0], w[1], w[2]);
        let sq = t.sqrt();
        let tp = (self.mu - q / sq) / self.eff;
        let e = n * n * t * sq;
        [tp, -self.c * e, -n * (1.0 + tp) / t, n, e]
    }

    /// q(-inf) and its derivative with respect to q0, from the state at depth x.
    fn far_flux(&self, x: f64, v: &[f64; 5]) -> (f64, f64) {
        let sq = (0.5 * (v[0] - self.s * x)).exp();
        let tail = self.c * (2.0 * x).exp() * sq / (2.0 - 0.5 * self.s);
        (v[1] - tail, v[4] - 0.5 * tail * v[3])
    }
}

fn options(rtol: f64) -> Options {
    Options {
        rtol,
        atol: rtol * 1e-2,
        ..Options::default()
    }
}

/// A solved profile: the mass-coordinate trajectory with its summary quantities.
#[derive(Clone, Debug)]
pub struct Solution {
    /// Coefficients used.
    pub parameters: Parameters,
    /// Boundary data.
    pub boundary: Boundary,
    /// Lowest point (z~, T~, n~, q~); its heat flux is q~ at the bottom (the wall's q~(0)).
    pub bottom: Point,
    /// Column mass above the lowest point, n~ T~ there (Nz for the wall).
    pub column_mass: f64,
    /// Temperature minimum (None when T~ grows from the lowest point on, q~ <= mu* sqrt(T~)
    /// there).
    pub minimum: Option<Point>,
    /// Density maximum (None when the density is largest at the lowest point).
    pub density_maximum: Option<Point>,
    /// Default top of the profile: the height where the mass above is
    /// [`DEFAULT_MASS_FRACTION`] of the column mass, or twice the height of the minimum above the
    /// lowest point if that is higher (so that the rise above the minimum shows).
    pub default_top: f64,
    /// Newton iterations of the shooting on q~ at the bottom.
    pub iterations: usize,
    /// Whether the final integration reached T = TAIL_GROWTH times the lowest point's T.
    tail_reached: bool,
    eq: Eq,
    trajectory: Trajectory<5>,
}

/// Solve for the profile with the given coefficients and boundary data; the trajectory reaches
/// at least height `height` (if given) and the depth where the mass above is 1e-8 of the column
/// mass.
///
/// Errors: invalid boundary data ([`Boundary::start`]), a requested height that cannot be
/// reached, [`SonineError::NoConvergence`] when the shooting fails.
pub fn solve(
    parameters: &Parameters,
    boundary: &Boundary,
    height: Option<f64>,
) -> Result<Solution> {
    solve_with_tolerance(parameters, boundary, height, RTOL)
}

/// [`solve`] with a given relative tolerance of the integration (the default is [`RTOL`]; the
/// absolute tolerance is 1e-2 of it). For convergence tests.
///
/// Errors: as [`solve`], and [`SonineError::InvalidParameter`] for rtol outside [1e-15, 1e-3].
pub fn solve_with_tolerance(
    parameters: &Parameters,
    boundary: &Boundary,
    height: Option<f64>,
    rtol: f64,
) -> Result<Solution> {
    if !(1e-15..=1e-3).contains(&rtol) {
        return Err(SonineError::InvalidParameter(format!(
            "integration tolerance must lie in [1e-15, 1e-3], got {rtol}"
        )));
    }
    let p = Parameters::new(
        parameters.d,
        parameters.kappa_star,
        parameters.mu_star,
        parameters.zeta0,
    )?;
    let (z0, t0, n0) = boundary.start()?;
    if let Some(h) = height {
        if !(h.is_finite() && h > z0) {
            return Err(SonineError::InvalidParameter(format!(
                "profile height must be finite and above the lowest point z = {z0}, got {h}"
            )));
        }
    }
    let eq = Eq::new(&p);
    let m0 = n0 * t0;
    let x0 = m0.ln();
    // depth where the tail formula is exact to 1e-15 relative, and at least 1e-8 of the mass
    let mut x_end = x0 - 8.0 * std::f64::consts::LN_10;
    if eq.c > 0.0 {
        let m_tail = (2e-15 * eq.eff * (2.0 - 0.5 * eq.s) / eq.c).sqrt();
        x_end = x_end.min(m_tail.ln());
    }
    let start = |q0: f64| [t0.ln() + eq.s * x0, q0, z0, 0.0, 1.0];
    let rhs = |x: f64, v: &[f64; 5]| eq.mass(x, v);
    let collapsed = |x: f64, v: &[f64; 5]| v[0] - eq.s * x < COLLAPSE_TEMPERATURE.ln();
    let opts = options(rtol);
    // F(q0) = q(-inf); None when the temperature collapses (q0 too large)
    let shoot = |q0: f64| -> Result<Option<(f64, f64)>> {
        let tr = ode::integrate(&rhs, x0, start(q0), x_end, &opts, &collapsed);
        match tr.termination {
            Termination::Reached => Ok(Some(eq.far_flux(tr.end(), tr.last()))),
            Termination::Stopped | Termination::StepUnderflow | Termination::NonFinite => Ok(None),
            Termination::MaxSteps => Err(SonineError::NoConvergence(format!(
                "profile integration used {} steps at q(bottom) = {q0}",
                opts.max_steps
            ))),
        }
    };
    // safeguarded Newton on F(q0) = 0 with a bracket [lo, hi], F(lo) <= 0 < F(hi)
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    let mut q0 = eq.c * m0 * m0 * t0.sqrt() / 2.0; // isothermal injection
    let mut iterations = 0;
    let mut converged = eq.c == 0.0;
    if converged {
        q0 = 0.0;
    }
    while !converged {
        iterations += 1;
        if iterations > 200 {
            return Err(SonineError::NoConvergence(format!(
                "shooting on the bottom heat flux did not converge (bracket [{lo:e}, {hi:e}])"
            )));
        }
        let next = match shoot(q0)? {
            None => {
                hi = q0;
                0.5 * (lo + hi)
            }
            Some((f, df)) => {
                if f == 0.0 {
                    break;
                }
                if f < 0.0 {
                    lo = q0;
                } else {
                    hi = q0;
                }
                let newton = q0 - f / df;
                if df > 0.0 && newton > lo && newton < hi {
                    newton
                } else if hi.is_finite() {
                    0.5 * (lo + hi)
                } else {
                    2.0 * q0.max(1e-300)
                }
            }
        };
        converged = (next - q0).abs() <= 4.0 * f64::EPSILON * q0.abs()
            || (hi - lo) <= 4.0 * f64::EPSILON * hi;
        q0 = next;
    }
    // final trajectory at the converged q0: down to x_end, at least up to the height asked, and
    // on into the asymptotic region (T grown by TAIL_GROWTH) unless MAX_DEPTH comes first
    let need = height.unwrap_or(z0);
    let reached = |x: f64, v: &[f64; 5]| x <= x_end && v[2] >= need;
    let stop = |x: f64, v: &[f64; 5]| {
        collapsed(x, v) || (reached(x, v) && v[0] - eq.s * x >= (TAIL_GROWTH * t0).ln())
    };
    let tr = ode::integrate(&rhs, x0, start(q0), x0 - MAX_DEPTH, &opts, &stop);
    let done = matches!(tr.termination, Termination::Stopped | Termination::Reached);
    if !done || collapsed(tr.end(), tr.last()) {
        return Err(SonineError::NoConvergence(format!(
            "final profile integration ended with {:?} at q(bottom) = {q0}",
            tr.termination
        )));
    }
    if !reached(tr.end(), tr.last()) {
        return Err(SonineError::InvalidParameter(format!(
            "profile height {need} is not reached before the mass above underflows (top z = {:.6})",
            tr.last()[2]
        )));
    }
    let mut sol = Solution {
        parameters: p,
        boundary: *boundary,
        bottom: Point {
            z: z0,
            temperature: t0,
            density: n0,
            heat_flux: q0,
        },
        column_mass: m0,
        minimum: None,
        density_maximum: None,
        default_top: z0,
        iterations,
        tail_reached: tr.termination == Termination::Stopped,
        eq,
        trajectory: tr,
    };
    let sqrt_t = |x: f64, v: &[f64; 5]| (0.5 * (v[0] - eq.s * x)).exp();
    let g_min = |x: f64, v: &[f64; 5]| eq.mu * sqrt_t(x, v) - v[1];
    let g_max = |x: f64, v: &[f64; 5]| eq.kappa * sqrt_t(x, v) - v[1];
    let v0 = sol.trajectory.y[0];
    if g_min(x0, &v0) < 0.0 {
        sol.minimum = sol.crossing(&g_min);
    }
    if g_max(x0, &v0) < 0.0 {
        sol.density_maximum = sol.crossing(&g_max);
    }
    let x_top = x0 + DEFAULT_MASS_FRACTION.ln();
    let z_mass = sol
        .crossing(&|x: f64, _v: &[f64; 5]| x - x_top)
        .map_or(z0, |p| p.z);
    let z_twice = sol.minimum.map_or(z0, |p| z0 + 2.0 * (p.z - z0));
    sol.default_top = z_mass.max(z_twice);
    Ok(sol)
}

impl Solution {
    fn point(&self, x: f64, v: &[f64; 5]) -> Point {
        let t = (v[0] - self.eq.s * x).exp();
        Point {
            z: v[2],
            temperature: t,
            density: x.exp() / t,
            heat_flux: v[1],
        }
    }

    fn crossing(&self, g: &dyn Fn(f64, &[f64; 5]) -> f64) -> Option<Point> {
        let eq = self.eq;
        let rhs = |x: f64, v: &[f64; 5]| eq.mass(x, v);
        self.trajectory
            .crossing(&rhs, &|x, v| g(x, v))
            .map(|(x, v)| self.point(x, &v))
    }

    /// Height up to which the profile can be evaluated.
    pub fn top(&self) -> f64 {
        self.trajectory.last()[2]
    }

    /// The profile at height z (between the lowest point and [`Solution::top`]).
    ///
    /// Errors: [`SonineError::InvalidParameter`] outside that range.
    pub fn at(&self, z: f64) -> Result<Point> {
        if !(z >= self.bottom.z && z <= self.top()) {
            return Err(SonineError::InvalidParameter(format!(
                "height {z} outside the computed profile [{}, {}]",
                self.bottom.z,
                self.top()
            )));
        }
        if z == self.bottom.z {
            return Ok(self.bottom);
        }
        self.crossing(&|_x, v| v[2] - z)
            .map(|p| Point { z, ..p })
            .ok_or_else(|| {
                SonineError::InvalidParameter(format!("height {z} not found in the profile"))
            })
    }

    /// `points` equally spaced heights from the lowest point to `top` (inclusive).
    ///
    /// Errors: fewer than 2 points, or `top` outside the computed profile.
    pub fn profile(&self, top: f64, points: usize) -> Result<Vec<Point>> {
        if points < 2 {
            return Err(SonineError::InvalidParameter(format!(
                "a profile needs at least 2 points, got {points}"
            )));
        }
        let z0 = self.bottom.z;
        (0..points)
            .map(|i| {
                let z = if i + 1 == points {
                    top
                } else {
                    z0 + (top - z0) * i as f64 / (points - 1) as f64
                };
                self.at(z)
            })
            .collect()
    }

    /// Summary quantities (for error propagation).
    pub fn summary(&self) -> Summary {
        Summary {
            q_bottom: self.bottom.heat_flux,
            z_min: self.minimum.map(|p| p.z),
            temperature_min: self.minimum.map(|p| p.temperature),
            q_at_z_min: self.minimum.map(|p| p.heat_flux),
            z_density_max: self.density_maximum.map(|p| p.z),
            density_max: Some(
                self.density_maximum
                    .map_or(self.bottom.density, |p| p.density),
            ),
            asymptotic_slope: Some(self.parameters.asymptotic_slope()),
            density_exponent: self.parameters.density_exponent(),
        }
    }

    /// Residuals of the solution against an independent integration of the equations in z,
    /// downward from `top` (where it starts from the mass solution's T, q, n) to the lowest
    /// point ([`Checks`]); `points` heights are compared point by point. Downward is the stable
    /// direction of the z equations (upward, an error in q grows like a wrong bottom flux).
    ///
    /// Errors: `top` outside the computed profile, or a failed integration.
    pub fn checks(&self, top: f64, points: usize) -> Result<Checks> {
        let eq = self.eq;
        let b = self.bottom;
        if top.is_nan() || top <= b.z {
            return Err(SonineError::InvalidParameter(format!(
                "check height {top} must lie above the lowest point z = {}",
                b.z
            )));
        }
        let rhs = |z: f64, w: &[f64; 5]| eq.height(z, w);
        let at_top = self.at(top)?;
        let w0 = [
            at_top.temperature,
            at_top.heat_flux,
            at_top.density,
            0.0,
            0.0,
        ];
        let tr = ode::integrate(&rhs, top, w0, b.z, &options(CHECK_RTOL), &|_, _| false);
        if tr.termination != Termination::Reached {
            return Err(SonineError::NoConvergence(format!(
                "check integration in z ended with {:?} at z = {}",
                tr.termination,
                tr.end()
            )));
        }
        let end = tr.last();
        let rel = |x: f64, reference: f64| {
            if reference == 0.0 {
                x.abs()
            } else {
                (x - reference).abs() / reference.abs()
            }
        };
        // the quadratures ran from top down: int_0^Z = -(their values)
        let m_top = at_top.density * at_top.temperature;
        let mass_balance = rel(-end[3] + m_top, self.column_mass);
        let energy_balance = if b.heat_flux == 0.0 {
            (-eq.c * end[4] + at_top.heat_flux).abs()
        } else {
            rel(-eq.c * end[4] + at_top.heat_flux, b.heat_flux)
        };
        let qs = b.heat_flux.abs();
        let dq = |x: f64, y: f64| {
            if qs == 0.0 {
                (x - y).abs()
            } else {
                (x - y).abs() / qs
            }
        };
        let bottom_mismatch = rel(end[0], b.temperature)
            .max(rel(end[2], b.density))
            .max(dq(end[1], b.heat_flux));
        // minimum located in the z integration, relation checked on the mass solution
        let flux_at_minimum = match self.minimum {
            None => None,
            Some(_) => {
                let g = |_z: f64, w: &[f64; 5]| eq.mu * w[0].sqrt() - w[1];
                let (zm, _) = tr.crossing(&rhs, &g).ok_or_else(|| {
                    SonineError::NoConvergence(
                        "the z integration has no temperature minimum".into(),
                    )
                })?;
                let p = self.at(zm)?;
                Some((p.heat_flux - eq.mu * p.temperature.sqrt()).abs())
            }
        };
        let mut agreement = 0.0f64;
        for p in self.profile(top, points.max(2))? {
            let w = tr.eval(&rhs, p.z).ok_or_else(|| {
                SonineError::NoConvergence(format!("height {} outside the check", p.z))
            })?;
            agreement = agreement
                .max(rel(w[0], p.temperature))
                .max(rel(w[2], p.density))
                .max(dq(w[1], p.heat_flux));
        }
        // deep tail: secant slope and local density exponent over the last step
        let (asymptotic_slope, density_exponent, tail_height) = if self.tail_reached {
            let n = self.trajectory.t.len();
            let (xa, xb) = (self.trajectory.t[n - 2], self.trajectory.t[n - 1]);
            let (pa, pb) = (
                self.point(xa, &self.trajectory.y[n - 2]),
                self.point(xb, &self.trajectory.y[n - 1]),
            );
            let slope = (pb.temperature - pa.temperature) / (pb.z - pa.z);
            let exponent = self.parameters.density_exponent().map(|k| {
                let e = -(pb.density.ln() - pa.density.ln()) / (pb.z.ln() - pa.z.ln());
                rel(e, k)
            });
            (Some(rel(slope, eq.s)), exponent, Some(pb.z))
        } else {
            (None, None, None)
        };
        Ok(Checks {
            mass_balance,
            energy_balance,
            bottom_mismatch,
            flux_at_minimum,
            profile_agreement: agreement,
            asymptotic_slope,
            density_exponent,
            tail_height,
            check_height: top,
        })
    }
}

/// Residuals of a solution (dimensionless). The z integration starts at the check height Z
/// from the mass solution's values there and runs down to the lowest point; otherwise the two
/// computations are independent.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Checks {
    /// |int_0^Z n dz + m(Z) - Nz| / Nz: the quadrature of n in the z integration plus the mass
    /// above Z from the mass formulation (column mass above the lowest point for interior data).
    pub mass_balance: f64,
    /// |c int_0^Z n^2 T^(3/2) dz + q(Z) - q(0)| / q(0) (absolute when q(0) = 0): dissipation
    /// below Z (z integration) plus the flux through Z (mass formulation) equals the injection.
    pub energy_balance: f64,
    /// Largest relative mismatch of T, n and q (relative to q(0)) of the z integration at the
    /// lowest point against the boundary data and the shooting's q(0).
    pub bottom_mismatch: f64,
    /// |q - mu* sqrt(T)| (absolute, units of kappa0(T0) m g) of the mass solution at the
    /// minimum located in the z integration (None without a minimum).
    pub flux_at_minimum: Option<f64>,
    /// Largest relative difference of T, n and q (relative to q(0)) between the two
    /// integrations at the profile points.
    pub profile_agreement: f64,
    /// |dT/dz - s|/s for the secant slope over the last step of the mass integration, far above
    /// the minimum (absolute when s = 0; None when T did not grow enough to be asymptotic).
    pub asymptotic_slope: Option<f64>,
    /// |(-d ln n/d ln z) - kappa*/mu*| / (kappa*/mu*) over the same last step (None when
    /// mu* is negligible or the tail was not reached).
    pub density_exponent: Option<f64>,
    /// Height of the last step (where the two asymptotic residuals are evaluated).
    pub tail_height: Option<f64>,
    /// Height Z where the z integration started.
    pub check_height: f64,
}

/// Summary quantities of a profile (Option: absent minimum or maximum).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// q~ at the lowest point.
    pub q_bottom: f64,
    /// Height of the temperature minimum.
    pub z_min: Option<f64>,
    /// T~ at the minimum.
    pub temperature_min: Option<f64>,
    /// q~ at the minimum (= mu* sqrt(T~_m)).
    pub q_at_z_min: Option<f64>,
    /// Height of the density maximum (None when the density is largest at the lowest point).
    pub z_density_max: Option<f64>,
    /// Largest density (at the maximum, or at the lowest point).
    pub density_max: Option<f64>,
    /// s = mu*/(kappa* - mu*).
    pub asymptotic_slope: Option<f64>,
    /// kappa*/mu*.
    pub density_exponent: Option<f64>,
}

impl Summary {
    fn fields(&self) -> [Option<f64>; 8] {
        [
            Some(self.q_bottom),
            self.z_min,
            self.temperature_min,
            self.q_at_z_min,
            self.z_density_max,
            self.density_max,
            self.asymptotic_slope,
            self.density_exponent,
        ]
    }
}

/// Error bars of the [`Summary`] quantities (None: no error bar, or the quantity is absent).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ErrorBars {
    /// Of q~ at the lowest point.
    pub q_bottom: Option<f64>,
    /// Of the height of the temperature minimum.
    pub z_min: Option<f64>,
    /// Of T~ at the minimum.
    pub temperature_min: Option<f64>,
    /// Of q~ at the minimum.
    pub q_at_z_min: Option<f64>,
    /// Of the height of the density maximum.
    pub z_density_max: Option<f64>,
    /// Of the largest density.
    pub density_max: Option<f64>,
    /// Of s = mu*/(kappa* - mu*).
    pub asymptotic_slope: Option<f64>,
    /// Of kappa*/mu*.
    pub density_exponent: Option<f64>,
}

impl ErrorBars {
    fn from_fields(f: [Option<f64>; 8]) -> Self {
        Self {
            q_bottom: f[0],
            z_min: f[1],
            temperature_min: f[2],
            q_at_z_min: f[3],
            z_density_max: f[4],
            density_max: f[5],
            asymptotic_slope: f[6],
            density_exponent: f[7],
        }
    }
}

/// What to compute.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Request {
    /// Dimension.
    pub d: usize,
    /// Coefficient of normal restitution.
    pub alpha: f64,
    /// Boundary data.
    pub boundary: Boundary,
    /// Source of kappa*, mu*.
    pub source: CoefficientSource,
    /// Source of zeta0.
    pub reference: ReferenceSpec,
    /// Top of the printed profile (None: [`Solution::default_top`]).
    pub height: Option<f64>,
    /// Number of profile points.
    pub points: usize,
}

/// A computed profile with its coefficients, checks and error bars.
#[derive(Clone, Debug)]
pub struct Report {
    /// Coefficients used.
    pub coefficients: Coefficients,
    /// The solution at the central coefficient values.
    pub solution: Solution,
    /// Summary quantities.
    pub summary: Summary,
    /// Error bars of the summary quantities propagated from the coefficient error bars.
    pub errors: ErrorBars,
    /// Top of the profile.
    pub top: f64,
    /// Profile points.
    pub profile: Vec<Point>,
    /// Residuals.
    pub checks: Checks,
}

/// Error bars of `summary` from re-solving at kappa* +- err and mu* +- err (one at a time):
/// err(Q) = |Q(kappa*+e) - Q(kappa*-e)|/2 + |Q(mu*+e) - Q(mu*-e)|/2, the linear sum because
/// the coefficient error bars are bounds from a convergence study, not independent standard
/// deviations. None for a quantity absent in any re-solve, and all None without error bars.
pub fn propagate(
    parameters: &Parameters,
    boundary: &Boundary,
    kappa_err: Option<f64>,
    mu_err: Option<f64>,
) -> ErrorBars {
    let mut acc: [Option<f64>; 8] = [None; 8];
    if kappa_err.is_none() && mu_err.is_none() {
        return ErrorBars::from_fields(acc);
    }
    acc = [Some(0.0); 8];
    let mut any = false;
    let shifts = [
        (kappa_err.unwrap_or(0.0), 0.0),
        (0.0, mu_err.unwrap_or(0.0)),
    ];
    for (dk, dm) in shifts {
        if dk == 0.0 && dm == 0.0 {
            continue;
        }
        let solve_at = |sign: f64| -> Option<Summary> {
            let p = Parameters {
                kappa_star: parameters.kappa_star + sign * dk,
                mu_star: parameters.mu_star + sign * dm,
                ..*parameters
            };
            solve(&p, boundary, None).ok().map(|s| s.summary())
        };
        match (solve_at(1.0), solve_at(-1.0)) {
            (Some(a), Some(b)) => {
                any = true;
                let (fa, fb) = (a.fields(), b.fields());
                for i in 0..8 {
                    acc[i] = match (acc[i], fa[i], fb[i]) {
                        (Some(e), Some(x), Some(y)) => Some(e + 0.5 * (x - y).abs()),
                        _ => None,
                    };
                }
            }
            _ => acc = [None; 8],
        }
    }
    if !any {
        acc = [None; 8];
    }
    ErrorBars::from_fields(acc)
}

/// Coefficients, solution, error bars, profile and checks for a request.
///
/// Errors: as [`coefficients`] and [`solve`]; fewer than 2 points.
pub fn compute(req: &Request) -> Result<Report> {
    if req.points < 2 {
        return Err(SonineError::InvalidParameter(format!(
            "a profile needs at least 2 points, got {}",
            req.points
        )));
    }
    req.boundary.start()?;
    let coefficients = coefficients(req.d, req.alpha, req.source, req.reference)?;
    let parameters = Parameters::new(
        req.d,
        coefficients.kappa_star.estimate.value,
        coefficients.mu_star.estimate.value,
        coefficients.zeta0,
    )?;
    let solution = solve(&parameters, &req.boundary, req.height)?;
    let top = req.height.unwrap_or(solution.default_top);
    let profile = solution.profile(top, req.points)?;
    let checks = solution.checks(top, req.points)?;
    let errors = propagate(
        &parameters,
        &req.boundary,
        coefficients.kappa_star.estimate.error,
        coefficients.mu_star.estimate.error,
    );
    Ok(Report {
        coefficients,
        summary: solution.summary(),
        solution,
        errors,
        top,
        profile,
        checks,
    })
}
