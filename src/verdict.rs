//! Verdicts on Galerkin sequences in the basis size N (docs/verdicts.md).
//!
//! The Maxwellian-weighted expansion is asymptotic, not convergent, for alpha < 1: spurious
//! eigenvalues, pushed by the drift term (zeta0/2)(2n + l), approach and cross the plateau bounds
//! as N grows. Every coefficient is therefore judged from its sequence x_n over the leading n x n
//! sub-blocks of one assembly (exact: the basis is hierarchical), n = n_min..N at one basis scale
//! theta.
//!
//! Breakdown at n ([`Breakdown`]): no plateau, plateau margin below [`MARGIN_FLOOR`], eigenvalue
//! condition number above [`CONDITION_CEILING`], or a jump of a settled sequence
//! (|x_n - x_(n-1)| above both [`JUMP_TOL`] |x_n| and [`JUMP_FACTOR`] times the smallest earlier
//! change). No estimate ever uses an n at or past the first breakdown.
//!
//! Error bar of a window of [`WINDOW`] consecutive n ending at m:
//!
//!   err = max_w x - min_w x  [+ D1 r/(1 - r), r = min(D1/D0, 0.95), when the window ends at the
//!   largest n of the sequence; D1 = |x_m - x_(m-1)|, D0 = |x_(m-1) - x_(m-2)|],
//!
//! the spread of the window plus, at the end of the sequence, the geometric estimate of the
//! changes still to come; never below 4 eps |x_m|. The value is x_m. Relative error
//! rel = err/max(|x_m|, [`SCALE_FLOOR`]).
//!
//! Statuses ([`Status`]): at a fixed basis size N the window ends at N ([`fixed`]):
//! `converged` (rel <= [`CONVERGED_TOL`], or <= [`SHRINKING_TOL`] while D1 < D0), `unconverged`
//! (a value with its error bar, rel <= [`ASYMPTOTIC_TOL`]), `no_plateau` (none at N) or
//! `broken_down` (a breakdown at some n <= N, or rel > [`ASYMPTOTIC_TOL`]: no value). A study
//! ([`judge`]) takes the window with the smallest relative error over every theta and position:
//! `converged` (same tolerances; shrinking only counts at the end of a clean sequence),
//! `asymptotic` (rel <= [`ASYMPTOTIC_TOL`]) or `broken_down`. Batch estimates of a statistical
//! engine are `statistical` (mean +- standard error over independent batches).

use serde::Serialize;

/// Number of consecutive basis sizes in an estimation window inside a sequence.
pub const WINDOW: usize = 3;
/// Number of consecutive basis sizes in a window that ends at the largest N of a sequence (one
/// more: a turning point just before N would otherwise pass for convergence).
pub const END_WINDOW: usize = 4;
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
/// Largest relative error bar of an `asymptotic` (study) or `unconverged` (fixed N) verdict;
/// beyond it there is no value (`broken_down`).
pub const ASYMPTOTIC_TOL: f64 = 5e-2;
/// Largest ratio r of successive changes used in the geometric tail estimate.
pub const TAIL_RATIO_CAP: f64 = 0.95;

/// One transport coefficient.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Thermal conductivity kappa* (l = 1 block).
    Kappa,
    /// Diffusive heat conductivity mu* (l = 1 block).
    Mu,
    /// Shear viscosity eta* (l = 2 block).
    Eta,
}

impl Quantity {
    /// All three, in output order.
    pub const ALL: [Quantity; 3] = [Quantity::Kappa, Quantity::Mu, Quantity::Eta];

    /// Name used in output ("kappa", "mu", "eta").
    pub fn name(&self) -> &'static str {
        match self {
            Quantity::Kappa => "kappa",
            Quantity::Mu => "mu",
            Quantity::Eta => "eta",
        }
    }

    /// Smallest basis size with a value: kappa and mu need a heat-flux function in l = 1
    /// (n = 0 is the momentum function), eta has one at N = 1.
    pub fn min_basis(&self) -> usize {
        match self {
            Quantity::Kappa | Quantity::Mu => 2,
            Quantity::Eta => 1,
        }
    }
}

impl std::fmt::Display for Quantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How far a coefficient can be trusted. Serialised in snake_case (`converged`, ...).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Value with an error bar of at most [`CONVERGED_TOL`] relative (or [`SHRINKING_TOL`] while
    /// the changes are still shrinking at the largest N).
    Converged,
    /// Study only: the best window stopped converging; value with an error bar of at most
    /// [`ASYMPTOTIC_TOL`] relative.
    Asymptotic,
    /// Statistical engine: mean +- standard error of independent batches at one N (the basis
    /// truncation is not assessed).
    Statistical,
    /// Fixed N only: value with its error bar, larger than the converged tolerances (no value at
    /// the smallest basis size, where there is nothing to compare with).
    Unconverged,
    /// Fixed N only: no hydrodynamic plateau at N (a kinetic eigenvalue past the bound); no value.
    NoPlateau,
    /// The expansion broke down (breakdown at or below N, or no window agreeing to
    /// [`ASYMPTOTIC_TOL`]); no value.
    BrokenDown,
}

impl Status {
    /// The string used in JSON, CSV and tables.
    pub fn as_str(&self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::Asymptotic => "asymptotic",
            Status::Statistical => "statistical",
            Status::Unconverged => "unconverged",
            Status::NoPlateau => "no_plateau",
            Status::BrokenDown => "broken_down",
        }
    }

    /// Order from most to least trustworthy (converged = 0).
    pub fn rank(&self) -> u8 {
        match self {
            Status::Converged => 0,
            Status::Asymptotic => 1,
            Status::Statistical => 2,
            Status::Unconverged => 3,
            Status::NoPlateau => 4,
            Status::BrokenDown => 5,
        }
    }

    /// The least trustworthy of several statuses (None for none).
    pub fn weakest(it: impl IntoIterator<Item = Status>) -> Option<Status> {
        it.into_iter().max_by_key(Status::rank)
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Why the expansion is declared broken down at one n.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Breakdown {
    /// No hydrodynamic plateau (or a non-finite value).
    NoPlateau,
    /// Plateau margin below [`MARGIN_FLOOR`].
    Margin,
    /// Eigenvalue condition number above [`CONDITION_CEILING`].
    Condition,
    /// A settled sequence jumped.
    Jump,
}

impl Breakdown {
    fn describe(&self) -> &'static str {
        match self {
            Breakdown::NoPlateau => "no plateau",
            Breakdown::Margin => "plateau margin below 0.02",
            Breakdown::Condition => "eigenvalue condition number above 1e8",
            Breakdown::Jump => "jump of a settled sequence",
        }
    }
}

/// The verdict on one quantity: value, error bar, status and where they come from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Verdict {
    /// The quantity.
    pub quantity: Quantity,
    /// How far the value can be trusted.
    pub status: Status,
    /// Best estimate (None for `broken_down` and `no_plateau`).
    pub value: Option<f64>,
    /// Error bar (absolute; None exactly when `value` is None).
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

impl Verdict {
    /// Whether `x` lies within the error bar (false without a value).
    pub fn contains(&self, x: f64) -> bool {
        matches!((self.value, self.error), (Some(v), Some(e)) if (x - v).abs() <= e)
    }
}

/// What one basis size n says about one quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// Basis size.
    pub n: usize,
    /// Reduced coefficient (None: no plateau at n).
    pub value: Option<f64>,
    /// Plateau margin (bound minus leading kinetic real part).
    pub margin: Option<f64>,
    /// Worst eigenvalue condition number of the block.
    pub condition: Option<f64>,
}

/// A sequence x_n at one theta (ascending, contiguous n) with its breakdown flags.
#[derive(Clone, Debug, PartialEq)]
pub struct Sequence {
    /// Basis scale.
    pub theta: f64,
    /// One point per n.
    pub points: Vec<Point>,
    /// Breakdown detected at each point (None: clean).
    pub breaks: Vec<Option<Breakdown>>,
}

impl Sequence {
    /// Apply the breakdown rules (module docs) to the points of one theta.
    pub fn new(theta: f64, points: Vec<Point>) -> Self {
        let mut breaks = Vec::with_capacity(points.len());
        let mut min_change = f64::INFINITY;
        let mut prev: Option<&Point> = None;
        for p in &points {
            // N = 1 has no heat-flux function in l = 1, so no change is judged from it
            let prev_v = prev.filter(|q| q.n > 1).and_then(|q| q.value);
            let jump = match (p.value, prev_v) {
                (Some(x), Some(y)) => {
                    let dx = (x - y).abs();
                    let j = dx > JUMP_TOL * x.abs().max(y.abs()).max(SCALE_FLOOR)
                        && dx > JUMP_FACTOR * min_change;
                    min_change = min_change.min(dx);
                    j
                }
                _ => false,
            };
            let b = if p.value.is_none_or(|x| !x.is_finite()) {
                Some(Breakdown::NoPlateau)
            } else if p.margin.is_some_and(|m| m < MARGIN_FLOOR) {
                Some(Breakdown::Margin)
            } else if p.condition.is_some_and(|c| c > CONDITION_CEILING) {
                Some(Breakdown::Condition)
            } else if jump {
                Some(Breakdown::Jump)
            } else {
                None
            };
            breaks.push(b);
            prev = Some(p);
        }
        Self {
            theta,
            points,
            breaks,
        }
    }

    /// Index and cause of the first breakdown.
    pub fn first_breakdown(&self) -> Option<(usize, Breakdown)> {
        self.breaks
            .iter()
            .enumerate()
            .find_map(|(i, b)| b.map(|b| (i, b)))
    }

    /// The valid prefix before the first breakdown: (n, x_n).
    fn valid(&self) -> Vec<(usize, f64)> {
        let end = self.first_breakdown().map_or(self.points.len(), |b| b.0);
        self.points[..end]
            .iter()
            .filter_map(|p| p.value.map(|v| (p.n, v)))
            .collect()
    }
}

/// A window estimate (module docs).
#[derive(Clone, Copy, Debug)]
struct Estimate {
    value: f64,
    error: f64,
    window: [usize; 2],
    /// The changes are still shrinking regularly (see [`regular`]); only for end windows.
    shrinking: bool,
    /// May be called converged: an end window, or an inner window that every later value of
    /// its clean sequence stays within.
    eligible: bool,
}

impl Estimate {
    fn rel(&self) -> f64 {
        self.error / self.value.abs().max(SCALE_FLOOR)
    }
}

/// The last three changes of `x` shrink in magnitude and are either of one sign (monotone) or
/// strictly alternating: the regular approach a geometric tail describes.
fn regular(x: &[f64]) -> bool {
    let k = x.len();
    if k < 4 {
        return false;
    }
    let c = [
        x[k - 3] - x[k - 4],
        x[k - 2] - x[k - 3],
        x[k - 1] - x[k - 2],
    ];
    let shrink = c[2].abs() < c[1].abs() && c[1].abs() < c[0].abs();
    let s = c.map(|v| v > 0.0);
    shrink && ((s[0] == s[1] && s[1] == s[2]) || (s[0] != s[1] && s[1] != s[2]))
}

/// Estimate at the end of a clean prefix `vals` (at least 2 values): the spread of the last
/// [`END_WINDOW`] values plus the geometric tail D1 r/(1 - r), r = min(D1/D0, cap).
fn estimate_end(vals: &[(usize, f64)]) -> Estimate {
    let k = vals.len();
    let x: Vec<f64> = vals.iter().map(|v| v.1).collect();
    let m = k.min(END_WINDOW);
    let win = &x[k - m..];
    let hi = win.iter().copied().fold(f64::MIN, f64::max);
    let lo = win.iter().copied().fold(f64::MAX, f64::min);
    let last = x[k - 1];
    let mut error = hi - lo;
    if k >= 3 {
        let d1 = (x[k - 1] - x[k - 2]).abs();
        let d0 = (x[k - 2] - x[k - 3]).abs();
        if d0 > 0.0 {
            let r = (d1 / d0).min(TAIL_RATIO_CAP);
            error += d1 * r / (1.0 - r);
        }
    }
    Estimate {
        value: last,
        // rounding floor
        error: error.max(4.0 * f64::EPSILON * last.abs()),
        window: [vals[k - m].0, vals[k - 1].0],
        shrinking: regular(&x),
        eligible: true,
    }
}

/// Estimate from the inner window `vals[i..i + WINDOW]`: its spread, widened to cover every
/// later clean value (a false plateau at a turning point is then exposed by what follows).
fn estimate_inner(vals: &[(usize, f64)], i: usize) -> Estimate {
    let win = &vals[i..i + WINDOW];
    let hi = win.iter().map(|x| x.1).fold(f64::MIN, f64::max);
    let lo = win.iter().map(|x| x.1).fold(f64::MAX, f64::min);
    let last = win[WINDOW - 1].1;
    let spread = hi - lo;
    let later = vals[i + WINDOW..]
        .iter()
        .map(|x| (x.1 - last).abs())
        .fold(0.0, f64::max);
    Estimate {
        value: last,
        error: spread.max(later).max(4.0 * f64::EPSILON * last.abs()),
        window: [win[0].0, win[WINDOW - 1].0],
        shrinking: false,
        eligible: later <= spread,
    }
}

fn fmt_rel(x: f64) -> String {
    format!("{x:.1e}")
}

/// The verdict at a fixed basis size: the last point of `seq` is N (module docs). A breakdown at
/// any n <= N, or a window spread above [`ASYMPTOTIC_TOL`], leaves no value; with only one basis
/// size (no smaller one to compare with) the status is `unconverged` without a value.
pub fn fixed(q: Quantity, seq: &Sequence) -> Verdict {
    let theta = seq.theta;
    let n_last = seq.points.last().map_or(0, |p| p.n);
    let mut v = Verdict {
        quantity: q,
        status: Status::BrokenDown,
        value: None,
        error: None,
        theta: Some(theta),
        window: None,
        breakdown_at: seq.first_breakdown().map(|(i, _)| seq.points[i].n),
        reason: String::new(),
    };
    if seq.points.last().is_none_or(|p| p.value.is_none()) {
        v.status = Status::NoPlateau;
        v.reason = format!("no hydrodynamic plateau at N = {n_last} (theta = {theta})");
        return v;
    }
    if let Some((i, b)) = seq.first_breakdown() {
        v.reason = format!(
            "breakdown at N = {} (theta = {theta}: {}); no value at N = {n_last} >= {}",
            seq.points[i].n,
            b.describe(),
            seq.points[i].n
        );
        return v;
    }
    let valid = seq.valid();
    if valid.len() < 2 {
        v.status = Status::Unconverged;
        v.reason = format!(
            "N = {n_last} is the smallest basis size: no smaller one to estimate an error from"
        );
        return v;
    }
    let e = estimate_end(&valid);
    let rel = e.rel();
    v.window = Some(e.window);
    let converged =
        valid.len() >= WINDOW && (rel <= CONVERGED_TOL || (e.shrinking && rel <= SHRINKING_TOL));
    if converged {
        v.status = Status::Converged;
        v.reason = format!(
            "changes over N = {}..{} (theta = {theta}) give a relative error bar {}{}",
            e.window[0],
            e.window[1],
            fmt_rel(rel),
            if rel > CONVERGED_TOL {
                " including the geometric tail of the still shrinking changes"
            } else {
                ""
            }
        );
    } else if rel <= ASYMPTOTIC_TOL {
        v.status = Status::Unconverged;
        v.reason = format!(
            "changes over N = {}..{} (theta = {theta}) give a relative error bar {}, above {} (converged); a convergence study (--basis auto) can do better",
            e.window[0],
            e.window[1],
            fmt_rel(rel),
            fmt_rel(if e.shrinking { SHRINKING_TOL } else { CONVERGED_TOL })
        );
    } else {
        v.reason = format!(
            "changes over N = {}..{} (theta = {theta}) give a relative error bar of {}, above {}: the expansion does not settle",
            e.window[0],
            e.window[1],
            fmt_rel(rel),
            fmt_rel(ASYMPTOTIC_TOL)
        );
        return v;
    }
    v.value = Some(e.value);
    v.error = Some(e.error);
    v
}

/// Status a study estimate earns (module docs).
fn study_status(e: &Estimate, clean: bool) -> Status {
    let rel = e.rel();
    if e.eligible && (rel <= CONVERGED_TOL || (clean && e.shrinking && rel <= SHRINKING_TOL)) {
        Status::Converged
    } else if rel <= ASYMPTOTIC_TOL {
        Status::Asymptotic
    } else {
        Status::BrokenDown
    }
}

/// The verdict of a study: over every theta and window before the first breakdown of its theta,
/// the estimate with the best status, and among those the smallest relative error bar (module
/// docs).
pub fn judge(q: Quantity, seqs: &[Sequence]) -> Verdict {
    let mut best: Option<(f64, Estimate, Option<usize>, Status)> = None;
    let mut first_break = None;
    for s in seqs {
        let bd = s.first_breakdown().map(|(i, _)| s.points[i].n);
        if first_break.is_none() {
            first_break = bd;
        }
        let valid = s.valid();
        if valid.len() < WINDOW {
            continue;
        }
        let mut cands: Vec<Estimate> = (0..valid.len() - WINDOW)
            .map(|i| estimate_inner(&valid, i))
            .collect();
        cands.push(estimate_end(&valid));
        for e in cands {
            // still converging at the largest N studied only counts without a breakdown
            let st = study_status(&e, bd.is_none());
            let better = best
                .as_ref()
                .is_none_or(|b| (st.rank(), e.rel()) < (b.3.rank(), b.1.rel()));
            if better {
                best = Some((s.theta, e, bd, st));
            }
        }
    }
    let Some((th, e, bd, status)) = best else {
        return Verdict {
            quantity: q,
            status: Status::BrokenDown,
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
        };
    };
    let rel = e.rel();
    let [w0, w1] = e.window;
    let reason = match status {
        Status::Converged if rel <= CONVERGED_TOL => format!(
            "changes over N = {w0}..{w1} (theta = {th}) below {CONVERGED_TOL:e} relative{}",
            if e.shrinking { " and still shrinking" } else { "" }
        ),
        Status::Converged => format!(
            "still converging at N = {w1} (theta = {th}); the error bar {} (relative) includes the geometric tail estimate, more N would shrink it",
            fmt_rel(rel)
        ),
        Status::Asymptotic => format!(
            "best window N = {w0}..{w1} (theta = {th}) has relative error {}; the expansion is asymptotic{}",
            fmt_rel(rel),
            bd.map(|n| format!(", breaking down at N = {n}"))
                .unwrap_or_default()
        ),
        _ => format!(
            "no window of {WINDOW} basis sizes agrees to {ASYMPTOTIC_TOL:e} (best {}){}",
            fmt_rel(rel),
            bd.map(|n| format!("; breakdown at N = {n}"))
                .unwrap_or_default()
        ),
    };
    let ok = status != Status::BrokenDown;
    Verdict {
        quantity: q,
        status,
        value: ok.then_some(e.value),
        error: ok.then_some(e.error),
        theta: Some(th),
        window: Some(e.window),
        breakdown_at: bd,
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seq(vals: &[f64]) -> Sequence {
        let pts = vals
            .iter()
            .enumerate()
            .map(|(i, &v)| Point {
                n: i + 2,
                value: Some(v),
                margin: Some(1.0),
                condition: Some(1.0),
            })
            .collect();
        Sequence::new(1.0, pts)
    }

    /// A geometric sequence x_n = 1 + 0.5^n: the tail estimate is exact, so the error bar is the
    /// spread of the last four values plus exactly the remaining distance to the limit.
    #[test]
    fn geometric_tail_is_exact() {
        let vals: Vec<f64> = (2..=30).map(|n| 1.0 + 0.5f64.powi(n)).collect();
        let v = fixed(Quantity::Kappa, &seq(&vals));
        let last = vals[vals.len() - 1];
        let spread = vals[vals.len() - END_WINDOW] - last;
        assert!((v.error.unwrap() - (spread + (last - 1.0))).abs() < 1e-15);
        assert_eq!(v.status, Status::Converged);
        assert!(v.contains(1.0));
    }

    /// A turning point just before N (the changes shrink, then flip sign) is not convergence,
    /// and the error bar spans the last four values.
    #[test]
    fn turning_point_is_not_converged() {
        let v = fixed(Quantity::Kappa, &seq(&[1.0, 1.01, 1.0105, 1.0106, 1.01059]));
        assert_eq!(v.status, Status::Unconverged, "{v:?}");
        assert_eq!(v.window, Some([3, 6]));
        assert!(v.error.unwrap() >= 1.0106 - 1.01);
    }

    /// An inner window that later values leave is widened to cover them and cannot be
    /// `converged`; a clean regular end window wins over it.
    #[test]
    fn false_plateau_is_exposed_by_later_values() {
        let vals = [
            1.2, 1.25, 1.25000001, 1.25000002, 1.2501, 1.2502, 1.24, 1.235, 1.2345,
        ];
        let v = judge(Quantity::Kappa, &[seq(&vals)]);
        assert_ne!(v.window, Some([3, 5]), "{v:?}");
        assert!(v.contains(1.2345), "{v:?}");
    }

    #[test]
    fn growing_oscillation_is_broken_down() {
        let v = fixed(Quantity::Kappa, &seq(&[1.6, 1.5, 1.7, 1.4, 2.0, 0.8]));
        assert_eq!(v.status, Status::BrokenDown);
        assert!(v.value.is_none() && v.error.is_none());
    }

    #[test]
    fn breakdown_below_n_leaves_no_value() {
        let mut s = seq(&[1.0, 1.1, 1.11, 1.111, 1.1111]);
        s.points[2].margin = Some(0.01);
        let s = Sequence::new(1.0, s.points);
        assert_eq!(s.breaks[2], Some(Breakdown::Margin));
        let v = fixed(Quantity::Kappa, &s);
        assert_eq!((v.status, v.breakdown_at), (Status::BrokenDown, Some(4)));
    }

    #[test]
    fn jump_of_settled_sequence() {
        let s = seq(&[1.0, 1.01, 1.011, 1.0111, 1.5]);
        assert_eq!(s.breaks[4], Some(Breakdown::Jump));
        assert!(s.breaks[..4].iter().all(Option::is_none));
    }

    #[test]
    fn single_point_has_no_value() {
        let v = fixed(Quantity::Kappa, &seq(&[1.0]));
        assert_eq!(v.status, Status::Unconverged);
        assert!(v.value.is_none());
    }

    #[test]
    fn statuses_serialise_as_before() {
        let s = serde_json::to_string(&[Status::Converged, Status::BrokenDown, Status::NoPlateau]);
        assert_eq!(s.unwrap(), r#"["converged","broken_down","no_plateau"]"#);
        assert_eq!(
            serde_json::to_string(&Quantity::Kappa).unwrap(),
            r#""kappa""#
        );
        assert_eq!(
            Status::weakest([Status::Converged, Status::Unconverged, Status::Asymptotic]),
            Some(Status::Unconverged)
        );
    }
}
