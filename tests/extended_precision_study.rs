//! Kind: independent anchor (ignored study). The study behind docs/verdicts.md "Large bases:
//! where double precision ends": the engine's errors at N = 16..48 against double-double
//! elements, the rounding scale to N = 64, condition numbers of the assembled blocks and the
//! sensitivity of a solve. Both tests are ignored by default; run with
//! `cargo test --release --test extended_precision_study -- --ignored --nocapture`.
//!
//! The double-double arithmetic and rules are in `tests/common/double_double.rs`, the
//! extended-precision elements (and the route they take) in `tests/common/extended.rs`, the
//! comparison with the engine in `tests/common/extended_measure.rs`.

mod common;
use common::extended::{Order, KS};
use common::extended_measure::{case, check, elements, measure, measure_with, one, rule_errors};
use sonine::collision::{assemble, gauss::GaussEngine, AssemblyRequest};

/// Condition numbers sigma_max/sigma_min of an N x N matrix (nalgebra SVD).
fn condition(m: &faer::Mat<f64>) -> f64 {
    let n = m.nrows();
    let a = nalgebra::DMatrix::from_fn(n, n, |i, j| m[(i, j)]);
    let sv = a.singular_values();
    sv.max() / sv.min()
}

/// The study behind docs/verdicts.md "Where double precision ends": the engine's error at
/// N = 16..48 against the extended elements, the growth of the quadrature terms and the
/// condition numbers of the assembled blocks (`condition_of_the_blocks`). Ignored by default
/// (about ten minutes on one core: the d = 3 engine at N = 48 alone takes over a minute); run with
/// `cargo test --release --test extended_precision -- --ignored --nocapture`.
#[test]
#[ignore]
fn where_double_precision_ends() {
    let ns = [16, 24, 32, 40, 48];
    let a = case(2, 1, 2.0);
    // the first ordering's elements reach N = 64 (beyond the engine's limit: extended only)
    let ns_ext = [16, 24, 32, 40, 48, 56, 64];
    let both = [
        (Order::First, elements(&ns_ext, true)),
        (Order::Second, elements(&ns, false)),
    ];
    let (ms, exts) = measure_with(&a, &both, &ns);
    check(&ms, "d=2 l=1 theta=2");
    // the rounding scale a double engine would meet: sum |terms| of the elements new at N,
    // relative to the largest computed element of the component (at N <= 48 that is the
    // engine's block maximum, compare the growth printed above)
    let (elems, ext) = (&both[0].1, &exts[0]);
    for (ki, k) in KS.iter().enumerate() {
        let top = ext.value[ki].iter().fold(0.0f64, |m, v| m.max(v.0.abs()));
        for &n in &ns_ext {
            let g = elems
                .iter()
                .zip(&ext.abs[ki])
                .filter(|(e, _)| e.0.max(e.1) == n - 1)
                .fold(0.0f64, |m, (_, a)| m.max(*a));
            eprintln!(
                "d=2 l=1 theta=2 first k={k} N={n}: sum|terms|/max (extended) = {:.1e}",
                g / top
            );
        }
    }
    let c = case(2, 2, 1.0);
    check(
        &measure(&c, &[(Order::First, elements(&[24, 48], true))], &[24, 48]),
        "d=2 l=2 first",
    );
    let s = case(3, 1, 2.0);
    let n3 = [24, 32, 40, 48];
    check(
        &measure(&s, &[(Order::First, elements(&n3, false))], &n3),
        "d=3 l=1 first",
    );
    let s0 = case(3, 0, 1.0);
    check(&one(&s0, Order::Second, 48), "d=3 l=0 second");
    for n in [64, 96] {
        eprintln!(
            "N = {n}: rules off by {:.2} x 2n eps at most",
            rule_errors(n)
        );
    }
}

/// Condition numbers of the assembled blocks (first-Sonine chi, alpha = 0.5) at N = 16..48
/// (d = 3 up to 32): Lambda^(l) = A + (zeta0/2) D, the collision part A (singular for l = 1:
/// momentum) and the drift D, with the smallest singular value of Lambda and the smallest
/// |eigenvalue| of Lambda, which say whether a large condition number comes from an eigenvalue
/// near zero (the spectrum) or from non-normality. Ignored (about a minute); part of the study.
#[test]
#[ignore]
fn condition_of_the_blocks() {
    for (d, l, theta) in [(2, 1, 2.0), (2, 2, 1.0), (3, 1, 2.0)] {
        for n in [16, 24, 32, 40, 48] {
            if d == 3 && n > 32 {
                continue;
            }
            let mut req = AssemblyRequest::first_sonine(d, 0.5, &[l], n).unwrap();
            req.theta = theta;
            let asm = assemble(&req, &GaussEngine::default()).unwrap();
            let b = &asm.blocks[0];
            let lam = nalgebra::DMatrix::from_fn(n, n, |i, j| b.lambda[(i, j)]);
            let sv = lam.singular_values();
            let ev = lam.complex_eigenvalues();
            let emin = ev.iter().fold(f64::INFINITY, |m, z| m.min(z.norm()));
            let emax = ev.iter().fold(0.0f64, |m, z| m.max(z.norm()));
            // sensitivity of a transport-like observable to element errors at the measured
            // level: x = Lambda^(-1) e_j with j the source function (heat flux n = 1 for
            // l = 1, shear n = 0 for l = 2), observable x_j; Lambda perturbed by
            // 1e-14 max|Lambda| times a fixed pseudo-random sign pattern (three patterns)
            let j = if l == 1 { 1 } else { 0 };
            let top = lam.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let mut e = nalgebra::DVector::zeros(n);
            e[j] = 1.0;
            let x = lam.clone().lu().solve(&e).unwrap();
            // (a) absolute errors 1e-14 max|Lambda|, (b) element-wise relative errors
            // 1e-13 |Lambda_ij| (the two ends of the measured error pattern)
            let (mut da, mut db): (f64, f64) = (0.0, 0.0);
            let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
            for _ in 0..3 {
                let mut signs = Vec::with_capacity(n * n);
                for _ in 0..n * n {
                    seed = seed
                        .wrapping_mul(6_364_136_223_846_793_005)
                        .wrapping_add(1_442_695_040_888_963_407);
                    signs.push(if seed >> 63 == 1 { 1.0 } else { -1.0 });
                }
                let pa = nalgebra::DMatrix::from_fn(n, n, |r, c| 1e-14 * top * signs[r * n + c]);
                let pb = nalgebra::DMatrix::from_fn(n, n, |r, c| {
                    1e-13 * lam[(r, c)].abs() * signs[r * n + c]
                });
                let xa = (&lam + pa).lu().solve(&e).unwrap();
                let xb = (&lam + pb).lu().solve(&e).unwrap();
                da = da.max(((xa[j] - x[j]) / x[j]).abs());
                db = db.max(((xb[j] - x[j]) / x[j]).abs());
            }
            eprintln!(
                "d={d} l={l} alpha=0.5 theta={theta} N={n}: observable x_{j} moves by {da:.1e} \
                 (errors 1e-14 max) or {db:.1e} (errors 1e-13 element-wise)"
            );
            eprintln!(
                "d={d} l={l} alpha=0.5 theta={theta} N={n}: cond(Lambda) = {:.2e} \
                 (sigma {:.2e}..{:.2e}, |eigenvalue| {:.2e}..{:.2e}), cond(A) = {:.2e}, \
                 cond(D) = {:.2e}",
                condition(&b.lambda),
                sv.min(),
                sv.max(),
                emin,
                emax,
                condition(&b.collision),
                condition(&b.drift)
            );
        }
    }
}
