//! Convergence studies in the basis size N (docs/theory.md section 8).
//!
//! The Maxwellian-weighted expansion is asymptotic, not convergent, for alpha < 1: spurious
//! eigenvalues, pushed by the drift term (zeta0/2)(2n + l), approach and cross the plateau bounds
//! as N grows. For each basis scale theta the blocks are assembled once at the largest N and the
//! coefficients are evaluated on the leading n x n sub-blocks (exact: the basis is hierarchical),
//! with spectral diagnostics for every n. A breakdown at n is declared when the plateau does not
//! exist, its margin falls below [`MARGIN_FLOOR`], an eigenvalue condition number exceeds
//! [`CONDITION_CEILING`], or a value that had settled jumps (its change from n-1 exceeds both
//! [`JUMP_TOL`] of the value and [`JUMP_FACTOR`] times the smallest earlier change: a spurious mode
//! can spoil a coefficient before any margin looks bad); no estimate ever uses an n at or past
//! the first breakdown.
//!
//! Verdict per quantity, from the window of [`WINDOW`] consecutive n (before breakdown) with the
//! smallest spread:
//! - `converged`: the relative error bar is at most [`CONVERGED_TOL`], or at most
//!   [`SHRINKING_TOL`] while the changes are still shrinking at the largest N studied;
//! - `asymptotic`: the error bar is larger but at most [`ASYMPTOTIC_TOL`] relative;
//! - `broken_down`: no such window (too few valid n, or larger spread).
//!
//! The error bar is the spread of the window; when the window ends at the largest n studied and
//! the changes are still shrinking geometrically with ratio r, the tail estimate
//! Delta_last r/(1-r) is added.

use crate::collision::{assemble, AssemblyRequest, CollisionEngine};
use crate::error::{Result, SonineError};
use crate::model::reference::ReferenceState;
use crate::transport::{from_assembly, Coefficient, Diagnostics, Margins, Quantities};
use std::time::Instant;

/// Number of consecutive basis sizes in an estimation window.
pub const WINDOW: usize = 3;
/// Plateau margin below which the expansion is declared broken down.
pub const MARGIN_FLOOR: f64 = 0.02;
/// Eigenvalue condition number above which the expansion is declared broken down.
pub const CONDITION_CEILING: f64 = 1e8;
/// A settled sequence that then changes by more than this fraction of its value ...
pub const JUMP_TOL: f64 = 0.05;
/// ... and by more than this factor times its smallest earlier change has broken down.
pub const JUMP_FACTOR: f64 = 100.0;
/// Smallest magnitude used to make error bars relative (mu* vanishes at alpha = 1).
pub const SCALE_FLOOR: f64 = 1e-8;
/// Largest relative error bar of a `converged` verdict.
pub const CONVERGED_TOL: f64 = 1e-5;
/// Largest relative error bar of a `converged` verdict whose sequence is still shrinking at the
/// largest N studied (its error bar includes the geometric tail estimate).
pub const SHRINKING_TOL: f64 = 1e-3;
/// Largest relative error bar of an `asymptotic` verdict.
pub const ASYMPTOTIC_TOL: f64 = 5e-2;

/// One quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// kappa*.
    Kappa,
    /// mu*.
    Mu,
    /// eta*.
    Eta,
}

impl Quantity {
    /// Name used in output ("kappa", "mu", "eta").
    pub fn name(&self) -> &'static str {
        match self {
            Quantity::Kappa => "kappa",
            Quantity::Mu => "mu",
            Quantity::Eta => "eta",
        }
    }

    /// The requested quantities in a fixed order.
    pub fn list(q: &Quantities) -> Vec<Quantity> {
        let mut v = Vec::new();
        if q.kappa {
            v.push(Quantity::Kappa);
        }
        if q.mu {
            v.push(Quantity::Mu);
        }
        if q.eta {
            v.push(Quantity::Eta);
        }
        v
    }
}

/// One (theta, N) row of a study.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Row {
    /// Basis scale.
    pub theta: f64,
    /// Basis size.
    pub n: usize,
    /// kappa*, mu*, eta* (None when not requested or no plateau).
    pub kappa: Option<f64>,
    /// mu*.
    pub mu: Option<f64>,
    /// eta*.
    pub eta: Option<f64>,
    /// Change from N-1 (absolute).
    pub dkappa: Option<f64>,
    /// Change of mu* from N-1.
    pub dmu: Option<f64>,
    /// Change of eta* from N-1.
    pub deta: Option<f64>,
    /// Plateau margins.
    pub margins: Margins,
    /// Leading eigenvalues and condition numbers.
    pub diagnostics: Diagnostics,
    /// Wall time of the evaluation at this N from the shared assembly, seconds.
    pub wall_time_s: f64,
    /// Which quantities are broken down at this N (plateau missing, margin collapse or
    /// ill-conditioning).
    pub breakdown: Vec<&'static str>,
}

/// Verdict for one quantity.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Verdict {
    /// Quantity name.
    pub quantity: &'static str,
    /// `converged`, `asymptotic` or `broken_down`.
    pub status: &'static str,
    /// Best estimate (None if broken down).
    pub value: Option<f64>,
    /// Error bar (absolute).
    pub error: Option<f64>,
    /// Basis scale of the estimate (for `broken_down`: of the best, rejected, window).
    pub theta: Option<f64>,
    /// The window of N the estimate comes from (for `broken_down`: the best, rejected, window;
    /// None when no window of valid N existed).
    pub window: Option<[usize; 2]>,
    /// First N at which a breakdown was detected for the chosen theta (None: none seen).
    pub breakdown_at: Option<usize>,
    /// Explanation.
    pub reason: String,
}

/// A full study.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Study {
    /// Dimension.
    pub d: usize,
    /// alpha.
    pub alpha: f64,
    /// zeta0 of the reference state.
    pub zeta0: f64,
    /// Engine name.
    pub engine: &'static str,
    /// Rows for every theta and N.
    pub rows: Vec<Row>,
    /// Assembly wall time per theta (seconds), in the order of `thetas`.
    pub assembly_time_s: Vec<f64>,
    /// Basis scales studied.
    pub thetas: Vec<f64>,
    /// One verdict per quantity.
    pub verdicts: Vec<Verdict>,
}

impl Study {
    /// The verdict for a quantity.
    pub fn verdict(&self, q: Quantity) -> Option<&Verdict> {
        self.verdicts.iter().find(|v| v.quantity == q.name())
    }
}

/// What to study.
#[derive(Clone, Debug)]
pub struct StudyRequest {
    /// Reference state (fixes d, alpha, zeta0).
    pub reference: ReferenceState,
    /// Quantities.
    pub quantities: Quantities,
    /// Smallest and largest N (inclusive).
    pub basis: (usize, usize),
    /// Basis scales.
    pub thetas: Vec<f64>,
    /// Stop studying further theta values once this much wall time has passed (seconds).
    pub time_budget_s: Option<f64>,
}

fn pick(q: Quantity, c: &crate::transport::Transport) -> Option<&Coefficient> {
    match q {
        Quantity::Kappa => c.kappa.as_ref(),
        Quantity::Mu => c.mu.as_ref(),
        Quantity::Eta => c.eta.as_ref(),
    }
}

fn margin(q: Quantity, m: &Margins) -> Option<f64> {
    match q {
        Quantity::Kappa => m.kappa,
        Quantity::Mu => m.mu,
        Quantity::Eta => m.eta,
    }
}

fn condition(q: Quantity, d: &Diagnostics) -> Option<f64> {
    match q {
        Quantity::Kappa | Quantity::Mu => d.worst_condition_l1,
        Quantity::Eta => d.worst_condition_l2,
    }
}

fn value(q: Quantity, r: &Row) -> Option<f64> {
    match q {
        Quantity::Kappa => r.kappa,
        Quantity::Mu => r.mu,
        Quantity::Eta => r.eta,
    }
}

/// Run a study; `progress` is called once per (theta, N) row.
pub fn study(
    req: &StudyRequest,
    engine: &dyn CollisionEngine,
    progress: &dyn Fn(),
) -> Result<Study> {
    let (n0, n1) = req.basis;
    if n0 == 0 || n1 < n0 {
        return Err(SonineError::InvalidParameter(format!(
            "basis range {n0}:{n1} must satisfy 1 <= min <= max"
        )));
    }
    if req.thetas.is_empty() {
        return Err(SonineError::InvalidParameter("no theta given".into()));
    }
    crate::transport::check_basis(n0, &req.quantities)?;
    let mut thetas_unique: Vec<f64> = Vec::new();
    for &t in &req.thetas {
        if !thetas_unique.contains(&t) {
            thetas_unique.push(t);
        }
    }
    let refs = &req.reference;
    let qs = Quantity::list(&req.quantities);
    let start = Instant::now();
    let mut rows = Vec::new();
    let mut times = Vec::new();
    let mut thetas = Vec::new();
    for &theta in &thetas_unique {
        if let Some(b) = req.time_budget_s {
            if !thetas.is_empty() && start.elapsed().as_secs_f64() > b {
                break;
            }
        }
        let t0 = Instant::now();
        let areq = AssemblyRequest {
            d: refs.d,
            alpha: refs.alpha,
            reference: refs.clone(),
            blocks: req.quantities.blocks(),
            basis: n1,
            theta,
        };
        let full = assemble(&areq, engine)?;
        times.push(t0.elapsed().as_secs_f64());
        thetas.push(theta);
        let mut prev: Option<Row> = None;
        let mut min_change = [f64::INFINITY; 3];
        for n in n0..=n1 {
            let t1 = Instant::now();
            let sub = full.truncate(n)?;
            let t = from_assembly(&sub, refs, &req.quantities, None)?;
            let wall = t1.elapsed().as_secs_f64();
            let v = |q: Quantity| pick(q, &t).and_then(Coefficient::value);
            let mut breakdown = Vec::new();
            for &q in &qs {
                // N = 1 has no heat-flux function in l = 1, so no change is judged from it
                let prev_v = prev.as_ref().filter(|p| p.n > 1).and_then(|p| value(q, p));
                let qi = q as usize;
                let jump = match (v(q), prev_v) {
                    (Some(x), Some(y)) => {
                        let dx = (x - y).abs();
                        let j = dx > JUMP_TOL * x.abs().max(y.abs()).max(SCALE_FLOOR)
                            && dx > JUMP_FACTOR * min_change[qi];
                        min_change[qi] = min_change[qi].min(dx);
                        j
                    }
                    _ => false,
                };
                let bad = jump
                    || v(q).is_none_or(|x| !x.is_finite())
                    || margin(q, &t.margins).is_some_and(|m| m < MARGIN_FLOOR)
                    || condition(q, &t.diagnostics).is_some_and(|c| c > CONDITION_CEILING);
                if bad {
                    breakdown.push(q.name());
                }
            }
            let diff = |a: Option<f64>, b: Option<f64>| match (a, b) {
                (Some(x), Some(y)) => Some(x - y),
                _ => None,
            };
            let row = Row {
                theta,
                n,
                kappa: v(Quantity::Kappa),
                mu: v(Quantity::Mu),
                eta: v(Quantity::Eta),
                dkappa: diff(v(Quantity::Kappa), prev.as_ref().and_then(|p| p.kappa)),
                dmu: diff(v(Quantity::Mu), prev.as_ref().and_then(|p| p.mu)),
                deta: diff(v(Quantity::Eta), prev.as_ref().and_then(|p| p.eta)),
                margins: t.margins,
                diagnostics: t.diagnostics,
                wall_time_s: wall,
                breakdown,
            };
            progress();
            prev = Some(row.clone());
            rows.push(row);
        }
    }
    let verdicts = qs.iter().map(|&q| judge(q, &rows, &thetas)).collect();
    Ok(Study {
        d: refs.d,
        alpha: refs.alpha,
        zeta0: refs.zeta0,
        engine: engine.name(),
        rows,
        assembly_time_s: times,
        thetas,
        verdicts,
    })
}

/// Candidate estimate from one theta's sequence.
struct Candidate {
    value: f64,
    error: f64,
    window: [usize; 2],
    breakdown_at: Option<usize>,
    /// The window ends at the largest N studied, no breakdown was seen, and the last change is
    /// smaller than the one before: the sequence is still converging.
    shrinking: bool,
}

fn candidate(q: Quantity, rows: &[&Row]) -> (Option<Candidate>, Option<usize>) {
    // valid prefix before the first breakdown
    let bpos = rows.iter().position(|r| r.breakdown.contains(&q.name()));
    let breakdown_at = bpos.map(|i| rows[i].n);
    let valid: Vec<(usize, f64)> = rows[..bpos.unwrap_or(rows.len())]
        .iter()
        .filter_map(|r| value(q, r).map(|v| (r.n, v)))
        .collect();
    if valid.len() < WINDOW {
        return (None, breakdown_at);
    }
    let mut best: Option<Candidate> = None;
    for w in 0..=valid.len() - WINDOW {
        let win = &valid[w..w + WINDOW];
        let hi = win.iter().map(|x| x.1).fold(f64::MIN, f64::max);
        let lo = win.iter().map(|x| x.1).fold(f64::MAX, f64::min);
        let spread = hi - lo;
        let at_end = w + WINDOW == valid.len();
        let last = win[WINDOW - 1].1;
        let mut error = spread;
        let d1 = (win[WINDOW - 1].1 - win[WINDOW - 2].1).abs();
        let d0 = (win[WINDOW - 2].1 - win[WINDOW - 3].1).abs();
        if at_end && d0 > 0.0 {
            let r = (d1 / d0).min(0.95);
            error += d1 * r / (1.0 - r);
        }
        // rounding floor
        error = error.max(4.0 * f64::EPSILON * last.abs());
        let c = Candidate {
            value: last,
            error,
            window: [win[0].0, win[WINDOW - 1].0],
            breakdown_at,
            shrinking: at_end && breakdown_at.is_none() && d1 < d0,
        };
        if best.as_ref().is_none_or(|b| c.error < b.error) {
            best = Some(c);
        }
    }
    (best, breakdown_at)
}

fn judge(q: Quantity, rows: &[Row], thetas: &[f64]) -> Verdict {
    let mut best: Option<(f64, Candidate)> = None;
    let mut first_break = None;
    for &th in thetas {
        let rs: Vec<&Row> = rows.iter().filter(|r| r.theta == th).collect();
        let (c, b) = candidate(q, &rs);
        if first_break.is_none() {
            first_break = b;
        }
        if let Some(c) = c {
            let rel = |c: &Candidate| c.error / c.value.abs().max(SCALE_FLOOR);
            if best.as_ref().is_none_or(|(_, b)| rel(&c) < rel(b)) {
                best = Some((th, c));
            }
        }
    }
    match best {
        Some((th, c)) => {
            let rel = c.error / c.value.abs().max(SCALE_FLOOR);
            let status = if rel <= CONVERGED_TOL || (c.shrinking && rel <= SHRINKING_TOL) {
                "converged"
            } else if rel <= ASYMPTOTIC_TOL {
                "asymptotic"
            } else {
                "broken_down"
            };
            let reason = match status {
                "converged" if rel <= CONVERGED_TOL => format!(
                    "changes over N = {}..{} (theta = {th}) below {CONVERGED_TOL:e} relative{}",
                    c.window[0],
                    c.window[1],
                    if c.shrinking { " and still shrinking" } else { "" }
                ),
                "converged" => format!(
                    "still converging at N = {} (theta = {th}); the error bar {rel:.1e} (relative) includes the geometric tail estimate, more N would shrink it",
                    c.window[1]
                ),
                "asymptotic" => format!(
                    "best window N = {}..{} (theta = {th}) has relative spread {rel:.2e}; the expansion is asymptotic{}",
                    c.window[0],
                    c.window[1],
                    c.breakdown_at
                        .map(|n| format!(", breaking down at N = {n}"))
                        .unwrap_or_default()
                ),
                _ => format!(
                    "no window of {WINDOW} basis sizes agrees to {ASYMPTOTIC_TOL:e} (best {rel:.2e}){}",
                    c.breakdown_at
                        .map(|n| format!("; breakdown at N = {n}"))
                        .unwrap_or_default()
                ),
            };
            let ok = status != "broken_down";
            Verdict {
                quantity: q.name(),
                status,
                value: ok.then_some(c.value),
                error: ok.then_some(c.error),
                theta: Some(th),
                window: Some(c.window),
                breakdown_at: c.breakdown_at,
                reason,
            }
        }
        None => Verdict {
            quantity: q.name(),
            status: "broken_down",
            value: None,
            error: None,
            theta: None,
            window: None,
            breakdown_at: first_break,
            reason: format!(
                "fewer than {WINDOW} basis sizes before the breakdown{}",
                first_break
                    .map(|n| format!(" at N = {n}"))
                    .unwrap_or_default()
            ),
        },
    }
}

/// Options of the automatic basis choice (`--basis auto`).
#[derive(Clone, Debug, PartialEq)]
pub struct AutoOptions {
    /// Largest basis size studied (size budget).
    pub max_basis: usize,
    /// Basis scales tried, in order.
    pub thetas: Vec<f64>,
    /// Time budget in seconds: no further theta is started after it is spent.
    pub time_budget_s: f64,
}

impl Default for AutoOptions {
    fn default() -> Self {
        Self {
            max_basis: 16,
            thetas: vec![1.0, 1.5, 2.0],
            time_budget_s: 60.0,
        }
    }
}

/// Transport coefficients with error bars and verdicts from a convergence study within the
/// given size and time budget (N = 2..max_basis for each theta).
pub fn auto(
    reference: &ReferenceState,
    quantities: &Quantities,
    opts: &AutoOptions,
    engine: &dyn CollisionEngine,
) -> Result<Study> {
    let req = StudyRequest {
        reference: reference.clone(),
        quantities: *quantities,
        basis: (2, opts.max_basis),
        thetas: opts.thetas.clone(),
        time_budget_s: Some(opts.time_budget_s),
    };
    study(&req, engine, &|| {})
}
