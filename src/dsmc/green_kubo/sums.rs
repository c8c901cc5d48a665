//! Per-sample flux sums over the particles: monomial dot products with the three weight arrays
//! in fixed lanes, AVX2 where the processor has it, with the bytes of the baseline build
//! (docs/dsmc.md, "How the sums are formed").

use super::Weight;

/// Number of orthonormal traceless symmetric components (l = 2): 5 (d = 3), 2 (d = 2).
pub(super) const fn shear_components(d: usize) -> usize {
    if d == 3 {
        5
    } else {
        2
    }
}

/// Fluxes of one sample for the three weights `[w, dw/da2, dw/da3]` (index v): l = 2:
/// A_k, B_k = sum w_v D_k; l = 1: Sigma, b3, b1 per component.
#[derive(Debug)]
pub(super) struct Sample {
    pub(super) a2: [f64; 5],
    pub(super) b2: [[f64; 5]; 3],
    pub(super) a1: [f64; 3],
    pub(super) b3: [[f64; 3]; 3],
    pub(super) b1: [[f64; 3]; 3],
    pub(super) bad: bool,
}

impl Sample {
    /// All sums zero, with the weight flag `bad`.
    pub(super) fn zero(bad: bool) -> Self {
        Sample {
            a2: [0.0; 5],
            b2: [[0.0; 5]; 3],
            a1: [0.0; 3],
            b3: [[0.0; 3]; 3],
            b1: [[0.0; 3]; 3],
            bad,
        }
    }
}

/// Scratch arrays of [`observe`], one per replica: x = c^2, the three weights and one monomial
/// per particle.
#[derive(Default)]
pub(super) struct Scratch {
    pub(super) x: Vec<f64>,
    pub(super) w: [Vec<f64>; 3],
    pub(super) m: Vec<f64>,
}

/// The equal-time one-particle moments ([`one_particle`]) are taken every this many samples: they
/// average over all particles and vary slowly, so sparser samples cost no precision that
/// matters (their bars stay well below those of C(0)) and save a fifth of the per-sample work.
pub(super) const ONE_PARTICLE_EVERY: usize = 4;

/// Lanes of the vectorised sums (independent partial sums, added in order at the end).
pub(super) const LANES: usize = 4;

/// `[sum m, sum w0 m, sum w1 m, sum w2 m]` over the particles: partial sums in [`LANES`] lanes
/// (particle i in lane i mod LANES, the remainder in lane 0), the lanes added in order, so the
/// bytes do not depend on the machine or the thread count.
#[inline(always)]
pub(super) fn dot4(m: &[f64], w: &[Vec<f64>; 3]) -> [f64; 4] {
    let n = m.len();
    let (w0, w1, w2) = (&w[0][..n], &w[1][..n], &w[2][..n]);
    let mut acc = [[0.0; LANES]; 4];
    let chunks = m
        .chunks_exact(LANES)
        .zip(w0.chunks_exact(LANES))
        .zip(w1.chunks_exact(LANES))
        .zip(w2.chunks_exact(LANES));
    for (((m, a), b), c) in chunks {
        for l in 0..LANES {
            acc[0][l] += m[l];
            acc[1][l] += a[l] * m[l];
            acc[2][l] += b[l] * m[l];
            acc[3][l] += c[l] * m[l];
        }
    }
    for i in n - n % LANES..n {
        acc[0][0] += m[i];
        acc[1][0] += w0[i] * m[i];
        acc[2][0] += w1[i] * m[i];
        acc[3][0] += w2[i] * m[i];
    }
    std::array::from_fn(|q| acc[q].iter().sum())
}

/// m_i = f(a_i, b_i) for every particle, then [`dot4`].
#[inline(always)]
pub(super) fn sums2(
    sc: &mut Scratch,
    a: &[f64],
    b: &[f64],
    f: impl Fn(f64, f64) -> f64,
) -> [f64; 4] {
    for ((m, &a), &b) in sc.m.iter_mut().zip(a).zip(b) {
        *m = f(a, b);
    }
    dot4(&sc.m, &sc.w)
}

/// m_i = f(a_i, b_i, c_i) for every particle, then [`dot4`].
#[inline(always)]
pub(super) fn sums3(
    sc: &mut Scratch,
    a: &[f64],
    b: &[f64],
    c: &[f64],
    f: impl Fn(f64, f64, f64) -> f64,
) -> [f64; 4] {
    for (((m, &a), &b), &c) in sc.m.iter_mut().zip(a).zip(b).zip(c) {
        *m = f(a, b, c);
    }
    dot4(&sc.m, &sc.w)
}

/// Pass one of [`observe`]: x = c^2 and the weights `[w, dw/da2, dw/da3]` of every particle into
/// the scratch arrays; returns the smallest chi_S/M = P(x) met (the weight needs P > 0).
#[inline(always)]
pub(super) fn weights<const D: usize>(c: &[&[f64]; D], w: &Weight, sc: &mut Scratch) -> f64 {
    let n = c[0].len();
    sc.x.clear();
    sc.x.resize(n, 0.0);
    sc.m.resize(n, 0.0);
    for ck in c {
        for (x, &v) in sc.x.iter_mut().zip(*ck) {
            *x += v * v;
        }
    }
    let [w0, w1, w2] = &mut sc.w;
    for q in [&mut *w0, &mut *w1, &mut *w2] {
        q.resize(n, 0.0);
    }
    for (((x, a), b), e) in sc.x.iter().zip(w0.iter_mut()).zip(w1.iter_mut()).zip(w2) {
        let ws = w.with_derivatives(*x);
        (*a, *b, *e) = (ws[0], ws[1], ws[2]);
    }
    sc.x.iter()
        .map(|&x| w.chihat(x))
        .fold(f64::INFINITY, f64::min)
}

/// The fluxes of one sample ([`Sample`]) from sums over particles of a few monomials, each
/// summed unweighted and with the three weights ([`dot4`]):
///
/// - D_k: A_D = sum D_k, B_D = sum w D_k;
/// - c_k, c_k x (x = c^2): Sigma_k = sum c_k x - h sum c_k (h = (d+2)/2),
///   b3_k = sum w c_k x - sum w c_k, b1_k = sum w c_k/2 - sum w c_k x.
///
/// Equal to the particle-by-particle sums of `tests::observe_direct` to rounding (tested).
#[inline(always)]
pub(super) fn observe_impl<const D: usize>(
    v: &[Vec<f64>; D],
    w: &Weight,
    sc: &mut Scratch,
) -> Sample {
    let n = v[0].len();
    let h = (D as f64 + 2.0) / 2.0;
    let r3 = 1.0 / (2.0 * 3f64.sqrt());
    let nc = shear_components(D);
    let c: [&[f64]; D] = std::array::from_fn(|k| &v[k][..n]);
    let pmin = weights(&c, w, sc);
    let mut s = Sample::zero(pmin <= 0.0);
    let mut dsum = [[0.0; 4]; 5];
    if D == 3 {
        let (cx, cy, cz) = (c[0], c[1], c[D - 1]);
        dsum[0] = sums2(sc, cx, cy, |a, b| a * b);
        dsum[1] = sums2(sc, cx, cz, |a, b| a * b);
        dsum[2] = sums2(sc, cy, cz, |a, b| a * b);
        dsum[3] = sums2(sc, cx, cy, |a, b| 0.5 * (a * a - b * b));
        dsum[4] = sums3(sc, cx, cy, cz, |a, b, e| r3 * (a * a + b * b - 2.0 * e * e));
    } else {
        dsum[0] = sums2(sc, c[0], c[1], |a, b| a * b);
        dsum[1] = sums2(sc, c[0], c[1], |a, b| 0.5 * (a * a - b * b));
    }
    for k in 0..nc {
        s.a2[k] = dsum[k][0];
        for q in 0..3 {
            s.b2[q][k] = dsum[k][q + 1];
        }
    }
    let x = std::mem::take(&mut sc.x);
    for k in 0..D {
        let m1 = dot4(c[k], &sc.w);
        let mx = sums2(sc, c[k], &x, |a, b| a * b);
        s.a1[k] = mx[0] - h * m1[0];
        for q in 0..3 {
            s.b3[q][k] = mx[q + 1] - m1[q + 1];
            s.b1[q][k] = 0.5 * m1[q + 1] - mx[q + 1];
        }
    }
    sc.x = x;
    s
}

/// The equal-time one-particle moments of F, K3, K1 (`[weight][curve]`) of the state whose
/// weights [`observe`] has just put in `sc`: the self part (1/n) sum_i a(c_i) b(c_i), and the
/// same minus the momentum-constraint term <a c_k><c_k b>/<c_k^2> (the molecular-chaos value of
/// C(0)). Monomials c_k^2, c_k^2 x and x, x^2, x^3, using sum_k D_k^2 = x^2 (d - 1)/(2d) (the
/// traceless part of c c) and sum_k Sigma_k b3_k = w x (x - h)(x - 1),
/// sum_k Sigma_k b1_k = w x (x - h)(1/2 - x).
#[inline(always)]
pub(super) fn one_particle_impl<const D: usize>(
    v: &[Vec<f64>; D],
    sc: &mut Scratch,
) -> [[[f64; 3]; 3]; 2] {
    let n = v[0].len();
    let df = D as f64;
    let h = (df + 2.0) / 2.0;
    let nc = shear_components(D) as f64;
    let x = std::mem::take(&mut sc.x);
    let (mut scc, mut b3c, mut b1c, mut cc) = ([0.0; 3], [[0.0; 3]; 3], [[0.0; 3]; 3], [0.0; 3]);
    for k in 0..D {
        let m2 = sums2(sc, &v[k][..n], &x, |a, _| a * a);
        let m2x = sums2(sc, &v[k][..n], &x, |a, b| a * a * b);
        cc[k] = m2[0];
        scc[k] = m2x[0] - h * m2[0];
        for q in 0..3 {
            b3c[q][k] = m2x[q + 1] - m2[q + 1];
            b1c[q][k] = 0.5 * m2[q + 1] - m2x[q + 1];
        }
    }
    let p1 = dot4(&x, &sc.w);
    let p2 = sums2(sc, &x, &x, |a, _| a * a);
    let p3 = sums2(sc, &x, &x, |a, _| a * a * a);
    sc.x = x;
    let nf = n as f64;
    let ddf = (df - 1.0) / (2.0 * df);
    let mut own = [[0.0; 3]; 3];
    let mut one = [[0.0; 3]; 3];
    for q in 0..3 {
        let (x1, x2, x3) = (p1[q + 1], p2[q + 1], p3[q + 1]);
        // x (x - h)(x - 1) = x^3 - (h + 1) x^2 + h x; x (x - h)(1/2 - x) = -x^3 + (h + 1/2) x^2 - h x/2
        own[q][0] = ddf * x2 / (nf * nc);
        own[q][1] = (x3 - (h + 1.0) * x2 + h * x1) / (nf * df);
        own[q][2] = (-x3 + (h + 0.5) * x2 - 0.5 * h * x1) / (nf * df);
        one[q] = own[q];
        for k in 0..D {
            one[q][1] -= scc[k] * b3c[q][k] / (cc[k] * nf * df);
            one[q][2] -= scc[k] * b1c[q][k] / (cc[k] * nf * df);
        }
    }
    [own, one]
}

/// [`observe_impl`], compiled for AVX2 where the processor has it. No fused multiply-add and a
/// fixed order of every operation: the same bytes as the baseline code (IEEE arithmetic).
pub(super) fn observe<const D: usize>(v: &[Vec<f64>; D], w: &Weight, sc: &mut Scratch) -> Sample {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor supports AVX2 (checked just above).
        return unsafe { observe_avx2(v, w, sc) };
    }
    observe_impl(v, w, sc)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn observe_avx2<const D: usize>(
    v: &[Vec<f64>; D],
    w: &Weight,
    sc: &mut Scratch,
) -> Sample {
    observe_impl(v, w, sc)
}

/// [`one_particle_impl`], compiled for AVX2 where the processor has it (as [`observe`]).
pub(super) fn one_particle<const D: usize>(
    v: &[Vec<f64>; D],
    sc: &mut Scratch,
) -> [[[f64; 3]; 3]; 2] {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor supports AVX2 (checked just above).
        return unsafe { one_particle_avx2(v, sc) };
    }
    one_particle_impl(v, sc)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn one_particle_avx2<const D: usize>(
    v: &[Vec<f64>; D],
    sc: &mut Scratch,
) -> [[[f64; 3]; 3]; 2] {
    one_particle_impl(v, sc)
}
