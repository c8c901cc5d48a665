//! The inelastic Maxwell model (IMM) as an exact test of the spectral pipeline (docs/theory.md
//! section 13): with the Maxwell kernel in the exact Gauss engine and the reference
//! chi = M (1 + a2 S2) with the exact IMM a2 and zeta0, the Green-Kubo solves of `transport` must
//! give the closed forms of `references::maxwell` to rounding at every basis size (1e-12, or the
//! solve's rounding floor of docs/verdicts.md where that is larger; measured deviations in
//! docs/theory.md section 13.8), because the IMM
//! blocks are lower triangular and kappa*, mu*, eta* only see their leading 2 x 2 (1 x 1) parts.
//! This tests the Gauss engine's kernel-independent parts (coordinates, zonal functions, gain and
//! loss bookkeeping, prefactors), the source and observable projections, the momentum projection
//! and deflation, the shifts, the mu* formula and the reductions by kappa~0, eta~0, at alpha < 1.

mod common;

use sonine::collision::gauss::GaussEngine;
use sonine::collision::{assemble, AssemblyRequest, Interaction};
use sonine::model::reference::ReferenceState;
use sonine::references::maxwell::{critical_alpha, maxwell};
use sonine::spectrum::condition_number;
use sonine::transport::{evaluate, solves, Coefficient, Quantities};
use sonine::verdict::ROUNDING_PER_CONDITION;

fn imm_assembly(
    d: usize,
    alpha: f64,
    n: usize,
    blocks: &[usize],
) -> (sonine::collision::Assembly, ReferenceState) {
    let cf = maxwell(d, alpha).unwrap();
    let refs = ReferenceState::custom(d, alpha, vec![cf.a2], cf.zeta0).unwrap();
    let req = AssemblyRequest {
        d,
        alpha,
        reference: refs.clone(),
        blocks: blocks.to_vec(),
        basis: n,
        theta: 1.0,
    };
    let engine = GaussEngine::with_interaction(Interaction::maxwell(d).unwrap());
    (assemble(&req, &engine).unwrap(), refs)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Ten alphas above the divergence of kappa*, mu* (alpha_c = 1/9 for d = 3, 1/3 for d = 2).
fn alphas(d: usize) -> Vec<f64> {
    let lo = critical_alpha(d).unwrap() + 0.05;
    (0..10).map(|i| lo + (1.0 - lo) * i as f64 / 9.0).collect()
}

#[test]
fn spectral_coefficients_equal_the_closed_forms_at_every_basis_size() {
    let mut worst = 0.0f64;
    let mut failures = Vec::new();
    let (mut worst_ratio, mut worst_small) = (0.0f64, 0.0f64);
    for d in [2usize, 3] {
        for &alpha in &alphas(d) {
            let cf = maxwell(d, alpha).unwrap();
            let (asm, refs) = imm_assembly(d, alpha, 16, &[1, 2]);
            for n in [2usize, 4, 8, 16] {
                let sub = asm.truncate(n).unwrap();
                let [k, m, e] = solves(&sub, &refs, &Quantities::ALL).unwrap();
                // the rounding floor of the solves (docs/verdicts.md): condition x 1e-14
                // of the full-size matrices `solves` inverts (evaluate solves the closed leading
                // problem, whose condition is smaller); at alpha = 1 the undeflated l = 1 block
                // is singular and evaluate's (deflated) condition stands in
                let ev = evaluate(&sub, &refs, &Quantities::ALL, None).unwrap();
                let cond = |a: &faer::Mat<f64>, shift: f64| {
                    let m = faer::Mat::from_fn(a.nrows(), a.ncols(), |i, j| {
                        a[(i, j)] + if i == j { shift } else { 0.0 }
                    });
                    condition_number(&m).unwrap_or(f64::INFINITY)
                };
                let (b1, b2) = (&sub.block(1).unwrap().lambda, &sub.block(2).unwrap().lambda);
                let z = sub.zeta0;
                let full1 = if alpha < 1.0 {
                    cond(b1, 0.5 * z).max(cond(b1, 0.0))
                } else {
                    0.0
                };
                let floor1 =
                    ev.diagnostics.solve_condition_l1.unwrap().max(full1) * ROUNDING_PER_CONDITION;
                let floor2 = ev
                    .diagnostics
                    .solve_condition_l2
                    .unwrap()
                    .max(cond(b2, -0.5 * z))
                    * ROUNDING_PER_CONDITION;
                let dev = [
                    rel(k.unwrap(), cf.kappa_star.unwrap()),
                    rel(m.unwrap(), cf.mu_star.unwrap()),
                    rel(e.unwrap(), cf.eta_star),
                ];
                // mu* vanishes at alpha = 1: compare it absolutely there
                let dev_mu = if alpha == 1.0 {
                    m.unwrap().abs()
                } else {
                    dev[1]
                };
                for (what, x, floor) in [
                    ("kappa", dev[0], floor1),
                    ("mu", dev_mu, floor1),
                    ("eta", dev[2], floor2),
                ] {
                    // 1e-12, or the solve's own rounding floor where its condition is larger
                    worst_ratio = worst_ratio.max(x / floor.max(1e-12));
                    if x >= floor.max(1e-12) {
                        failures.push(format!(
                            "d {d} alpha {alpha} N {n} {what}: deviation {x:e} ({k:?}, {m:?}, {e:?} vs {cf:?})"
                        ));
                    }
                    worst = worst.max(x);
                }
                eprintln!(
                    "d {d} alpha {alpha:.4} N {n:2}: kappa* {:.1e} mu* {:.1e} eta* {:.1e}, floors {floor1:.1e} {floor2:.1e}",
                    dev[0], dev_mu, dev[2]
                );
                if n <= 4 {
                    worst_small = worst_small.max(dev[0].max(dev_mu).max(dev[2]));
                }
            }
        }
    }
    eprintln!(
        "IMM: largest relative deviation of kappa*, mu*, eta* from the closed forms: {worst:e}"
    );
    eprintln!("IMM: N <= 4: {worst_small:e}; largest deviation / max(1e-12, rounding floor): {worst_ratio:e}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_cooling_rate_and_a2_are_the_models_own() {
    // zeta0 = -(2/d) int c^2 J[chi, chi] is fixed by <c^2> for the IMM, and the c^4 moment of the
    // HCS equation holds with the exact a2: the l = 0 rows 1 and 2 of the collision tensor.
    // Checked through the l = 0 block: the bilinear collision part A^(0) applied to chi's own
    // coefficients gives 2 J[chi, chi] (both orderings), so row 1 (phi_1 ~ c^2 - d/2) carries zeta0
    // and row 2 the c^4 balance.
    use sonine::model::reference::sonine_to_basis;
    for d in [2usize, 3] {
        for alpha in [0.2, 0.5, 0.9] {
            let cf = maxwell(d, alpha).unwrap();
            let (asm, _) = imm_assembly(d, alpha, 3, &[0]);
            let b = asm.block(0).unwrap();
            // chi in trial coefficients: x_0 = sigma_0, x_2 = a2 sigma_2 (M S_k = sigma_k psi_k0)
            let x = [sonine_to_basis(d, 0), 0.0, cf.a2 * sonine_to_basis(d, 2)];
            // J[chi, chi] in test coefficients: (1/2) A^(0) x; the HCS equation says
            // J[chi, chi] = (zeta0/2) div(c chi), whose test coefficients are -(zeta0/2) D x.
            for row in 0..3 {
                let jchi: f64 = 0.5 * (0..3).map(|j| b.collision[(row, j)] * x[j]).sum::<f64>();
                let drift: f64 =
                    -0.5 * cf.zeta0 * (0..3).map(|j| b.drift[(row, j)] * x[j]).sum::<f64>();
                let scale = 0.5 * cf.zeta0 * 8.0;
                assert!(
                    (jchi - drift).abs() < 1e-13 * scale.max(1e-3),
                    "d {d} alpha {alpha} row {row}: {jchi} vs {drift}"
                );
            }
        }
    }
}

/// `evaluate`, plateau test included, gives the closed forms at every basis size above alpha_c.
/// At N > 2 the triangular l = 1 block has higher modes slower than -zeta0/2 at strong
/// dissipation (d = 3, alpha = 0.2: kappa* = 37.7 exists), which the source and Sigma_z do not
/// couple to: the plateau test and the solves are those of the closed leading sub-block (docs/theory.md
/// section 13.6), and below alpha_c the coupled
/// heat-flux mode itself crosses the bound, so there is no value, with the reason.
#[test]
fn evaluate_gives_the_closed_forms_at_every_basis_size_and_no_value_below_alpha_c() {
    for d in [2usize, 3] {
        for &alpha in &alphas(d) {
            let cf = maxwell(d, alpha).unwrap();
            let (asm, refs) = imm_assembly(d, alpha, 16, &[1, 2]);
            for n in [2usize, 8, 16] {
                let sub = asm.truncate(n).unwrap();
                let ev = evaluate(&sub, &refs, &Quantities::ALL, None).unwrap();
                let floor = |c: Option<f64>| (c.unwrap() * ROUNDING_PER_CONDITION).max(1e-12);
                let k = ev.kappa.as_ref().unwrap().value();
                let e = ev.eta.as_ref().unwrap().value();
                assert!(
                    k.is_some() && e.is_some(),
                    "d {d} alpha {alpha} N {n}: no value ({:?}, {:?})",
                    ev.kappa,
                    ev.eta
                );
                let dk = rel(k.unwrap(), cf.kappa_star.unwrap());
                assert!(
                    dk < floor(ev.diagnostics.solve_condition_l1),
                    "d {d} alpha {alpha} N {n}: kappa* off by {dk:e}"
                );
                let de = rel(e.unwrap(), cf.eta_star);
                assert!(
                    de < floor(ev.diagnostics.solve_condition_l2),
                    "d {d} alpha {alpha} N {n}: eta* off by {de:e}"
                );
                // the margin is the coupled heat-flux mode's: -zeta0/2 - (-(nu_kappa - 3 zeta/2))
                assert!(ev.margins.kappa.unwrap() > 0.0);
            }
        }
        // below the divergence: the heat-flux eigenvalue crosses -zeta0/2 and `evaluate` says why
        let ac = critical_alpha(d).unwrap();
        for alpha in [0.5 * ac, 0.9 * ac] {
            let cf = maxwell(d, alpha).unwrap();
            assert!(cf.kappa_star.is_none() && cf.mu_star.is_none());
            for n in [2usize, 8] {
                let (asm, refs) = imm_assembly(d, alpha, n, &[1, 2]);
                let ev = evaluate(&asm, &refs, &Quantities::ALL, None).unwrap();
                match ev.kappa.as_ref().unwrap() {
                    Coefficient::NoPlateau { reason, .. } => assert!(reason.contains("plateau")),
                    other => panic!("d {d} alpha {alpha}: expected no plateau, got {other:?}"),
                }
                assert!(ev.mu.as_ref().unwrap().value().is_none());
                // eta* exists at every alpha
                let e = ev.eta.as_ref().unwrap().value().unwrap();
                assert!(rel(e, cf.eta_star) < 1e-12);
            }
        }
    }
}

#[test]
fn the_maxwell_blocks_are_lower_triangular() {
    for d in [2usize, 3] {
        let (asm, _) = imm_assembly(d, 0.6, 8, &[0, 1, 2]);
        for b in &asm.blocks {
            let big = (0..8)
                .flat_map(|i| (0..8).map(move |j| (i, j)))
                .map(|(i, j)| b.collision[(i, j)].abs())
                .fold(0.0, f64::max);
            for i in 0..8 {
                for j in i + 1..8 {
                    assert!(
                        b.collision[(i, j)].abs() < 1e-13 * big,
                        "d {d} l {} ({i}, {j}) = {:e}",
                        b.l,
                        b.collision[(i, j)]
                    );
                }
            }
        }
    }
}

/// `sonine transport --model maxwell` (the library's report with `Kernel::Maxwell`): the default
/// study around the exact a2, zeta0 gives the closed forms within its total bar, that bar is at
/// the solves' rounding level (at most 1e-8 relative: condition numbers up to about 1e5, measured
/// 3e-9 for mu* at d = 3, alpha = 0.7; the reference part is exactly zero, since only a2 enters),
/// and the row carries
/// the closed forms it must equal. Where the closed form has no kappa*, mu* (alpha <= (4-d)/(3d))
/// the report gives none. Bad input: an unknown model is a one-line error naming the models, and
/// the Maxwell model refuses another reference.
#[test]
fn report_with_the_maxwell_kernel_gives_the_closed_forms() {
    use sonine::collision::Kernel;
    use sonine::report::{transport_report, Cache, TransportRequest};
    use sonine::transport::Quantity;
    for (d, alphas) in [(3usize, vec![0.5, 0.7, 0.9, 1.0]), (2, vec![0.7, 0.9])] {
        let mut req = TransportRequest::new(d, alphas);
        req.kernel = Kernel::Maxwell;
        req.cache = Cache::Memory;
        let rep = transport_report(&req, &|| {}).unwrap();
        for row in &rep.rows {
            let cf = row.maxwell.as_ref().expect("closed forms in the row");
            assert_eq!(cf.a2, row.a2);
            for (q, want) in [
                (Quantity::Kappa, cf.kappa_star.unwrap()),
                (Quantity::Mu, cf.mu_star.unwrap()),
                (Quantity::Eta, cf.eta_star),
            ] {
                let c = row.coefficient(q).unwrap();
                let (x, e) = (c.value.unwrap(), c.error.unwrap());
                assert!(
                    (x - want).abs() <= e.max(1e-12 * want.abs()),
                    "d = {d}, alpha = {}: {q:?} {x} +- {e} against {want}",
                    row.alpha
                );
                assert!(
                    e <= 1e-8 * want.abs().max(1.0),
                    "d = {d}, alpha = {}: {q:?} bar {e}",
                    row.alpha
                );
                assert_eq!(
                    c.uncertainty.as_ref().unwrap().reference.unwrap().get(),
                    0.0
                );
            }
        }
    }
    let mut req = TransportRequest::new(3, vec![0.05]);
    req.kernel = Kernel::Maxwell;
    req.cache = Cache::Memory;
    let rep = transport_report(&req, &|| {}).unwrap();
    assert!(rep.rows[0].maxwell.as_ref().unwrap().kappa_star.is_none());
    for q in [Quantity::Kappa, Quantity::Mu] {
        let c = rep.rows[0].coefficient(q).unwrap();
        assert!(c.value.is_none());
        // "none" with the physical reason first
        assert!(c.reason.starts_with("no kappa*, mu*"), "{}", c.reason);
        assert!(c.reason.contains("diverges"), "{}", c.reason);
    }
    let e = "nope".parse::<Kernel>().unwrap_err().to_string();
    assert!(
        e.contains("hard-spheres") && e.contains("maxwell") && !e.contains('\n'),
        "{e}"
    );
    let mut req = TransportRequest::new(3, vec![0.5]);
    req.kernel = Kernel::Maxwell;
    req.reference = "sonine1".parse().unwrap();
    assert!(req
        .validate()
        .unwrap_err()
        .to_string()
        .contains("--model maxwell"));
}

/// The HCS study with the Maxwell kernel (`sonine hcs --model maxwell`): a2 and zeta0 are the
/// closed forms at every K (triangular moment equations; to 1e-9 relative: the Newton solution
/// of the Gauss-assembled quadratic equations, measured 8.4e-11 at d = 2, alpha = 0.3 where
/// a2 = 1.16), and a_k with k >= s(alpha) (the
/// algebraic tail F ~ c^(-d-2s)) has no value, with the reason, although the truncated
/// equations give a number: d = 2, alpha = 0.3 has s = 2.68, so a3 does not exist; at d = 3,
/// alpha = 0.7 (s = 8.2) a2 and a3 both do.
#[test]
fn hcs_study_gives_no_coefficient_beyond_the_tail_exponent() {
    use sonine::collision::Kernel;
    use sonine::hcs::{study_with_kernel, HcsQuantity};
    use sonine::references::maxwell::tail_exponent;
    use sonine::verdict::Status;
    for (d, alpha, a3_exists) in [(2usize, 0.3, false), (3, 0.7, true), (3, 0.3, true)] {
        let s = tail_exponent(d, alpha).unwrap().unwrap();
        assert_eq!(a3_exists, s > 3.0, "d = {d}, alpha = {alpha}: s = {s}");
        let cf = maxwell(d, alpha).unwrap();
        let st = study_with_kernel(d, alpha, 6, 1.0, Kernel::Maxwell).unwrap();
        let get = |q: HcsQuantity| {
            st.verdict
                .verdicts
                .iter()
                .find(|v| v.quantity == q)
                .unwrap()
        };
        let a2 = get(HcsQuantity::A(2));
        assert!(
            rel(a2.value.unwrap(), cf.a2) < 1e-9,
            "{a2:?} against {}",
            cf.a2
        );
        let z = get(HcsQuantity::Zeta0);
        assert!(
            rel(z.value.unwrap(), cf.zeta0) < 1e-9,
            "{z:?} against {}",
            cf.zeta0
        );
        let a3 = get(HcsQuantity::A(3));
        if a3_exists {
            assert!(a3.value.is_some(), "{a3:?}");
        } else {
            assert_eq!(a3.status, Status::Absent);
            assert!(
                a3.value.is_none() && a3.reason.contains("algebraic tail"),
                "{a3:?}"
            );
            // the truncated equations do give a number: the verdict, not the solver, withholds it
            assert!(st.by_terms.last().unwrap().a3.is_some());
        }
    }
}

/// The Monte Carlo engine with the Maxwell kernel estimates the same elements as the exact Gauss
/// engine with it (two methods, one kernel): 6 blocks (d = 2, 3; l = 0, 1, 2) x 2 Sonine
/// components x 9 elements at N = 3, alpha = 0.5, each within 4 standard errors (+1e-12) of the
/// Gauss value, with an rms deviation/error near 1; the Maxwell blocks' upper triangle, zero for
/// the Gauss engine, is zero within the bars too. Fixed seeds (deterministic); a correct engine
/// fails 4 errors with probability about 1e-2 over the ~100 statistical elements.
#[test]
fn monte_carlo_with_the_maxwell_kernel_agrees_with_gauss() {
    use sonine::collision::montecarlo::MonteCarloEngine;
    use sonine::collision::{BlockSpec, CollisionEngine};
    let alpha = 0.5;
    let (mut sum_z2, mut count) = (0.0, 0usize);
    for d in [2usize, 3] {
        let imm = Interaction::maxwell(d).unwrap();
        for l in 0..=2usize {
            let s = BlockSpec::new(d, l, 0.5 * (1.0 + alpha), 1.0, 3, 1.0).unwrap();
            let chi = [0usize, 2];
            let (exact, _) = GaussEngine::with_interaction(imm)
                .components(&s, &chi)
                .unwrap();
            let mc = MonteCarloEngine {
                samples: 200_000,
                seed: 11 + (3 * d + l) as u64,
                interaction: imm,
            };
            assert_eq!(mc.name(), "montecarlo:maxwell");
            let (est, _) = mc.components(&s, &chi).unwrap();
            for (m, x) in est.iter().zip(&exact) {
                let err = m.first_err.as_ref().unwrap();
                for i in 0..3 {
                    for j in 0..3 {
                        let v = m.first[(i, j)] + m.second[(i, j)];
                        let g = x.first[(i, j)] + x.second[(i, j)];
                        let e = err[(i, j)];
                        assert!(
                            (v - g).abs() <= 4.0 * e + 1e-12,
                            "d {d} l {l} k {} ({i},{j}): {v} +- {e} against Gauss {g}",
                            m.k
                        );
                        if e > 1e-13 {
                            sum_z2 += ((v - g) / e).powi(2);
                            count += 1;
                        }
                    }
                }
            }
        }
    }
    let rms = (sum_z2 / count as f64).sqrt();
    eprintln!("IMM Monte Carlo against Gauss: {count} elements, rms deviation/error {rms:.3}");
    assert!(count > 60, "{count}");
    assert!((0.6..1.4).contains(&rms), "rms deviation/error {rms}");
}

/// `transport --model maxwell --engine montecarlo --basis 4`: the statistical pipeline (batches
/// of the Monte Carlo engine with the Maxwell kernel, Green-Kubo solves, batch statistics) gives
/// the closed forms within 3 of its standard errors at d = 3, alpha = 0.7, with the closed forms in
/// the row. The Monte Carlo blocks are not triangular (their upper triangle is noise), so the
/// full plateau test applies.
#[test]
fn report_with_the_maxwell_kernel_and_the_monte_carlo_engine() {
    use sonine::collision::Kernel;
    use sonine::report::{transport_report, Basis, Cache, EngineSpec, TransportRequest};
    use sonine::transport::Quantity;
    let mut req = TransportRequest::new(3, vec![0.7]);
    req.kernel = Kernel::Maxwell;
    req.cache = Cache::Memory;
    req.basis = Basis::Fixed { n: 4, theta: 1.0 };
    req.engine = EngineSpec::MonteCarlo {
        samples: 400_000,
        batches: 8,
        seed: 3,
    };
    req.reference_part = false;
    let rep = transport_report(&req, &|| {}).unwrap();
    let row = &rep.rows[0];
    assert_eq!(row.engine, "montecarlo:maxwell");
    let cf = row.maxwell.as_ref().unwrap();
    for (q, want) in [
        (Quantity::Kappa, cf.kappa_star.unwrap()),
        (Quantity::Mu, cf.mu_star.unwrap()),
        (Quantity::Eta, cf.eta_star),
    ] {
        let c = row.coefficient(q).unwrap();
        let (x, e) = (c.value.unwrap(), c.error.unwrap());
        assert!(e > 0.0 && e < 0.05 * want, "{q:?}: bar {e}");
        assert!(
            (x - want).abs() <= 3.0 * e,
            "{q:?}: {x} +- {e} against {want}"
        );
    }
}

/// `spectrum --model maxwell` and `modes --model maxwell`: the exact IMM reference (printed as
/// `maxwell-exact`) and the Maxwell engine. The l = 1 block's momentum eigenvalue is +zeta0/2, the
/// l = 2 block has the exact shear eigenvalue -(nu_eta - zeta) of docs/theory.md 13.3, and the
/// l = 0 block, with the temperature term of the rate nu ~ T^(1/2) (section 13.8), has the density
/// 0 and the temperature -zeta0/2, at theta = 1 and 2, to 1e-10. Bad input (unknown model,
/// another reference) is a one-line error.
#[test]
fn spectrum_and_modes_take_the_maxwell_model() {
    for (d, alpha, theta) in [
        (3usize, 0.5, "1"),
        (3, 0.5, "2"),
        (2, 0.7, "1"),
        (2, 0.3, "1.5"),
    ] {
        let cf = maxwell(d, alpha).unwrap();
        let (ds, als) = (d.to_string(), alpha.to_string());
        let out = common::sonine_ok(
            &[
                "spectrum", "--dim", &ds, "--alpha", &als, "--basis", "6", "--theta", theta,
                "--model", "maxwell", "--json",
            ],
            &[],
        );
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["engine"], "gauss:maxwell");
        assert_eq!(v["reference"], "maxwell-exact");
        let z = v["zeta0"].as_f64().unwrap();
        assert!(rel(z, cf.zeta0) < 1e-14);
        let nu0 = cf.zeta0 / cf.zeta_star;
        let shear = (cf.zeta_star - cf.nu_eta_star) * nu0;
        let eig = |l: usize| -> Vec<[f64; 2]> {
            let b = v["blocks"]
                .as_array()
                .unwrap()
                .iter()
                .find(|b| b["l"] == l)
                .unwrap();
            serde_json::from_value(b["eigenvalues"].clone()).unwrap()
        };
        let near = |l: usize, x: f64| {
            eig(l)
                .iter()
                .map(|e| (e[0] - x).abs() + e[1].abs())
                .fold(f64::INFINITY, f64::min)
        };
        let what = format!("d {d} alpha {alpha} theta {theta}");
        assert!(near(0, 0.0) < 1e-10, "{what}: density {:?}", eig(0));
        assert!(
            near(0, -0.5 * z) < 1e-10,
            "{what}: temperature {:?}",
            eig(0)
        );
        assert!(near(1, 0.5 * z) < 1e-10, "{what}: momentum");
        assert!(
            near(2, shear) < 1e-10,
            "{what}: shear {shear}: {:?}",
            eig(2)
        );
    }
    let txt = common::sonine_ok(
        &[
            "modes", "--dim", "3", "--alpha", "0.7", "--model", "maxwell", "--basis", "4",
            "--lmax", "3",
        ],
        &[],
    );
    assert!(txt.contains("reference = maxwell-exact"), "{txt}");
    for args in [
        &["spectrum", "--model", "soft"][..],
        &["spectrum", "--model", "maxwell", "--reference", "hcs:4"][..],
        &["modes", "--model", "maxwell", "--reference", "hcs:4"][..],
    ] {
        common::assert_one_line_error(common::SONINE, args);
    }
}
