//! Self-consistent homogeneous cooling state (docs/theory.md, section 2).
//!
//! The Galerkin projection of the HCS equation (zeta0/2) div_c(c chi) = J[chi, chi] onto the l = 0
//! test functions phi_0..phi_K, with chi = theta^(-d/2) M(c/sqrt theta) sum_k a_k S_k(c^2/theta),
//! is a set of quadratic equations in a_2..a_K (a_0 = 1, a_1 = 1 - 1/theta fixed by the
//! normalisation), solved by Newton with the exact projected collision tensor
//! <phi_i, J[chi_j, chi_k]> from the Gauss engine; zeta0 = -(2/d) int c^2 J[chi, chi] comes from
//! the energy equation. The reference state itself lives in [`crate::model::reference`].
//!
//! [`study`] solves every K' <= K from one tensor and judges a_2, a_3 and zeta0 as sequences in K
//! with the one verdict engine ([`crate::verdict`], docs/verdicts.md).

use crate::collision::{gauss::GaussEngine, BlockSpec, CollisionEngine};
use crate::error::Result;
use crate::model::basis::{check_theta, drift_matrix};
use crate::model::reference::{
    a2_first_sonine, sonine_to_basis, ReferenceKind, ReferenceSpec, ReferenceState,
};
use crate::model::{check_alpha, check_dim};
use crate::verdict::{judge, Point, Sequence, Status, Summary};

/// The projected collision tensor T_j[(i, k)] = <phi_i, J[chi_j, chi_k]> of the Sonine
/// components chi_k = theta^(-d/2) M(c/sqrt theta) S_k(c^2/theta), i, j, k = 0..=K, and the
/// projected drift G_i(a) = <phi_i, div(c chi)> = -sum_k a_k sigma_k D_ik (docs/theory.md section 2).
#[derive(Clone, Debug)]
pub struct CollisionTensor {
    d: usize,
    k: usize,
    sigma: Vec<f64>,
    /// t[[j, i, k]] = <phi_i, J[chi_j, chi_k]>.
    t: ndarray::Array3<f64>,
    drift: faer::Mat<f64>,
}

impl CollisionTensor {
    /// Assemble exactly (Gauss engine) for terms up to K, scale theta.
    pub fn new(d: usize, alpha: f64, k: usize, theta: f64) -> Result<Self> {
        Self::with_kernel(d, alpha, k, theta, crate::collision::Kernel::HardSpheres)
    }

    /// [`CollisionTensor::new`] for the collision model `kernel`.
    pub fn with_kernel(
        d: usize,
        alpha: f64,
        k: usize,
        theta: f64,
        kernel: crate::collision::Kernel,
    ) -> Result<Self> {
        check_dim(d)?;
        check_alpha(alpha)?;
        check_theta(theta)?;
        if !(2..=MAX_TERMS).contains(&k) {
            return Err(crate::SonineError::InvalidParameter(format!(
                "number of Sonine terms K must be in 2..={MAX_TERMS}, got {k}"
            )));
        }
        let spec = BlockSpec::new(d, 0, crate::model::beta(alpha), theta, k + 1, theta)?;
        let chi: Vec<usize> = (0..=k).collect();
        // only <phi_i, J[chi_j, chi_k]> with chi_j first is read
        let mats =
            GaussEngine::with_interaction(kernel.interaction(d)?).first_components(&spec, &chi)?;
        let sigma: Vec<f64> = (0..=k).map(|j| sonine_to_basis(d, j)).collect();
        let t = ndarray::Array3::from_shape_fn((k + 1, k + 1, k + 1), |(j, i, kk)| {
            sigma[kk] * mats[j][(i, kk)]
        });
        Ok(Self {
            d,
            k,
            sigma,
            t,
            drift: drift_matrix(d, 0, k + 1)?,
        })
    }

    /// F_i(a) = <phi_i, J[chi, chi]> for chi = sum_k a_k chi_k, i = 0..=K' (K' = a.len()-1 <= K).
    pub fn collision(&self, a: &[f64]) -> Vec<f64> {
        let kk = a.len();
        (0..kk)
            .map(|i| {
                let mut s = 0.0;
                for (j, aj) in a.iter().enumerate() {
                    for (k, ak) in a.iter().enumerate() {
                        s += aj * ak * self.t[[j, i, k]];
                    }
                }
                s
            })
            .collect()
    }

    /// G_i(a) = <phi_i, div(c chi)>.
    pub fn drift(&self, a: &[f64]) -> Vec<f64> {
        (0..a.len())
            .map(|i| {
                -(0..a.len())
                    .map(|k| a[k] * self.sigma[k] * self.drift[(i, k)])
                    .sum::<f64>()
            })
            .collect()
    }

    /// The tensor t[[j, i, k]] = <phi_i, J[chi_j, chi_k]> (phi_i the l = 0 test functions).
    pub fn tensor(&self) -> &ndarray::Array3<f64> {
        &self.t
    }

    /// Largest K available.
    pub fn max_terms(&self) -> usize {
        self.k
    }
}

/// Largest number of Sonine terms K of the self-consistent HCS.
pub const MAX_TERMS: usize = 16;

/// Self-consistent HCS in K Sonine terms (docs/theory.md section 2).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HcsSolution {
    /// Dimension.
    pub d: usize,
    /// alpha.
    pub alpha: f64,
    /// Scale theta of the expansion.
    pub theta: f64,
    /// Number of terms K.
    pub terms: usize,
    /// a_2..a_K.
    pub a: Vec<f64>,
    /// zeta0 = -(2/d) int c^2 J[chi, chi] (energy equation).
    pub zeta0: f64,
    /// max_k |<S_k, (zeta0/2) div(c chi) - J[chi, chi]>|, k = 2..K, at the solution.
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

/// Residuals R_i = (zeta0/2) G_i - F_i (i = 2..K) and zeta0 = 2 F_1/G_1 for full coefficients a.
fn residual(t: &CollisionTensor, a: &[f64]) -> (Vec<f64>, f64) {
    let f = t.collision(a);
    let g = t.drift(a);
    let z = 2.0 * f[1] / g[1];
    let r = (2..a.len()).map(|i| 0.5 * z * g[i] - f[i]).collect();
    (r, z)
}

/// Solve the K-term Galerkin HCS by Newton from first Sonine, with the collision tensor given.
pub fn solve_with(t: &CollisionTensor, alpha: f64, k: usize, theta: f64) -> Result<HcsSolution> {
    if k < 2 || k > t.max_terms() {
        return Err(crate::SonineError::InvalidParameter(format!(
            "K = {k} outside 2..={}",
            t.max_terms()
        )));
    }
    let d = t.d;
    let mut a = vec![0.0; k + 1];
    a[0] = 1.0;
    a[1] = 1.0 - 1.0 / theta;
    a[2] = a2_first_sonine(d, alpha)?;
    let m = k - 1;
    let norm = |r: &[f64]| r.iter().fold(0.0f64, |x, y| x.max(y.abs()));
    let (mut r, mut z) = residual(t, &a);
    let mut it = 0;
    while it < 60 && norm(&r) > 1e-15 {
        it += 1;
        // Jacobian dR_i/da_mm, i, mm = 2..K
        let f1: Vec<f64> = (0..=k)
            .map(|mm| {
                (0..=k)
                    .map(|kk| a[kk] * (t.t[[mm, 1, kk]] + t.t[[kk, 1, mm]]))
                    .sum()
            })
            .collect();
        let g = t.drift(&a);
        let mut jac = faer::Mat::<f64>::zeros(m, m);
        for i in 2..=k {
            for mm in 2..=k {
                let dfi: f64 = (0..=k)
                    .map(|kk| a[kk] * (t.t[[mm, i, kk]] + t.t[[kk, i, mm]]))
                    .sum();
                let dz = 2.0 * f1[mm] / g[1];
                jac[(i - 2, mm - 2)] =
                    0.5 * dz * g[i] - 0.5 * z * t.sigma[mm] * t.drift[(i, mm)] - dfi;
            }
        }
        let rhs = faer::Mat::<f64>::from_fn(m, 1, |i, _| -r[i]);
        use faer::prelude::Solve;
        let step = jac.partial_piv_lu().solve(&rhs);
        let r0 = norm(&r);
        let mut lam = 1.0;
        loop {
            let mut trial = a.clone();
            for i in 0..m {
                trial[i + 2] += lam * step[(i, 0)];
            }
            let (rt, zt) = residual(t, &trial);
            if norm(&rt) < r0 || lam < 1e-3 {
                a = trial;
                r = rt;
                z = zt;
                break;
            }
            lam *= 0.5;
        }
        if a.iter().any(|x| !x.is_finite()) {
            break;
        }
        if lam * (0..m).fold(0.0f64, |x, i| x.max(step[(i, 0)].abs())) < 1e-16 {
            break;
        }
    }
    let res = norm(&r);
    if !res.is_finite() || res > 1e-9 {
        return Err(crate::SonineError::NoConvergence(format!(
            "HCS Newton iteration for K = {k}, alpha = {alpha}: residual {res:e} after {it} steps"
        )));
    }
    Ok(HcsSolution {
        d,
        alpha,
        theta,
        terms: k,
        a: a[2..].to_vec(),
        zeta0: z,
        residual: res,
        iterations: it,
    })
}

/// Solve the K-term self-consistent HCS (Newton, exact collision tensor).
pub fn solve(d: usize, alpha: f64, k: usize, theta: f64) -> Result<HcsSolution> {
    let t = CollisionTensor::new(d, alpha, k, theta)?;
    solve_with(&t, alpha, k, theta)
}

/// a2 and zeta0 from the K = 2 Galerkin equation linearised in a2 (reproduces (2.6) and (2.7)).
pub fn linearized_first_sonine(d: usize, alpha: f64) -> Result<(f64, f64)> {
    let t = CollisionTensor::new(d, alpha, 2, 1.0)?;
    // R_2(a2) = (zeta0/2) G_2 - F_2 with zeta0 = 2 F_1/G_1; expand to first order in a2.
    let at = |a2: f64| [1.0, 0.0, a2];
    let f0 = t.collision(&at(0.0));
    let g0 = t.drift(&at(0.0));
    // derivatives are exact polynomials: use the linear parts directly
    let df: Vec<f64> = (0..3).map(|i| t.t[[0, i, 2]] + t.t[[2, i, 0]]).collect();
    let dg: Vec<f64> = (0..3).map(|i| -t.sigma[2] * t.drift[(i, 2)]).collect();
    let z0 = 2.0 * f0[1] / g0[1];
    let dz = 2.0 * df[1] / g0[1];
    // 0 = (z0 + dz a2)/2 (g0 + dg a2) - (f0 + df a2) to first order
    let c0 = 0.5 * z0 * g0[2] - f0[2];
    let c1 = 0.5 * (dz * g0[2] + z0 * dg[2]) - df[2];
    let a2 = -c0 / c1;
    Ok((a2, z0 + dz * a2))
}

/// Self-consistent reference state hcs:K for the linearised operator.
pub fn self_consistent_reference(
    d: usize,
    alpha: f64,
    k: usize,
    theta: f64,
) -> Result<ReferenceState> {
    let s = solve(d, alpha, k, theta)?;
    Ok(ReferenceState {
        d,
        alpha,
        a: s.a,
        zeta0: s.zeta0,
        theta,
        kind: ReferenceKind::SelfConsistent { terms: k },
    })
}

/// One row of the convergence-in-K table.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HcsRow {
    /// Number of Sonine terms K.
    pub terms: usize,
    /// a_2 (None if Newton failed).
    pub a2: Option<f64>,
    /// a_3 (None for K = 2 or failure).
    pub a3: Option<f64>,
    /// zeta0.
    pub zeta0: Option<f64>,
    /// Newton residual.
    pub residual: Option<f64>,
    /// Error message when Newton failed.
    pub error: Option<String>,
}

/// A quantity of the HCS K-study: a Sonine coefficient a_k or the cooling rate zeta0 (serialised
/// as its [`HcsQuantity::name`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum HcsQuantity {
    /// The Sonine coefficient a_k (k >= 2).
    A(usize),
    /// The cooling rate zeta0.
    Zeta0,
}

impl HcsQuantity {
    /// Output name ("a2", "a3", "zeta0").
    pub fn name(&self) -> String {
        match self {
            HcsQuantity::A(k) => format!("a{k}"),
            HcsQuantity::Zeta0 => "zeta0".into(),
        }
    }
}

impl std::fmt::Display for HcsQuantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(&self.name())
    }
}

impl serde::Serialize for HcsQuantity {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(&self.name())
    }
}

/// The verdict of the K-study (docs/verdicts.md): one [`crate::verdict::Verdict`] each for a_2,
/// a_3 and zeta0 from their sequences in K, and the weakest of their labels.
pub type HcsVerdict = Summary<HcsQuantity>;

/// Solution at K plus the convergence-in-K table and verdict.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HcsStudy {
    /// Solution at the requested K (None if Newton failed there).
    pub solution: Option<HcsSolution>,
    /// Rows for K = 2..=requested.
    pub by_terms: Vec<HcsRow>,
    /// Verdicts on a_2, a_3 and zeta0 from their sequences in K.
    pub verdict: HcsVerdict,
}

/// Solve for every K = 2..=k (one tensor assembly) and judge the sequences in K with the verdict
/// engine ([`crate::verdict::judge`], docs/verdicts.md): a_2 over K = 2..k, a_3 over K = 3..k (it
/// does not exist at K = 2), zeta0 over K = 2..k. A Newton failure at some K is a breakdown there.
/// The a_k error bars are made relative to max(|a_2|, |a_3|) at the largest K solved (the size
/// of the deviation from the Maxwellian; a_2 alone nearly vanishes near alpha = 1/sqrt 2), the
/// zeta0 error bar to zeta0. The expansion is expected to stop settling below alpha ~ 0.6.
pub fn study(d: usize, alpha: f64, k: usize, theta: f64) -> Result<HcsStudy> {
    study_with_kernel(d, alpha, k, theta, crate::collision::Kernel::HardSpheres)
}

/// [`study`] for the collision model `kernel`. With the inelastic Maxwell model the cooling
/// state has an algebraic tail F ~ c^(-d-2s) ([`crate::references::maxwell::tail_exponent`]), so
/// its moments of order 2k, and a_k, exist only for k < s: a_k with k >= s gets no value
/// ([`crate::verdict::Status::Absent`] with that reason), whatever the truncated equations give.
pub fn study_with_kernel(
    d: usize,
    alpha: f64,
    k: usize,
    theta: f64,
    kernel: crate::collision::Kernel,
) -> Result<HcsStudy> {
    let t = CollisionTensor::with_kernel(d, alpha, k, theta, kernel)?;
    let tail = match kernel {
        crate::collision::Kernel::Maxwell => crate::references::maxwell::tail_exponent(d, alpha)?,
        crate::collision::Kernel::HardSpheres => None,
    };
    let mut rows = Vec::new();
    let mut solution = None;
    for kk in 2..=k {
        match solve_with(&t, alpha, kk, theta) {
            Ok(s) => {
                rows.push(HcsRow {
                    terms: kk,
                    a2: Some(s.a[0]),
                    a3: s.a.get(1).copied(),
                    zeta0: Some(s.zeta0),
                    residual: Some(s.residual),
                    error: None,
                });
                if kk == k {
                    solution = Some(s);
                }
            }
            Err(e) => rows.push(HcsRow {
                terms: kk,
                a2: None,
                a3: None,
                zeta0: None,
                residual: None,
                error: Some(e.to_string()),
            }),
        }
    }
    let deviation = rows
        .iter()
        .rev()
        .find(|r| r.error.is_none())
        .map_or(0.0, |r| {
            r.a2.map_or(0.0, f64::abs).max(r.a3.map_or(0.0, f64::abs))
        });
    let judged = |q: HcsQuantity, from: usize, value: fn(&HcsRow) -> Option<f64>, scale: f64| {
        let points = rows
            .iter()
            .filter(|r| r.terms >= from)
            .map(|r| Point::new(r.terms, value(r)))
            .collect();
        let seq = Sequence::new(theta, points)
            .with_scale(scale)
            .with_index("K");
        judge(q, &[seq])
    };
    // a_k of a state with an algebraic tail c^(-d-2s) does not exist for k >= s
    let exists = |q: HcsQuantity, v: crate::verdict::Verdict<HcsQuantity>| {
        match (q, tail) {
        (HcsQuantity::A(kq), Some(s)) if kq as f64 >= s => crate::verdict::Verdict::none(
            q,
            Status::Absent,
            format!(
                "no a{kq}: the inelastic Maxwell model's cooling state has the algebraic tail F ~ c^(-d-2s) with s = {s:.4} at alpha = {alpha}, so its moments of order 2k, and a_k, exist only for k < s (the truncated equations' values are not its coefficients)"
            ),
        ),
        _ => v,
    }
    };
    let verdict = Summary::of(vec![
        exists(
            HcsQuantity::A(2),
            judged(HcsQuantity::A(2), 2, |r| r.a2, deviation),
        ),
        exists(
            HcsQuantity::A(3),
            judged(HcsQuantity::A(3), 3, |r| r.a3, deviation),
        ),
        judged(HcsQuantity::Zeta0, 2, |r| r.zeta0, 0.0),
    ]);
    Ok(HcsStudy {
        solution,
        by_terms: rows,
        verdict,
    })
}

/// The reference state chi = M (1 + sum_k a_k S_k) with given a_2.. (`a[0]` = a_2) and its exact
/// cooling rate zeta0 = 2 <phi_1, J[chi, chi]> / <phi_1, div(c chi)> (the energy moment of the
/// HCS equation, as in the Newton solution; Gauss-exact for this chi). Not a solution of the HCS
/// equation: the higher moments are not adjusted.
fn moments_reference(d: usize, alpha: f64, a: &[f64]) -> Result<ReferenceState> {
    let k = (a.len() + 1).max(2);
    let t = CollisionTensor::new(d, alpha, k, 1.0)?;
    let mut full = vec![1.0, 0.0];
    full.extend_from_slice(a);
    let (_, zeta0) = residual(&t, &full);
    ReferenceState::custom(d, alpha, a.to_vec(), zeta0)
}

/// The reference state radial:K: the exact a_2..a_K and zeta0 of the radial cooling state on
/// the default grid ([`crate::hcs_radial::cached`]).
fn radial_reference(d: usize, alpha: f64, terms: usize) -> Result<ReferenceState> {
    let st = crate::hcs_radial::cached(d, alpha)?;
    let a = (2..=terms)
        .map(|k| st.sonine(k))
        .collect::<Result<Vec<_>>>()?;
    Ok(ReferenceState {
        d,
        alpha,
        a,
        zeta0: st.zeta0,
        theta: 1.0,
        kind: ReferenceKind::Radial { terms },
    })
}

/// The reference state a [`ReferenceSpec`] names at (d, alpha): the seed's first-Sonine chi, the
/// self-consistent HCS with K Sonine terms at theta = 1 ([`self_consistent_reference`]), or the
/// state of given Sonine coefficients with its exact cooling rate (`moments:`; validated by
/// [`ReferenceSpec::validate`] before any assembly).
///
/// Errors: invalid d or alpha; a `moments:` reference with non-finite coefficients or a
/// non-positive distribution; failures of the HCS solution.
pub fn reference_state(spec: &ReferenceSpec, d: usize, alpha: f64) -> Result<ReferenceState> {
    spec.validate(d)?;
    match *spec {
        ReferenceSpec::FirstSonine => ReferenceState::first_sonine(d, alpha),
        ReferenceSpec::Hcs { terms } => self_consistent_reference(d, alpha, terms, 1.0),
        ReferenceSpec::Moments { a, len } => moments_reference(d, alpha, &a[..len]),
        ReferenceSpec::Radial { terms } => radial_reference(d, alpha, terms),
    }
}
