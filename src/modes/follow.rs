//! Continuation of the hydrodynamic branches of H(k) from k = 0 (docs/modes.md, "Following a
//! branch").
//!
//! All branches of one pencil are stepped together on an adaptive grid that stops at every
//! requested k. At a new k the matrix is fully decomposed and each branch is matched to the
//! eigenpair whose unit right eigenvector x_j makes the smallest angle theta_j = acos|x_j^H v|
//! with the branch's previous vector v. The match is accepted when it is clear: theta_1 <=
//! [`MAX_ANGLE`], theta_2 >= [`ANGLE_RATIO`] theta_1 for the runner-up, no other branch claims the
//! same eigenpair, and either the matched eigenvalue is also the one nearest the extrapolated
//! value or theta_2 >= [`CLEAR_RATIO`] theta_1. Otherwise the step is halved; a branch that is
//! still ambiguous at the smallest step [`FollowOptions::h_min`] is reported as lost at the last
//! k where it was identified (the point is reported, the branch is not guessed beyond it).
//!
//! Two branches lost together with (nearly) equal eigenvalues have met at an exceptional point.
//! If just beyond it the two eigenvalues nearest the meeting point form a complex-conjugate pair
//! (H(k) is similar to its complex conjugate: S H(k) S = conj H(k) with S = (-1)^l), they are
//! continued as sound+ (Im > 0) and sound- (Im < 0), each restricted to its half plane.
//!
//! A zero of Re lambda between two accepted points is refined by the Illinois variant of regula
//! falsi on the followed branch (each evaluation matched from the left end of the bracket), to
//! [`ROOT_TOL`] in k.

use super::eigen::{column, eigen_complex, ComplexEigen};
use super::perturbation::{BranchName, Expansion, Pencil};
use crate::error::{Result, SonineError};
use faer::c64;

/// Largest angle (radians) between successive eigenvectors of an accepted match.
pub const MAX_ANGLE: f64 = 0.35;
/// The runner-up eigenvector must be at least this many times farther (in angle).
pub const ANGLE_RATIO: f64 = 3.0;
/// With this angle ratio the match is accepted even if another eigenvalue is nearer the
/// extrapolated value.
pub const CLEAR_RATIO: f64 = 10.0;
/// Bracket width at which a zero of Re lambda is accepted.
pub const ROOT_TOL: f64 = 1e-13;

/// Step control.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FollowOptions {
    /// Largest step in k (units of 1/l).
    pub h_max: f64,
    /// Smallest step: a branch still ambiguous at this step is lost.
    pub h_min: f64,
}

impl Default for FollowOptions {
    fn default() -> Self {
        Self {
            h_max: 0.02,
            h_min: 1e-7,
        }
    }
}

/// A zero of Re lambda on a branch.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Crossing {
    /// Wavenumber of the zero (units 1/l), refined to [`ROOT_TOL`].
    pub k: f64,
    /// True when Re lambda goes from negative to positive with growing k.
    pub rising: bool,
}

/// One followed branch.
#[derive(Clone, Debug, PartialEq)]
pub struct Branch {
    /// Name.
    pub name: BranchName,
    /// k where the branch starts (0, or the exceptional point for sound modes born there).
    pub born_at: f64,
    /// Eigenvalue at each requested k (None before birth or after loss).
    pub values: Vec<Option<c64>>,
    /// Last k where the branch was identified, if it was lost before the last requested k.
    pub lost_at: Option<f64>,
    /// Why it was lost.
    pub lost_reason: Option<String>,
    /// Zeros of Re lambda met while following (k = 0 excluded).
    pub crossings: Vec<Crossing>,
}

/// Result of following all branches of one pencil.
#[derive(Clone, Debug, PartialEq)]
pub struct Followed {
    /// Requested wavenumbers, sorted and without repeats.
    pub ks: Vec<f64>,
    /// Branches, starting ones first, then those born on the way.
    pub branches: Vec<Branch>,
    /// Number of eigen-decompositions done.
    pub evaluations: usize,
}

#[derive(Clone, Debug)]
struct State {
    out: usize,
    k: f64,
    value: c64,
    prev: Option<(f64, c64)>,
    series: Option<(c64, c64, c64)>,
    vec: Vec<c64>,
    half: Option<f64>,
}

impl State {
    fn predict(&self, k: f64) -> c64 {
        match (self.prev, self.series) {
            (Some((kp, vp)), _) if self.k > kp => {
                self.value + (self.value - vp) * ((k - self.k) / (self.k - kp))
            }
            (_, Some((a, b, c))) => a + b * k + c * k * k,
            _ => self.value,
        }
    }
}

fn allowed(st: &State, v: c64) -> bool {
    match st.half {
        Some(s) => v.im * s > 1e-12 * (1.0 + v.norm()),
        None => true,
    }
}

/// The index of the clear match of `st` in `e`, or None.
fn match_one(e: &ComplexEigen, st: &State, k: f64) -> Option<usize> {
    let n = e.values.len();
    let mut best: [(f64, usize); 2] = [(f64::INFINITY, usize::MAX); 2];
    for j in 0..n {
        if !allowed(st, e.values[j]) {
            continue;
        }
        let s: c64 = (0..n).map(|r| e.right[(r, j)].conj() * st.vec[r]).sum();
        let th = s.norm().min(1.0).acos();
        if th < best[0].0 {
            best[1] = best[0];
            best[0] = (th, j);
        } else if th < best[1].0 {
            best[1] = (th, j);
        }
    }
    let (t1, j1) = best[0];
    let (t2, _) = best[1];
    if j1 == usize::MAX || t1 > MAX_ANGLE || t2 < ANGLE_RATIO * t1 {
        return None;
    }
    if t2 >= CLEAR_RATIO * t1 {
        return Some(j1);
    }
    let p = st.predict(k);
    let nearest = (0..n)
        .filter(|&j| allowed(st, e.values[j]))
        .min_by(|&a, &b| {
            (e.values[a] - p)
                .norm()
                .partial_cmp(&(e.values[b] - p).norm())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
    (nearest == Some(j1)).then_some(j1)
}

/// Matches for all states; a shared eigenpair counts as ambiguous for everyone claiming it.
fn match_all(e: &ComplexEigen, states: &[State], k: f64) -> Vec<Option<usize>> {
    let mut m: Vec<Option<usize>> = states.iter().map(|s| match_one(e, s, k)).collect();
    for a in 0..m.len() {
        for b in a + 1..m.len() {
            if m[a].is_some() && m[a] == m[b] {
                m[a] = None;
                m[b] = None;
            }
        }
    }
    m
}

fn decompose(p: &Pencil, k: f64, count: &mut usize) -> Result<ComplexEigen> {
    *count += 1;
    eigen_complex(&p.at(k))
}

/// Zero of Re lambda of branch `st` in (st.k, k1], Re changing sign; Illinois regula falsi.
fn refine(p: &Pencil, st: &State, k1: f64, v1: f64, count: &mut usize) -> Result<f64> {
    let (mut a, mut fa) = (st.k, st.value.re);
    let (mut b, mut fb) = (k1, v1);
    let mut side = 0i32;
    for _ in 0..200 {
        if (b - a).abs() <= ROOT_TOL {
            break;
        }
        let mut c = b - fb * (b - a) / (fb - fa);
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let e = decompose(p, c, count)?;
        let fc = match match_one(&e, st, c) {
            Some(j) => e.values[j].re,
            None => {
                return Err(SonineError::NoConvergence(format!(
                    "branch lost while refining a zero of Re lambda near k = {c}"
                )))
            }
        };
        if fc == 0.0 {
            return Ok(c);
        }
        if (fc > 0.0) == (fb > 0.0) {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
        // keep the bracket ordered by the branch's start so that matches stay one step
        if (b - a).abs() <= ROOT_TOL {
            break;
        }
    }
    Ok(0.5 * (a + b))
}

/// Follow the branches started by `exps` through the sorted, non-negative wavenumbers `ks`.
/// `stop_after_crossing`: stop as soon as that branch has a zero of Re lambda (used to locate a
/// critical wavenumber without following further).
pub fn follow(
    p: &Pencil,
    exps: &[Expansion],
    ks: &[f64],
    opts: &FollowOptions,
    stop_after_crossing: Option<BranchName>,
) -> Result<Followed> {
    if !(opts.h_min > 0.0 && opts.h_max >= opts.h_min && opts.h_max.is_finite()) {
        return Err(SonineError::InvalidParameter(format!(
            "follow steps must satisfy 0 < h_min <= h_max < inf, got {} and {}",
            opts.h_min, opts.h_max
        )));
    }
    let mut ks_sorted: Vec<f64> = Vec::with_capacity(ks.len());
    for &k in ks {
        if !(k.is_finite() && k >= 0.0) {
            return Err(SonineError::InvalidParameter(format!(
                "wavenumber k must be finite and >= 0, got {k}"
            )));
        }
        ks_sorted.push(k);
    }
    ks_sorted.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    ks_sorted.dedup();
    let nk = ks_sorted.len();
    let mut branches: Vec<Branch> = Vec::new();
    let mut states: Vec<State> = Vec::new();
    for e in exps {
        branches.push(Branch {
            name: e.name,
            born_at: 0.0,
            values: vec![None; nk],
            lost_at: None,
            lost_reason: None,
            crossings: Vec::new(),
        });
        let half = match e.name {
            BranchName::SoundPlus => Some(1.0),
            BranchName::SoundMinus => Some(-1.0),
            _ => None,
        };
        states.push(State {
            out: branches.len() - 1,
            k: 0.0,
            value: e.lambda0,
            prev: None,
            series: Some((e.lambda0, e.lambda1, e.lambda2)),
            vec: e.right.clone(),
            half,
        });
    }
    let mut count = 0usize;
    let mut k = 0.0f64;
    let mut h = opts.h_max;
    let mut spawn: Option<(f64, c64)> = None;
    let record = |branches: &mut Vec<Branch>, states: &[State], i: usize| {
        for s in states {
            branches[s.out].values[i] = Some(s.value);
        }
    };
    let mut done = false;
    for (ti, &t) in ks_sorted.iter().enumerate() {
        while k < t && !done && !states.is_empty() {
            let stop = spawn.map_or(t, |(ks, _)| ks.min(t));
            let kn = (k + h).min(stop);
            let e = decompose(p, kn, &mut count)?;
            let m = match_all(&e, &states, kn);
            let step = kn - k;
            if m.iter().any(Option::is_none) && step > opts.h_min {
                h = 0.5 * step;
                continue;
            }
            // accept the step; ambiguous branches are lost at k
            let mut lost: Vec<(usize, c64)> = Vec::new();
            let mut keep: Vec<State> = Vec::new();
            for (st, mj) in states.drain(..).zip(&m) {
                match mj {
                    None => {
                        let b = &mut branches[st.out];
                        b.lost_at = Some(st.k);
                        b.lost_reason = Some(format!(
                            "no unambiguous continuation beyond k = {:.9} (eigenvector overlaps do not single out one eigenpair at step {step:.1e})",
                            st.k
                        ));
                        lost.push((st.out, st.value));
                    }
                    Some(j) => {
                        let j = *j;
                        let v = e.values[j];
                        let mut st = st;
                        if st.value.re.abs() > 1e-12
                            && v.re != 0.0
                            && (st.value.re > 0.0) != (v.re > 0.0)
                        {
                            let root = refine(p, &st, kn, v.re, &mut count)?;
                            branches[st.out].crossings.push(Crossing {
                                k: root,
                                rising: v.re > 0.0,
                            });
                            if stop_after_crossing == Some(branches[st.out].name) {
                                done = true;
                            }
                        }
                        st.prev = Some((st.k, st.value));
                        st.k = kn;
                        st.value = v;
                        st.vec = column(&e.right, j);
                        keep.push(st);
                    }
                }
            }
            states = keep;
            k = kn;
            if let Some((ksp, vcoll)) = spawn {
                if ksp == kn {
                    spawn = None;
                    spawn_pair(&e, vcoll, kn, nk, &mut branches, &mut states);
                }
            }
            if lost.len() == 2 {
                let (va, vb) = (lost[0].1, lost[1].1);
                if (va - vb).norm() <= 1e-2 * (1.0 + va.norm()) {
                    spawn = Some((k + 10.0 * opts.h_min, 0.5 * (va + vb)));
                }
            }
            h = (2.0 * step).min(opts.h_max).max(opts.h_min);
        }
        if k == t {
            record(&mut branches, &states, ti);
        }
        if done {
            break;
        }
    }
    Ok(Followed {
        ks: ks_sorted,
        branches,
        evaluations: count,
    })
}

/// Start sound+ / sound- just beyond an exceptional point if the two eigenvalues nearest the
/// meeting value form a complex-conjugate pair.
fn spawn_pair(
    e: &ComplexEigen,
    vcoll: c64,
    k: f64,
    nk: usize,
    branches: &mut Vec<Branch>,
    states: &mut Vec<State>,
) {
    let n = e.values.len();
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| {
        (e.values[a] - vcoll)
            .norm()
            .partial_cmp(&(e.values[b] - vcoll).norm())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    if n < 2 {
        return;
    }
    let (a, b) = (idx[0], idx[1]);
    let (va, vb) = (e.values[a], e.values[b]);
    let scale = 1.0 + vcoll.norm();
    let conjugate = (va - vb.conj()).norm() <= 1e-6 * scale && va.im.abs() > 1e-9 * scale;
    let close = (va - vcoll).norm() <= 1e-2 * scale && (vb - vcoll).norm() <= 1e-2 * scale;
    if !(conjugate && close) {
        return;
    }
    let (jp, jm) = if va.im > 0.0 { (a, b) } else { (b, a) };
    for (j, name, half) in [
        (jp, BranchName::SoundPlus, 1.0),
        (jm, BranchName::SoundMinus, -1.0),
    ] {
        branches.push(Branch {
            name,
            born_at: k,
            values: vec![None; nk],
            lost_at: None,
            lost_reason: None,
            crossings: Vec::new(),
        });
        states.push(State {
            out: branches.len() - 1,
            k,
            value: e.values[j],
            prev: None,
            series: None,
            vec: column(&e.right, j),
            half: Some(half),
        });
    }
}
