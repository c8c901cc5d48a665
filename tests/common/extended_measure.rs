//! The double-precision Gauss engine measured against the double-double elements of
//! [`super::extended`] and rules of [`super::double_double`] (`tests/extended_precision_*.rs`).

use super::double_double::{dd, hermite, laguerre, legendre, Rule};
use super::extended::{extended, Case, Extended, Order, KS};
use sonine::collision::{
    gauss::{exact_orders, GaussEngine},
    BlockSpec, CollisionEngine, ComponentMatrices,
};
use sonine::quadrature::{gauss_hermite, gauss_laguerre, gauss_legendre};

/// A block at alpha = 0.5 with the chi components on the Maxwellian (theta_chi = 1).
pub const fn case(d: usize, l: usize, theta: f64) -> Case {
    Case {
        d,
        l,
        alpha: 0.5,
        theta,
        chi_theta: 1.0,
    }
}

/// [`measure`] at one N with the elements of that N (no corner).
pub fn one(case: &Case, order: Order, n: usize) -> Vec<Measured> {
    measure(case, &[(order, elements(&[n], false))], &[n])
}

/// The engine's component matrices of a case at basis size n.
pub fn engine(case: &Case, n: usize) -> Vec<ComponentMatrices> {
    let spec = BlockSpec::new(
        case.d,
        case.l,
        0.5 * (1.0 + case.alpha),
        case.theta,
        n,
        case.chi_theta,
    )
    .unwrap();
    GaussEngine::default().components(&spec, &KS).unwrap().0
}

/// The elements checked for the sizes `ns`: for each N the first and last rows and columns at
/// their ends, (0, 0), (0, N-1), (N-1, 0), a diagonal element (N/2, N/2) and, if `corner`,
/// (N-1, N-1) (the most expensive: it needs the rules of the full block).
pub fn elements(ns: &[usize], corner: bool) -> Vec<(usize, usize)> {
    let mut e = vec![(0, 0)];
    for &n in ns {
        e.extend([(0, n - 1), (n - 1, 0), (n / 2, n / 2)]);
        if corner {
            e.push((n - 1, n - 1));
        }
    }
    e.sort_unstable();
    e.dedup();
    e
}

/// The engine's error at one N over the elements with indices < N.
#[derive(Clone, Copy, Debug)]
pub struct Measured {
    pub n: usize,
    /// max |engine - extended| / max |engine matrix element|.
    pub rel: f64,
    /// max |engine - extended| / |extended| over the elements above 1e-3 of the scale.
    pub elem: f64,
    /// max |engine - extended| / (eps sum |quadrature terms|): the error in units of the
    /// rounding scale of the sums.
    pub ulps: f64,
    /// max sum |quadrature terms| / max |engine matrix element| over the elements new at this N
    /// (max(n, n') = N - 1): how far the terms of the sums outgrow the block.
    pub growth: f64,
    /// (k, n, n') of the element with the largest error relative to the scale.
    pub worst: (usize, usize, usize),
}

/// Compares the engine at every N in `ns` with the extended elements of each ordering in
/// `orders` (one engine call per N); one [`Measured`] per (ordering, N).
pub fn measure(
    case: &Case,
    orders: &[(Order, Vec<(usize, usize)>)],
    ns: &[usize],
) -> Vec<Measured> {
    measure_with(case, orders, ns).0
}

/// [`measure`], also returning the extended elements of each ordering.
pub fn measure_with(
    case: &Case,
    orders: &[(Order, Vec<(usize, usize)>)],
    ns: &[usize],
) -> (Vec<Measured>, Vec<Extended>) {
    let exts: Vec<Extended> = orders.iter().map(|(o, e)| extended(case, *o, e)).collect();
    let mut out = Vec::new();
    for &n in ns {
        let mats = engine(case, n);
        for ((order, elems), ext) in orders.iter().zip(&exts) {
            out.push(compare(case, *order, n, &mats, elems, ext));
        }
    }
    (out, exts)
}

/// The engine's error at size n over the elements with indices < n.
pub fn compare(
    case: &Case,
    order: Order,
    n: usize,
    mats: &[ComponentMatrices],
    elems: &[(usize, usize)],
    ext: &Extended,
) -> Measured {
    {
        let mut m = Measured {
            n,
            rel: 0.0,
            elem: 0.0,
            ulps: 0.0,
            growth: 0.0,
            worst: (0, 0, 0),
        };
        for (ki, c) in mats.iter().enumerate() {
            assert_eq!(c.k, KS[ki]);
            let a = match order {
                Order::First => &c.first,
                Order::Second => &c.second,
            };
            let mut scale: f64 = 0.0;
            for j in 0..n {
                for i in 0..n {
                    scale = scale.max(a[(i, j)].abs());
                }
            }
            for (e, &(i, j)) in elems.iter().enumerate() {
                if i >= n || j >= n {
                    continue;
                }
                let x = ext.value[ki][e];
                let diff = (dd(a[(i, j)]) - x).0.abs();
                if diff / scale > m.rel {
                    m.rel = diff / scale;
                    m.worst = (KS[ki], i, j);
                }
                if i.max(j) == n - 1 {
                    m.growth = m.growth.max(ext.abs[ki][e] / scale);
                }
                if x.0.abs() > 1e-3 * scale {
                    m.elem = m.elem.max(diff / x.0.abs());
                }
                m.ulps = m.ulps.max(diff / (f64::EPSILON * ext.abs[ki][e]));
            }
        }
        let Case {
            d,
            l,
            alpha,
            theta,
            chi_theta,
        } = *case;
        eprintln!(
            "d={d} l={l} alpha={alpha} theta={theta} theta_chi={chi_theta} {order:?} N={n}: \
             |engine - extended|/max = {:.2e} (k, n, n' = {:?}), element-wise {:.2e}, \
             {:.1} eps*sum|terms|, sum|terms|/max = {:.1e}",
            m.rel, m.worst, m.elem, m.ulps, m.growth
        );
        m
    }
}

/// The bound on the engine's error, in units of eps times the sum of the absolute values of
/// the quadrature terms of the element (the scale on which double rounding acts): N. Each
/// radial value comes from an N-step recurrence, and the matrix element is a sum of products
/// of such values; a worst-case accumulation of one rounding per step of the longest
/// recurrence gives N eps sum|terms|, while the Gauss rules themselves (relative errors of a
/// few eps on nodes and weights) add O(1) eps sum|terms|. Measured with the polar rule of
/// issue 27: at most 25.1 (N = 32), 19.9 (N = 40), 27.5 (N = 48; the tensor rule before it: 23, 18,
/// 12), so the bound is not reached but is of the observed order.
pub fn bound(n: usize) -> f64 {
    n as f64
}

pub fn check(ms: &[Measured], what: &str) {
    for m in ms {
        assert!(
            m.ulps < bound(m.n) && m.rel < 1e-12,
            "{what} N = {}: error {:.2e} of the largest element, {:.1} eps*sum|terms| (bound {})",
            m.n,
            m.rel,
            m.ulps,
            bound(m.n)
        );
    }
}

/// The largest error of the engine's rules for block size N (l = 2, chi up to S_2), in units of
/// 2n eps (n the size of the rule).
pub fn rule_errors(n: usize) -> f64 {
    let o = exact_orders(2, n, 2, 0);
    let mut worst: f64 = 0.0; // in units of n eps
    let mut rules: Vec<(String, Vec<f64>, Vec<f64>, Rule)> = Vec::new();
    let h = gauss_hermite(o.hermite).unwrap();
    rules.push((
        format!("hermite {}", o.hermite),
        h.nodes,
        h.weights,
        hermite(o.hermite),
    ));
    for (m, a) in [(3, 0.5), (4, 1.0)] {
        let r = gauss_laguerre(o.radial, a).unwrap();
        rules.push((
            format!("laguerre {} a={a}", o.radial),
            r.nodes,
            r.weights,
            laguerre(o.radial, m),
        ));
    }
    for k in [o.angular, 2 * o.angular] {
        let r = gauss_legendre(k).unwrap();
        rules.push((format!("legendre {k}"), r.nodes, r.weights, legendre(k)));
    }
    for (name, x64, w64, r) in &rules {
        let (mut ex, mut ew): (f64, f64) = (0.0, 0.0);
        for (i, (x, w)) in x64.iter().zip(w64).enumerate() {
            // the double-double rule was seeded with these nodes, in the same order
            let (xd, wd) = (r.x[i], r.w[i]);
            if xd.0 != 0.0 {
                ex = ex.max(((dd(*x) - xd) / xd).0.abs());
            }
            ew = ew.max(((dd(*w) - wd) / wd).0.abs());
        }
        eprintln!(
            "N = {n}: {name}: node {:.1} eps, weight {:.1} eps",
            ex / f64::EPSILON,
            ew / f64::EPSILON
        );
        worst = worst.max(ex.max(ew) / (2.0 * x64.len() as f64 * f64::EPSILON));
    }
    worst
}
