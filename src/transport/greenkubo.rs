//! The Green-Kubo vectors and solves at one basis size (module docs of [`crate::transport`]):
//! the projections y_S, x_3, x_1 (l = 1) and y_D, x_2 (l = 2) of the source and observable, the
//! momentum projector P and deflation, the plateau margins, the long-time solves and the
//! finite-time curves from one eigendecomposition per block.

use super::{check_basis, Coefficient, Diagnostics, Margins, Quantities, Quantity};
use crate::collision::Assembly;
use crate::error::{Result, SonineError};
use crate::model::basis::{radial_norm, sphere_area, RecurrenceTable};
use crate::model::reference::ReferenceState;
use crate::references::{eta_tilde_0, kappa_tilde_0};
use crate::spectrum::{self, Eigen};
use crate::verdict::{Point, ROUNDING_PER_CONDITION};
use faer::prelude::Solve;
use faer::{c64, Mat};
use std::f64::consts::PI;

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
/// [`evaluate`] and [`raw`](super::raw); [`Transport`](super::Transport) adds the verdicts).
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
    /// Magnitude of the larger of the two terms mu* is the difference of (reduced units; None
    /// when mu* was not computed): the scale of its rounding error ([`Evaluation::point`]).
    #[serde(skip)]
    pub mu_terms: Option<f64>,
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

    /// The 2-norm condition number of the Green-Kubo solve(s) of `q`'s block.
    pub fn solve_condition(&self, q: Quantity) -> Option<f64> {
        match q {
            Quantity::Kappa | Quantity::Mu => self.diagnostics.solve_condition_l1,
            Quantity::Eta => self.diagnostics.solve_condition_l2,
        }
    }

    /// What this basis size says about `q`, for the verdict rules; its absolute rounding floor
    /// is the solve's condition number times [`ROUNDING_PER_CONDITION`] times the magnitude of
    /// the terms: |value| for kappa* and eta*, the larger of the two solves' terms for mu*
    /// (mu* = (2 kappa~ - y^T Lambda1^(-1) P x_1)/kappa~0 is a difference of O(kappa*) terms).
    pub fn point(&self, q: Quantity) -> Point {
        let value = self.coefficient(q).and_then(Coefficient::value);
        let magnitude = match q {
            Quantity::Mu => self.mu_terms.or(value.map(f64::abs)),
            _ => value.map(f64::abs),
        };
        Point {
            n: self.basis,
            value,
            margin: self.margin(q),
            condition: self.condition(q),
            rounding: self
                .solve_condition(q)
                .zip(magnitude)
                .map(|(c, m)| c * ROUNDING_PER_CONDITION * m),
        }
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

/// The Green-Kubo source and observable vectors of the basis (N = `nb`, scale `theta`) around
/// `refs` (docs/theory.md section 6): `y_sigma`, `x3`, `x1` in block l = 1 (the heat-flux
/// observable Sigma_z; the trial coefficients of the sources c xi3 and c xi1 of (2.17)) and
/// `y_d`, `x2` in block l = 2 (the shear observable c^2 Y_2 and the source c c xi2). With the
/// block Lambda^(l), the momentum mode r_m, l_m removed from x (oblique projection) and
/// kappa~0, eta~0 of [`crate::references`], the solves [`evaluate`] does are (alpha < 1;
/// dimensionless)
///
///   kappa* = -(1/2) y_sigma . (Lambda^(1) + zeta0/2)^(-1) P x3 / kappa~0,
///   mu*    = [-y_sigma . (Lambda^(1))^(-1) P x1 + 2 kappa* kappa~0] / kappa~0,
///   eta*   = -|S_d|/(d(d+2)) y_d . (Lambda^(2) - zeta0/2)^(-1) x2 / eta~0.
#[derive(Clone, Debug, PartialEq)]
pub struct GreenKuboVectors {
    /// l = 1 observable of the heat flux.
    pub y_sigma: Vec<f64>,
    /// l = 1 source of kappa.
    pub x3: Vec<f64>,
    /// l = 1 source of mu.
    pub x1: Vec<f64>,
    /// l = 2 observable of the pressure tensor.
    pub y_d: Vec<f64>,
    /// l = 2 source of eta.
    pub x2: Vec<f64>,
}

/// The Green-Kubo vectors of every quantity ([`GreenKuboVectors`]).
///
/// Errors: invalid basis size or scale.
pub fn green_kubo_vectors(
    refs: &ReferenceState,
    nb: usize,
    theta: f64,
) -> Result<GreenKuboVectors> {
    crate::model::basis::check_basis_size(nb)?;
    crate::model::basis::check_theta(theta)?;
    let v = vectors(refs, nb, theta, &Quantities::ALL)?;
    Ok(GreenKuboVectors {
        y_sigma: v.y_sigma,
        x3: v.x3,
        x1: v.x1,
        y_d: v.y_d,
        x2: v.x2,
    })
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

/// A + shift (the matrix a Green-Kubo solve inverts).
fn shifted(a: &Mat<f64>, shift: f64) -> Mat<f64> {
    let n = a.nrows();
    Mat::from_fn(n, n, |i, j| a[(i, j)] + if i == j { shift } else { 0.0 })
}

/// Solve m z = b for real m, b and return y^T z.
fn solve_dot(m: &Mat<f64>, b: &[f64], y: &[f64]) -> Result<f64> {
    let n = m.nrows();
    let z = m.partial_piv_lu().solve(col(b));
    let v: f64 = (0..n).map(|i| y[i] * z[(i, 0)]).sum();
    if !v.is_finite() {
        return Err(SonineError::LinearAlgebra(
            "singular Green-Kubo solve".into(),
        ));
    }
    Ok(v)
}

/// Index of the momentum mode (closest to +zeta0/2) in the l = 1 spectrum. Momentum
/// conservation puts it at +zeta0/2 to rounding for every engine; an l = 1 block whose closest
/// eigenvalue is farther than the identification tolerance ([`spectrum::HydroMode::suspect`])
/// does not conserve momentum, and projecting out the wrong mode would give a wrong kappa*,
/// mu* that looks fine, so it is an error.
fn momentum_index(e: &Eigen, zeta0: f64) -> Result<usize> {
    let h = spectrum::hydrodynamic_modes(1, &e.values, zeta0)
        .into_iter()
        .next()
        .ok_or_else(|| SonineError::LinearAlgebra("the l = 1 block has no eigenvalues".into()))?;
    if h.suspect {
        return Err(SonineError::LinearAlgebra(format!(
            "the l = 1 block has no momentum mode: its closest eigenvalue to +zeta0/2 = {:.6e} is {:.6e}{:+.6e}i, {:.1e} away (the block does not conserve momentum)",
            h.expected, h.found[0], h.found[1], h.deviation
        )));
    }
    Ok(h.index)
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

/// A block is lower triangular (row = test function) when every element above the diagonal is
/// at most 1e-12 of the largest element: the moment hierarchy of its kernel closes (the
/// inelastic Maxwell model, docs/theory.md section 13.2; hard-sphere blocks are full).
pub fn triangular(a: &Mat<f64>) -> bool {
    let n = a.nrows();
    let mut big: f64 = 0.0;
    let mut upper: f64 = 0.0;
    for i in 0..n {
        for j in 0..a.ncols() {
            big = big.max(a[(i, j)].abs());
            if j > i {
                upper = upper.max(a[(i, j)].abs());
            }
        }
    }
    upper <= 1e-12 * big
}

/// The size k of the closed problem of a triangular block for the observable y: y^T e^(sA) b
/// and y^T (A - s)^(-1) b involve only the leading k x k sub-block, k = 1 + the last index where
/// y is not round-off (|y_i| > 1e-12 max |y|), because y^T A stays supported on the first k
/// components when A is lower triangular. None for a full block (every mode counts). For the
/// Maxwell model Sigma_z and c_x c_y have k = 2 and 1: the slower higher modes of the block are
/// not seen by kappa*, mu*, eta*, whose plateau test and solve are those of the leading block.
fn closed_size(a: &Mat<f64>, y: &[f64]) -> Option<usize> {
    if !triangular(a) {
        return None;
    }
    let ymax = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Some(
        y.iter()
            .rposition(|v| v.abs() > 1e-12 * ymax)
            .map_or(1, |i| i + 1),
    )
}

/// The leading k x k sub-block of a (all of it for None).
fn lead_block(a: &Mat<f64>, k: Option<usize>) -> Mat<f64> {
    let k = k.unwrap_or(a.nrows()).min(a.nrows());
    Mat::from_fn(k, k, |i, j| a[(i, j)])
}

/// The 2-norm condition number of the solve with `closed`, a leading sub-block of `full`, scaled
/// by ||full||_F/||closed||_F >= 1: the sub-block's elements come out of the assembly of the
/// whole block, so their rounding is relative to its scale, not to the sub-block's (the rounding
/// floor of docs/verdicts.md multiplies this by 1e-14). Equal to the plain condition number
/// when the block is not cut.
fn closed_condition(closed: &Mat<f64>, full: &Mat<f64>) -> Result<f64> {
    let c = spectrum::condition_number(closed)?;
    if closed.nrows() == full.nrows() {
        return Ok(c);
    }
    let frob = |a: &Mat<f64>| {
        let mut s = 0.0;
        for j in 0..a.ncols() {
            for i in 0..a.nrows() {
                s += a[(i, j)] * a[(i, j)];
            }
        }
        s.sqrt()
    };
    Ok(c * (frob(full) / frob(closed)).max(1.0))
}

/// The first k entries of v (all for None).
fn lead_vec(v: &[f64], k: Option<usize>) -> Vec<f64> {
    v[..k.unwrap_or(v.len()).min(v.len())].to_vec()
}

/// The Green-Kubo weights w_i = (y.r_i)(l_i^H b)/(l_i^H r_i) of y^T e^(sA) b = sum_i w_i
/// e^(s lambda_i), mode `skip` left out (zero).
fn weights(e: &Eigen, skip: Option<usize>, b: &[f64], y: &[f64]) -> Vec<c64> {
    let r = e.right.as_ref().expect("vectors");
    let l = e.left.as_ref().expect("vectors");
    let n = b.len();
    (0..n)
        .map(|i| {
            if Some(i) == skip {
                return c64::new(0.0, 0.0);
            }
            let lr: c64 = (0..n).map(|k| l[(k, i)].conj() * r[(k, i)]).sum();
            let lb: c64 = (0..n).map(|k| l[(k, i)].conj() * b[k]).sum();
            let yr: c64 = (0..n).map(|k| r[(k, i)] * y[k]).sum();
            yr * lb / lr
        })
        .collect()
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
    let w = weights(e, skip, b, y);
    let terms: Vec<(c64, c64)> = (0..b.len())
        .filter(|&i| Some(i) != skip)
        .map(|i| (e.values[i], w[i]))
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
/// (l = 1 for kappa/mu, l = 2 for eta); no verdict (see [`certify`](super::certify)).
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
    let mut mu_terms = None;
    let mut diag = Diagnostics::default();
    if q.kappa || q.mu {
        let b1 = asm
            .block(1)
            .ok_or_else(|| SonineError::InvalidParameter("kappa/mu need the l = 1 block".into()))?;
        let e = spectrum::eigen(&b1.lambda)?;
        let m = momentum_index(&e, z)?;
        mom = Some([e.values[m].re, e.values[m].im]);
        // a triangular block: the closed leading problem that Sigma_z sees (closed_size), whose
        // eigendecomposition, momentum projection and deflation are the sub-block's own (those
        // of the full block are the same in exact arithmetic, but its higher eigenvectors are
        // ill-conditioned and leak round-off into the projection: 1e-10 at N = 12)
        let k1 = closed_size(&b1.lambda, &v.y_sigma);
        let sub = match k1 {
            Some(_) => {
                let es = spectrum::eigen(&lead_block(&b1.lambda, k1))?;
                let ms = momentum_index(&es, z)?;
                Some((es, ms))
            }
            None => None,
        };
        let (ee, me) = sub.as_ref().map_or((&e, m), |(es, ms)| (es, *ms));
        let lead = leading(&ee.values, Some(me));
        diag.leading_l1 = lead.map(|v| [v.re, v.im]);
        diag.worst_condition_l1 = worst(ee, Some(me));
        let mk = lead.map(|v| -0.5 * z - v.re).unwrap_or(f64::INFINITY);
        let mm = lead.map(|v| (0.0 - v.re).min(mk)).unwrap_or(f64::INFINITY);
        margins.kappa = Some(mk);
        margins.mu = Some(mm);
        let (x3, x1, ys) = (
            lead_vec(&v.x3, k1),
            lead_vec(&v.x1, k1),
            lead_vec(&v.y_sigma, k1),
        );
        let x3 = project(ee, me, &x3);
        let x1 = project(ee, me, &x1);
        // deflate the momentum mode so the solves stay regular at alpha = 1
        let lam = deflate(&lead_block(&b1.lambda, k1), ee, me, -(1.0 + z));
        let m3 = shifted(&lam, 0.5 * z);
        let kt = -0.5 * solve_dot(&m3, &x3, &ys)?;
        let mut c1 = closed_condition(&m3, &b1.lambda)?;
        if q.mu {
            c1 = c1.max(closed_condition(&lam, &b1.lambda)?);
        }
        diag.solve_condition_l1 = Some(c1);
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
                let s1 = -solve_dot(&lam, &x1, &ys)?;
                let mt = s1 + 2.0 * kt;
                mu_terms = Some(s1.abs().max((2.0 * kt).abs()) / k0);
                Coefficient::Value { value: mt / k0 }
            } else {
                no_plateau(if mk <= 0.0 { -0.5 * z } else { 0.0 }, "mu")
            });
        }
        if let (Some(c), Some(s)) = (curves.as_mut(), curve_s) {
            let kc = curve(ee, Some(me), 0.5 * z, &lead_vec(&v.x3, k1), &ys, s);
            if q.kappa {
                c.kappa = Some(kc.iter().map(|x| 0.5 * x / k0).collect());
            }
            if q.mu {
                let mc = curve(ee, Some(me), 0.0, &lead_vec(&v.x1, k1), &ys, s);
                c.mu = Some(mc.iter().zip(&kc).map(|(a, b)| (a + b) / k0).collect());
            }
        }
    }
    if q.eta {
        let b2 = asm
            .block(2)
            .ok_or_else(|| SonineError::InvalidParameter("eta needs the l = 2 block".into()))?;
        let pre = sphere_area(d) / (d as f64 * (d as f64 + 2.0));
        // a triangular block: the closed leading problem that c_x c_y sees (closed_size)
        let k2 = closed_size(&b2.lambda, &v.y_d);
        let a2 = lead_block(&b2.lambda, k2);
        let (x2, yd) = (lead_vec(&v.x2, k2), lead_vec(&v.y_d, k2));
        let e2 = spectrum::eigen(&a2)?;
        let lead = leading(&e2.values, None);
        diag.leading_l2 = lead.map(|v| [v.re, v.im]);
        diag.worst_condition_l2 = worst(&e2, None);
        let me = lead.map(|v| 0.5 * z - v.re).unwrap_or(f64::INFINITY);
        margins.eta = Some(me);
        let m2 = shifted(&a2, -0.5 * z);
        diag.solve_condition_l2 = Some(closed_condition(&m2, &b2.lambda)?);
        eta = Some(if me > 0.0 {
            let et = -pre * solve_dot(&m2, &x2, &yd)?;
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
            let ec = curve(&e2, None, -0.5 * z, &x2, &yd, s);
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
        mu_terms,
    })
}

/// The reduced kappa*, mu*, eta* of the Green-Kubo solves of [`evaluate`] (same vectors, momentum
/// projection, deflation and shifts) without its plateau test: each requested one is `Some` even
/// where a kinetic eigenvalue crosses the plateau bound. Meaningful only where the modes the
/// source and observable couple to decay; for the inelastic Maxwell model the blocks are
/// triangular and the slow higher modes are decoupled from Sigma_z and c_x c_y, so these are its
/// coefficients at every alpha above the divergence (docs/theory.md section 13.6). Returns
/// [kappa*, mu*, eta*].
///
/// Errors: as [`evaluate`] (missing blocks, N < 2 for kappa or mu, a singular solve).
pub fn solves(asm: &Assembly, refs: &ReferenceState, q: &Quantities) -> Result<[Option<f64>; 3]> {
    let d = asm.d;
    let z = asm.zeta0;
    check_basis(asm.basis, q)?;
    let v = vectors(refs, asm.basis, asm.theta, q)?;
    let k0 = kappa_tilde_0(d)?;
    let mut out = [None; 3];
    if q.kappa || q.mu {
        let b1 = asm
            .block(1)
            .ok_or_else(|| SonineError::InvalidParameter("kappa/mu need the l = 1 block".into()))?;
        let e = spectrum::eigen(&b1.lambda)?;
        let m = momentum_index(&e, z)?;
        let x3 = project(&e, m, &v.x3);
        let x1 = project(&e, m, &v.x1);
        let lam = deflate(&b1.lambda, &e, m, -(1.0 + z));
        let kt = -0.5 * solve_dot(&shifted(&lam, 0.5 * z), &x3, &v.y_sigma)?;
        if q.kappa {
            out[0] = Some(kt / k0);
        }
        if q.mu {
            out[1] = Some((-solve_dot(&lam, &x1, &v.y_sigma)? + 2.0 * kt) / k0);
        }
    }
    if q.eta {
        let b2 = asm
            .block(2)
            .ok_or_else(|| SonineError::InvalidParameter("eta needs the l = 2 block".into()))?;
        let pre = sphere_area(d) / (d as f64 * (d as f64 + 2.0));
        let et = -pre * solve_dot(&shifted(&b2.lambda, -0.5 * z), &v.x2, &v.y_d)?;
        out[2] = Some(et / eta_tilde_0(d)?);
    }
    Ok(out)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::gauss::GaussEngine;
    use crate::collision::{assemble, AssemblyRequest, Interaction};

    /// The l = 1 and l = 2 blocks of one assembly with the Green-Kubo vectors.
    fn blocks(d: usize, alpha: f64, n: usize, theta: f64, imm: bool) -> (Assembly, Vectors) {
        let refs = if imm {
            let cf = crate::references::maxwell::maxwell(d, alpha).unwrap();
            ReferenceState::custom(d, alpha, vec![cf.a2], cf.zeta0).unwrap()
        } else {
            ReferenceState::first_sonine(d, alpha).unwrap()
        };
        let req = AssemblyRequest {
            d,
            alpha,
            reference: refs.clone(),
            blocks: vec![1, 2],
            basis: n,
            theta,
        };
        let engine = GaussEngine::with_interaction(if imm {
            Interaction::maxwell(d).unwrap()
        } else {
            Interaction::HardSpheres
        });
        let asm = assemble(&req, &engine).unwrap();
        let v = vectors(&refs, n, theta, &Quantities::ALL).unwrap();
        (asm, v)
    }

    /// The closed-problem rule applies to the inelastic Maxwell model and leaves hard spheres
    /// alone: hard-sphere blocks are full (not [`triangular`]), so every kinetic mode counts in
    /// their plateau test and solve as before; the Maxwell model's blocks are triangular, Sigma_z
    /// and c_x c_y close on the leading 2 x 2 and 1 x 1 sub-blocks, and the Green-Kubo weights
    /// (y.r_i)(l_i.b)/(l_i.r_i) of every mode outside them are round-off (1e-11 of the total at d = 3, alpha = 0.2, N = 8, growing
    /// to 5e-8 at N = 16 with the eigenvector condition: the reason the closed problem, not a
    /// weight threshold, decides which modes count).
    #[test]
    fn only_triangular_blocks_close_and_their_outer_modes_carry_no_weight() {
        for (d, alpha, n, theta) in [(3, 0.3, 12, 1.0), (3, 0.9, 16, 2.0), (2, 0.2, 16, 4.0)] {
            let (asm, v) = blocks(d, alpha, n, theta, false);
            assert_eq!(closed_size(&asm.block(1).unwrap().lambda, &v.y_sigma), None);
            assert_eq!(closed_size(&asm.block(2).unwrap().lambda, &v.y_d), None);
        }
        for (d, alpha, n) in [(3, 0.2, 8), (3, 0.7, 16), (2, 0.5, 12)] {
            let (asm, v) = blocks(d, alpha, n, 1.0, true);
            let (b1, b2) = (&asm.block(1).unwrap().lambda, &asm.block(2).unwrap().lambda);
            assert_eq!(closed_size(b1, &v.y_sigma), Some(2), "d {d} alpha {alpha}");
            assert_eq!(closed_size(b2, &v.y_d), Some(1), "d {d} alpha {alpha}");
            let e1 = spectrum::eigen(b1).unwrap();
            let m = momentum_index(&e1, asm.zeta0).unwrap();
            let w1 = weights(&e1, Some(m), &project(&e1, m, &v.x3), &v.y_sigma);
            let e2 = spectrum::eigen(b2).unwrap();
            let w2 = weights(&e2, None, &v.x2, &v.y_d);
            for w in [w1, w2] {
                let mut r: Vec<f64> = w.iter().map(|x| x.norm()).collect();
                let total: f64 = r.iter().sum();
                r.sort_by(|a, b| b.partial_cmp(a).unwrap());
                // one coupled mode (weight ~ total), the others round-off
                assert!(r[0] > 0.5 * total, "d {d} alpha {alpha}: {r:?}");
                assert!(r[1] < 1e-6 * total, "d {d} alpha {alpha}: {r:?}");
            }
        }
    }

    /// The momentum mode is identified only within the tolerance of
    /// [`spectrum::hydrodynamic_modes`]: an l = 1 block without an eigenvalue near +zeta0/2 (a
    /// block that does not conserve momentum) is an error naming the closest eigenvalue, not a
    /// silent projection of whichever mode is closest. Exact input: a diagonal matrix's
    /// eigenvalues are its diagonal.
    #[test]
    fn a_block_without_a_momentum_mode_is_an_error() {
        let zeta0 = 0.2;
        let with = Mat::from_fn(3, 3, |i, j| if i == j { [-1.0, 0.1, -2.0][i] } else { 0.0 });
        let e = spectrum::eigen(&with).unwrap();
        let m = momentum_index(&e, zeta0).unwrap();
        assert!((e.values[m].re - 0.1).abs() < 1e-14);
        // closest eigenvalue 0.05 away from +zeta0/2, beyond zeta0/8 = 0.025
        let without = Mat::from_fn(
            3,
            3,
            |i, j| if i == j { [-1.0, 0.15, -2.0][i] } else { 0.0 },
        );
        let e = spectrum::eigen(&without).unwrap();
        let msg = momentum_index(&e, zeta0).unwrap_err().to_string();
        assert!(
            msg.contains("no momentum mode") && msg.contains("1.5"),
            "{msg}"
        );
        assert!(!msg.contains('\n'));
    }
}
