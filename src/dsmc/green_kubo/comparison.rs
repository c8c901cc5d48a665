//! The coefficients from the measured correlation functions, and their comparison with the
//! spectral operator: window integrals plus a tail at the spectral decay rate ([`TailRates`]),
//! the tail's systematic bound, and the full-operator, first- and modified-Sonine values at the
//! simulation's measured reference state ([`compare`]). The measurement itself is the parent
//! module, [`super`].

use super::*;
use crate::uncertainty::{Bound, StdError, Uncertainty};
/// Decay rates (units v0/l, > 0) of the reduced integrands beyond the window, from the spectral
/// operator: eta e^((lambda_2 - zeta0/2) s), kappa e^((lambda_1 + zeta0/2) s), the K1 part of mu
/// e^(lambda_1 s), lambda_l the leading kinetic eigenvalue of block l (the plateau margins).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TailRates {
    /// zeta0/2 - Re lambda_2.
    pub eta: f64,
    /// -zeta0/2 - Re lambda_1.
    pub kappa: f64,
    /// -Re lambda_1.
    pub mu_k1: f64,
}

/// A coefficient from the simulation: window integral plus tail, with its statistical error
/// (replicas) and the tail's systematic bound, kept apart: `estimate` carries one standard error
/// only, `reported` the printed total of both ([`crate::uncertainty`]: the tail bound as the
/// truncation part of the time integral, plus two standard errors).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GreenKuboValue {
    /// Value with one standard error (replicas; nu's and a2, a3's errors propagated).
    pub estimate: Statistic,
    /// Value with the printed total bar and its parts (statistical; truncation = the tail bound;
    /// finite size = [`FINITE_SIZE`] C/n |value|).
    pub reported: Option<crate::uncertainty::Measured>,
    /// Integral over the window (no tail), with its replica error.
    pub window: Statistic,
    /// Tail beyond the window, with its replica error.
    pub tail: Statistic,
    /// Systematic bound of the tail (spectral curve's single-exponential tail against its
    /// plateau), or 0 when no spectral curve is given.
    pub tail_bound: f64,
}

/// Measured finite-size coefficients C of the n-particle DSMC (`[eta, kappa, mu]`): the
/// coefficients carry a bias of about -C/n relative (measured at alpha = 1 and 0.7 with
/// n = 250..4000, docs/dsmc.md, "Accuracy and cost"). [`coefficients`] puts C/n |value| into the
/// `finite_size` part of the reported bar.
pub const FINITE_SIZE: [f64; 3] = [5.0, 8.0, 8.0];

/// Refuse tails that cannot be added to a time integral (the `integral` named in the error,
/// "Green-Kubo" or "response"): a spectral rate that does not decay, or a non-finite tail bound
/// `[eta, kappa, mu]` (no spectral plateau to bound the tail against).
/// Only the quantities `[eta, kappa, mu]` marked in `exists` are checked (the Maxwell model has
/// no kappa*, mu* below alpha_c, where their rates do not decay).
pub(crate) fn check_tails_where(
    rates: &TailRates,
    bounds: &[f64; 3],
    integral: &str,
    exists: [bool; 3],
) -> Result<()> {
    for (q, (name, r)) in [
        ("eta", rates.eta),
        ("kappa", rates.kappa),
        ("mu", rates.mu_k1),
    ]
    .into_iter()
    .enumerate()
    {
        if !exists[q] {
            continue;
        }
        if !(r.is_finite() && r > 0.0) {
            return Err(SonineError::NoCertifiedValue(format!(
                "no decaying spectral tail for {name} (rate {r}): the {integral} integral has no plateau"
            )));
        }
    }
    for (q, (name, b)) in ["eta", "kappa", "mu"].iter().zip(bounds).enumerate() {
        if !exists[q] {
            continue;
        }
        if !(b.is_finite() && *b >= 0.0) {
            return Err(SonineError::NoCertifiedValue(format!(
                "the tail bound of {name} is not finite ({b}): the spectral curve has no plateau to bound the tail against"
            )));
        }
    }
    Ok(())
}

/// kappa*, mu*, eta* (in that order: eta, kappa, mu) with tails at the given rates; `bounds`
/// are the tail systematics `[eta, kappa, mu]`. The statistical error is the replica spread, with
/// the relative error of nu (the time scale) and the errors of the measured a2, a3 (through the
/// weight, by the derivative curves) added in quadrature.
pub fn coefficients(
    run: &GreenKuboRun,
    rates: &TailRates,
    bounds: [f64; 3],
) -> Result<[GreenKuboValue; 3]> {
    let [e, k, m] = coefficients_where(run, rates, bounds, [true; 3])?;
    match (e, k, m) {
        (Some(e), Some(k), Some(m)) => Ok([e, k, m]),
        _ => Err(SonineError::NoCertifiedValue(
            "a Green-Kubo coefficient was not formed".into(),
        )),
    }
}

/// [`coefficients`] for the quantities `[eta, kappa, mu]` marked in `exists` (None for the
/// others, whose rates and bounds are not used): the Maxwell model below alpha_c has eta* but
/// no kappa*, mu*.
pub fn coefficients_where(
    run: &GreenKuboRun,
    rates: &TailRates,
    bounds: [f64; 3],
    exists: [bool; 3],
) -> Result<[Option<GreenKuboValue>; 3]> {
    check_tails_where(rates, &bounds, "Green-Kubo", exists)?;
    let d = run.config.d;
    let k0 = kappa_tilde_0(d)?;
    let e0 = eta_tilde_0(d)?;
    let z = run.zeta0.value;
    let s = &run.s;
    let l = s.len() - 1;
    let sw = s[l];
    let h = s[1] - s[0];
    let from = l - l / 5;
    let nu_rel = run.nu.relative().unwrap_or(0.0);
    // extrapolate g(s_k) e^(-r (s_w - s_k)) to s_w from the last fifth of the window, averaged
    let tail_of = |g: &[f64], r: f64| {
        let m = (from..=l)
            .map(|k| g[k] * (-r * (sw - s[k])).exp())
            .sum::<f64>()
            / (l - from + 1) as f64;
        m / r
    };
    // [window, tail] of (eta, kappa, mu) for one set of curves
    let functional = |r: &ReplicaCurves| -> [[f64; 2]; 3] {
        let (e, k, m) = integrands(r, s, z, k0, e0);
        let last = |g: &[f64]| *running_integral(g, h).last().expect("lags");
        let k1: Vec<f64> = r.k1.iter().map(|x| x / k0).collect();
        let k3: Vec<f64> = k.iter().map(|x| 2.0 * x).collect();
        [
            [last(&e), tail_of(&e, rates.eta)],
            [last(&k), tail_of(&k, rates.kappa)],
            [
                last(&m),
                tail_of(&k1, rates.mu_k1) + tail_of(&k3, rates.kappa),
            ],
        ]
    };
    let vals: Vec<[[[f64; 2]; 3]; 3]> = run
        .replicas
        .iter()
        .map(|r| std::array::from_fn(|v| functional(&r[v])))
        .collect();
    let (e2, e3) = (
        run.a2.stderr().unwrap_or(0.0),
        run.a3.stderr().unwrap_or(0.0),
    );
    Ok(std::array::from_fn(|q| {
        if !exists[q] {
            return None;
        }
        let pick = |v: usize, part: &dyn Fn(&[f64; 2]) -> f64| {
            mean_err(&vals.iter().map(|x| part(&x[v][q])).collect::<Vec<_>>())
        };
        let win = pick(0, &|x| x[0]);
        let tail = pick(0, &|x| x[1]);
        let tot = pick(0, &|x| x[0] + x[1]);
        let (s2, s3) = (
            pick(1, &|x| x[0] + x[1]).value,
            pick(2, &|x| x[0] + x[1]).value,
        );
        let stat = tot.stderr().map(|e| {
            (e * e + (nu_rel * tot.value).powi(2) + (s2 * e2).powi(2) + (s3 * e3).powi(2)).sqrt()
        });
        let estimate = Statistic {
            value: tot.value,
            error: stat.and_then(StdError::new),
        };
        let parts = Uncertainty {
            statistical: estimate.error,
            truncation: Bound::new(bounds[q]),
            finite_size: Bound::new(FINITE_SIZE[q] / run.config.particles as f64 * tot.value.abs()),
            ..Default::default()
        };
        Some(GreenKuboValue {
            reported: crate::uncertainty::Measured::new(tot.value, parts),
            estimate,
            window: win,
            tail,
            tail_bound: bounds[q],
        })
    }))
}

/// The spectral operator's side of the comparison, around chi_S = M (1 + a2 S2 + a3 S3) with
/// the simulation's measured a2, a3 and zeta0 ([`ReferenceState::custom`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Spectral {
    /// The reference state's a2, a3 and zeta0.
    pub a2: f64,
    /// a3 of the reference state.
    pub a3: f64,
    /// zeta0 of the reference state.
    pub zeta0: f64,
    /// Full-operator truncation verdicts around the measured a2, a3 and zeta0 (convergence
    /// study, [`crate::convergence::auto`]): kappa, mu, eta; they choose the basis of the curves
    /// and of the tail rates. Their bars are the truncation part only: compare with `full`.
    pub verdicts: Vec<crate::transport::Verdict>,
    /// The full operator's kappa*, mu*, eta* with their total bars (truncation, reference with
    /// the measured moments' standard errors propagated, rounding), around moments:a2,a3 (zeta0
    /// exact for that chi) ([`crate::coefficients::full_operator_row`]): the values the
    /// simulation is held against.
    pub full: std::collections::BTreeMap<crate::transport::Quantity, crate::report::Reported>,
    /// Why `full` is empty (for example measured moments whose chi is negative somewhere, as a
    /// short noisy run can give); None when it is there (or when [`spectral`] is used alone, which
    /// leaves `full` empty).
    pub full_error: Option<String>,
    /// Basis size and scale of the kappa/mu curves and tail rates (the kappa verdict's window
    /// end, capped at [`RATE_BASIS`], [`RATE_THETA`]).
    pub l1_basis: [f64; 2],
    /// Basis size and scale of the eta curve.
    pub l2_basis: [f64; 2],
    /// Reduced running Green-Kubo curves on the simulation's lag grid ([`crate::transport::Curves`]).
    pub curves: crate::transport::Curves,
    /// Decay rates used for the simulation's tails.
    pub rates: TailRates,
    /// Tail bounds `[eta, kappa, mu]`: |spectral plateau - curve(s_w) - spectral tail estimate|.
    pub tail_bounds: [f64; 3],
    /// The plateaus `[eta, kappa, mu]` of the capped evaluation the curves come from (NaN without
    /// one).
    pub plateaus: [f64; 3],
}

/// The simulation held against the spectral operator and the closed forms.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// The simulation.
    pub run: GreenKuboRun,
    /// kappa*, mu*, eta* from the simulation (window integral, spectral tail, error bars); None
    /// (JSON null) where the coefficient does not exist (the Maxwell model below alpha_c: the
    /// reason is `maxwell.no_value_reason`).
    pub kappa: Option<GreenKuboValue>,
    /// mu* from the simulation (None where it does not exist, as kappa).
    pub mu: Option<GreenKuboValue>,
    /// eta* from the simulation.
    pub eta: GreenKuboValue,
    /// The spectral side.
    pub spectral: Spectral,
    /// Standard first Sonine (a2 from (2.6)).
    pub first_sonine: crate::references::SonineApprox,
    /// Modified first Sonine.
    pub modified_sonine: crate::references::SonineApprox,
    /// Flags on the simulation's numbers ([`verdict`]).
    pub verdict: crate::dsmc::stats::SimulationCheck,
    /// Where the tails come from, stated with every result.
    pub tail_note: String,
    /// The inelastic Maxwell model's exact closed forms the run is held against (absent for
    /// hard spheres, whose `spectral` is the full operator).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub maxwell: Option<crate::references::maxwell::MaxwellClosedForms>,
}

/// The statement every Green-Kubo and response result carries about its tail.
pub const TAIL_NOTE: &str = "the tail beyond the window decays at the spectral operator's rate (around the measured a2, a3, zeta0), not at a rate measured from the data; its bound is the spectral curve's own single-exponential tail error";

/// The verdict on a run's numbers: an s = 0 value C(0) more than 3 bars from the exact identity
/// of the true source (the weight's error, or the static pair correlations of the n-particle
/// state), a coefficient without a bar.
pub fn verdict(
    run: &GreenKuboRun,
    values: [Option<&GreenKuboValue>; 3],
) -> crate::dsmc::stats::SimulationCheck {
    let mut v = crate::dsmc::stats::SimulationCheck::new();
    for (name, e) in ["F(0)", "K3(0)", "K1(0)"].iter().zip(&run.equal_time) {
        let (c, id) = (&e.correlation, &e.identity);
        let bar = (c.stderr().unwrap_or(0.0).powi(2) + id.stderr().unwrap_or(0.0).powi(2)).sqrt();
        if c.error.is_some() && (c.value - id.value).abs() > 3.0 * bar {
            v.flag(format!(
                "{name} = {:.5} is more than 3 bars ({bar:.1e}) from the exact identity {:.5} of the Green-Kubo source",
                c.value, id.value
            ));
        }
    }
    for (name, x) in ["eta*", "kappa*", "mu*"].iter().zip(values) {
        if let Some(x) = x {
            v.require_bar(name, &x.estimate);
        }
    }
    v
}

/// Where the Maxwell model's comparison values come from, stated in `Spectral::full_error`.
pub const MAXWELL_NOTE: &str = "inelastic Maxwell model: the run is held against the exact closed forms (references::maxwell, docs/theory.md section 13), not the hard-sphere operator; the curves and tail rates are the exact single exponentials";

/// The spectral side of the inelastic Maxwell model, exact: with zero total momentum the shear
/// flux c_x c_y and the heat flux Sigma_z are left eigenfunctions of the linearised operator
/// (docs/theory.md sections 13.3, 13.4), so every Green-Kubo integrand is one exponential:
/// eta e^(-r_eta s), r_eta = (nu_eta* - zeta*/2) nu0; kappa e^(-r_kappa s),
/// r_kappa = (nu_kappa* - 2 zeta*) nu0; the K1 part of mu e^(-r_mu s), r_mu = (nu_kappa* -
/// 3 zeta*/2) nu0 (rates in v0/l, nu0 = [`crate::references::nu0`]). The reduced running curves
/// on the grid `s` (units l/v0) are eta*(1 - e^(-r_eta s)), kappa*(1 - e^(-r_kappa s)) and
/// mu~(s) = int_0^s (K1(0) e^(-r_mu s') + K3(0) e^(-r_kappa s')) ds'/kappa~0 with
/// K1(0) = -(d+2)(2 + 3 a2)/4, K3(0) = (d+2)(1 + 2 a2)/2 (plateau mu*); the tail bounds are
/// those of the single-exponential estimator on an exact exponential (rounding). Below alpha_c
/// (kappa*, mu* do not exist) the kappa, mu curves are None and their plateaus NaN.
///
/// Errors: invalid d or alpha; an empty grid.
pub fn spectral_maxwell(
    d: usize,
    alpha: f64,
    s: &[f64],
) -> Result<(Spectral, crate::references::maxwell::MaxwellClosedForms)> {
    let m = crate::references::maxwell::maxwell(d, alpha)?;
    let nu0 = crate::references::nu0(d)?;
    let k0 = kappa_tilde_0(d)?;
    let sw = *s.last().ok_or_else(|| {
        SonineError::InvalidParameter("the spectral curves need a lag grid".into())
    })?;
    let df = d as f64;
    let rates = TailRates {
        eta: (m.nu_eta_star - 0.5 * m.zeta_star) * nu0,
        kappa: (m.nu_kappa_star - 2.0 * m.zeta_star) * nu0,
        mu_k1: (m.nu_kappa_star - 1.5 * m.zeta_star) * nu0,
    };
    let k3 = (df + 2.0) * (1.0 + 2.0 * m.a2) / 2.0;
    let k1 = -(df + 2.0) * (2.0 + 3.0 * m.a2) / 4.0;
    let ramp = |r: f64, t: f64| -(-r * t).exp_m1() / r;
    let eta: Vec<f64> = s
        .iter()
        .map(|&t| m.eta_star * -(-rates.eta * t).exp_m1())
        .collect();
    let exists = m.kappa_star.is_some();
    let (kappa, mu) = if exists {
        (
            Some(
                s.iter()
                    .map(|&t| 0.5 * k3 * ramp(rates.kappa, t) / k0)
                    .collect::<Vec<f64>>(),
            ),
            Some(
                s.iter()
                    .map(|&t| (k1 * ramp(rates.mu_k1, t) + k3 * ramp(rates.kappa, t)) / k0)
                    .collect::<Vec<f64>>(),
            ),
        )
    } else {
        (None, None)
    };
    let plateaus = [
        m.eta_star,
        m.kappa_star.unwrap_or(f64::NAN),
        m.mu_star.unwrap_or(f64::NAN),
    ];
    // the tail estimator I(s_w) + I'(s_w)/r on an exact exponential: zero up to rounding
    let end = |c: &Option<Vec<f64>>| c.as_ref().and_then(|c| c.last().copied());
    let (ee, ke, me) = (end(&Some(eta.clone())), end(&kappa), end(&mu));
    let tail_bounds = [
        (plateaus[0] - ee.unwrap_or(f64::NAN) - m.eta_star * (-rates.eta * sw).exp()).abs(),
        if exists {
            (plateaus[1]
                - ke.unwrap_or(f64::NAN)
                - 0.5 * k3 * (-rates.kappa * sw).exp() / (rates.kappa * k0))
                .abs()
        } else {
            f64::NAN
        },
        if exists {
            (plateaus[2]
                - me.unwrap_or(f64::NAN)
                - (k1 * (-rates.mu_k1 * sw).exp() / rates.mu_k1
                    + k3 * (-rates.kappa * sw).exp() / rates.kappa)
                    / k0)
                .abs()
        } else {
            f64::NAN
        },
    ];
    let curves = crate::transport::Curves {
        s: s.to_vec(),
        kappa,
        mu,
        eta: Some(eta),
    };
    Ok((
        Spectral {
            a2: m.a2,
            a3: f64::NAN,
            zeta0: m.zeta0,
            verdicts: Vec::new(),
            full: Default::default(),
            full_error: Some(MAXWELL_NOTE.to_string()),
            l1_basis: [f64::NAN; 2],
            l2_basis: [f64::NAN; 2],
            curves,
            rates,
            tail_bounds,
            plateaus,
        },
        m,
    ))
}

use crate::model::reference::ReferenceState;

/// Largest basis size of the spectral curves and tail rates (see [`compare`]).
pub const RATE_BASIS: usize = 16;
/// Largest basis scale of the spectral curves and tail rates.
pub const RATE_THETA: f64 = 4.0;

fn moments_array(a: &[f64]) -> [f64; crate::model::reference::MAX_MOMENTS] {
    let mut v = [0.0; crate::model::reference::MAX_MOMENTS];
    v[..a.len()].copy_from_slice(a);
    v
}

/// Where a verdict's estimate comes from: (N, theta), defaulting to N = 8, theta = 1.
fn verdict_basis(v: Option<&crate::transport::Verdict>) -> (usize, f64) {
    match v {
        Some(v) => (v.window.map(|w| w[1]).unwrap_or(8), v.theta.unwrap_or(1.0)),
        None => (8, 1.0),
    }
}

/// The spectral side at (d, alpha) around chi_S = M (1 + a2 S2 + a3 S3) with cooling rate
/// zeta0 (units v0/l): convergence study for the values, one Galerkin evaluation (at the
/// verdict's basis, capped at [`RATE_BASIS`], [`RATE_THETA`]) for the reduced running curves on
/// the lag grid `s` (uniform from 0, units l/v0), the decay rates of the tails beyond a window
/// ([`TailRates`]) and the tail bounds at the window s_w = the last point of `s`.
pub fn spectral(d: usize, alpha: f64, a2: f64, a3: f64, zeta0: f64, s: &[f64]) -> Result<Spectral> {
    use crate::collision::gauss::GaussEngine;
    use crate::convergence::{auto, AutoOptions};
    use crate::transport::{raw, Quantities, Quantity};
    let refs = ReferenceState::custom(d, alpha, vec![a2, a3], zeta0)?;
    let engine = GaussEngine::default();
    let study = auto(&refs, &Quantities::ALL, &AutoOptions::default(), &engine)?;
    let sw = *s.last().ok_or_else(|| {
        SonineError::InvalidParameter("the spectral curves need a lag grid".into())
    })?;
    let delta = 1e-3;
    let mut grid = s.to_vec();
    grid.extend([sw - delta, sw + delta]);
    let l = s.len();
    let (n1, t1) = verdict_basis(study.verdict(Quantity::Kappa));
    let (n2, t2) = verdict_basis(study.verdict(Quantity::Eta));
    let q1 = Quantities {
        kappa: true,
        mu: true,
        eta: false,
    };
    let q2 = Quantities {
        kappa: false,
        mu: false,
        eta: true,
    };
    // curves and decay rates from the verdict's basis capped at N = 16, theta = 4: a climbed wide
    // basis at large N has spurious slow eigenvalues near the plateau bound, and its margins
    // (the tails' decay rates) fall far below the slowest kinetic rate (d = 2, alpha = 0.1:
    // 0.02 at theta = 6, N = 32 against 0.99 at theta = 3 with N <= 16 before issue 15's climb);
    // the first of the capped scale and 3, 2, 1.5, 1 below it with a plateau is taken, else the
    // verdict's own basis
    type Capped = (crate::transport::Evaluation, usize, f64);
    let capped = |q: &Quantities, n: usize, t: f64| -> Result<Capped> {
        let nc = n.min(RATE_BASIS);
        let top = t.min(RATE_THETA);
        let mut scales: Vec<f64> = vec![top];
        scales.extend([3.0, 2.0, 1.5, 1.0].iter().filter(|&&x| x < top));
        for tc in scales {
            let e = raw(&refs, nc, tc, q, Some(&grid), &engine)?;
            let m = if q.eta {
                e.margins.eta
            } else {
                e.margins.kappa
            };
            if m.is_some_and(|m| m > 0.0) {
                return Ok((e, nc, tc));
            }
        }
        Ok((raw(&refs, n, t, q, Some(&grid), &engine)?, n, t))
    };
    let (e1, n1, t1) = capped(&q1, n1, t1)?;
    let (e2, n2, t2) = capped(&q2, n2, t2)?;
    let z = refs.zeta0;
    let lead1 = e1.diagnostics.leading_l1.map(|v| v[0]).unwrap_or(f64::NAN);
    let rates = TailRates {
        eta: e2.margins.eta.unwrap_or(f64::NAN),
        kappa: e1.margins.kappa.unwrap_or(f64::NAN),
        mu_k1: -lead1,
    };
    let c1 = e1.curves.as_ref().expect("curves requested");
    let c2 = e2.curves.as_ref().expect("curves requested");
    let (kc, mc, ec) = (
        c1.kappa.clone().unwrap_or_default(),
        c1.mu.clone().unwrap_or_default(),
        c2.eta.clone().unwrap_or_default(),
    );
    let slope = |c: &[f64]| (c[l + 1] - c[l]) / (2.0 * delta);
    let plateau = |c: Option<&crate::transport::Coefficient>| {
        c.and_then(crate::transport::Coefficient::value)
            .unwrap_or(f64::NAN)
    };
    // a non-finite bound (no spectral plateau) stays non-finite: [`coefficients`] refuses it
    let bound = |c: &[f64], p: f64, tail: f64| (p - c[l - 1] - tail).abs();
    let (dk, dm, de) = (slope(&kc), slope(&mc), slope(&ec));
    let tail_bounds = [
        bound(&ec, plateau(e2.eta.as_ref()), de / rates.eta),
        bound(&kc, plateau(e1.kappa.as_ref()), dk / rates.kappa),
        bound(
            &mc,
            plateau(e1.mu.as_ref()),
            (dm - 2.0 * dk) / rates.mu_k1 + 2.0 * dk / rates.kappa,
        ),
    ];
    let cut = |c: Vec<f64>| Some(c[..l].to_vec());
    let plateaus = [
        plateau(e2.eta.as_ref()),
        plateau(e1.kappa.as_ref()),
        plateau(e1.mu.as_ref()),
    ];
    let curves = crate::transport::Curves {
        s: s.to_vec(),
        kappa: cut(kc),
        mu: cut(mc),
        eta: cut(ec),
    };
    Ok(Spectral {
        a2,
        a3,
        zeta0: z,
        verdicts: study.verdicts.clone(),
        // filled by [`compare`], which knows the moments' standard errors
        full: Default::default(),
        full_error: None,
        l1_basis: [n1 as f64, t1],
        l2_basis: [n2 as f64, t2],
        curves,
        rates,
        tail_bounds,
        plateaus,
    })
}

/// Compare a run with the full operator around its measured a2, a3, zeta0 ([`spectral`] on the
/// run's lag grid) and the first and modified Sonine closed forms.
pub fn compare(run: GreenKuboRun) -> Result<Comparison> {
    let d = run.config.d;
    let alpha = run.config.alpha;
    if run.config.model == crate::collision::Kernel::Maxwell {
        let (spectral, m) = spectral_maxwell(d, alpha, &run.s)?;
        let exists = [true, m.kappa_star.is_some(), m.mu_star.is_some()];
        let [eta, kappa, mu] =
            coefficients_where(&run, &spectral.rates, spectral.tail_bounds, exists)?;
        let eta = eta.ok_or_else(|| SonineError::NoCertifiedValue("no eta*".into()))?;
        let verdict = verdict(&run, [Some(&eta), kappa.as_ref(), mu.as_ref()]);
        return Ok(Comparison {
            verdict,
            tail_note: MAXWELL_NOTE.to_string(),
            kappa,
            mu,
            eta,
            spectral,
            first_sonine: crate::references::first_sonine(d, alpha)?,
            modified_sonine: crate::references::modified_sonine(d, alpha)?,
            maxwell: Some(m),
            run,
        });
    }
    let mut spectral = spectral(
        d,
        alpha,
        run.a2.value,
        run.a3.value,
        run.zeta0.value,
        &run.s,
    )?;
    // the values the run is held against: the full operator's totals around the measured a2,
    // a3 with their standard errors propagated into the reference part
    let measured = crate::report::reference::ReferenceChoice::Measured {
        a: moments_array(&[run.a2.value, run.a3.value]),
        err: moments_array(&[
            run.a2.stderr().unwrap_or(0.0),
            run.a3.stderr().unwrap_or(0.0),
        ]),
        len: 2,
    };
    match crate::coefficients::full_operator_row(
        d,
        alpha,
        &measured,
        crate::transport::Quantities::ALL,
    ) {
        Ok(row) => spectral.full = row.coefficients,
        Err(e) => spectral.full_error = Some(e.to_string()),
    }
    let [eta, kappa, mu] = coefficients(&run, &spectral.rates, spectral.tail_bounds)?;
    let verdict = verdict(&run, [Some(&eta), Some(&kappa), Some(&mu)]);
    Ok(Comparison {
        verdict,
        tail_note: TAIL_NOTE.to_string(),
        kappa: Some(kappa),
        mu: Some(mu),
        eta,
        maxwell: None,
        spectral,
        first_sonine: crate::references::first_sonine(d, alpha)?,
        modified_sonine: crate::references::modified_sonine(d, alpha)?,
        run,
    })
}
