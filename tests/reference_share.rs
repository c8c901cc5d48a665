//! Kind: exact identities and an independent route. The reference's share of the error
//! (src/reference_share.rs): the component assembly is linear in chi's Sonine coefficients, so
//! the block around any reference state built from one quadrature of its components must equal
//! the block assembled directly around that state (a separate quadrature with its own orders);
//! the values around hcs:K in the share must equal `transport` at the same (theta, N) with
//! `--reference hcs:K` (the direct route); at alpha = 1 every reference state is the Maxwellian,
//! so the spread vanishes; and the share is reported apart from the truncation bar.

use sonine::collision::gauss::GaussEngine;
use sonine::collision::tabulation::{ComponentPool, Components};
use sonine::collision::{assemble, AssemblyRequest};
use sonine::convergence::{auto_pooled, AutoOptions};
use sonine::model::reference::{ReferenceSpec, ReferenceState};
use sonine::reference_share::{indices, reference_set, reference_share};
use sonine::transport::{transport, Quantities, Quantity};

fn max_rel_diff(a: &faer::Mat<f64>, b: &faer::Mat<f64>) -> f64 {
    let mut big = 0.0f64;
    let mut diff = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            big = big.max(a[(i, j)].abs());
            diff = diff.max((a[(i, j)] - b[(i, j)]).abs());
        }
    }
    diff / big
}

#[test]
fn components_combine_to_the_direct_block_of_every_reference() {
    let engine = GaussEngine::default();
    for &(d, alpha, theta) in &[(3usize, 0.5f64, 2.0f64), (2, 0.7, 1.0)] {
        let refs = [
            ReferenceState::first_sonine(d, alpha).unwrap(),
            sonine::hcs::reference_state(&ReferenceSpec::Hcs { terms: 4 }, d, alpha).unwrap(),
        ];
        let c = Components::new(
            None,
            d,
            alpha,
            &[1, 2],
            10,
            theta,
            1.0,
            &[0, 2, 3, 4],
            &engine,
        )
        .unwrap();
        for r in &refs {
            for n in [6usize, 10] {
                let direct = assemble(
                    &AssemblyRequest {
                        d,
                        alpha,
                        reference: r.clone(),
                        blocks: vec![1, 2],
                        basis: n,
                        theta,
                    },
                    &engine,
                )
                .unwrap();
                let combined = c.assemble(r, &[1, 2], n).unwrap();
                for l in [1usize, 2] {
                    let e = max_rel_diff(
                        &direct.block(l).unwrap().lambda,
                        &combined.block(l).unwrap().lambda,
                    );
                    assert!(e < 1e-12, "d = {d}, l = {l}, n = {n}: {e:e}");
                }
            }
        }
        // a reference with an index outside the components is refused
        let k6 = sonine::hcs::reference_state(&ReferenceSpec::Hcs { terms: 6 }, d, alpha).unwrap();
        assert!(c.assemble(&k6, &[1], 6).is_err());
    }
}

#[test]
fn share_values_equal_the_direct_route_and_vanish_at_alpha_one() {
    let engine = GaussEngine::default();
    let q = Quantities::ALL;
    for &(d, alpha) in &[(3usize, 0.9f64), (2, 0.5), (3, 1.0)] {
        let main = ReferenceState::first_sonine(d, alpha).unwrap();
        let (set, trusted) = reference_set(&main, &ReferenceSpec::FirstSonine).unwrap();
        assert!(set.len() >= 2, "at least sonine1 and one hcs:K");
        let mut pool = ComponentPool::new(&indices(&set));
        let st = auto_pooled(&main, &q, &AutoOptions::default(), &engine, &mut pool).unwrap();
        let shares = reference_share(&set, &trusted, &st.verdicts, &mut pool, &engine).unwrap();
        assert_eq!(shares.len(), 3);
        for sh in &shares {
            // the main reference's value is the verdict's Galerkin value at its window end
            let v = st.verdict(sh.quantity).unwrap();
            let first = sh.values[0].value.unwrap();
            if v.window.map(|w| w[1]) == Some(sh.basis) {
                if let Some(g) = v.galerkin {
                    assert!(
                        (first - g).abs() <= 1e-10 * g.abs().max(1.0),
                        "{first} vs {g}"
                    );
                }
            }
            // every other state against a direct transport run at the same truncation
            for rv in &sh.values[1..] {
                let spec: ReferenceSpec = rv.reference.parse().unwrap();
                let r = sonine::hcs::reference_state(&spec, d, alpha).unwrap();
                let only = Quantities {
                    kappa: sh.quantity == Quantity::Kappa,
                    mu: sh.quantity == Quantity::Mu,
                    eta: sh.quantity == Quantity::Eta,
                };
                let t = transport(&r, sh.basis, sh.theta, &only, None, &engine).unwrap();
                let direct = t
                    .raw
                    .coefficient(sh.quantity)
                    .and_then(|c| c.value())
                    .unwrap();
                let x = rv.value.unwrap();
                assert!(
                    (x - direct).abs() <= 1e-10 * direct.abs().max(1.0),
                    "d = {d}, alpha = {alpha}, {}: {x} vs {direct}",
                    rv.reference
                );
            }
            let spread = sh.spread.unwrap();
            if alpha == 1.0 {
                assert!(spread <= 1e-12, "elastic spread {spread:e}");
            } else {
                assert!(spread > 0.0);
            }
        }
    }
}

#[test]
fn cli_table_and_json_show_both_error_parts() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sonine"))
        .args(["transport", "--dim", "3", "--alpha", "0.9", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let row = &v[0];
    for k in ["kappa", "mu", "eta"] {
        let trunc = row[format!("{k}_star_err")].as_f64().unwrap();
        let refe = row[format!("{k}_star_ref_err")].as_f64().unwrap();
        assert!(trunc > 0.0 && refe > 0.0);
        assert_eq!(row["reference_share"][k]["spread"].as_f64().unwrap(), refe);
    }
    // at alpha = 0.9 the HCS study trusts its K window: the set is larger than sonine1 + hcs:2
    let trusted = row["reference_share"]["kappa"]["hcs_trusted"]
        .as_array()
        .unwrap();
    assert!(!trusted.is_empty());
    let table = std::process::Command::new(env!("CARGO_BIN_EXE_sonine"))
        .args(["transport", "--dim", "3", "--alpha", "0.9"])
        .output()
        .unwrap();
    let text = String::from_utf8(table.stdout).unwrap();
    assert!(text.contains("ref +- "), "{text}");
    let skip = std::process::Command::new(env!("CARGO_BIN_EXE_sonine"))
        .args([
            "transport",
            "--alpha",
            "0.9",
            "--no-reference-share",
            "--json",
        ])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&skip.stdout).unwrap();
    assert!(v[0]["kappa_star_ref_err"].is_null());
}
