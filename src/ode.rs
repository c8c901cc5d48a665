//! Adaptive explicit Runge-Kutta integration of y' = f(t, y), y in R^N (Dormand-Prince 5(4)).
//!
//! One step of size h from (t, y) with stages k_i = f(t + c_i h, y + h sum_j a_ij k_j) gives the
//! fifth-order solution y1 = y + h sum_i b_i k_i and the error estimate
//! e = h sum_i (b_i - bhat_i) k_i against the embedded fourth-order solution. A step is accepted
//! when the scaled norm sqrt(mean_i (e_i / (atol + rtol max(|y_i|, |y1_i|)))^2) is at most 1; the
//! next step is h * clamp(0.9 err^(-1/5), 0.2, 5) (no growth right after a rejection). The last
//! stage is evaluated at (t + h, y1), so it is the first stage of the next step (FSAL).
//!
//! Values between the accepted steps ("dense output") are computed by a fresh partial step of
//! size theta h (0 < theta <= 1) from the start of the accepted step that contains the point.
//! Its local error is at most that of the accepted step (the leading term scales as
//! (theta h)^6), so interpolated values are as accurate as the step points themselves, unlike a
//! low-order continuous extension. Crossings of a scalar function g(t, y) = 0 are located with
//! such partial steps (Illinois regula falsi in theta, to rounding).
//!
//! The coefficient table's order conditions (all 17 rooted trees up to order 5 for b, the 8 up to
//! order 4 for bhat) are checked in the tests, as is the accuracy on problems with known solutions.

/// Nodes c_i of the Dormand-Prince 5(4) tableau.
pub const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];

/// Coupling coefficients a_ij (row i, columns j < i) of the Dormand-Prince 5(4) tableau.
pub const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];

/// Fifth-order weights b_i (equal to the last row of [`A`]; b_7 = 0).
pub const B: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];

/// Embedded fourth-order weights bhat_i.
pub const BHAT: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// Step-size control and limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Relative tolerance of the local error.
    pub rtol: f64,
    /// Absolute tolerance of the local error.
    pub atol: f64,
    /// First step size (magnitude); `None` chooses it from the derivatives at the start.
    pub initial_step: Option<f64>,
    /// Largest number of attempted steps.
    pub max_steps: usize,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            rtol: 1e-12,
            atol: 1e-14,
            initial_step: None,
            max_steps: 200_000,
        }
    }
}

/// Why an integration stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// The requested end point was reached.
    Reached,
    /// The user's stop condition became true at the last accepted point.
    Stopped,
    /// The step size fell below the resolution of t (a singularity ahead). The final step,
    /// clipped to end exactly at t1, never counts as an underflow however short it is.
    StepUnderflow,
    /// The right-hand side or the solution became infinite or NaN.
    NonFinite,
    /// [`Options::max_steps`] attempts were used up.
    MaxSteps,
}

/// Accepted steps of one integration: t_i, y_i and f(t_i, y_i), in the order integrated.
#[derive(Clone, Debug)]
pub struct Trajectory<const N: usize> {
    /// Accepted points t_0 (start), t_1, ..., monotone in the direction of integration.
    pub t: Vec<f64>,
    /// Solution at the accepted points.
    pub y: Vec<[f64; N]>,
    /// Right-hand side at the accepted points.
    pub f: Vec<[f64; N]>,
    /// Why the integration stopped.
    pub termination: Termination,
    /// Number of rejected steps.
    pub rejected: usize,
    /// Number of right-hand-side evaluations.
    pub evaluations: usize,
}

/// One Dormand-Prince step from (t, y) with f(t, y) = k1 and signed size h: (y1, error estimate,
/// f(t + h, y1)).
pub fn step<const N: usize, F>(
    rhs: &F,
    t: f64,
    y: &[f64; N],
    k1: &[f64; N],
    h: f64,
) -> ([f64; N], [f64; N], [f64; N])
where
    F: Fn(f64, &[f64; N]) -> [f64; N],
{
    let mut k = [[0.0; N]; 7];
    k[0] = *k1;
    for i in 1..7 {
        let mut yi = *y;
        for (j, kj) in k.iter().enumerate().take(i) {
            let a = A[i][j];
            if a != 0.0 {
                for n in 0..N {
                    yi[n] += h * a * kj[n];
                }
            }
        }
        k[i] = rhs(t + C[i] * h, &yi);
    }
    let mut y1 = *y;
    let mut err = [0.0; N];
    for i in 0..7 {
        let (b, e) = (B[i], B[i] - BHAT[i]);
        for n in 0..N {
            y1[n] += h * b * k[i][n];
            err[n] += h * e * k[i][n];
        }
    }
    // k7 was evaluated at y + h sum a_7j k_j = y1 (the last row of A equals b)
    (y1, err, k[6])
}

fn finite<const N: usize>(v: &[f64; N]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn scaled_norm<const N: usize>(e: &[f64; N], y0: &[f64; N], y1: &[f64; N], o: &Options) -> f64 {
    let s: f64 = (0..N)
        .map(|n| {
            let sc = o.atol + o.rtol * y0[n].abs().max(y1[n].abs());
            (e[n] / sc).powi(2)
        })
        .sum();
    (s / N as f64).sqrt()
}

/// Integrate y' = rhs(t, y) from (t0, y0) to t1 (t1 < t0 integrates backward). The integration
/// ends early when `stop(t, y)` is true at an accepted point, or on a singularity
/// ([`Termination`]); the accepted steps up to there are returned either way.
pub fn integrate<const N: usize, F, S>(
    rhs: &F,
    t0: f64,
    y0: [f64; N],
    t1: f64,
    opts: &Options,
    stop: &S,
) -> Trajectory<N>
where
    F: Fn(f64, &[f64; N]) -> [f64; N],
    S: Fn(f64, &[f64; N]) -> bool,
{
    let dir = if t1 >= t0 { 1.0 } else { -1.0 };
    let f0 = rhs(t0, &y0);
    let mut tr = Trajectory {
        t: vec![t0],
        y: vec![y0],
        f: vec![f0],
        termination: Termination::Reached,
        rejected: 0,
        evaluations: 1,
    };
    if !finite(&y0) || !finite(&f0) {
        tr.termination = Termination::NonFinite;
        return tr;
    }
    let span = (t1 - t0).abs();
    if span == 0.0 {
        return tr;
    }
    let mut h = match opts.initial_step {
        Some(h) => h.abs().min(span),
        None => {
            let (h, ev) = initial_step(rhs, t0, &y0, &f0, dir, opts);
            tr.evaluations += ev;
            h.min(span)
        }
    };
    let (mut t, mut y, mut f) = (t0, y0, f0);
    let mut just_rejected = false;
    for _ in 0..opts.max_steps {
        let remaining = (t1 - t).abs();
        let last = h >= remaining;
        if last {
            h = remaining;
        }
        // a step below the resolution of t is a singularity ahead, unless it is the final step
        // clipped to what remains of [t0, t1] (which may be that small by chance)
        if !last && h <= 4.0 * f64::EPSILON * t.abs().max(span) {
            tr.termination = Termination::StepUnderflow;
            return tr;
        }
        let (y1, e, f1) = step(rhs, t, &y, &f, dir * h);
        tr.evaluations += 6;
        let err = if finite(&y1) && finite(&f1) {
            scaled_norm(&e, &y, &y1, opts)
        } else {
            f64::INFINITY
        };
        if err <= 1.0 {
            t = if last { t1 } else { t + dir * h };
            y = y1;
            f = f1;
            tr.t.push(t);
            tr.y.push(y);
            tr.f.push(f);
            if stop(t, &y) {
                tr.termination = Termination::Stopped;
                return tr;
            }
            if last {
                tr.termination = Termination::Reached;
                return tr;
            }
            let fac = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            h *= if just_rejected { fac.min(1.0) } else { fac };
            just_rejected = false;
        } else {
            tr.rejected += 1;
            just_rejected = true;
            h *= if err.is_finite() {
                (0.9 * err.powf(-0.2)).clamp(0.2, 1.0)
            } else {
                0.2
            };
        }
    }
    tr.termination = Termination::MaxSteps;
    tr
}

/// Starting step size from the scaled size of y0, f0 and of the second derivative (Hairer,
/// Norsett, Wanner, Solving ODE I, II.4); returns (h, evaluations used).
fn initial_step<const N: usize, F>(
    rhs: &F,
    t0: f64,
    y0: &[f64; N],
    f0: &[f64; N],
    dir: f64,
    o: &Options,
) -> (f64, usize)
where
    F: Fn(f64, &[f64; N]) -> [f64; N],
{
    let zero = [0.0; N];
    let d0 = scaled_norm(y0, y0, &zero, o);
    let d1 = scaled_norm(f0, y0, &zero, o);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let mut y1 = *y0;
    for n in 0..N {
        y1[n] += dir * h0 * f0[n];
    }
    let f1 = rhs(t0 + dir * h0, &y1);
    let mut df = [0.0; N];
    for n in 0..N {
        df[n] = f1[n] - f0[n];
    }
    let d2 = scaled_norm(&df, y0, &zero, o) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    let h = (100.0 * h0).min(h1);
    (if h.is_finite() && h > 0.0 { h } else { 1e-6 }, 1)
}

impl<const N: usize> Trajectory<N> {
    /// First point reached.
    pub fn start(&self) -> f64 {
        self.t[0]
    }

    /// Last accepted point.
    pub fn end(&self) -> f64 {
        *self.t.last().expect("a trajectory has its start point")
    }

    /// Solution at the last accepted point.
    pub fn last(&self) -> &[f64; N] {
        self.y.last().expect("a trajectory has its start point")
    }

    /// Whether t lies between the start and the last accepted point.
    pub fn covers(&self, t: f64) -> bool {
        let (a, b) = (self.start(), self.end());
        t >= a.min(b) && t <= a.max(b)
    }

    /// Index i of the accepted step [t_i, t_(i+1)] containing t (None outside the trajectory).
    pub fn segment(&self, t: f64) -> Option<usize> {
        if !self.covers(t) || self.t.len() < 2 {
            return None;
        }
        let forward = self.end() >= self.start();
        // number of knots strictly before t in the direction of integration
        let k = self
            .t
            .partition_point(|&ti| if forward { ti < t } else { ti > t });
        Some(k.saturating_sub(1).min(self.t.len() - 2))
    }

    /// Solution at t from a partial step inside the accepted step containing t (None outside the
    /// trajectory). Same right-hand side as the integration.
    pub fn eval<F>(&self, rhs: &F, t: f64) -> Option<[f64; N]>
    where
        F: Fn(f64, &[f64; N]) -> [f64; N],
    {
        let i = self.segment(t)?;
        Some(self.eval_in(rhs, i, t))
    }

    fn eval_in<F>(&self, rhs: &F, i: usize, t: f64) -> [f64; N]
    where
        F: Fn(f64, &[f64; N]) -> [f64; N],
    {
        let h = t - self.t[i];
        if h == 0.0 {
            return self.y[i];
        }
        if t == self.t[i + 1] {
            return self.y[i + 1];
        }
        step(rhs, self.t[i], &self.y[i], &self.f[i], h).0
    }

    /// First crossing of g(t, y(t)) = 0 along the trajectory (a sign change between accepted
    /// points, or an accepted point where g vanishes), located to rounding by regula falsi
    /// (Illinois) on partial steps. Returns (t, y(t)), or None if g keeps its sign.
    pub fn crossing<F, G>(&self, rhs: &F, g: &G) -> Option<(f64, [f64; N])>
    where
        F: Fn(f64, &[f64; N]) -> [f64; N],
        G: Fn(f64, &[f64; N]) -> f64,
    {
        let mut ga = g(self.t[0], &self.y[0]);
        if ga == 0.0 {
            return Some((self.t[0], self.y[0]));
        }
        for i in 0..self.t.len() - 1 {
            let gb = g(self.t[i + 1], &self.y[i + 1]);
            if gb == 0.0 {
                return Some((self.t[i + 1], self.y[i + 1]));
            }
            if ga.signum() != gb.signum() && ga.is_finite() && gb.is_finite() {
                let t = self.refine(rhs, g, i, ga, gb);
                return Some((t, self.eval_in(rhs, i, t)));
            }
            ga = gb;
        }
        None
    }

    /// Root of g inside accepted step i, where g changes sign from ga (at t_i) to gb (at t_(i+1)).
    fn refine<F, G>(&self, rhs: &F, g: &G, i: usize, ga: f64, gb: f64) -> f64
    where
        F: Fn(f64, &[f64; N]) -> [f64; N],
        G: Fn(f64, &[f64; N]) -> f64,
    {
        let (mut a, mut b) = (self.t[i], self.t[i + 1]);
        let (mut fa, mut fb) = (ga, gb);
        let mut side = 0i32;
        for _ in 0..200 {
            let (lo, hi) = (a.min(b), a.max(b));
            let t = (a * fb - b * fa) / (fb - fa);
            let t = if t > lo && t < hi { t } else { 0.5 * (a + b) };
            if t == a || t == b {
                break;
            }
            let ft = g(t, &self.eval_in(rhs, i, t));
            if ft == 0.0 {
                return t;
            }
            if ft.signum() == fb.signum() {
                b = t;
                fb = ft;
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            } else {
                a = t;
                fa = ft;
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            }
            if (b - a).abs() <= 2.0 * f64::EPSILON * a.abs().max(b.abs()) {
                break;
            }
        }
        if fa.abs() <= fb.abs() {
            a
        } else {
            b
        }
    }
}
