//! Exact Gauss assembly of the collision matrices (docs/theory.md section 5).
//!
//! Every integrand is a polynomial times a Gaussian, so Gauss rules of sufficient order are exact.
//! Both orderings of J are integrated over the pair Gaussian e^(-a c1^2 - b c2^2) with chi at c1
//! (a = 1/theta_chi) and the trial function at c2 (b = 1/theta): <phi, J[chi, psi]> with the test
//! function at c1' = c1 - beta (s.g) s, and <phi, J[psi, chi]>, after the exchange c1 <-> c2,
//! s -> -s, with the test function at c2' = c2 + beta (s.g) s. We use
//! c1 = G' + (1/2 - gamma) g, c2 = G' - (1/2 + gamma) g, gamma = (a-b)/(2(a+b)), weight
//! e^(-(a+b) G'^2) e^(-kappa g^2), kappa = ab/(a+b). After the m-average the integrand is invariant
//! under joint rotations, so g is fixed along one axis and, for d = 3, the impact vector s in a
//! plane containing g. With D = 4(N-1) + 2l + 2K the total polynomial degree (K = highest Sonine
//! index of chi):
//!
//! - G' along g: Gauss-Hermite, `hermite` = floor(D/2)+1 nodes;
//! - G' perpendicular to g: chi and the trial function depend on it only through its square, the
//!   test function also through its direction. For d = 3, polar coordinates: Gauss-Laguerre in
//!   the squared radius (`hermite_half` = floor(D/4)+1 nodes) times a trapezoidal rule in the
//!   angle with ceil((N+l)/2) nodes on (0, pi) (the angle enters through the test function
//!   alone, a polynomial of degree N-1+l in its cosine); for d = 2, the Gauss-Hermite nodes +-x
//!   of the perpendicular component paired;
//! - |g|: generalized Gauss-Laguerre in y = kappa g^2 with exponent (d-1)/2, floor(D/4)+1 nodes;
//! - s: Gauss-Legendre in mu^2 on [0, 1] (d = 3) or the positive half of a Legendre rule in
//!   t = sin(angle) (d = 2), floor(D/4)+1 nodes.
//!
//! An outer node is (|g|, G'_par, |G'_perp|): its trial values V (N values) and chi weights W are
//! computed once, and its test vector Z (N values) sums the gain minus loss of every inner lane
//! (perpendicular direction x impact node x ordering) by the O(N) recurrence, four groups of
//! eight lanes at a time. The N x N matrix of a chunk of outer nodes is then one dense product
//! Z W V^T; the work is dominated by the recurrences (docs/performance.md).

use super::{
    check_chi, BlockSpec, CollisionEngine, ComponentMatrices, Interaction, QuadratureOrders,
};
use crate::error::Result;
use crate::model::basis::{RecurrenceTable, MAX_BASIS};
use crate::model::reference::sonine_values;
use crate::quadrature;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Exact Gauss-quadrature engine.
#[derive(Clone, Copy, Debug, Default)]
pub struct GaussEngine {
    /// Nodes added to every rule beyond the exact minimum (for exactness checks).
    pub extra_nodes: usize,
    /// The collision kernel (hard spheres by default; docs/theory.md section 13.8).
    pub interaction: Interaction,
}

impl GaussEngine {
    /// The exact engine for another kernel, with the minimal exact rules.
    pub fn with_interaction(interaction: Interaction) -> Self {
        Self {
            extra_nodes: 0,
            interaction,
        }
    }
}

/// Quadrature orders that make the block with N functions, angular momentum l and chi of
/// highest Sonine index `kmax` exact, plus `extra` nodes per rule.
pub fn exact_orders(l: usize, n: usize, kmax: usize, extra: usize) -> QuadratureOrders {
    let deg = 4 * (n.max(1) - 1) + 2 * l + 2 * kmax;
    QuadratureOrders {
        hermite: deg / 2 + 1 + extra,
        hermite_half: deg / 4 + 1 + extra,
        radial: deg / 4 + 1 + extra,
        angular: deg / 4 + 1 + extra,
    }
}

/// The nodes of one pass. The centre-of-mass rule is split into the component of G' along g
/// (`par`) and the components perpendicular to it: the trial values and chi weights depend on
/// those only through |G'_perp|^2, so they are computed once per outer node `perp`, and the test
/// vector is summed over that node's inner lanes (x, y^2, weight) before the dense product
/// (docs/theory.md section 5).
struct Nodes {
    /// G' component along g: (z, weight).
    par: Vec<(f64, f64)>,
    /// Outer nodes of G'_perp: (|G'_perp|^2, first inner lane, end of its inner lanes).
    perp: Vec<(f64, usize, usize)>,
    /// Inner lanes [x, y^2, weight]: x the in-plane component perpendicular to g, y the
    /// component normal to the collision plane (0 for d = 2).
    inner: Vec<[f64; 3]>,
    /// |g| values and weights.
    radial: Vec<(f64, f64)>,
    /// (s_perp, s_par, weight) of the impact direction; weights sum to b_d.
    angular: Vec<(f64, f64, f64)>,
}

/// The rules of one pass. The kernel's |g|^gamma joins the Jacobian g^(d-1) in the radial weight
/// (exponent (d - 2 + gamma)/2 in y = kappa g^2); its (s.g^)^omega is the weight of the impact
/// rule: omega = 1 (hard spheres) Gauss-Legendre in mu^2 (d = 3) or in t = sin(angle) (d = 2);
/// omega = 0 (uniform) the positive half of a Gauss-Legendre rule in mu (d = 3) or of a
/// Gauss-Chebyshev rule in t (d = 2, d(angle) = dt/sqrt(1 - t^2)). After the G' integral the
/// integrand is an even polynomial in mu (or t) of the same degree for both, so the node counts
/// of [`exact_orders`] are exact for both.
///
/// G'_perp: for d = 3 polar coordinates (rho, phi) in the plane perpendicular to g: Gauss-Laguerre
/// in u = (a + b) rho^2 (`hermite_half` nodes, exact to degree D/2 + 1 in rho^2) times the
/// trapezoidal rule of M = 2 `phi` equally spaced angles (2j + 1) pi/M, folded by the symmetry
/// y -> -y to the `phi` angles in (0, pi). chi and the trial function depend on rho and
/// G'_par only, so the angle enters through the test function alone: |e|^2 and e.c2 are linear
/// in cos(phi), p_n(|e|^2) has degree n <= N-1 in it and the zonal factor degree l, and the
/// trapezoidal rule, exact for trigonometric polynomials of degree < M, needs only
/// M >= N + l (not the D + 1 of a rule for the whole integrand). For d = 2 the Gauss-Hermite
/// rule of the perpendicular component, its nodes +-x paired into one outer node.
fn nodes(
    d: usize,
    a: f64,
    b: f64,
    ord: &QuadratureOrders,
    phi: usize,
    kernel: &Interaction,
) -> Result<Nodes> {
    let s = a + b;
    let kap = a * b / s;
    let sc = 1.0 / s.sqrt();
    let h = quadrature::gauss_hermite(ord.hermite)?;
    let par: Vec<(f64, f64)> = h
        .nodes
        .iter()
        .zip(&h.weights)
        .map(|(x, w)| (x * sc, w * sc))
        .collect();
    let (mut perp, mut inner) = (Vec::new(), Vec::new());
    if d == 3 {
        let lag = quadrature::gauss_laguerre(ord.hermite_half, 0.0)?;
        let m = phi.max(1);
        let angles: Vec<(f64, f64)> = (0..m)
            .map(|j| {
                let phi = (2 * j + 1) as f64 * PI / (2 * m) as f64;
                (phi.cos(), phi.sin())
            })
            .collect();
        for (u, wu) in lag.nodes.iter().zip(&lag.weights) {
            let r2 = u / s;
            let r = r2.sqrt();
            let w = PI * wu / (s * m as f64);
            let start = inner.len();
            for &(c, sn) in &angles {
                let y = r * sn;
                inner.push([r * c, y * y, w]);
            }
            perp.push((r2, start, inner.len()));
        }
    } else {
        // ascending and exactly symmetric: the upper half holds x >= 0 (x = 0 once if odd)
        let n = par.len();
        for &(x, w) in &par[n / 2..] {
            let start = inner.len();
            if x == 0.0 {
                inner.push([0.0, 0.0, w]);
            } else {
                inner.push([x, 0.0, w]);
                inner.push([-x, 0.0, w]);
            }
            perp.push((x * x, start, inner.len()));
        }
    }
    let gp = kernel.speed_power();
    let rl = quadrature::gauss_laguerre(ord.radial, (d as f64 - 2.0 + gp) / 2.0)?;
    let gfac = 0.5 * kap.powf(-(d as f64 + gp) / 2.0);
    let radial = rl
        .nodes
        .iter()
        .zip(&rl.weights)
        .map(|(y, w)| ((y / kap).sqrt(), w * gfac))
        .collect();
    let angular = if kernel.angular_power() == 0 {
        uniform_impact(d, ord.angular)?
    } else if d == 3 {
        let lg = quadrature::gauss_legendre(ord.angular)?;
        lg.nodes
            .iter()
            .zip(&lg.weights)
            .map(|(t, w)| {
                let x = 0.5 * (t + 1.0);
                ((1.0 - x).sqrt(), x.sqrt(), PI * 0.5 * w)
            })
            .collect()
    } else {
        let lg = quadrature::gauss_legendre(2 * ord.angular)?;
        lg.nodes
            .iter()
            .zip(&lg.weights)
            .filter(|(t, _)| **t > 0.0)
            .map(|(t, w)| (*t, (1.0 - t * t).sqrt(), 2.0 * w))
            .collect()
    };
    Ok(Nodes {
        par,
        perp,
        inner,
        radial,
        angular,
    })
}

/// Impact rule of a kernel uniform on the hemisphere: (s_perp, s_par, weight), weights summing to
/// |S|/2. d = 3: s = (sqrt(1 - mu^2), mu), 2 pi dmu on [0, 1], the positive half of a 2n-node
/// Gauss-Legendre rule (the integrand is even in mu); d = 2: s = (t, sqrt(1 - t^2)),
/// d(angle) = dt/sqrt(1 - t^2) on [-1, 1], the positive half of a 2n-node Gauss-Chebyshev rule
/// (nodes cos((2j - 1) pi/(4n)), weights pi/(2n), doubled).
fn uniform_impact(d: usize, n: usize) -> Result<Vec<(f64, f64, f64)>> {
    if d == 3 {
        let lg = quadrature::gauss_legendre(2 * n)?;
        Ok(lg
            .nodes
            .iter()
            .zip(&lg.weights)
            .filter(|(t, _)| **t > 0.0)
            .map(|(t, w)| ((1.0 - t * t).sqrt(), *t, 2.0 * PI * w))
            .collect())
    } else {
        let m = 2 * n;
        Ok((1..=n)
            .map(|j| {
                let t = ((2 * j - 1) as f64 * PI / (2 * m) as f64).cos();
                (t, (1.0 - t * t).sqrt(), 2.0 * PI / m as f64)
            })
            .collect())
    }
}

/// Outer nodes (|g|, G'_par, |G'_perp|) per dense product.
const CHUNK: usize = 64;
/// Number of task groups the chunks are split into (fixed, so that the order of the
/// floating-point sums is the same for any number of threads).
const GROUPS: usize = 64;
/// Lanes of the hot loop: four independent recurrences of eight lanes each.
const BLOCK: usize = 32;

/// Which of the two orderings of J a matrix belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Order {
    /// <phi, J[chi, psi]>: chi at c1, trial at c2, test at c1' = c1 - beta (s.g) s.
    First,
    /// <phi, J[psi, chi]>: by the exchange c1 <-> c2, s -> -s the same as chi at c1, trial at c2
    /// and the test function at c2' = c2 + beta (s.g) s (loss at c2), so both orderings share
    /// one pass, its trial values and its chi weights.
    Second,
}

/// One matrix accumulated by a pass: `target` += (gain - loss of `order`) weighted by
/// chi = sum_k coef[k] S_k.
struct Output {
    order: Order,
    coef: Vec<f64>,
    target: usize,
}

/// a * b + c with one rounding (IEEE fused multiply-add) in every variant: the instruction where
/// the CPU has it, the correctly rounded software fma of `f64::mul_add` elsewhere, so the
/// elements are the same bits on every CPU (the hot loop is compiled once per variant; only its
/// speed differs).
trait Arith {
    fn fma(a: f64, b: f64, c: f64) -> f64;
}
struct Plain;
impl Arith for Plain {
    #[inline(always)]
    fn fma(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}
#[cfg(target_arch = "x86_64")]
struct Fused;
#[cfg(target_arch = "x86_64")]
impl Arith for Fused {
    #[inline(always)]
    fn fma(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

/// Everything a pass needs that does not change from point to point.
struct Pass<'a> {
    d: usize,
    l: usize,
    n: usize,
    beta: f64,
    inv_th: f64,
    inv_thc: f64,
    gam: f64,
    kmax: usize,
    /// p_0 and the recurrence steps (shift, b_(k-1), 1/b_k), k = 1..N-1.
    p0: f64,
    steps: Vec<[f64; 3]>,
    /// The same polynomials monic: q_0 = 1, q_k = (x - shift) q_(k-1) - b_(k-1)^2 q_(k-2), with
    /// p_k = scale[k] q_k (three operations per step instead of four; the scale is applied once
    /// per outer node). No overflow: |q_k| stays below 1e150 and scale[k] above 1e-80 for
    /// N <= 48, l <= 12 at the arguments of the rules.
    monic: Vec<[f64; 2]>,
    scale: Vec<f64>,
    /// Zonal recurrence Q_(k+1) = za[k] s Q_k - zb[k] r Q_(k-1) (no division in the loop).
    za: Vec<f64>,
    zb: Vec<f64>,
    nodes: Nodes,
    /// Impact nodes followed by the loss node (no momentum transfer, weight -b_d), as
    /// concatenated arrays s_perp, s_par, weight.
    angular: Vec<f64>,
    /// The orderings of every slot: one test vector per slot, each summed over its orderings
    /// (one slot when every output has its mirror in the other ordering).
    slots: Vec<Vec<Order>>,
    /// Slot of every output; None for the second of a mirrored pair (its first carries the sum).
    slot_of: Vec<Option<usize>>,
    outputs: &'a [Output],
}

/// Per-worker buffers, allocated once per task group (nothing is allocated in the kernel).
struct Scratch {
    /// Lanes of one slot: test-function argument, weight, and the zonal work arrays.
    xe: Vec<f64>,
    wq: Vec<f64>,
    sd: Vec<f64>,
    rr: Vec<f64>,
    qm: Vec<f64>,
    q: Vec<f64>,
    /// Test vectors (slot, outer node, k), trial values, weighted trial values.
    z: Vec<f64>,
    v: Vec<f64>,
    vw: Vec<f64>,
    /// chi weight of every output and outer node.
    w: Vec<f64>,
    /// |c2|^2/theta of every outer node of the chunk.
    x2: Vec<f64>,
    sk: Vec<f64>,
    vsp: Vec<f64>,
    vpar: Vec<f64>,
    acc: Vec<[f64; 8]>,
}

impl Scratch {
    fn new(p: &Pass) -> Self {
        let n = p.n;
        let na = p.angular.len() / 3;
        let inner = p.nodes.perp.iter().map(|x| x.2 - x.1).max().unwrap_or(0);
        let per_slot = p.slots.iter().map(|s| s.len()).max().unwrap_or(1);
        let lanes = (per_slot * inner * na).div_ceil(BLOCK) * BLOCK;
        Scratch {
            xe: vec![0.0; lanes],
            wq: vec![0.0; lanes],
            sd: vec![0.0; lanes],
            rr: vec![0.0; lanes],
            qm: vec![0.0; lanes],
            q: vec![0.0; lanes],
            z: vec![0.0; p.slots.len() * n * CHUNK],
            v: vec![0.0; n * CHUNK],
            vw: vec![0.0; n * CHUNK],
            w: vec![0.0; p.outputs.len() * CHUNK],
            x2: vec![0.0; CHUNK],
            sk: vec![0.0; p.kmax + 1],
            vsp: vec![0.0; na],
            vpar: vec![0.0; na],
            acc: vec![[0.0; 8]; n],
        }
    }
}

/// p_k(x_j), k < N, for 8 points at once into out[k][j].
#[inline(always)]
fn laguerre_lanes<A: Arith>(p: &Pass, x: &[f64; 8], out: &mut [[f64; 8]]) {
    let mut pm = [0.0; 8];
    let mut pc = [p.p0; 8];
    out[0] = pc;
    for (k, st) in p.steps.iter().enumerate() {
        let mut pn = [0.0; 8];
        for j in 0..8 {
            pn[j] = A::fma(x[j] - st[0], pc[j], -(st[1] * pm[j])) * st[2];
        }
        pm = pc;
        pc = pn;
        out[k + 1] = pc;
    }
}

/// The lanes of one ordering at one outer node, from `pos` on: for every inner lane (x, y^2, w)
/// and impact node j (the last one the loss), the test-function argument |e|^2/theta and the
/// weight w w_j e.ct-part, e = c1 - v_j (FIRST) or c2 + v_j, with v_j = beta (s_j.g) s_j; the
/// zonal factor's arguments s = e.c2, r = |e|^2 |c2|^2 go to `sd`, `rr`. Returns the new end.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn lanes_of<A: Arith, const FIRST: bool>(
    p: &Pass,
    inner: &[[f64; 3]],
    cz: f64,
    c2z: f64,
    sc: &mut Scratch,
    mut pos: usize,
) -> usize {
    let na = sc.vsp.len();
    let ws = &p.angular[2 * na..3 * na];
    for &[x, y2, w] in inner {
        let c2sq = A::fma(x, x, A::fma(c2z, c2z, y2));
        let xe = &mut sc.xe[pos..pos + na];
        let wq = &mut sc.wq[pos..pos + na];
        let sd = &mut sc.sd[pos..pos + na];
        let rr = &mut sc.rr[pos..pos + na];
        for j in 0..na {
            let (e0, e1) = if FIRST {
                (x - sc.vsp[j], cz - sc.vpar[j])
            } else {
                (x + sc.vsp[j], cz + sc.vpar[j])
            };
            let e2 = A::fma(e0, e0, A::fma(e1, e1, y2));
            xe[j] = e2 * p.inv_th;
            wq[j] = w * ws[j];
            sd[j] = A::fma(e0, x, A::fma(e1, c2z, y2));
            rr[j] = e2 * c2sq;
        }
        pos += na;
    }
    pos
}

/// Multiply the lane weights `wq[..m]` by the zonal factor Q_l(s, r).
#[inline(always)]
#[allow(clippy::needless_range_loop)] // the recurrence indexes four arrays in step
fn zonal_lanes<A: Arith>(p: &Pass, sc: &mut Scratch, m: usize) {
    match p.l {
        0 => {}
        1 => {
            for (w, s) in sc.wq[..m].iter_mut().zip(&sc.sd[..m]) {
                *w *= s;
            }
        }
        _ => {
            let (sd, rr) = (&sc.sd[..m], &sc.rr[..m]);
            let (qm, q) = (&mut sc.qm[..m], &mut sc.q[..m]);
            qm.fill(1.0);
            q.copy_from_slice(sd);
            for k in 1..p.l {
                let (a, b) = (p.za[k], p.zb[k]);
                for j in 0..m {
                    let qn = A::fma(a * sd[j], q[j], -(b * rr[j] * qm[j]));
                    qm[j] = q[j];
                    q[j] = qn;
                }
            }
            for (w, x) in sc.wq[..m].iter_mut().zip(q.iter()) {
                *w *= x;
            }
        }
    }
}

/// The hot loop: acc[k][i] += sum over the lanes j = i (mod 8) of wq_j q_k(xe_j), k < N (the
/// monic polynomials, p_k = scale[k] q_k), four
/// independent recurrences of eight lanes at a time (their latencies overlap). The lane count
/// is a multiple of [`BLOCK`]; padding lanes have weight 0.
#[inline(always)]
fn test_sums<A: Arith>(p: &Pass, xe: &[f64], wq: &[f64], acc: &mut [[f64; 8]]) {
    for a in acc.iter_mut() {
        *a = [0.0; 8];
    }
    for (xb, wb) in xe.chunks_exact(BLOCK).zip(wq.chunks_exact(BLOCK)) {
        let x: [[f64; 8]; 4] = std::array::from_fn(|g| std::array::from_fn(|j| xb[8 * g + j]));
        let w: [[f64; 8]; 4] = std::array::from_fn(|g| std::array::from_fn(|j| wb[8 * g + j]));
        let mut pm = [[0.0; 8]; 4];
        let mut pc = [[1.0; 8]; 4];
        {
            let a = &mut acc[0];
            for j in 0..8 {
                a[j] = A::fma(
                    w[0][j],
                    pc[0][j],
                    A::fma(
                        w[1][j],
                        pc[1][j],
                        A::fma(w[2][j], pc[2][j], A::fma(w[3][j], pc[3][j], a[j])),
                    ),
                );
            }
        }
        for (st, a) in p.monic.iter().zip(acc[1..].iter_mut()) {
            for g in 0..4 {
                for j in 0..8 {
                    let pn = A::fma(x[g][j] - st[0], pc[g][j], -(st[1] * pm[g][j]));
                    pm[g][j] = pc[g][j];
                    pc[g][j] = pn;
                }
            }
            for j in 0..8 {
                a[j] = A::fma(
                    w[0][j],
                    pc[0][j],
                    A::fma(
                        w[1][j],
                        pc[1][j],
                        A::fma(w[2][j], pc[2][j], A::fma(w[3][j], pc[3][j], a[j])),
                    ),
                );
            }
        }
    }
}

/// Sum of 8 lanes (a fixed tree).
#[inline(always)]
fn hsum8(a: &[f64; 8]) -> f64 {
    ((a[0] + a[4]) + (a[1] + a[5])) + ((a[2] + a[6]) + (a[3] + a[7]))
}

/// One chunk of outer nodes: accumulates every output of the pass.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // lane loops index several arrays in step
fn chunk_body<A: Arith>(p: &Pass, ci: usize, sc: &mut Scratch, acc: &mut [Mat<f64>]) {
    let (n, d) = (p.n, p.d);
    let na = p.angular.len() / 3;
    let (nz, nr) = (p.nodes.par.len(), p.nodes.perp.len());
    let total = p.nodes.radial.len() * nz * nr;
    let lo = ci * CHUNK;
    let hi = (lo + CHUNK).min(total);
    let np = hi - lo;
    let mut last_g = usize::MAX;
    for ip in 0..np {
        let o = lo + ip;
        let (ig, iz, ir) = (o / (nz * nr), (o / nr) % nz, o % nr);
        let (g, wg) = p.nodes.radial[ig];
        if ig != last_g {
            // the momentum transfer beta (s.g) s of every impact node at this |g|
            for j in 0..na {
                let (sp, spar) = (p.angular[j], p.angular[na + j]);
                let vv = p.beta * g * spar;
                sc.vsp[j] = vv * sp;
                sc.vpar[j] = vv * spar;
            }
            last_g = ig;
        }
        let (zp, wz) = p.nodes.par[iz];
        let (r2, a, b) = p.nodes.perp[ir];
        let c1z = zp + (0.5 - p.gam) * g;
        let c2z = zp - (0.5 + p.gam) * g;
        let c12 = r2 + c1z * c1z;
        let c22 = r2 + c2z * c2z;
        // chi weights (chi at c1) and the trial argument (trial at c2)
        sonine_values(d, c12 * p.inv_thc, &mut sc.sk);
        let wpt = wz * wg;
        for (m, out) in p.outputs.iter().enumerate() {
            let chi: f64 = out.coef.iter().zip(&sc.sk).map(|(a, s)| a * s).sum();
            sc.w[m * CHUNK + ip] = wpt * chi;
        }
        sc.x2[ip] = c22 * p.inv_th;
        // the test vectors of every slot, summed over the inner lanes of this outer node
        let inner = &p.nodes.inner[a..b];
        for (si, orders) in p.slots.iter().enumerate() {
            let mut m = 0;
            for &ord in orders {
                m = if ord == Order::First {
                    lanes_of::<A, true>(p, inner, c1z, c2z, sc, m)
                } else {
                    lanes_of::<A, false>(p, inner, c2z, c2z, sc, m)
                };
            }
            zonal_lanes::<A>(p, sc, m);
            let padded = m.div_ceil(BLOCK) * BLOCK;
            sc.xe[m..padded].fill(0.0);
            sc.wq[m..padded].fill(0.0);
            test_sums::<A>(p, &sc.xe[..padded], &sc.wq[..padded], &mut sc.acc);
            let zo = &mut sc.z[(si * CHUNK + ip) * n..(si * CHUNK + ip + 1) * n];
            for ((zk, a), c) in zo.iter_mut().zip(&sc.acc).zip(&p.scale) {
                *zk = c * hsum8(a);
            }
        }
    }
    // trial values p_k(|c2|^2/theta), 8 outer nodes at a time
    let mut vals = [[0.0; 8]; MAX_BASIS];
    let mut ip0 = 0;
    while ip0 < np {
        let x: [f64; 8] = std::array::from_fn(|j| sc.x2[(ip0 + j).min(np - 1)]);
        laguerre_lanes::<A>(p, &x, &mut vals[..n]);
        for j in 0..8.min(np - ip0) {
            for k in 0..n {
                sc.v[(ip0 + j) * n + k] = vals[k][j];
            }
        }
        ip0 += 8;
    }
    for (m, out) in p.outputs.iter().enumerate() {
        let Some(si) = p.slot_of[m] else {
            continue;
        };
        for ip in 0..np {
            let w = sc.w[m * CHUNK + ip];
            for k in 0..n {
                sc.vw[ip * n + k] = sc.v[ip * n + k] * w;
            }
        }
        let zm =
            MatRef::from_column_major_slice(&sc.z[si * CHUNK * n..si * CHUNK * n + n * np], n, np);
        let vm = MatRef::from_column_major_slice(&sc.vw[..n * np], n, np);
        matmul(
            acc[out.target].as_mut(),
            Accum::Add,
            zm,
            vm.transpose(),
            1.0,
            Par::Seq,
        );
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
unsafe fn chunk_avx512(p: &Pass, ci: usize, sc: &mut Scratch, acc: &mut [Mat<f64>]) {
    chunk_body::<Fused>(p, ci, sc, acc)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn chunk_avx2(p: &Pass, ci: usize, sc: &mut Scratch, acc: &mut [Mat<f64>]) {
    chunk_body::<Fused>(p, ci, sc, acc)
}

/// The widest variant of the chunk kernel this CPU runs (detected at run time).
fn chunk(p: &Pass, ci: usize, sc: &mut Scratch, acc: &mut [Mat<f64>]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports every feature the variant was compiled for.
            return unsafe { chunk_avx512(p, ci, sc, acc) };
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: as above.
            return unsafe { chunk_avx2(p, ci, sc, acc) };
        }
    }
    chunk_body::<Plain>(p, ci, sc, acc)
}

/// Accumulate `outputs` (gain minus loss of their ordering, weighted by their chi) into
/// `ntargets` matrices, in one pass over the rule of the pair Gaussian e^(-c1^2/theta_chi -
/// c2^2/theta) (chi at c1, trial at c2; the second ordering with its test function at c2',
/// see [`Order::Second`]). Outputs of the two orderings with the same chi and target share one
/// test vector (its gain and loss summed before the dense product).
fn run(
    kernel: &Interaction,
    spec: &BlockSpec,
    ord: &QuadratureOrders,
    kmax: usize,
    outputs: &[Output],
    ntargets: usize,
) -> Result<Vec<Mat<f64>>> {
    kernel.validate()?;
    let (d, l, n, th, beta) = (spec.d(), spec.l(), spec.n(), spec.theta(), spec.beta());
    let thc = spec.chi_theta();
    let mut orders: Vec<Order> = Vec::new();
    for o in outputs {
        if !orders.contains(&o.order) {
            orders.push(o.order);
        }
    }
    // one slot when every output has its mirror (same chi and target, other ordering)
    let mirrored = outputs.iter().all(|o| {
        outputs
            .iter()
            .any(|m| m.order != o.order && m.target == o.target && m.coef == o.coef)
    });
    let slots: Vec<Vec<Order>> = if mirrored {
        vec![orders.clone()]
    } else {
        orders.iter().map(|&o| vec![o]).collect()
    };
    let slot_of: Vec<Option<usize>> = outputs
        .iter()
        .map(|o| {
            if mirrored && orders.len() == 2 && o.order == Order::Second {
                None
            } else {
                slots.iter().position(|s| s.contains(&o.order))
            }
        })
        .collect();
    let rec = RecurrenceTable::new(d, l, n);
    let (p0, steps) = rec.steps();
    let monic: Vec<[f64; 2]> = steps.iter().map(|st| [st[0], st[1] * st[1]]).collect();
    let scale: Vec<f64> = std::iter::once(p0)
        .chain(steps.iter().scan(p0, |c, st| {
            *c *= st[2];
            Some(*c)
        }))
        .collect();
    let (za, zb): (Vec<f64>, Vec<f64>) = (0..l.max(1))
        .map(|k| {
            let kf = k as f64;
            if d == 3 {
                ((2.0 * kf + 1.0) / (kf + 1.0), kf / (kf + 1.0))
            } else {
                (2.0, 1.0)
            }
        })
        .unzip();
    // Gaussians e^(-a c1^2 - b c2^2): chi at c1, the trial at c2
    let (a, b) = (1.0 / thc, 1.0 / th);
    // angles of the d = 3 perpendicular rule: M = 2 phi >= N + l, plus the extra nodes of `ord`
    let extra = ord
        .hermite
        .saturating_sub(exact_orders(l, n, kmax, 0).hermite);
    let phi = (n + l).div_ceil(2) + extra;
    let nodes = nodes(d, a, b, ord, phi, kernel)?;
    // the loss lane's weight: the hemisphere integral of the kernel's angular factor
    let bd = if kernel.angular_power() == 0 {
        crate::model::basis::sphere_area(d) / 2.0
    } else if d == 3 {
        PI
    } else {
        2.0
    };
    let mut ang = nodes.angular.clone();
    ang.push((0.0, 0.0, -bd));
    let angular: Vec<f64> = ang
        .iter()
        .map(|x| x.0)
        .chain(ang.iter().map(|x| x.1))
        .chain(ang.iter().map(|x| x.2))
        .collect();
    let pass = Pass {
        d,
        l,
        n,
        beta,
        inv_th: 1.0 / th,
        inv_thc: 1.0 / thc,
        gam: (a - b) / (2.0 * (a + b)),
        kmax,
        p0,
        steps,
        monic,
        scale,
        za,
        zb,
        angular,
        outputs,
        slots,
        slot_of,
        nodes,
    };
    let total = pass.nodes.radial.len() * pass.nodes.par.len() * pass.nodes.perp.len();
    let tasks: Vec<usize> = (0..total.div_ceil(CHUNK)).collect();
    // Fixed groups of consecutive chunks, each summed sequentially with its own scratch, then
    // the group sums added in order: the result does not depend on the thread count or on
    // rayon's scheduling (a fold/reduce would add partial sums in a run-dependent order).
    let group = tasks.len().div_ceil(GROUPS).max(1);
    let parts: Vec<Vec<Mat<f64>>> = tasks
        .par_chunks(group)
        .map(|g| {
            let mut acc = vec![Mat::<f64>::zeros(n, n); ntargets];
            let mut sc = Scratch::new(&pass);
            for &c in g {
                chunk(&pass, c, &mut sc, &mut acc);
            }
            acc
        })
        .collect();
    let mut total: Vec<Mat<f64>> = vec![Mat::zeros(n, n); ntargets];
    for p in parts {
        for (a, b) in total.iter_mut().zip(p) {
            *a += b;
        }
    }
    let df = d as f64;
    let sphere = crate::model::basis::sphere_area(d);
    let pref = PI.powf(-df)
        * th.powf(-df / 2.0 - l as f64)
        * thc.powf(-df / 2.0)
        * libm::tgamma(df / 2.0)
        * sphere
        * kernel.rate(d);
    for m in total.iter_mut() {
        *m *= faer::Scale(pref);
    }
    Ok(total)
}

/// Unit coefficient vector of Sonine index k (length kmax + 1).
fn unit(k: usize, kmax: usize) -> Vec<f64> {
    let mut v = vec![0.0; kmax + 1];
    v[k] = 1.0;
    v
}

impl CollisionEngine for GaussEngine {
    fn name(&self) -> &'static str {
        match self.interaction {
            Interaction::HardSpheres => "gauss",
            Interaction::Maxwell { .. } => "gauss:maxwell",
        }
    }

    fn options(&self) -> String {
        format!("x{}", self.extra_nodes)
    }

    fn interaction(&self) -> Interaction {
        self.interaction
    }

    fn kind(&self) -> super::EngineKind {
        super::EngineKind::Exact
    }

    fn components(
        &self,
        spec: &BlockSpec,
        chi: &[usize],
    ) -> Result<(Vec<ComponentMatrices>, Option<QuadratureOrders>)> {
        let kmax = check_chi(chi)?;
        let ord = exact_orders(spec.l(), spec.n(), kmax, self.extra_nodes);
        let outputs: Vec<Output> = chi
            .iter()
            .enumerate()
            .flat_map(|(i, &k)| {
                [
                    Output {
                        order: Order::First,
                        coef: unit(k, kmax),
                        target: 2 * i,
                    },
                    Output {
                        order: Order::Second,
                        coef: unit(k, kmax),
                        target: 2 * i + 1,
                    },
                ]
            })
            .collect();
        let mut mats =
            run(&self.interaction, spec, &ord, kmax, &outputs, 2 * chi.len())?.into_iter();
        let out = chi
            .iter()
            .map(|&k| ComponentMatrices {
                k,
                first: mats.next().expect("first"),
                second: mats.next().expect("second"),
                first_err: None,
                second_err: None,
            })
            .collect();
        Ok((out, Some(ord)))
    }

    fn summed_components(
        &self,
        spec: &BlockSpec,
        chi: &[usize],
    ) -> Result<(Vec<Mat<f64>>, Option<QuadratureOrders>)> {
        let kmax = check_chi(chi)?;
        let ord = exact_orders(spec.l(), spec.n(), kmax, self.extra_nodes);
        let outputs: Vec<Output> = chi
            .iter()
            .enumerate()
            .flat_map(|(i, &k)| {
                [Order::First, Order::Second].map(|order| Output {
                    order,
                    coef: unit(k, kmax),
                    target: i,
                })
            })
            .collect();
        Ok((
            run(&self.interaction, spec, &ord, kmax, &outputs, chi.len())?,
            Some(ord),
        ))
    }

    fn first_components(&self, spec: &BlockSpec, chi: &[usize]) -> Result<Vec<Mat<f64>>> {
        let kmax = check_chi(chi)?;
        let ord = exact_orders(spec.l(), spec.n(), kmax, self.extra_nodes);
        let outputs: Vec<Output> = chi
            .iter()
            .enumerate()
            .map(|(i, &k)| Output {
                order: Order::First,
                coef: unit(k, kmax),
                target: i,
            })
            .collect();
        run(&self.interaction, spec, &ord, kmax, &outputs, chi.len())
    }

    fn collision_matrix(
        &self,
        spec: &BlockSpec,
        comps: &[(usize, f64)],
    ) -> Result<super::CollisionPart> {
        let ks: Vec<usize> = comps.iter().map(|c| c.0).collect();
        let kmax = check_chi(&ks)?;
        let mut coef = vec![0.0; kmax + 1];
        for &(k, a) in comps {
            coef[k] += a;
        }
        let outputs = [Order::First, Order::Second].map(|order| Output {
            order,
            coef: coef.clone(),
            target: 0,
        });
        let ord = exact_orders(spec.l(), spec.n(), kmax, self.extra_nodes);
        let m = run(&self.interaction, spec, &ord, kmax, &outputs, 1)?;
        Ok((m.into_iter().next().expect("one matrix"), None, Some(ord)))
    }
}
