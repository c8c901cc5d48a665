//! The one verdict engine (docs/verdicts.md): value, error bar and label of every quantity sonine
//! judges from a sequence of Galerkin truncations.
//!
//! Three users hand over sequences x_n (ascending, contiguous n), one per basis scale theta, and
//! the rules below know nothing else about x: the transport coefficients kappa*, mu*, eta* in the
//! basis size N (the leading n x n sub-blocks of one assembly, exact: the basis is hierarchical),
//! the self-consistent HCS a_2, a_3, zeta0 in the number of Sonine terms K, and the modes
//! quantities (critical wavenumbers, k^2 coefficients) in N and in L.
//!
//! Breakdown at n ([`Breakdown`]): no value at n (no plateau, no Newton solution, branch lost) or
//! a non-finite one, plateau margin below [`MARGIN_FLOOR`], eigenvalue condition number above
//! [`CONDITION_CEILING`], or a jump of a settled sequence (|x_n - x_(n-1)| above both
//! [`JUMP_TOL`] |x_n| and [`JUMP_FACTOR`] times the smallest earlier change). No estimate ever
//! uses an n at or past the first breakdown.
//!
//! Estimates ([`Model`]) on the clean prefix x_(n0)..x_(m*) before the first breakdown:
//!
//! - end window: the last [`END_WINDOW`] values, err = spread + D1 r/(1 - r),
//!   r = min(D1/D0, [`TAIL_RATIO_CAP`]), D1 = |x_(m*) - x_(m*-1)|, D0 = |x_(m*-1) - x_(m*-2)|
//!   (the spread plus the geometric estimate of the changes still to come);
//! - inner window: [`WINDOW`] consecutive values ending at m <= m* - [`WINDOW`] (a plateau is
//!   confirmed by at least as many later values as it spans), err = max(spread + own tail,
//!   max_(m < j <= m*) |x_j - x_m|, |x_(m*) - x_m| + D1 r/(1 - r) while D1 < D0) (widened to
//!   every later clean value, so that a false plateau at a turning point is exposed by what
//!   follows, and, while the sequence is still converging at its end, to the geometric tail of
//!   the limit it approaches); the own tail is the geometric tail d1 r/(1 - r),
//!   r = min(|d1/d0|, [`TAIL_RATIO_CAP`]), of the window's two changes d0, d1 when they have one
//!   sign (a window still moving is no plateau), else 0.
//!
//! - tail model (Extrapolation; only for sequences marked [`Sequence::with_tail_model`], the
//!   transport coefficients in N): when the last [`TAIL_CHANGES`] changes d_j of the clean prefix
//!   have one sign and shrink strictly, and their ratios rho_j = |d_j/d_(j-1)| are at most
//!   [`TAIL_RATIO_CAP`] (the latest at least [`TAIL_RATIO_MIN`]: a slow tail), each of the last
//!   [`TAIL_FIT`] ratios predicts the remaining sum
//!   T = sum_(j > m) |d_j| under two models: geometric (Aitken, d_j ~ r^j): T = |d_m| rho/(1 - rho);
//!   algebraic (Richardson in 1/N, d_j ~ j^(-q), q = ln rho_n / ln((n-1)/n) > 1):
//!   T = |d_m| m^q (m + 1/2)^(1-q)/(q - 1). The data choose the model whose predictions agree
//!   better (smaller spread S relative to the latest prediction T); if neither agrees to
//!   [`TAIL_FIT_TOL`], there is no extrapolation. The value is x_m + sign(d_m) T, the error bar
//!   S + |T_geometric - T_algebraic| (the spread of the chosen model plus the disagreement of
//!   the two models, from the latest ratio; infinite, i.e. no value, when q <= 1). Its label is
//!   `extrapolated` when rel <= [`ASYMPTOTIC_TOL`].
//!
//! The value of a window is its last x_m; err >= 4 eps |x_m|; the relative error is
//! rel = err/max(|x_m|, s) with the sequence's scale s >= [`SCALE_FLOOR`] (mu* vanishes at
//! alpha = 1; an HCS a_k is judged against the size of the deviation from the Maxwellian).
//!
//! The label of a window is a function of rel alone ([`grade`]): `converged` for
//! rel <= [`CONVERGED_TOL`], `asymptotic` for rel <= [`ASYMPTOTIC_TOL`], otherwise `broken_down`
//! (no value); a tail model's limit is `extrapolated` up to [`ASYMPTOTIC_TOL`]. [`judge`] takes,
//! over every sequence and estimate, a `converged` window first, else the estimate with the
//! smallest rel among `extrapolated` and `asymptotic` ones,
//! where an inner window that later values leave (a possible stall at a turning point) competes
//! as `asymptotic` at best. When even the best estimate is above [`ASYMPTOTIC_TOL`] the verdict is
//! `unconverged` (no value) if some sequence is clean and still converging at its end (more basis
//! sizes are needed), else `broken_down`; without any window (fewer
//! than [`WINDOW`] clean values) the verdict is `broken_down` when a breakdown cut the sequence
//! short and `unconverged` otherwise, both without a value. [`fixed`] (one basis size N) is the
//! same judgement on the one sequence n <= N, except `no_plateau` when N itself has no value.
//! [`combine`] joins two independent truncation directions (modes: N and L). Batch estimates of
//! a statistical engine are `statistical` (mean +- standard error over independent batches).

use serde::Serialize;

/// Number of consecutive basis sizes in an estimation window inside a sequence.
pub const WINDOW: usize = 3;
/// Number of consecutive basis sizes in a window that ends at the largest clean n of a sequence
/// (one more: a turning point just before it would otherwise pass for convergence).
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
/// Largest relative error bar labelled `converged`.
pub const CONVERGED_TOL: f64 = 1e-3;
/// Largest relative error bar labelled `asymptotic`; beyond it there is no value (`broken_down`).
pub const ASYMPTOTIC_TOL: f64 = 5e-2;
/// Largest ratio r of successive changes used in the geometric tail estimate.
pub const TAIL_RATIO_CAP: f64 = 0.95;
/// Smallest latest ratio of successive changes for which a tail model is fitted: faster
/// sequences are judged by their end window (its geometric tail is then small), and at mild
/// dissipation their monotone stretches at a wide scale can turn later, which a fit to six
/// changes cannot see (the trust pin measured limits 1-2.3 bars off at ratios 0.41-0.51, all at
/// theta = 2 for alpha >= 0.6); the slow tails of strong dissipation have ratios 0.6-0.95.
pub const TAIL_RATIO_MIN: f64 = 0.6;
/// Number of trailing changes a tail model is fitted to (module docs, "Extrapolation").
pub const TAIL_CHANGES: usize = 6;
/// Number of latest change ratios whose tail predictions must agree.
pub const TAIL_FIT: usize = 3;
/// A tail model fits when its [`TAIL_FIT`] predictions of the remaining sum agree to this
/// fraction of the latest one; when neither model fits there is no extrapolation.
pub const TAIL_FIT_TOL: f64 = 0.5;

/// How far a value can be trusted. Serialised in snake_case (`converged`, ...). The labels with
/// a value are a function of the relative error bar alone ([`grade`]); the others name a failure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Relative error bar at most [`CONVERGED_TOL`].
    Converged,
    /// The value is the limit of a tail model fitted to the last changes of a monotone
    /// sequence (geometric or algebraic), with a relative error bar at most [`ASYMPTOTIC_TOL`].
    Extrapolated,
    /// Relative error bar above [`CONVERGED_TOL`] and at most [`ASYMPTOTIC_TOL`] (what an
    /// asymptotic expansion gives at its best window).
    Asymptotic,
    /// Statistical engine: mean +- standard error of independent batches at one N (the basis
    /// truncation is not assessed).
    Statistical,
    /// No value at any basis size: the quantity does not exist for this state (modes: the
    /// elastic gas has no unstable range, hence no critical wavenumber).
    Absent,
    /// Too few basis sizes: fewer than [`WINDOW`] without a breakdown, or no window within
    /// [`ASYMPTOTIC_TOL`] while a clean sequence is still converging at its end; no value.
    Unconverged,
    /// Fixed N only: no value at N itself (transport: a kinetic eigenvalue past the plateau
    /// bound); no value.
    NoPlateau,
    /// The expansion broke down: no window agrees to [`ASYMPTOTIC_TOL`] and no clean sequence is
    /// still converging, or a breakdown left fewer than [`WINDOW`] clean basis sizes; no value.
    BrokenDown,
}

impl Status {
    /// The string used in JSON, CSV and tables.
    pub fn as_str(&self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::Extrapolated => "extrapolated",
            Status::Asymptotic => "asymptotic",
            Status::Statistical => "statistical",
            Status::Absent => "absent",
            Status::Unconverged => "unconverged",
            Status::NoPlateau => "no_plateau",
            Status::BrokenDown => "broken_down",
        }
    }

    /// Order from most to least trustworthy (converged = 0).
    pub fn rank(&self) -> u8 {
        match self {
            Status::Converged => 0,
            Status::Extrapolated => 1,
            Status::Asymptotic => 2,
            Status::Statistical => 3,
            Status::Absent => 4,
            Status::Unconverged => 5,
            Status::NoPlateau => 6,
            Status::BrokenDown => 7,
        }
    }

    /// Whether a verdict with this status carries a value and an error bar.
    pub fn has_value(&self) -> bool {
        matches!(
            self,
            Status::Converged | Status::Extrapolated | Status::Asymptotic | Status::Statistical
        )
    }

    /// The least trustworthy of several statuses (None for none).
    pub fn weakest(it: impl IntoIterator<Item = Status>) -> Option<Status> {
        it.into_iter().max_by_key(Status::rank)
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

/// The label of a relative error bar rel: `converged` (rel <= [`CONVERGED_TOL`]), `asymptotic`
/// (rel <= [`ASYMPTOTIC_TOL`]) or `broken_down` (larger, or not a number). Monotone in rel.
pub fn grade(rel: f64) -> Status {
    if rel <= CONVERGED_TOL {
        Status::Converged
    } else if rel <= ASYMPTOTIC_TOL {
        Status::Asymptotic
    } else {
        Status::BrokenDown
    }
}

/// Which estimate carried a verdict (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Model {
    /// The last [`END_WINDOW`] clean values: their spread plus the geometric tail estimate.
    EndTail,
    /// [`WINDOW`] values inside the clean sequence, widened to cover every later clean value.
    InnerWindow,
    /// Mean and standard error of independent batches (statistical engines).
    Batches,
    /// Limit of a geometric tail (Aitken): changes d_n = C r^n.
    Geometric,
    /// Limit of an algebraic tail (Richardson in 1/N): changes d_n = C n^(-q).
    Algebraic,
}

impl Model {
    /// A short description for reasons and tables.
    pub fn describe(&self) -> &'static str {
        match self {
            Model::EndTail => "end window + geometric tail",
            Model::InnerWindow => "inner window widened to later values",
            Model::Batches => "batch mean +- standard error",
            Model::Geometric => "geometric tail limit (Aitken)",
            Model::Algebraic => "algebraic tail limit (Richardson in 1/N)",
        }
    }

    /// A one-word tag for tables (`tail`, `window`, `batches`).
    pub fn tag(&self) -> &'static str {
        match self {
            Model::EndTail => "tail",
            Model::InnerWindow => "window",
            Model::Batches => "batches",
            Model::Geometric => "geom",
            Model::Algebraic => "alg",
        }
    }

    /// Whether the value is the limit of a tail model rather than a computed Galerkin value.
    pub fn extrapolates(&self) -> bool {
        matches!(self, Model::Geometric | Model::Algebraic)
    }
}

/// Why the expansion is declared broken down at one n.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Breakdown {
    /// No value at n (no plateau, no Newton solution, branch lost) or a non-finite one.
    NoValue,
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
            Breakdown::NoValue => "no value (no plateau or no solution)",
            Breakdown::Margin => "plateau margin below 0.02",
            Breakdown::Condition => "eigenvalue condition number above 1e8",
            Breakdown::Jump => "jump of a settled sequence",
        }
    }
}

/// The verdict on one quantity `Q` (transport: [`crate::transport::Quantity`]; HCS and modes
/// have their own): value, error bar, label and where they come from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Verdict<Q> {
    /// The quantity.
    pub quantity: Q,
    /// How far the value can be trusted.
    pub status: Status,
    /// Best estimate (None exactly when the status carries no value).
    pub value: Option<f64>,
    /// Error bar (absolute; None exactly when `value` is None).
    pub error: Option<f64>,
    /// Basis scale of the estimate (for `broken_down`: of the best, rejected, window).
    pub theta: Option<f64>,
    /// The window of basis sizes (N, K or L) the estimate comes from (for `broken_down`: the
    /// best, rejected, window; None when no window existed).
    pub window: Option<[usize; 2]>,
    /// Which estimate carried the verdict (None when no window existed).
    pub model: Option<Model>,
    /// First basis size at which a breakdown was detected for the chosen theta (None: none).
    pub breakdown_at: Option<usize>,
    /// The raw Galerkin value at the largest basis size of the sequence judged (at a fixed N:
    /// at N itself), whatever the label; None where that basis size has no value.
    pub galerkin: Option<f64>,
    /// Explanation.
    pub reason: String,
}

impl<Q> Verdict<Q> {
    /// Whether `x` lies within the error bar (false without a value).
    pub fn contains(&self, x: f64) -> bool {
        matches!((self.value, self.error), (Some(v), Some(e)) if (x - v).abs() <= e)
    }

    /// A verdict without a value, estimate or window (status and reason only).
    pub fn none(quantity: Q, status: Status, reason: String) -> Self {
        Verdict {
            quantity,
            status,
            value: None,
            error: None,
            theta: None,
            window: None,
            model: None,
            breakdown_at: None,
            galerkin: None,
            reason,
        }
    }
}

/// Several verdicts and their weakest label: the headline of a study of several quantities.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary<Q> {
    /// The weakest status of `verdicts` (`broken_down` for none).
    pub status: Status,
    /// The reasons of the verdicts that are not `converged`, each prefixed with its quantity
    /// ("every quantity converged" when all are).
    pub reason: String,
    /// One verdict per quantity.
    pub verdicts: Vec<Verdict<Q>>,
}

impl<Q: std::fmt::Display> Summary<Q> {
    /// The summary of `verdicts`.
    pub fn of(verdicts: Vec<Verdict<Q>>) -> Self {
        let status =
            Status::weakest(verdicts.iter().map(|v| v.status)).unwrap_or(Status::BrokenDown);
        let reasons: Vec<String> = verdicts
            .iter()
            .filter(|v| v.status != Status::Converged)
            .map(|v| format!("{}: {}", v.quantity, v.reason))
            .collect();
        let reason = if reasons.is_empty() {
            format!(
                "every quantity converged (relative error bars <= {})",
                fmt_rel(CONVERGED_TOL)
            )
        } else {
            reasons.join("; ")
        };
        Summary {
            status,
            reason,
            verdicts,
        }
    }
}

/// What one basis size n says about one quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// Basis size (N, K or L).
    pub n: usize,
    /// The value at n (None: none, e.g. no plateau or no solution).
    pub value: Option<f64>,
    /// Plateau margin (bound minus leading kinetic real part), where there is one.
    pub margin: Option<f64>,
    /// Worst eigenvalue condition number of the block, where there is one.
    pub condition: Option<f64>,
}

impl Point {
    /// A point with a value (or none) and no spectral diagnostics.
    pub fn new(n: usize, value: Option<f64>) -> Self {
        Point {
            n,
            value,
            margin: None,
            condition: None,
        }
    }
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
    /// Magnitude error bars are made relative to when |x| is smaller ([`SCALE_FLOOR`] unless
    /// set with [`Sequence::with_scale`]).
    pub scale: f64,
    /// Name of the basis size in reasons ("N" unless set with [`Sequence::with_index`]).
    pub index: &'static str,
    /// Whether a tail model may extrapolate the sequence (off unless set with
    /// [`Sequence::with_tail_model`]).
    pub extrapolate: bool,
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
                Some(Breakdown::NoValue)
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
            scale: SCALE_FLOOR,
            index: "N",
            extrapolate: false,
        }
    }

    /// Let a tail model extrapolate the sequence (module docs, "Extrapolation"): used for the
    /// transport coefficients in N, whose monotone tails at strong dissipation are measured
    /// (docs/verdicts.md); the HCS K-sequences and the modes sequences are not extrapolated.
    pub fn with_tail_model(mut self) -> Self {
        self.extrapolate = true;
        self
    }

    /// Make error bars relative to max(|x|, `scale`) (never below [`SCALE_FLOOR`]).
    pub fn with_scale(mut self, scale: f64) -> Self {
        self.scale = if scale.is_finite() {
            scale.abs().max(SCALE_FLOOR)
        } else {
            SCALE_FLOOR
        };
        self
    }

    /// Name the basis size in reasons ("N", "K", "L").
    pub fn with_index(mut self, index: &'static str) -> Self {
        self.index = index;
        self
    }

    /// Index and cause of the first breakdown.
    pub fn first_breakdown(&self) -> Option<(usize, Breakdown)> {
        self.breaks
            .iter()
            .enumerate()
            .find_map(|(i, b)| b.map(|b| (i, b)))
    }

    /// The basis size of the first breakdown.
    fn breakdown_n(&self) -> Option<usize> {
        self.first_breakdown().map(|(i, _)| self.points[i].n)
    }

    /// The value at the largest basis size (None when it has none or a non-finite one).
    fn last_value(&self) -> Option<f64> {
        self.points
            .last()
            .and_then(|p| p.value)
            .filter(|x| x.is_finite())
    }

    /// Clean to its end, with its last change smaller than the one before: more basis sizes
    /// would continue its approach.
    fn still_converging(&self) -> bool {
        let x: Vec<f64> = self.valid().into_iter().map(|v| v.1).collect();
        let k = x.len();
        self.first_breakdown().is_none()
            && k >= 3
            && (x[k - 1] - x[k - 2]).abs() < (x[k - 2] - x[k - 3]).abs()
    }

    /// The valid prefix before the first breakdown: (n, x_n).
    fn valid(&self) -> Vec<(usize, f64)> {
        let end = self.first_breakdown().map_or(self.points.len(), |b| b.0);
        self.points[..end]
            .iter()
            .filter_map(|p| p.value.map(|v| (p.n, v)))
            .collect()
    }

    /// Every window estimate of the clean prefix (none with fewer than [`WINDOW`] values).
    fn estimates(&self) -> Vec<Estimate> {
        let valid = self.valid();
        if valid.len() < WINDOW {
            return Vec::new();
        }
        let end = estimate_end(&valid, self.scale);
        // an inner window is confirmed by at least WINDOW later values
        let inner = (valid.len() + 1).saturating_sub(2 * WINDOW);
        let mut out: Vec<Estimate> = (0..inner)
            .map(|i| estimate_inner(&valid, i, self.scale, end.tail))
            .collect();
        out.push(end);
        if self.extrapolate {
            out.extend(estimate_tail(&valid, self.scale));
        }
        out
    }
}

/// A window estimate (module docs).
#[derive(Clone, Copy, Debug)]
struct Estimate {
    value: f64,
    error: f64,
    rel: f64,
    window: [usize; 2],
    model: Model,
    /// End window: the tail ratio r used (None: too few values or D0 = 0). Inner window: None.
    ratio: Option<f64>,
    /// End window: the geometric tail D1 r/(1 - r) while the changes still shrink (D1 < D0),
    /// else None. Inner window: whether that tail widened its error bar.
    tail: Option<f64>,
    /// Inner window: the last clean n its error bar was widened to.
    last: usize,
    /// A genuine plateau: the end window, or an inner window that every later clean value stays
    /// within (its spread is not widened by them).
    plateau: bool,
}

impl Estimate {
    fn new(value: f64, error: f64, scale: f64, window: [usize; 2], model: Model) -> Self {
        // rounding floor
        let error = error.max(4.0 * f64::EPSILON * value.abs());
        Estimate {
            value,
            error,
            rel: error / value.abs().max(scale).max(SCALE_FLOOR),
            window,
            model,
            ratio: None,
            tail: None,
            last: window[1],
            plateau: true,
        }
    }

    /// Selection order of [`judge`]: the label, except that an inner window which later values
    /// leave counts as no better than `asymptotic` (its small spread may be a stall at a turning
    /// point), then the relative error bar.
    fn key(&self) -> (u8, f64) {
        // extrapolated and asymptotic estimates compete on their relative error bars alone
        let rank = match self.label() {
            Status::Converged => 0,
            Status::Extrapolated | Status::Asymptotic => 1,
            s => s.rank(),
        };
        let rank = if self.plateau { rank } else { rank.max(1) };
        (rank, self.rel)
    }

    /// The label: [`grade`] of the relative error bar, except that a tail model's limit within
    /// [`ASYMPTOTIC_TOL`] is `extrapolated`.
    fn label(&self) -> Status {
        match grade(self.rel) {
            Status::Converged | Status::Asymptotic if self.model.extrapolates() => {
                Status::Extrapolated
            }
            s => s,
        }
    }

    /// How the error bar was made, for reasons.
    fn describe(&self, index: &str, theta: f64) -> String {
        let [w0, w1] = self.window;
        match self.model {
            Model::EndTail => format!(
                "end window {index} = {w0}..{w1} (theta = {theta}): spread of the last {} values plus the geometric tail{} give a relative error bar {}",
                w1 + 1 - w0,
                self.ratio
                    .map(|r| format!(" (ratio {r:.2})"))
                    .unwrap_or_default(),
                fmt_rel(self.rel)
            ),
            Model::Geometric | Model::Algebraic => format!(
                "{} fitted to the changes over {index} = {w0}..{w1} (theta = {theta}), ratio {:.3}: the limit lies {:.2e} beyond the last value, its predictions from the last {TAIL_FIT} ratios agree to a relative error bar {}",
                self.model.describe(),
                self.ratio.unwrap_or(f64::NAN),
                self.tail.unwrap_or(f64::NAN),
                fmt_rel(self.rel)
            ),
            _ => format!(
                "window {index} = {w0}..{w1} (theta = {theta}), widened to cover the later values up to {index} = {}{}, gives a relative error bar {}",
                self.last,
                if self.tail.is_some() {
                    " and their geometric tail"
                } else {
                    ""
                },
                fmt_rel(self.rel)
            ),
        }
    }
}

fn spread(x: impl Iterator<Item = f64> + Clone) -> f64 {
    let hi = x.clone().fold(f64::MIN, f64::max);
    let lo = x.fold(f64::MAX, f64::min);
    hi - lo
}

/// Estimate at the end of a clean prefix `vals` (at least 2 values): the spread of the last
/// [`END_WINDOW`] values plus the geometric tail D1 r/(1 - r), r = min(D1/D0, cap).
fn estimate_end(vals: &[(usize, f64)], scale: f64) -> Estimate {
    let k = vals.len();
    let x: Vec<f64> = vals.iter().map(|v| v.1).collect();
    let m = k.min(END_WINDOW);
    let mut error = spread(x[k - m..].iter().copied());
    let (mut ratio, mut tail) = (None, None);
    if k >= 3 {
        let d1 = (x[k - 1] - x[k - 2]).abs();
        let d0 = (x[k - 2] - x[k - 3]).abs();
        if d0 > 0.0 {
            let r = (d1 / d0).min(TAIL_RATIO_CAP);
            let t = d1 * r / (1.0 - r);
            error += t;
            ratio = Some(r);
            tail = (d1 < d0).then_some(t);
        }
    }
    let mut e = Estimate::new(
        x[k - 1],
        error,
        scale,
        [vals[k - m].0, vals[k - 1].0],
        Model::EndTail,
    );
    e.ratio = ratio;
    e.tail = tail;
    e
}

/// Estimate from the inner window `vals[i..i + WINDOW]`: its spread, widened to cover every
/// later clean value (a false plateau at a turning point is then exposed by what follows) and,
/// while the changes still shrink at the end of the prefix, the geometric `tail` beyond its last
/// value (the limit the sequence is still approaching).
fn estimate_inner(vals: &[(usize, f64)], i: usize, scale: f64, tail: Option<f64>) -> Estimate {
    let win = &vals[i..i + WINDOW];
    let last = win[WINDOW - 1].1;
    let later = vals[i + WINDOW..]
        .iter()
        .map(|x| (x.1 - last).abs())
        .fold(0.0, f64::max);
    let end = vals.last().map_or(last, |x| x.1);
    let reach = tail.map_or(0.0, |t| (end - last).abs() + t);
    let width = spread(win.iter().map(|x| x.1));
    // a window that is itself still moving (its two changes of one sign) is no plateau: add
    // its own geometric tail, as for the end window (ratio capped at TAIL_RATIO_CAP)
    let (d0, d1) = (win[1].1 - win[0].1, win[2].1 - win[1].1);
    let own = if d0 * d1 > 0.0 {
        let r = (d1 / d0).min(TAIL_RATIO_CAP);
        d1.abs() * r / (1.0 - r)
    } else {
        0.0
    };
    let mut e = Estimate::new(
        last,
        (width + own).max(later).max(reach),
        scale,
        [win[0].0, win[WINDOW - 1].0],
        Model::InnerWindow,
    );
    e.last = vals.last().map_or(e.last, |x| x.0);
    e.tail = tail.filter(|_| reach > 0.0);
    e.plateau = later <= width;
    e
}

/// Remaining sum sum_(j > m) |d_j| of an algebraic tail |d_j| = |d_m| (m/j)^q (q > 1), by the
/// midpoint rule sum_(j > m) j^(-q) ~ (m + 1/2)^(1-q)/(q - 1) (relative error O(q^2/m^2)).
fn algebraic_tail(d: f64, m: f64, q: f64) -> f64 {
    d * m.powf(q) * (m + 0.5).powf(1.0 - q) / (q - 1.0)
}

/// The tail-model estimate at the end of a clean prefix (module docs, "Extrapolation"), or None
/// when the last [`TAIL_CHANGES`] changes are not monotone or neither model fits.
fn estimate_tail(vals: &[(usize, f64)], scale: f64) -> Option<Estimate> {
    let k = vals.len();
    if k < TAIL_CHANGES + 1 {
        return None;
    }
    let w = &vals[k - TAIL_CHANGES - 1..];
    let d: Vec<f64> = w.windows(2).map(|p| p[1].1 - p[0].1).collect();
    let sign = d[TAIL_CHANGES - 1].signum();
    let ad: Vec<f64> = d.iter().map(|x| x * sign).collect();
    if ad.iter().any(|&x| x <= 0.0 || !x.is_finite()) || ad.windows(2).any(|p| p[1] >= p[0]) {
        return None;
    }
    // ratios rho_j = |d_j/d_(j-1)| at the last TAIL_FIT basis sizes n_j
    let last = ad[TAIL_CHANGES - 1];
    let m = w[TAIL_CHANGES].0 as f64;
    let fits: Vec<(f64, f64, f64)> = (TAIL_CHANGES - TAIL_FIT..TAIL_CHANGES)
        .map(|j| {
            let rho = ad[j] / ad[j - 1];
            let n = w[j + 1].0 as f64;
            let q = rho.ln() / ((n - 1.0) / n).ln();
            let geo = last * rho / (1.0 - rho);
            let alg = if q > 1.0 {
                algebraic_tail(last, m, q)
            } else {
                f64::INFINITY
            };
            (rho, geo, alg)
        })
        .collect();
    if fits.iter().any(|f| f.0 > TAIL_RATIO_CAP) || fits[TAIL_FIT - 1].0 < TAIL_RATIO_MIN {
        return None;
    }
    let judge = |t: &dyn Fn(&(f64, f64, f64)) -> f64| {
        let latest = t(&fits[TAIL_FIT - 1]);
        let s = spread(fits.iter().map(t));
        (latest, s, s / latest)
    };
    let geo = judge(&|f| f.1);
    let alg = judge(&|f| f.2);
    let (model, (t, s, fit)) = if alg.2 < geo.2 {
        (Model::Algebraic, alg)
    } else {
        (Model::Geometric, geo)
    };
    // a NaN fit (0/0) is no fit either
    if fit.is_nan() || fit > TAIL_FIT_TOL {
        return None;
    }
    let x = w[TAIL_CHANGES].1;
    // the spread of the chosen model's predictions plus the disagreement of the two models
    let mut e = Estimate::new(
        x + sign * t,
        s + (geo.0 - alg.0).abs(),
        scale,
        [w[0].0, w[TAIL_CHANGES].0],
        model,
    );
    e.ratio = Some(fits[TAIL_FIT - 1].0);
    e.tail = Some(t);
    Some(e)
}

fn fmt_rel(x: f64) -> String {
    format!("{x:.1e}")
}

/// Why a relative error bar earns its label.
fn label_reason(rel: f64) -> String {
    match grade(rel) {
        Status::Converged => format!(" <= {} (converged)", fmt_rel(CONVERGED_TOL)),
        Status::Asymptotic => format!(
            " (asymptotic: above {} for converged, at most {})",
            fmt_rel(CONVERGED_TOL),
            fmt_rel(ASYMPTOTIC_TOL)
        ),
        _ => format!(
            ", above {}: the expansion does not settle",
            fmt_rel(ASYMPTOTIC_TOL)
        ),
    }
}

/// The verdict of a study: over every sequence (theta) and every window before the first
/// breakdown of its sequence, the estimate with the best label and, among equal labels, the
/// smallest relative error bar, labelled by [`grade`] of its relative error bar (module docs; an
/// inner window that later values leave competes as `asymptotic` at best).
pub fn judge<Q>(q: Q, seqs: &[Sequence]) -> Verdict<Q> {
    let mut best: Option<(usize, Estimate)> = None;
    for (k, s) in seqs.iter().enumerate() {
        for e in s.estimates() {
            if best.as_ref().is_none_or(|b| e.key() < b.1.key()) {
                best = Some((k, e));
            }
        }
    }
    let Some((k, e)) = best else {
        // no window anywhere: too few clean values
        let cut = seqs
            .iter()
            .find_map(|s| s.first_breakdown().map(|(i, b)| (s, s.points[i].n, b)));
        let one = (seqs.len() == 1).then(|| &seqs[0]);
        let index = seqs.first().map_or("N", |s| s.index);
        let mut v = match cut {
            Some((s, n, b)) => Verdict::none(
                q,
                Status::BrokenDown,
                format!(
                    "fewer than {WINDOW} basis sizes before the breakdown at {index} = {n} (theta = {}: {})",
                    s.theta,
                    b.describe()
                ),
            ),
            None => Verdict::none(
                q,
                Status::Unconverged,
                format!(
                    "{} basis size(s) {index} = {}: {WINDOW} are needed to estimate an error bar",
                    seqs.iter().map(|s| s.points.len()).max().unwrap_or(0),
                    one.and_then(|s| Some((s.points.first()?.n, s.points.last()?.n)))
                        .map(|(a, b)| format!("{a}..{b}"))
                        .unwrap_or_else(|| "-".into())
                ),
            ),
        };
        v.breakdown_at = cut.map(|c| c.1);
        v.theta = one.map(|s| s.theta);
        v.galerkin = one.and_then(Sequence::last_value);
        return v;
    };
    let s = &seqs[k];
    let bd = s.first_breakdown();
    let mut status = e.label();
    let mut why = if status == Status::Extrapolated {
        format!(
            " <= {} (extrapolated: the value is the tail model's limit, not a computed Galerkin value)",
            fmt_rel(ASYMPTOTIC_TOL)
        )
    } else {
        label_reason(e.rel)
    };
    if status == Status::BrokenDown {
        // too few basis sizes rather than a failure to settle
        if let Some(c) = seqs.iter().find(|s| s.still_converging()) {
            status = Status::Unconverged;
            why = format!(
                ", above {}, but the sequence at theta = {} is still converging at {} = {}: more basis sizes are needed",
                fmt_rel(ASYMPTOTIC_TOL),
                c.theta,
                c.index,
                c.points.last().map_or(0, |p| p.n)
            );
        }
    }
    let ok = status.has_value();
    Verdict {
        quantity: q,
        status,
        value: ok.then_some(e.value),
        error: ok.then_some(e.error),
        theta: Some(s.theta),
        window: Some(e.window),
        model: Some(e.model),
        breakdown_at: bd.map(|(i, _)| s.points[i].n),
        galerkin: s.last_value(),
        reason: format!(
            "{}{why}{}",
            e.describe(s.index, s.theta),
            bd.map(|(i, b)| format!(
                "; breakdown at {} = {} ({})",
                s.index,
                s.points[i].n,
                b.describe()
            ))
            .unwrap_or_default()
        ),
    }
}

/// The verdict at a fixed basis size N, the last point of `seq`: the [`judge`]ment of the one
/// sequence n <= N (the same rule as a study of it), except `no_plateau` (no value) when N itself
/// has no value. `galerkin` is the raw value at N.
pub fn fixed<Q>(q: Q, seq: &Sequence) -> Verdict<Q> {
    if seq.last_value().is_none() {
        let n = seq.points.last().map_or(0, |p| p.n);
        let mut v = Verdict::none(
            q,
            Status::NoPlateau,
            format!(
                "no value at {} = {n} (theta = {}): no hydrodynamic plateau",
                seq.index, seq.theta
            ),
        );
        v.theta = Some(seq.theta);
        v.breakdown_at = seq.breakdown_n();
        return v;
    }
    judge(q, std::slice::from_ref(seq))
}

/// The verdict on a quantity truncated in two independent directions (modes: the basis size N
/// and the angular cut-off L), from the verdicts of its two sequences, whose directions are named
/// `names`: the value, theta, window and model of `first`, the error bar the sum of both, the
/// label [`grade`]d on the combined relative error err/max(|value|, `scale`). Without a value
/// in either direction, the weaker verdict of the two (with its direction named in the reason).
pub fn combine<Q>(
    first: Verdict<Q>,
    second: &Verdict<Q>,
    scale: f64,
    names: [&str; 2],
) -> Verdict<Q> {
    let (Some((x, e1)), Some(e2)) = (first.value.zip(first.error), second.error) else {
        // no value in some direction: that failure (the weaker one if both failed)
        let take_first = first.value.is_none()
            && (second.value.is_some() || first.status.rank() >= second.status.rank());
        if take_first {
            return Verdict {
                reason: format!("{} sequence: {}", names[0], first.reason),
                ..first
            };
        }
        return Verdict {
            status: second.status,
            value: None,
            error: None,
            window: second.window,
            model: second.model,
            breakdown_at: second.breakdown_at,
            reason: format!("{} sequence: {}", names[1], second.reason),
            ..first
        };
    };
    let err = e1 + e2;
    let rel = err / x.abs().max(scale.abs()).max(SCALE_FLOOR);
    let status = grade(rel);
    let ok = status.has_value();
    let part = |name: &str, v: &Verdict<Q>| {
        format!(
            "{name} window {} ({}, error {:.1e})",
            v.window
                .map_or_else(|| "-".into(), |w| format!("{}..{}", w[0], w[1])),
            v.model.map_or("-", |m| m.describe()),
            v.error.unwrap_or(f64::NAN)
        )
    };
    let reason = format!(
        "{}, {}: combined relative error bar {}{}",
        part(names[0], &first),
        part(names[1], second),
        fmt_rel(rel),
        label_reason(rel)
    );
    Verdict {
        status,
        value: ok.then_some(x),
        error: ok.then_some(err),
        reason,
        ..first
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

    fn valid(vals: &[f64]) -> Vec<(usize, f64)> {
        vals.iter().enumerate().map(|(i, &v)| (i + 2, v)).collect()
    }

    /// A geometric sequence x_n = 1 + 0.5^n: the tail estimate of the end window is exact, so
    /// its error bar is the spread of the last four values plus exactly the remaining distance
    /// to the limit; the verdict (whichever window wins) contains the limit.
    #[test]
    fn geometric_tail_is_exact() {
        let vals: Vec<f64> = (2..=30).map(|n| 1.0 + 0.5f64.powi(n)).collect();
        let e = estimate_end(&valid(&vals), SCALE_FLOOR);
        let last = vals[vals.len() - 1];
        let spread = vals[vals.len() - END_WINDOW] - last;
        assert!((e.error - (spread + (last - 1.0))).abs() < 1e-15);
        assert_eq!(e.model, Model::EndTail);
        let v = fixed("x", &seq(&vals));
        assert_eq!(v.status, Status::Converged);
        assert!(v.contains(1.0), "{v:?}");
        assert_eq!(v.galerkin, Some(last));
    }

    /// The tail models: a geometric sequence x_n = 1 + 0.8^n is extrapolated geometrically to
    /// its limit (to rounding, far inside the bar); an algebraic one x_n = 2 - 1/n^2 is fitted
    /// algebraically and its bar contains 2 though the last value is 4e-4 short; an oscillating
    /// sequence is not extrapolated.
    #[test]
    fn tail_models_fit_their_sequences() {
        let geo: Vec<f64> = (2..=24).map(|n| 1.0 + 0.8f64.powi(n)).collect();
        let e = estimate_tail(&valid(&geo), SCALE_FLOOR).unwrap();
        assert_eq!(e.model, Model::Geometric);
        assert!((e.value - 1.0).abs() < 1e-12, "{e:?}");
        let v = judge("x", &[seq(&geo).with_tail_model()]);
        assert!(v.contains(1.0), "{v:?}");
        let alg: Vec<f64> = (2..=50).map(|n| 2.0 - 1.0 / (n * n) as f64).collect();
        let e = estimate_tail(&valid(&alg), SCALE_FLOOR).unwrap();
        assert_eq!(e.model, Model::Algebraic, "{e:?}");
        assert!((e.value - 2.0).abs() <= e.error, "{e:?}");
        assert!(
            (e.value - 2.0).abs() < 0.1 * (2.0 - alg[alg.len() - 1]),
            "{e:?}"
        );
        let osc: Vec<f64> = (2..=24).map(|n| 1.0 + (-0.8f64).powi(n)).collect();
        assert!(estimate_tail(&valid(&osc), SCALE_FLOOR).is_none());
        // without the opt-in a sequence is never extrapolated
        assert!(seq(&geo)
            .estimates()
            .iter()
            .all(|e| !e.model.extrapolates()));
    }

    /// A turning point just before N (the changes shrink, then flip sign): the error bar spans
    /// the values either side of the turn, not the last tiny change.
    #[test]
    fn turning_point_error_bar_spans_the_turn() {
        let v = fixed("x", &seq(&[1.0, 1.01, 1.0105, 1.0106, 1.01059]));
        assert!(v.error.unwrap() >= 1.0106 - 1.01, "{v:?}");
    }

    /// An inner window that later values leave is widened to cover them: the plateau
    /// 1.25, 1.25000001, 1.25000002 does not keep its spread of 2e-8.
    #[test]
    fn false_plateau_is_exposed_by_later_values() {
        let vals = [
            1.2, 1.25, 1.25000001, 1.25000002, 1.2501, 1.2502, 1.24, 1.235, 1.2345,
        ];
        let v = judge("x", &[seq(&vals)]);
        assert!(v.error.unwrap() >= 1.25000002 - 1.2345, "{v:?}");
        assert!(v.contains(1.2345), "{v:?}");
        assert_eq!(v.status, Status::Asymptotic, "{v:?}");
    }

    #[test]
    fn growing_oscillation_is_broken_down() {
        let v = fixed("x", &seq(&[1.6, 1.5, 1.7, 1.4, 2.0, 0.8]));
        assert_eq!(v.status, Status::BrokenDown);
        assert!(v.value.is_none() && v.error.is_none());
        assert_eq!(v.galerkin, Some(0.8));
    }

    /// A breakdown at n <= N: the estimate uses only the clean prefix (as a study does), and
    /// names the breakdown; with fewer than three clean values there is no value.
    #[test]
    fn breakdown_below_n_limits_the_estimate() {
        let mut s = seq(&[1.0, 1.1, 1.11, 1.111, 1.1111, 1.11111]);
        s.points[4].margin = Some(0.01);
        let s = Sequence::new(1.0, s.points);
        assert_eq!(s.breaks[4], Some(Breakdown::Margin));
        let v = fixed("x", &s);
        assert_eq!(v.breakdown_at, Some(6));
        assert!(v.window.unwrap()[1] < 6, "{v:?}");
        let mut s = seq(&[1.0, 1.1, 1.11, 1.111, 1.1111]);
        s.points[2].margin = Some(0.01);
        let v = fixed("x", &Sequence::new(1.0, s.points));
        assert_eq!((v.status, v.breakdown_at), (Status::BrokenDown, Some(4)));
        assert!(v.value.is_none());
    }

    #[test]
    fn jump_of_settled_sequence() {
        let s = seq(&[1.0, 1.01, 1.011, 1.0111, 1.5]);
        assert_eq!(s.breaks[4], Some(Breakdown::Jump));
        assert!(s.breaks[..4].iter().all(Option::is_none));
    }

    /// One or two basis sizes without a breakdown: too few for an error bar.
    #[test]
    fn short_sequences_are_unconverged() {
        for vals in [&[1.0][..], &[1.0, 1.1]] {
            let v = fixed("x", &seq(vals));
            assert_eq!(v.status, Status::Unconverged, "{v:?}");
            assert!(v.value.is_none() && v.galerkin.is_some());
        }
    }

    /// The label depends on the relative error bar alone, and is monotone in it.
    #[test]
    fn label_is_monotone_in_the_relative_error() {
        let mut last = 0;
        for k in 0..200 {
            let rel = 1e-12 * 10f64.powf(k as f64 * 0.06);
            let r = grade(rel).rank();
            assert!(r >= last, "rel {rel:e}");
            last = r;
        }
        assert_eq!(grade(CONVERGED_TOL), Status::Converged);
        assert_eq!(grade(2.0 * CONVERGED_TOL), Status::Asymptotic);
        assert_eq!(grade(2.0 * ASYMPTOTIC_TOL), Status::BrokenDown);
        assert_eq!(grade(f64::NAN), Status::BrokenDown);
    }

    #[test]
    fn statuses_serialise_as_before() {
        let s = serde_json::to_string(&[Status::Converged, Status::BrokenDown, Status::NoPlateau]);
        assert_eq!(s.unwrap(), r#"["converged","broken_down","no_plateau"]"#);
        assert_eq!(
            Status::weakest([Status::Converged, Status::Unconverged, Status::Asymptotic]),
            Some(Status::Unconverged)
        );
    }
}
