//! Exact Gauss assembly of the collision matrices (docs/theory.md section 5).
//!
//! Every integrand is a polynomial times a Gaussian, so Gauss rules of sufficient order are exact.
//! For a pair with Gaussian e^(-a c1^2 - b c2^2) (a, b = 1 or 1/theta) we use
//! c1 = G' + (1/2 - gamma) g, c2 = G' - (1/2 + gamma) g, gamma = (a-b)/(2(a+b)), weight
//! e^(-(a+b) G'^2) e^(-kappa g^2), kappa = ab/(a+b). After the m-average the integrand is invariant
//! under joint rotations, so g is fixed along one axis and, for d = 3, the impact vector s in a
//! plane containing g. After the G' integral the integrand is a polynomial in |g|^2 and (s.g)^2 only,
//! which is what the node counts below exploit:
//!
//! - G': tensor Gauss-Hermite, `hermite` = floor(D/2)+1 nodes per in-plane component; for d = 3 the
//!   out-of-plane component is even, so the positive half of a 2*`hermite_half`-node rule
//!   (`hermite_half` = floor(D/4)+1) is exact;
//! - |g|: generalized Gauss-Laguerre in y = kappa g^2 with exponent (d-1)/2, floor(D/4)+1 nodes;
//! - s: Gauss-Legendre in mu^2 on [0, 1] (d = 3) or the positive half of a Legendre rule in
//!   t = sin(angle) (d = 2), floor(D/4)+1 nodes,
//!
//! with D = 4(N-1) + 2l + 2K the total polynomial degree (K = highest Sonine index of chi). The
//! gain minus loss of one G' point is accumulated into a test vector Z (N values), so the work per
//! point is O(N) and the N x N matrix is a dense product Z W V^T per chunk of points.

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

struct Nodes {
    /// Centre-of-mass points [perp, par, normal] and weights.
    pts: Vec<[f64; 3]>,
    wts: Vec<f64>,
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
fn nodes(d: usize, a: f64, b: f64, ord: &QuadratureOrders, kernel: &Interaction) -> Result<Nodes> {
    let s = a + b;
    let kap = a * b / s;
    let sc = 1.0 / s.sqrt();
    let h = quadrature::gauss_hermite(ord.hermite)?;
    let full: Vec<(f64, f64)> = h
        .nodes
        .iter()
        .zip(&h.weights)
        .map(|(x, w)| (x * sc, w * sc))
        .collect();
    let (mut pts, mut wts) = (Vec::new(), Vec::new());
    if d == 3 {
        let hh = quadrature::gauss_hermite(2 * ord.hermite_half)?;
        let half: Vec<(f64, f64)> = hh
            .nodes
            .iter()
            .zip(&hh.weights)
            .filter(|(x, _)| **x > 0.0)
            .map(|(x, w)| (x * sc, 2.0 * w * sc))
            .collect();
        for &(x, wx) in &full {
            for &(z, wz) in &full {
                for &(y, wy) in &half {
                    pts.push([x, z, y]);
                    wts.push(wx * wy * wz);
                }
            }
        }
    } else {
        for &(x, wx) in &full {
            for &(z, wz) in &full {
                pts.push([x, z, 0.0]);
                wts.push(wx * wz);
            }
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
        pts,
        wts,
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

const CHUNK: usize = 2048;
/// Number of task groups the quadrature points are split into (fixed, so that the order of the
/// floating-point sums is the same for any number of threads).
const GROUPS: usize = 64;

/// Which of the two orderings of J a matrix belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Order {
    /// <phi, J[chi, psi]>: chi at c1, trial at c2.
    First,
    /// <phi, J[psi, chi]>: trial at c1, chi at c2.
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
    /// Zonal recurrence Q_(k+1) = za[k] s Q_k - zb[k] r Q_(k-1) (no division in the loop).
    za: Vec<f64>,
    zb: Vec<f64>,
    nodes: Nodes,
    /// Impact nodes followed by the loss node (no momentum transfer, weight -b_d), as
    /// concatenated arrays s_perp, s_par, weight.
    angular: Vec<f64>,
    /// Lane count of one group (a multiple of 8, at most [`MAX_LANES`]).
    lanes: usize,
    /// Orderings computed together (one, or both when the trial and chi Gaussians agree).
    orders: Vec<Order>,
    outputs: Vec<&'a Output>,
}

/// Per-worker buffers, allocated once per rayon split.
struct Scratch {
    z: Vec<f64>,
    v: Vec<f64>,
    vw: Vec<f64>,
    w: Vec<f64>,
    sk: Vec<f64>,
    acc: Vec<f64>,
    /// c1 (3 values), |c1|^2, |c2|^2 of every point of the chunk.
    pos: Vec<[f64; 5]>,
}

impl Scratch {
    fn new(p: &Pass) -> Self {
        let (n, r) = (p.n, p.orders.len());
        Scratch {
            z: vec![0.0; r * n * CHUNK],
            v: vec![0.0; r * n * CHUNK],
            vw: vec![0.0; n * CHUNK],
            w: vec![0.0; p.outputs.len() * CHUNK],
            sk: vec![0.0; p.kmax + 1],
            acc: vec![0.0; r * n * MAX_LANES],
            pos: vec![[0.0; 5]; CHUNK],
        }
    }
}

#[inline(always)]
fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Largest lane group: the impact nodes of one point (plus the loss lane) are processed in
/// groups of at most this many lanes.
const MAX_LANES: usize = 64;

/// Zonal function of M lanes at once (see [`zonal`]), without divisions.
#[inline(always)]
fn zonal_lanes<A: Arith, const M: usize>(p: &Pass, s: &[f64; M], r: &[f64; M]) -> [f64; M] {
    match p.l {
        0 => [1.0; M],
        1 => *s,
        _ => {
            let (mut qm, mut q) = ([1.0; M], *s);
            for k in 1..p.l {
                let (a, b) = (p.za[k], p.zb[k]);
                let mut qn = [0.0; M];
                for j in 0..M {
                    qn[j] = A::fma(a * s[j], q[j], -(b * r[j] * qm[j]));
                }
                qm = q;
                q = qn;
            }
            q
        }
    }
}

/// Gain minus loss of one point for M lanes of impact nodes (the loss is the lane with no
/// momentum transfer and weight -b_d): acc[(o n + k) M + j] += w_j Q_o(e_j . ct_o) p_k(|e_j|^2/theta),
/// e_j = c1 - beta (s_j.g) s_j.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn gain_lanes<A: Arith, const M: usize, const FIRST: bool>(
    p: &Pass,
    vsp: &[f64; M],
    vpar: &[f64; M],
    ws: &[f64; M],
    c1: &[f64; 3],
    ct: &[[f64; 3]; 2],
    ct2: &[f64; 2],
    acc: &mut [f64],
) {
    let n = p.n;
    let r = p.orders.len();
    let z2 = c1[2] * c1[2];
    let mut e0 = [0.0; M];
    let mut e1 = [0.0; M];
    let mut e2 = [0.0; M];
    let mut x = [0.0; M];
    for j in 0..M {
        e0[j] = c1[0] - vsp[j];
        e1[j] = c1[1] - vpar[j];
        e2[j] = A::fma(e0[j], e0[j], A::fma(e1[j], e1[j], z2));
        x[j] = e2[j] * p.inv_th;
    }
    let mut w = [[0.0; M]; 2];
    for o in 0..r {
        let t = ct[o];
        let mut sd = [0.0; M];
        let mut rr = [0.0; M];
        for j in 0..M {
            sd[j] = A::fma(e0[j], t[0], A::fma(e1[j], t[1], c1[2] * t[2]));
            rr[j] = e2[j] * ct2[o];
        }
        let q = zonal_lanes::<A, M>(p, &sd, &rr);
        for j in 0..M {
            w[o][j] = ws[j] * q[j];
        }
    }
    let mut pm = [0.0; M];
    let mut pc = [p.p0; M];
    for k in 0..n {
        if k > 0 {
            let st = p.steps[k - 1];
            let mut pn = [0.0; M];
            for j in 0..M {
                pn[j] = A::fma(x[j] - st[0], pc[j], -(st[1] * pm[j])) * st[2];
            }
            pm = pc;
            pc = pn;
        }
        for o in 0..r {
            let a = &mut acc[(o * n + k) * M..(o * n + k + 1) * M];
            for j in 0..M {
                a[j] = if FIRST {
                    w[o][j] * pc[j]
                } else {
                    A::fma(w[o][j], pc[j], a[j])
                };
            }
        }
    }
}

/// Sum of M lanes (M a multiple of 8): vertical adds into 8 partial sums, then a tree.
#[inline(always)]
fn hsum<const M: usize>(t: &[f64; M]) -> f64 {
    let mut part = [0.0; 8];
    for c in t.chunks_exact(8) {
        for j in 0..8 {
            part[j] += c[j];
        }
    }
    ((part[0] + part[4]) + (part[1] + part[5])) + ((part[2] + part[6]) + (part[3] + part[7]))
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

/// One chunk of centre-of-mass points at radial node `ri`: accumulates every output of the pass.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // lane loops index several arrays in step
fn chunk_body<A: Arith, const M: usize>(
    p: &Pass,
    ri: usize,
    ci: usize,
    sc: &mut Scratch,
    acc: &mut [Mat<f64>],
) {
    let (n, d) = (p.n, p.d);
    let r = p.orders.len();
    let (g, wr) = p.nodes.radial[ri];
    let lo = ci * CHUNK;
    let hi = (lo + CHUNK).min(p.nodes.pts.len());
    let np = hi - lo;
    let off1 = (0.5 - p.gam) * g;
    let off2 = -(0.5 + p.gam) * g;
    // lane arrays of the momentum transfer beta (s.g) s at this |g|, padded to groups of M
    let na = p.angular.len() / 3;
    let groups = na.div_ceil(M);
    let mut vsp = vec![[0.0; M]; groups];
    let mut vpar = vec![[0.0; M]; groups];
    let mut ws = vec![[0.0; M]; groups];
    for i in 0..na {
        let (sp, spar, w) = (p.angular[i], p.angular[na + i], p.angular[2 * na + i]);
        let vv = p.beta * g * spar;
        vsp[i / M][i % M] = vv * sp;
        vpar[i / M][i % M] = vv * spar;
        ws[i / M][i % M] = w;
    }
    // positions and chi weights
    for ip in 0..np {
        let q = p.nodes.pts[lo + ip];
        let c1 = [q[0], q[1] + off1, q[2]];
        let c2 = [q[0], q[1] + off2, q[2]];
        let (c12, c22) = (dot3(&c1, &c1), dot3(&c2, &c2));
        sc.pos[ip] = [c1[0], c1[1], c1[2], c12, c22];
        let wpt = p.nodes.wts[lo + ip] * wr;
        for &ord in &p.orders {
            let cx2 = if ord == Order::First { c12 } else { c22 };
            sonine_values(d, cx2 * p.inv_thc, &mut sc.sk);
            for (m, out) in p.outputs.iter().enumerate() {
                if out.order == ord {
                    let chi: f64 = out.coef.iter().zip(&sc.sk).map(|(a, s)| a * s).sum();
                    sc.w[m * CHUNK + ip] = wpt * chi;
                }
            }
        }
    }
    // trial values of each ordering, 8 points at a time: p_k(|c2|^2/theta) (first),
    // p_k(|c1|^2/theta) (second)
    let mut vals = [[0.0; 8]; MAX_BASIS];
    for (o, &ord) in p.orders.iter().enumerate() {
        let col = if ord == Order::First { 4 } else { 3 };
        let mut ip0 = 0;
        while ip0 < np {
            let x: [f64; 8] =
                std::array::from_fn(|j| sc.pos[(ip0 + j).min(np - 1)][col] * p.inv_th);
            laguerre_lanes::<A>(p, &x, &mut vals[..n]);
            for j in 0..8.min(np - ip0) {
                let base = o * n * CHUNK + (ip0 + j) * n;
                for k in 0..n {
                    sc.v[base + k] = vals[k][j];
                }
            }
            ip0 += 8;
        }
    }
    // gain minus loss of every point
    let accn = r * n * M;
    for ip in 0..np {
        let [x0, x1, x2, c12, c22] = sc.pos[ip];
        let c1 = [x0, x1, x2];
        let c2 = [x0, x1 - off1 + off2, x2];
        let mut ct = [[0.0; 3]; 2];
        let mut ct2 = [0.0; 2];
        for (o, &ord) in p.orders.iter().enumerate() {
            (ct[o], ct2[o]) = if ord == Order::First {
                (c2, c22)
            } else {
                (c1, c12)
            };
        }
        let a = &mut sc.acc[..accn];
        gain_lanes::<A, M, true>(p, &vsp[0], &vpar[0], &ws[0], &c1, &ct, &ct2, a);
        for gi in 1..groups {
            gain_lanes::<A, M, false>(p, &vsp[gi], &vpar[gi], &ws[gi], &c1, &ct, &ct2, a);
        }
        for o in 0..r {
            let zo = &mut sc.z[o * n * CHUNK + ip * n..o * n * CHUNK + (ip + 1) * n];
            for (k, zk) in zo.iter_mut().enumerate() {
                let lanes: &[f64; M] = a[(o * n + k) * M..(o * n + k + 1) * M]
                    .try_into()
                    .expect("M lanes");
                *zk = hsum(lanes);
            }
        }
    }
    for (m, out) in p.outputs.iter().enumerate() {
        let o = p.orders.iter().position(|&x| x == out.order).unwrap_or(0);
        let v = &sc.v[o * n * CHUNK..o * n * CHUNK + n * np];
        for ip in 0..np {
            let w = sc.w[m * CHUNK + ip];
            for k in 0..n {
                sc.vw[ip * n + k] = v[ip * n + k] * w;
            }
        }
        let zm =
            MatRef::from_column_major_slice(&sc.z[o * n * CHUNK..o * n * CHUNK + n * np], n, np);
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

/// The chunk kernel with the lane count M chosen for the pass (all impact nodes of a point in
/// one group where possible).
#[inline(always)]
fn chunk_lanes<A: Arith>(p: &Pass, ri: usize, ci: usize, sc: &mut Scratch, acc: &mut [Mat<f64>]) {
    match p.lanes {
        8 => chunk_body::<A, 8>(p, ri, ci, sc, acc),
        16 => chunk_body::<A, 16>(p, ri, ci, sc, acc),
        24 => chunk_body::<A, 24>(p, ri, ci, sc, acc),
        32 => chunk_body::<A, 32>(p, ri, ci, sc, acc),
        40 => chunk_body::<A, 40>(p, ri, ci, sc, acc),
        48 => chunk_body::<A, 48>(p, ri, ci, sc, acc),
        56 => chunk_body::<A, 56>(p, ri, ci, sc, acc),
        _ => chunk_body::<A, MAX_LANES>(p, ri, ci, sc, acc),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
unsafe fn chunk_avx512(p: &Pass, ri: usize, ci: usize, sc: &mut Scratch, acc: &mut [Mat<f64>]) {
    chunk_lanes::<Fused>(p, ri, ci, sc, acc)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn chunk_avx2(p: &Pass, ri: usize, ci: usize, sc: &mut Scratch, acc: &mut [Mat<f64>]) {
    chunk_lanes::<Fused>(p, ri, ci, sc, acc)
}

/// The widest variant of the chunk kernel this CPU runs (detected at run time).
fn chunk(p: &Pass, ri: usize, ci: usize, sc: &mut Scratch, acc: &mut [Mat<f64>]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports every feature the variant was compiled for.
            return unsafe { chunk_avx512(p, ri, ci, sc, acc) };
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: as above.
            return unsafe { chunk_avx2(p, ri, ci, sc, acc) };
        }
    }
    chunk_lanes::<Plain>(p, ri, ci, sc, acc)
}

/// Accumulate `outputs` (gain minus loss of their ordering, weighted by their chi) into
/// `ntargets` matrices. Both orderings share one pass (the same points, test functions at c1 and
/// c1') when the trial and chi Gaussians have the same scale; otherwise each ordering has its
/// own centre-of-mass rule.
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
    let mut wanted: Vec<Order> = Vec::new();
    for o in outputs {
        if !wanted.contains(&o.order) {
            wanted.push(o.order);
        }
    }
    let passes: Vec<Vec<Order>> = if wanted.len() == 2 && th == thc {
        vec![vec![Order::First, Order::Second]]
    } else {
        wanted.iter().map(|&o| vec![o]).collect()
    };
    let rec = RecurrenceTable::new(d, l, n);
    let (p0, steps) = rec.steps();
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
    let mut total: Vec<Mat<f64>> = vec![Mat::zeros(n, n); ntargets];
    for orders in passes {
        // Gaussians e^(-a c1^2 - b c2^2): chi's and the trial's scales at their positions
        let (a, b) = match orders[0] {
            Order::First => (1.0 / thc, 1.0 / th),
            Order::Second => (1.0 / th, 1.0 / thc),
        };
        let nodes = nodes(d, a, b, ord, kernel)?;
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
        let lanes = ang.len().div_ceil(8).clamp(1, MAX_LANES / 8) * 8;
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
            lanes,
            gam: (a - b) / (2.0 * (a + b)),
            kmax,
            p0,
            steps: steps.clone(),
            za: za.clone(),
            zb: zb.clone(),
            angular,
            outputs: outputs
                .iter()
                .filter(|o| orders.contains(&o.order))
                .collect(),
            orders,
            nodes,
        };
        let nchunks = pass.nodes.pts.len().div_ceil(CHUNK);
        let tasks: Vec<(usize, usize)> = (0..pass.nodes.radial.len())
            .flat_map(|r| (0..nchunks).map(move |c| (r, c)))
            .collect();
        // Fixed groups of consecutive tasks, each summed sequentially with its own scratch, then
        // the group sums added in order: the result does not depend on the thread count or on
        // rayon's scheduling (a fold/reduce would add partial sums in a run-dependent order).
        let group = tasks.len().div_ceil(GROUPS).max(1);
        let parts: Vec<Vec<Mat<f64>>> = tasks
            .par_chunks(group)
            .map(|g| {
                let mut acc = vec![Mat::<f64>::zeros(n, n); ntargets];
                let mut sc = Scratch::new(&pass);
                for &(r, c) in g {
                    chunk(&pass, r, c, &mut sc, &mut acc);
                }
                acc
            })
            .collect();
        let mut part = vec![Mat::<f64>::zeros(n, n); ntargets];
        for p in parts {
            for (a, b) in part.iter_mut().zip(p) {
                *a += b;
            }
        }
        for (t, m) in total.iter_mut().zip(part) {
            *t += m;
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
