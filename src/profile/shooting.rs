//! Shooting on the bottom heat flux and the solved profile ([`Solution`]).
//!
//! F(q0) = q(x = -inf) from the mass-coordinate integration started at the lowest point with
//! q = q0; the profile has F(q0) = 0. Below the depth x_end the solution is asymptotic,
//! q(-inf) = q(x_end) - c m^2 sqrt(T)/(2 - s/2) at x_end, and dF/dq0 comes from the variational
//! equations. A safeguarded Newton iteration keeps a bracket [lo, hi] with F(lo) <= 0 < F(hi):
//!
//! - a trial integration that reaches x_end gives F and dF/dq0;
//! - one whose state proves q0 too large (`Eq::too_large`: the temperature must collapse, or
//!   q(-inf) > 0) counts as F > 0;
//! - any other end (step underflow, non-finite values, the step budget) is an error, never
//!   taken for "too large".
//!
//! The iteration stops when the step or the bracket is at rounding; the solution is accepted
//! only if the residual |q(-inf)| at that q0 is at most [`FAR_FLUX_TOLERANCE`] q0 (a bracket
//! can shrink onto a point where F jumps instead of vanishing, or the problem can be too
//! ill-conditioned, dF/dq0 q0 ~ 1/eps, for q0 to fix q(-inf) in double precision).

use crate::error::{Result, SonineError};
use crate::ode::{self, Termination, Trajectory};

use super::equations::{options, Eq};
use super::propagation::Summary;
use super::{Boundary, Parameters, Point, DEFAULT_MASS_FRACTION, RTOL};

/// Largest |q(-inf)|/q0 accepted from the shooting: q(-inf) is the heat flux that leaves
/// through the top, zero for the profile, so this is the largest fraction of the injected
/// energy allowed to escape. A larger residual is an error ([`SonineError::NoConvergence`]).
/// With q0 converged to rounding the residual is about eps q0 dF/dq0 (dF/dq0 grows steeply with
/// the column mass and the inelasticity), 1e-16 to 1e-10 for the profiles of docs/profile.md;
/// a bracket that closes on a jump of F instead of a root leaves residuals of order one.
pub const FAR_FLUX_TOLERANCE: f64 = 1e-8;
/// Largest depth ln(m_start/m) integrated (m underflows far beyond).
const MAX_DEPTH: f64 = 700.0;
/// The final integration goes on until T has grown to this multiple of its value at the lowest
/// point (or MAX_DEPTH), so that the asymptotic residuals of [`super::Checks`] are taken far
/// above the minimum.
const TAIL_GROWTH: f64 = 1e8;
/// Largest number of shooting iterations.
const MAX_ITERATIONS: usize = 200;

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
    /// Heat flux q~(-inf) through the top at the converged bottom flux (the shooting residual,
    /// at most [`FAR_FLUX_TOLERANCE`] |q~ at the bottom|).
    pub far_flux: f64,
    /// dq~(-inf)/dq~(bottom) at the converged bottom flux (the conditioning of the shooting).
    pub far_flux_derivative: f64,
    /// Whether the final integration reached T = TAIL_GROWTH times the lowest point's T.
    pub(super) tail_reached: bool,
    pub(super) eq: Eq,
    /// The mass integration, in the units of the lowest point (T/T(bottom), (z - z(bottom))/
    /// T(bottom), q/sqrt(T(bottom))); [`Solution::point`] maps a state back.
    pub(super) trajectory: Trajectory<5>,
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
    // The integration runs in the units of the lowest point (T/t0, (z - z0)/t0, q/sqrt(t0);
    // m = n T is unchanged): the equations are invariant under this scaling, and the
    // integrator's absolute tolerance then means the same for any boundary data.
    let q_unit = t0.sqrt();
    let start = |q0: f64| [eq.s * x0, q0, 0.0, 0.0, 1.0];
    let rhs = |x: f64, v: &[f64; 5]| eq.mass(x, v);
    let too_large = |x: f64, v: &[f64; 5]| eq.too_large(x, v);
    let opts = options(rtol);
    let failed = |what: &str, q0: f64, tr: &Trajectory<5>| {
        let (x, v) = (tr.end(), tr.last());
        SonineError::NoConvergence(format!(
            "{what} at q(bottom) = {:e} ended with {:?} at ln m = {x:.6} (T = {:e}, q = {:e}), \
             not a collapse of the temperature",
            q_unit * q0,
            tr.termination,
            t0 * (v[0] - eq.s * x).exp(),
            q_unit * v[1]
        ))
    };
    // F(q0) = q(-inf) with dF/dq0; None when the state proves q0 too large
    let shoot = |q0: f64| -> Result<Option<(f64, f64)>> {
        let tr = ode::integrate(&rhs, x0, start(q0), x_end, &opts, &too_large);
        match tr.termination {
            Termination::Reached => Ok(Some(eq.far_flux(tr.end(), tr.last()))),
            Termination::Stopped => Ok(None),
            Termination::StepUnderflow | Termination::NonFinite | Termination::MaxSteps => {
                Err(failed("shooting integration", q0, &tr))
            }
        }
    };
    // safeguarded Newton on F(q0) = 0 with a bracket [lo, hi], F(lo) <= 0 < F(hi)
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    let mut q0 = eq.c * m0 * m0 / 2.0; // isothermal injection
    let mut iterations = 0;
    let mut converged = eq.c == 0.0;
    if converged {
        q0 = 0.0;
    }
    while !converged {
        iterations += 1;
        if iterations > MAX_ITERATIONS {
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
    let need = height.map_or(0.0, |h| (h - z0) / t0);
    let reached = |x: f64, v: &[f64; 5]| x <= x_end && v[2] >= need;
    let stop = |x: f64, v: &[f64; 5]| {
        too_large(x, v) || (reached(x, v) && v[0] - eq.s * x >= TAIL_GROWTH.ln())
    };
    let tr = ode::integrate(&rhs, x0, start(q0), x0 - MAX_DEPTH, &opts, &stop);
    if too_large(tr.end(), tr.last()) {
        return Err(SonineError::NoConvergence(format!(
            "the shooting converged to q(bottom) = {:e}, where the temperature collapses \
             (the bracket closed on the edge of the collapse, not on a root)",
            q_unit * q0
        )));
    }
    if !matches!(tr.termination, Termination::Stopped | Termination::Reached) {
        return Err(failed("final profile integration", q0, &tr));
    }
    if !reached(tr.end(), tr.last()) {
        return Err(SonineError::InvalidParameter(format!(
            "profile height {} is not reached before the mass above underflows (top z = {:.6})",
            height.unwrap_or(z0),
            z0 + t0 * tr.last()[2]
        )));
    }
    // the residual: q(-inf) at the converged q0, from the final trajectory at x_end
    let v_end = tr.eval(&rhs, x_end).ok_or_else(|| {
        SonineError::NoConvergence("the final profile integration does not cover x_end".into())
    })?;
    let (far_flux, far_flux_derivative) = eq.far_flux(x_end, &v_end);
    if far_flux.abs() > FAR_FLUX_TOLERANCE * q0.abs() {
        return Err(SonineError::NoConvergence(format!(
            "the shooting stopped at q(bottom) = {:e} with q(top) = {:e} \
             ({:.1e} of q(bottom), tolerance {FAR_FLUX_TOLERANCE:e}); dq(top)/dq(bottom) = \
             {far_flux_derivative:.1e}: the bottom flux does not fix q(top) to working precision",
            q_unit * q0,
            q_unit * far_flux,
            (far_flux / q0).abs()
        )));
    }
    let mut sol = Solution {
        parameters: p,
        boundary: *boundary,
        bottom: Point {
            z: z0,
            temperature: t0,
            density: n0,
            heat_flux: q_unit * q0,
        },
        column_mass: m0,
        minimum: None,
        density_maximum: None,
        default_top: z0,
        iterations,
        far_flux: q_unit * far_flux,
        far_flux_derivative,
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
    // (the final integration may end, at MAX_DEPTH, below twice the minimum's height)
    sol.default_top = z_mass.max(z_twice).min(sol.top());
    Ok(sol)
}

impl Solution {
    /// The point of a state of the mass integration (in the units of the lowest point, see
    /// [`solve_with_tolerance`]).
    pub(super) fn point(&self, x: f64, v: &[f64; 5]) -> Point {
        let (z0, t0) = (self.bottom.z, self.bottom.temperature);
        let t = t0 * (v[0] - self.eq.s * x).exp();
        Point {
            z: z0 + t0 * v[2],
            temperature: t,
            density: x.exp() / t,
            heat_flux: t0.sqrt() * v[1],
        }
    }

    pub(super) fn crossing(&self, g: &dyn Fn(f64, &[f64; 5]) -> f64) -> Option<Point> {
        let eq = self.eq;
        let rhs = |x: f64, v: &[f64; 5]| eq.mass(x, v);
        self.trajectory
            .crossing(&rhs, &|x, v| g(x, v))
            .map(|(x, v)| self.point(x, &v))
    }

    /// Height up to which the profile can be evaluated.
    pub fn top(&self) -> f64 {
        self.bottom.z + self.bottom.temperature * self.trajectory.last()[2]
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
        let zs = (z - self.bottom.z) / self.bottom.temperature;
        self.crossing(&|_x, v| v[2] - zs)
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
}
