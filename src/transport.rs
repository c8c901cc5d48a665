//! Navier-Stokes transport coefficients from the full linearised operator (docs/theory.md section 6).
//!
//! Green-Kubo forms (4.3)-(4.7) with Sigma(c) = (c^2 - (d+2)/2) c, in the Galerkin blocks:
//!
//!   kappa~ = -(1/2) y_S^T (Lambda1 + zeta0/2)^(-1) P x_3,           x_3 <-> c xi3,
//!   mu~    = -y_S^T Lambda1^(-1) P x_1 + 2 kappa~,                  x_1 <-> c xi1,
//!   eta~   = -(|S|/(d(d+2))) y_D^T (Lambda2 - zeta0/2)^(-1) x_2,   x_2 <-> c c xi2 (l = 2 part),
//!
//! where y are the test-side coefficients of Sigma_z and c^2 Y_2m, x the trial-side coefficients,
//! and P = 1 - r_m l_m^H / (l_m^H r_m) removes the momentum mode (eigenvalue ~ +zeta0/2, right and
//! left eigenvectors r_m, l_m from one decomposition) that makes the time integrals grow; Sigma
//! annihilates it only in the continuum. The plateau (long-time limit) exists only if every other
//! l = 1 eigenvalue has Re < -zeta0/2 (kappa; mu needs that and Re < 0) and every l = 2 eigenvalue
//! has Re < zeta0/2 (eta); otherwise a [`Coefficient::NoPlateau`] names the offending eigenvalue.
//!
//! Every coefficient leaves this module with a verdict (docs/verdicts.md): [`transport`] and
//! [`sweep`] evaluate the leading n x n sub-blocks n = 1..N of the same exact assembly (the basis
//! is hierarchical) and judge the sequence with [`crate::verdict::fixed`]; [`transport_batches`]
//! gives statistical engines' batch means with their standard errors. The raw values at one N
//! ([`evaluate`], [`raw`]) are the low-level layer studies and benchmarks build on.
//!
//! Reduced coefficients: kappa* = kappa~/kappa~0, mu* = n mu/(T kappa0) = mu~/kappa~0,
//! eta* = eta~/eta~0 with the elastic first-Sonine values kappa~0, eta~0 of
//! [`crate::references`]. The seed's (4.2) writes mu = m l v0^3 mu~; the correct kinetic-energy-flux
//! normalisation is mu = (m/2) l v0^3 mu~ (docs/theory.md section 6), i.e. the seed drops a factor 1/2.

use crate::collision::EngineKind;
use crate::collision::{assemble, require_exact, Assembly, AssemblyRequest, CollisionEngine};
use crate::error::{Result, SonineError};
use crate::model::basis::{radial_norm, sphere_area, RecurrenceTable};
pub use crate::model::reference::ReferenceSpec;
use crate::model::reference::ReferenceState;
use crate::references::{eta_tilde_0, kappa_tilde_0};
use crate::spectrum::{self, Eigen};
use crate::verdict::{Point, Sequence};
pub use crate::verdict::{Quantity, Status, Verdict};
use faer::prelude::Solve;
use faer::{c64, Mat};
use std::f64::consts::PI;

/// Which coefficients to compute (and hence which blocks to assemble).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Quantities {
    /// Thermal conductivity kappa* (l = 1 block).
    pub kappa: bool,
    /// Diffusive heat conductivity mu* (l = 1 block).
    pub mu: bool,
    /// Shear viscosity eta* (l = 2 block).
    pub eta: bool,
}

impl Quantities {
    /// All three.
    pub const ALL: Quantities = Quantities {
        kappa: true,
        mu: true,
        eta: true,
    };

    /// No quantity (a starting point for [`Quantities::with`]).
    pub const NONE: Quantities = Quantities {
        kappa: false,
        mu: false,
        eta: false,
    };

    /// These quantities plus `q`.
    pub fn with(mut self, q: Quantity) -> Self {
        match q {
            Quantity::Kappa => self.kappa = true,
            Quantity::Mu => self.mu = true,
            Quantity::Eta => self.eta = true,
        }
        self
    }

    /// Whether `q` is requested.
    pub fn contains(&self, q: Quantity) -> bool {
        match q {
            Quantity::Kappa => self.kappa,
            Quantity::Mu => self.mu,
            Quantity::Eta => self.eta,
        }
    }

    /// The requested quantities in output order (kappa, mu, eta).
    pub fn list(&self) -> Vec<Quantity> {
        Quantity::ALL
            .into_iter()
            .filter(|&q| self.contains(q))
            .collect()
    }

    /// The requested quantities that have a value at basis size n (kappa and mu need n >= 2).
    pub fn at_basis(&self, n: usize) -> Quantities {
        self.list()
            .into_iter()
            .filter(|q| n >= q.min_basis())
            .fold(Quantities::NONE, Quantities::with)
    }

    /// Whether nothing is requested.
    pub fn is_empty(&self) -> bool {
        !(self.kappa || self.mu || self.eta)
    }

    /// Parse a comma list of `kappa`, `mu`, `eta`.
    pub fn parse(s: &str) -> Result<Self> {
        let mut q = Quantities {
            kappa: false,
            mu: false,
            eta: false,
        };
        for w in s.split(',').map(str::trim).filter(|w| !w.is_empty()) {
            match w {
                "kappa" => q.kappa = true,
                "mu" => q.mu = true,
                "eta" => q.eta = true,
                _ => {
                    return Err(SonineError::InvalidParameter(format!(
                        "unknown quantity `{w}` (use kappa, mu, eta)"
                    )))
                }
            }
        }
        if !(q.kappa || q.mu || q.eta) {
            return Err(SonineError::InvalidParameter(
                "no quantity requested".into(),
            ));
        }
        Ok(q)
    }

    /// Blocks l needed.
    pub fn blocks(&self) -> Vec<usize> {
        let mut b = Vec::new();
        if self.kappa || self.mu {
            b.push(1);
        }
        if self.eta {
            b.push(2);
        }
        b
    }
}

/// A transport coefficient or the reason there is none.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Coefficient {
    /// The plateau exists; reduced value (kappa*, mu* or eta*).
    Value {
        /// Reduced coefficient.
        value: f64,
    },
    /// No hydrodynamic plateau: a kinetic eigenvalue violates the bound.
    NoPlateau {
        /// Block of the offending eigenvalue.
        l: usize,
        /// The offending eigenvalue [re, im].
        eigenvalue: [f64; 2],
        /// The bound its real part must stay below.
        bound: f64,
        /// One-line explanation.
        reason: String,
    },
}

impl Coefficient {
    /// The value, if there is a plateau.
    pub fn value(&self) -> Option<f64> {
        match self {
            Coefficient::Value { value } => Some(*value),
            Coefficient::NoPlateau { .. } => None,
        }
    }
}

/// Plateau margins: bound minus the largest real part of the relevant kinetic eigenvalues
/// (positive means the plateau exists).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Margins {
    /// -zeta0/2 - max Re lambda (l = 1, momentum mode excluded).
    pub kappa: Option<f64>,
    /// min(kappa margin, 0 - max Re lambda (l = 1, momentum excluded)).
    pub mu: Option<f64>,
    /// zeta0/2 - max Re lambda (l = 2).
    pub eta: Option<f64>,
}

/// Spectral diagnostics that explain a coefficient's behaviour with N.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Diagnostics {
    /// Leading kinetic eigenvalue of the l = 1 block (momentum mode excluded) [re, im].
    pub leading_l1: Option<[f64; 2]>,
    /// Leading eigenvalue of the l = 2 block [re, im].
    pub leading_l2: Option<[f64; 2]>,
    /// Worst eigenvalue condition number of the l = 1 block (momentum excluded).
    pub worst_condition_l1: Option<f64>,
    /// Worst eigenvalue condition number of the l = 2 block.
    pub worst_condition_l2: Option<f64>,
}

/// Finite-time Green-Kubo curves on a grid of s (reduced like the coefficients). Without a
/// plateau a growing mode makes the curve diverge; values that overflow are NaN (null in JSON).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Curves {
    /// Times s (units of l/v0 accumulated, (2.8)).
    pub s: Vec<f64>,
    /// kappa~(s)/kappa~0.
    pub kappa: Option<Vec<f64>>,
    /// mu~(s)/kappa~0.
    pub mu: Option<Vec<f64>>,
    /// eta~(s)/eta~0.
    pub eta: Option<Vec<f64>>,
}

/// The raw Galerkin values at one basis size N, before any verdict (the low-level result of
/// [`evaluate`] and [`raw`]; [`Transport`] adds the verdicts).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Evaluation {
    /// Dimension.
    pub d: usize,
    /// alpha.
    pub alpha: f64,
    /// Basis size N.
    pub basis: usize,
    /// Basis scale theta.
    pub theta: f64,
    /// zeta0 of the reference state.
    pub zeta0: f64,
    /// kappa* (None if not requested).
    pub kappa: Option<Coefficient>,
    /// mu*.
    pub mu: Option<Coefficient>,
    /// eta*.
    pub eta: Option<Coefficient>,
    /// Plateau margins.
    pub margins: Margins,
    /// Momentum eigenvalue used for the projection [re, im].
    pub momentum_eigenvalue: Option<[f64; 2]>,
    /// Spectral diagnostics of the blocks used.
    pub diagnostics: Diagnostics,
    /// Green-Kubo curves if requested.
    pub curves: Option<Curves>,
}

impl Evaluation {
    /// The coefficient of `q` (None if not requested).
    pub fn coefficient(&self, q: Quantity) -> Option<&Coefficient> {
        match q {
            Quantity::Kappa => self.kappa.as_ref(),
            Quantity::Mu => self.mu.as_ref(),
            Quantity::Eta => self.eta.as_ref(),
        }
    }

    /// The plateau margin that governs `q`.
    pub fn margin(&self, q: Quantity) -> Option<f64> {
        match q {
            Quantity::Kappa => self.margins.kappa,
            Quantity::Mu => self.margins.mu,
            Quantity::Eta => self.margins.eta,
        }
    }

    /// The worst eigenvalue condition number of the block `q` is computed from.
    pub fn condition(&self, q: Quantity) -> Option<f64> {
        match q {
            Quantity::Kappa | Quantity::Mu => self.diagnostics.worst_condition_l1,
            Quantity::Eta => self.diagnostics.worst_condition_l2,
        }
    }

    /// What this basis size says about `q`, for the verdict rules.
    pub fn point(&self, q: Quantity) -> Point {
        Point {
            n: self.basis,
            value: self.coefficient(q).and_then(Coefficient::value),
            margin: self.margin(q),
            condition: self.condition(q),
        }
    }
}

/// Coefficients at a fixed basis size N, each with its verdict from the sub-blocks n <= N
/// (docs/verdicts.md): value, error bar and status per requested quantity.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Transport {
    /// Dimension.
    pub d: usize,
    /// alpha.
    pub alpha: f64,
    /// Basis size N.
    pub basis: usize,
    /// Basis scale theta.
    pub theta: f64,
    /// zeta0 of the reference state.
    pub zeta0: f64,
    /// One verdict per requested quantity, in the order kappa, mu, eta.
    pub verdicts: Vec<Verdict>,
    /// The raw Galerkin values at N (plateau details, margins, diagnostics, curves).
    pub raw: Evaluation,
}

impl Transport {
    /// The verdict on `q` (None if not requested).
    pub fn verdict(&self, q: Quantity) -> Option<&Verdict> {
        self.verdicts.iter().find(|v| v.quantity == q)
    }
}

/// v_n = int_0^inf c^(d-1+2l) e^(-c^2/tw) f(c) p_n(c^2/theta) dc, n < nb (p_n the orthonormal
/// Laguerre polynomials of block l), with an nq-node Gauss-Laguerre rule in x = c^2/tw; exact when
/// f is a polynomial in c^2 of degree < 2 nq - nb.
fn radial_projection(
    d: usize,
    l: usize,
    tw: f64,
    nq: usize,
    (nb, theta): (usize, f64),
    f: impl Fn(f64) -> f64,
) -> Result<Vec<f64>> {
    let a = l as f64 + d as f64 / 2.0 - 1.0;
    let rule = crate::quadrature::gauss_laguerre(nq, a)?;
    let table = RecurrenceTable::new(d, l, nb);
    let mut v = vec![0.0; nb];
    for (x, w) in rule.nodes.iter().zip(&rule.weights) {
        let c = (tw * x).sqrt();
        table.accumulate(c * c / theta, w * f(c), &mut v);
    }
    let scale = 0.5 * tw.powf(a + 1.0);
    v.iter_mut().for_each(|x| *x *= scale);
    Ok(v)
}

/// Source and observable vectors of the Green-Kubo integrands.
struct Vectors {
    y_sigma: Vec<f64>,
    x3: Vec<f64>,
    x1: Vec<f64>,
    y_d: Vec<f64>,
    x2: Vec<f64>,
}

fn vectors(refs: &ReferenceState, nb: usize, theta: f64, q: &Quantities) -> Result<Vectors> {
    let d = refs.d;
    let df = d as f64;
    let kn = radial_norm(d);
    let sq = (sphere_area(d) / df).sqrt();
    let nq = nb + refs.max_index() + 4;
    let thc = refs.theta;
    let basis = (nb, theta);
    // trial-side Gaussian prefactor theta^(-d/2) pi^(-d/2) (its e^(-c^2/theta) is in the rule)
    let gt = theta.powf(-df / 2.0) * PI.powf(-df / 2.0);
    // chi and c chi' without their Gaussian e^(-c^2/thc), which is in the rule
    let chi = |c: f64| refs.chi_and_radial_derivative_unweighted(c);
    let (mut y_sigma, mut x3, mut x1, mut y_d, mut x2) = (vec![], vec![], vec![], vec![], vec![]);
    if q.kappa || q.mu {
        // test side of Sigma_z: y_n = int psi_n Sigma_z
        //   = sq K theta^(-1/2) gt int c^(d+1) e^(-c^2/theta) p_n (c^2 - (d+2)/2)
        let pre = sq * kn / theta.sqrt();
        y_sigma = radial_projection(d, 1, theta, nq, basis, |c| {
            gt * pre * (c * c - (df + 2.0) / 2.0)
        })?;
        // trial coefficients of c_z g(c): x_n = sq K theta^(-1/2) int c^(d+1) p_n g, with
        // g = -(d chi + c chi') for c xi3 and (1 + d) chi + c chi' for c xi1 (2.17)
        x3 = radial_projection(d, 1, thc, nq, basis, |c| {
            let (ch, cd) = chi(c);
            -pre * (df * ch + cd)
        })?;
        x1 = radial_projection(d, 1, thc, nq, basis, |c| {
            let (ch, cd) = chi(c);
            pre * ((1.0 + df) * ch + cd)
        })?;
    }
    if q.eta {
        // y_n = int psi_n c^2 Y_2m = K/theta gt int c^(d+3) e^(-c^2/theta) p_n
        y_d = radial_projection(d, 2, theta, nq, basis, |_| gt * kn / theta)?;
        // c_i c_j xi2_j = c_i c_j f with f = -chi'/c: x_n = K/theta int c^(d+3) p_n f
        x2 = radial_projection(d, 2, thc, nq, basis, |c| -kn / theta * chi(c).1 / (c * c))?;
    }
    Ok(Vectors {
        y_sigma,
        x3,
        x1,
        y_d,
        x2,
    })
}

fn col(v: &[f64]) -> Mat<f64> {
    Mat::from_fn(v.len(), 1, |i, _| v[i])
}

/// Solve (A + shift) z = b for real A, b and return y^T z.
fn solve_dot(a: &Mat<f64>, shift: f64, b: &[f64], y: &[f64]) -> Result<f64> {
    let n = a.nrows();
    let m = Mat::from_fn(n, n, |i, j| a[(i, j)] + if i == j { shift } else { 0.0 });
    let z = m.partial_piv_lu().solve(col(b));
    let v: f64 = (0..n).map(|i| y[i] * z[(i, 0)]).sum();
    if !v.is_finite() {
        return Err(SonineError::LinearAlgebra(
            "singular Green-Kubo solve".into(),
        ));
    }
    Ok(v)
}

/// Index of the momentum mode (closest to +zeta0/2) in the l = 1 spectrum.
fn momentum_index(e: &Eigen, zeta0: f64) -> usize {
    spectrum::hydrodynamic_modes(1, &e.values, zeta0)[0].index
}

/// Remove the component of b along the right eigenvector r_m (oblique projector with l_m);
/// real because the momentum mode is real.
fn project(e: &Eigen, m: usize, b: &[f64]) -> Vec<f64> {
    let r = e.right.as_ref().expect("vectors");
    let l = e.left.as_ref().expect("vectors");
    let n = b.len();
    let lr: c64 = (0..n).map(|i| l[(i, m)].conj() * r[(i, m)]).sum();
    let lb: c64 = (0..n).map(|i| l[(i, m)].conj() * b[i]).sum();
    let c = lb / lr;
    (0..n).map(|i| b[i] - (c * r[(i, m)]).re).collect()
}

/// Largest real part among eigenvalues except index `skip`, with the eigenvalue.
fn leading(values: &[c64], skip: Option<usize>) -> Option<c64> {
    values
        .iter()
        .enumerate()
        .filter(|(i, _)| Some(*i) != skip)
        .map(|(_, v)| *v)
        .max_by(|a, b| a.re.partial_cmp(&b.re).unwrap_or(std::cmp::Ordering::Equal))
}

/// The Green-Kubo time integral int_0^s e^(s' (lambda + shift)) ds' of one mode.
fn mode_integral(lam: c64, shift: f64, s: f64) -> c64 {
    let z = lam + c64::new(shift, 0.0);
    if z.norm() * s < 1e-8 {
        return c64::new(s, 0.0) + z * (s * s / 2.0);
    }
    ((z * s).exp() - c64::new(1.0, 0.0)) / z
}

/// y^T int_0^s e^(s'(A + shift)) ds' P b from the eigen-decomposition (mode `skip` removed).
fn curve(e: &Eigen, skip: Option<usize>, shift: f64, b: &[f64], y: &[f64], s: &[f64]) -> Vec<f64> {
    let r = e.right.as_ref().expect("vectors");
    let l = e.left.as_ref().expect("vectors");
    let n = b.len();
    let terms: Vec<(c64, c64)> = (0..n)
        .filter(|&i| Some(i) != skip)
        .map(|i| {
            let lr: c64 = (0..n).map(|k| l[(k, i)].conj() * r[(k, i)]).sum();
            let lb: c64 = (0..n).map(|k| l[(k, i)].conj() * b[k]).sum();
            let yr: c64 = (0..n).map(|k| r[(k, i)] * y[k]).sum();
            (e.values[i], yr * lb / lr)
        })
        .collect();
    s.iter()
        .map(|&t| {
            terms
                .iter()
                .map(|&(lam, w)| w * mode_integral(lam, shift, t))
                .sum::<c64>()
                .re
        })
        .collect()
}

/// Raw transport coefficients at the assembly's basis size from already assembled blocks
/// (l = 1 for kappa/mu, l = 2 for eta); no verdict (see [`certify`]).
pub fn evaluate(
    asm: &Assembly,
    refs: &ReferenceState,
    q: &Quantities,
    curve_s: Option<&[f64]>,
) -> Result<Evaluation> {
    let d = asm.d;
    let z = asm.zeta0;
    let nb = asm.basis;
    check_basis(nb, q)?;
    let v = vectors(refs, nb, asm.theta, q)?;
    let k0 = kappa_tilde_0(d)?;
    let e0 = eta_tilde_0(d)?;
    let mut margins = Margins {
        kappa: None,
        mu: None,
        eta: None,
    };
    let (mut kappa, mut mu, mut eta) = (None, None, None);
    let mut curves = curve_s.map(|s| Curves {
        s: s.to_vec(),
        kappa: None,
        mu: None,
        eta: None,
    });
    let mut mom = None;
    let mut diag = Diagnostics::default();
    if q.kappa || q.mu {
        let b1 = asm
            .block(1)
            .ok_or_else(|| SonineError::InvalidParameter("kappa/mu need the l = 1 block".into()))?;
        let e = spectrum::eigen(&b1.lambda)?;
        let m = momentum_index(&e, z);
        mom = Some([e.values[m].re, e.values[m].im]);
        let lead = leading(&e.values, Some(m));
        diag.leading_l1 = lead.map(|v| [v.re, v.im]);
        diag.worst_condition_l1 = worst(&e, Some(m));
        let mk = lead.map(|v| -0.5 * z - v.re).unwrap_or(f64::INFINITY);
        let mm = lead.map(|v| (0.0 - v.re).min(mk)).unwrap_or(f64::INFINITY);
        margins.kappa = Some(mk);
        margins.mu = Some(mm);
        let x3 = project(&e, m, &v.x3);
        let x1 = project(&e, m, &v.x1);
        // deflate the momentum mode so the solves stay regular at alpha = 1
        let lam = deflate(&b1.lambda, &e, m, -(1.0 + z));
        let kt = -0.5 * solve_dot(&lam, 0.5 * z, &x3, &v.y_sigma)?;
        let no_plateau = |bound: f64, what: &str| {
            let v = lead.unwrap_or(c64::new(f64::NAN, f64::NAN));
            Coefficient::NoPlateau {
                l: 1,
                eigenvalue: [v.re, v.im],
                bound,
                reason: format!(
                    "no hydrodynamic plateau for {what}: l = 1 kinetic eigenvalue {:.6}{:+.6}i has Re >= {bound:.6}",
                    v.re, v.im
                ),
            }
        };
        if q.kappa {
            kappa = Some(if mk > 0.0 {
                Coefficient::Value { value: kt / k0 }
            } else {
                no_plateau(-0.5 * z, "kappa")
            });
        }
        if q.mu {
            mu = Some(if mm > 0.0 {
                let mt = -solve_dot(&lam, 0.0, &x1, &v.y_sigma)? + 2.0 * kt;
                Coefficient::Value { value: mt / k0 }
            } else {
                no_plateau(if mk <= 0.0 { -0.5 * z } else { 0.0 }, "mu")
            });
        }
        if let (Some(c), Some(s)) = (curves.as_mut(), curve_s) {
            let kc = curve(&e, Some(m), 0.5 * z, &v.x3, &v.y_sigma, s);
            if q.kappa {
                c.kappa = Some(kc.iter().map(|x| 0.5 * x / k0).collect());
            }
            if q.mu {
                let mc = curve(&e, Some(m), 0.0, &v.x1, &v.y_sigma, s);
                c.mu = Some(mc.iter().zip(&kc).map(|(a, b)| (a + b) / k0).collect());
            }
        }
    }
    if q.eta {
        let b2 = asm
            .block(2)
            .ok_or_else(|| SonineError::InvalidParameter("eta needs the l = 2 block".into()))?;
        let pre = sphere_area(d) / (d as f64 * (d as f64 + 2.0));
        let e2 = spectrum::eigen(&b2.lambda)?;
        let lead = leading(&e2.values, None);
        diag.leading_l2 = lead.map(|v| [v.re, v.im]);
        diag.worst_condition_l2 = worst(&e2, None);
        let me = lead.map(|v| 0.5 * z - v.re).unwrap_or(f64::INFINITY);
        margins.eta = Some(me);
        eta = Some(if me > 0.0 {
            let et = -pre * solve_dot(&b2.lambda, -0.5 * z, &v.x2, &v.y_d)?;
            Coefficient::Value { value: et / e0 }
        } else {
            let v = lead.unwrap_or(c64::new(f64::NAN, f64::NAN));
            Coefficient::NoPlateau {
                l: 2,
                eigenvalue: [v.re, v.im],
                bound: 0.5 * z,
                reason: format!(
                    "no hydrodynamic plateau for eta: l = 2 eigenvalue {:.6}{:+.6}i has Re >= {:.6}",
                    v.re,
                    v.im,
                    0.5 * z
                ),
            }
        });
        if let (Some(c), Some(s)) = (curves.as_mut(), curve_s) {
            let ec = curve(&e2, None, -0.5 * z, &v.x2, &v.y_d, s);
            c.eta = Some(ec.iter().map(|x| pre * x / e0).collect());
        }
    }
    Ok(Evaluation {
        d,
        alpha: asm.alpha,
        basis: nb,
        theta: asm.theta,
        zeta0: z,
        kappa,
        mu,
        eta,
        margins,
        momentum_eigenvalue: mom,
        diagnostics: diag,
        curves,
    })
}

/// Largest eigenvalue condition number 1/|y^H x| of a block (optionally skipping one mode).
fn worst(e: &Eigen, skip: Option<usize>) -> Option<f64> {
    e.condition.as_ref().map(|c| {
        c.iter()
            .enumerate()
            .filter(|(i, _)| Some(*i) != skip)
            .fold(0.0f64, |a, (_, &x)| a.max(x))
    })
}

/// A - (lambda_m - target) r_m l_m^H/(l_m^H r_m): moves the momentum eigenvalue to `target` and
/// leaves the others and all eigenvectors unchanged (used with right-hand sides free of r_m, so
/// the solution does not depend on the target; -(1 + zeta0) keeps both shifted solves regular).
fn deflate(a: &Mat<f64>, e: &Eigen, m: usize, target: f64) -> Mat<f64> {
    let r = e.right.as_ref().expect("vectors");
    let l = e.left.as_ref().expect("vectors");
    let n = a.nrows();
    let lr: c64 = (0..n).map(|i| l[(i, m)].conj() * r[(i, m)]).sum();
    let shift = e.values[m] - c64::new(target, 0.0);
    Mat::from_fn(n, n, |i, j| {
        a[(i, j)] - (shift * r[(i, m)] * l[(j, m)].conj() / lr).re
    })
}

/// kappa and mu need a heat-flux function in l = 1: N >= 2 (n = 0 is the momentum mode).
pub fn check_basis(n: usize, q: &Quantities) -> Result<()> {
    if (q.kappa || q.mu) && n < 2 {
        return Err(SonineError::InvalidParameter(
            "kappa and mu need N >= 2: at N = 1 the l = 1 block holds only the momentum function"
                .into(),
        ));
    }
    Ok(())
}

/// Coefficients with verdicts from an assembly at basis size N: the raw values at N plus, per
/// quantity, the verdict of [`crate::verdict::fixed`] on the sequence over the leading sub-blocks
/// n = 1..N (exact truncations of the same blocks, so nothing is assembled again). Green-Kubo
/// curves, if requested, are computed at N only.
pub fn certify(
    asm: &Assembly,
    refs: &ReferenceState,
    q: &Quantities,
    curve_s: Option<&[f64]>,
) -> Result<Transport> {
    let n = asm.basis;
    check_basis(n, q)?;
    let raw = evaluate(asm, refs, q, curve_s)?;
    let qs = q.list();
    let mut points: Vec<Vec<Point>> = vec![Vec::new(); qs.len()];
    for m in 1..n {
        let qm = q.at_basis(m);
        if qm.is_empty() {
            continue;
        }
        let e = evaluate(&asm.truncate(m)?, refs, &qm, None)?;
        for (i, &x) in qs.iter().enumerate() {
            if qm.contains(x) {
                points[i].push(e.point(x));
            }
        }
    }
    let verdicts = qs
        .iter()
        .zip(points)
        .map(|(&x, mut pts)| {
            pts.push(raw.point(x));
            let mut v = crate::verdict::fixed(x, &Sequence::new(asm.theta, pts));
            if let (Status::NoPlateau, Some(Coefficient::NoPlateau { reason, .. })) =
                (v.status, raw.coefficient(x))
            {
                v.reason = reason.clone();
            }
            v
        })
        .collect();
    Ok(Transport {
        d: asm.d,
        alpha: asm.alpha,
        basis: n,
        theta: asm.theta,
        zeta0: asm.zeta0,
        verdicts,
        raw,
    })
}

fn request(refs: &ReferenceState, basis: usize, theta: f64, q: &Quantities) -> AssemblyRequest {
    AssemblyRequest {
        d: refs.d,
        alpha: refs.alpha,
        reference: refs.clone(),
        blocks: q.blocks(),
        basis,
        theta,
    }
}

/// The requested coefficients at one alpha and a fixed basis size N, each with its value, error
/// bar and verdict (see [`certify`]); assembles only the blocks they need. Needs an exact engine:
/// the verdict compares sub-blocks of the same assembly, which for a statistical engine share its
/// samples (use [`transport_batches`] there).
///
/// ```
/// use sonine::collision::gauss::GaussEngine;
/// use sonine::model::reference::ReferenceState;
/// use sonine::transport::{transport, Quantities, Quantity, Status};
/// let chi = ReferenceState::first_sonine(3, 0.8).unwrap();
/// let q = Quantities { kappa: true, mu: true, eta: false };
/// let t = transport(&chi, 12, 1.0, &q, None, &GaussEngine::default()).unwrap();
/// let kappa = t.verdict(Quantity::Kappa).unwrap();
/// assert_eq!(kappa.status, Status::Converged);
/// assert!(kappa.contains(1.196865849)); // the converged value of a larger study
/// ```
pub fn transport(
    refs: &ReferenceState,
    basis: usize,
    theta: f64,
    q: &Quantities,
    curve_s: Option<&[f64]>,
    engine: &dyn CollisionEngine,
) -> Result<Transport> {
    require_exact(
        engine,
        "a fixed-N verdict (it compares the sub-blocks N-1, N-2 of one assembly)",
    )?;
    check_basis(basis, q)?;
    let asm = assemble(&request(refs, basis, theta, q), engine)?;
    certify(&asm, refs, q, curve_s)
}

/// The raw coefficients at one basis size, without a verdict (any engine; the low-level route of
/// studies, batch estimates and benchmarks).
pub fn raw(
    refs: &ReferenceState,
    basis: usize,
    theta: f64,
    q: &Quantities,
    curve_s: Option<&[f64]>,
    engine: &dyn CollisionEngine,
) -> Result<Evaluation> {
    check_basis(basis, q)?;
    let asm = assemble(&request(refs, basis, theta, q), engine)?;
    evaluate(&asm, refs, q, curve_s)
}

/// A coefficient estimate with a statistical error from independent batches (Monte Carlo).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct BatchEstimate {
    /// (mean, standard error of the mean) of kappa* over the batches; None when any batch had
    /// no plateau for it.
    pub kappa: Option<(f64, f64)>,
    /// mu*.
    pub mu: Option<(f64, f64)>,
    /// eta*.
    pub eta: Option<(f64, f64)>,
    /// Number of batches.
    pub batches: usize,
    /// Batches in which some requested coefficient had no plateau.
    pub no_plateau: usize,
    /// One verdict per requested quantity: `statistical` (mean +- standard error) or
    /// `no_plateau` (some batch had none).
    pub verdicts: Vec<Verdict>,
}

impl BatchEstimate {
    /// The verdict on `q` (None if not requested).
    pub fn verdict(&self, q: Quantity) -> Option<&Verdict> {
        self.verdicts.iter().find(|v| v.quantity == q)
    }
}

/// Uncertainty propagation by repeated batches: the coefficients are computed from `batches`
/// independent assemblies (engines from `make(b)`, which must be statistical, e.g. Monte Carlo
/// with different seeds) and reported as mean +- standard error of the mean. The spread includes
/// every correlation between matrix elements; the bias of the nonlinear map (of the order of the
/// variance of one batch) is not corrected, nor is the truncation in N assessed.
pub fn transport_batches(
    refs: &ReferenceState,
    basis: usize,
    theta: f64,
    q: &Quantities,
    batches: usize,
    make: &dyn Fn(usize) -> Box<dyn CollisionEngine>,
) -> Result<BatchEstimate> {
    if batches < 2 {
        return Err(SonineError::InvalidParameter(
            "at least 2 batches are needed for an error estimate".into(),
        ));
    }
    let mut vals: [Vec<f64>; 3] = [vec![], vec![], vec![]];
    let mut failed = [0usize; 3];
    let mut bad = 0;
    for b in 0..batches {
        let e = make(b);
        if e.kind() == EngineKind::Exact {
            return Err(SonineError::InvalidParameter(format!(
                "batch estimates need a statistical engine: the {} engine is exact, so every batch would be the same (use transport)",
                e.name()
            )));
        }
        let t = raw(refs, basis, theta, q, None, e.as_ref())?;
        let mut ok = true;
        for (i, c) in [&t.kappa, &t.mu, &t.eta].iter().enumerate() {
            if let Some(c) = c {
                match c.value() {
                    Some(v) => vals[i].push(v),
                    None => {
                        ok = false;
                        failed[i] += 1;
                    }
                }
            }
        }
        if !ok {
            bad += 1;
        }
    }
    // a quantity without a plateau in any batch gets no value: averaging only the batches that
    // had one would select on the noise
    let stat = |v: &Vec<f64>, failed: usize| -> Option<(f64, f64)> {
        if failed > 0 || v.len() < 2 {
            return None;
        }
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
        Some((m, (var / n).sqrt()))
    };
    let est = [
        stat(&vals[0], failed[0]),
        stat(&vals[1], failed[1]),
        stat(&vals[2], failed[2]),
    ];
    let verdicts = q
        .list()
        .into_iter()
        .map(|x| {
            let i = x as usize;
            let (status, reason) = match est[i] {
                Some(_) => (
                    Status::Statistical,
                    format!(
                        "mean +- standard error of {batches} independent batches at N = {basis} (theta = {theta}); the truncation in N is not assessed"
                    ),
                ),
                None => (
                    Status::NoPlateau,
                    format!(
                        "{} of {batches} batches had no hydrodynamic plateau for {x} at N = {basis}",
                        failed[i]
                    ),
                ),
            };
            Verdict {
                quantity: x,
                status,
                value: est[i].map(|e| e.0),
                error: est[i].map(|e| e.1),
                theta: Some(theta),
                window: Some([basis, basis]),
                breakdown_at: None,
                reason,
            }
        })
        .collect();
    Ok(BatchEstimate {
        kappa: est[0],
        mu: est[1],
        eta: est[2],
        batches,
        no_plateau: bad,
        verdicts,
    })
}

/// Transport coefficients with verdicts for many reference states (an alpha sweep at fixed N and
/// theta; see [`certify`]). When the sweep has more points than the Chebyshev nodes an exact
/// tabulation in beta needs (2(N-1) + l + 1, see [`crate::collision::tabulation`]), the blocks
/// are tabulated once and evaluated per alpha; otherwise every alpha is assembled directly. The
/// two routes agree to rounding, and the truncation to the sub-blocks is exact on either. All
/// states must share d, the Sonine indices and the expansion scale. Needs an exact engine
/// (interpolating noisy matrices would hide their errors).
pub fn sweep(
    refs: &[ReferenceState],
    basis: usize,
    theta: f64,
    q: &Quantities,
    curve_s: Option<&[f64]>,
    engine: &dyn CollisionEngine,
) -> Result<Vec<Transport>> {
    use crate::collision::tabulation::{node_count, Sweep};
    use rayon::prelude::*;
    require_exact(
        engine,
        "an alpha sweep (beta tabulation and fixed-N verdicts)",
    )?;
    let Some(first) = refs.first() else {
        return Ok(Vec::new());
    };
    check_basis(basis, q)?;
    let blocks = q.blocks();
    let nodes = blocks
        .iter()
        .map(|&l| node_count(l, basis))
        .max()
        .unwrap_or(1);
    if refs.len() <= nodes {
        return refs
            .par_iter()
            .map(|r| transport(r, basis, theta, q, curve_s, engine))
            .collect();
    }
    let table = Sweep::new(first, &blocks, basis, theta, engine)?;
    refs.par_iter()
        .map(|r| {
            let asm = table.assemble(r)?;
            certify(&asm, r, q, curve_s)
        })
        .collect()
}

impl std::str::FromStr for Quantities {
    type Err = SonineError;
    fn from_str(s: &str) -> Result<Self> {
        Quantities::parse(s)
    }
}
