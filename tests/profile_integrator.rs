//! The profile integrator (exact and closed forms): the Dormand-Prince order conditions
//! enumerated from the rooted trees; the harmonic oscillator, y' = -2 t y^2, a blow-up, and a
//! final step clipped to the rounding of t1. No value in this file was taken from this code's
//! output.

use sonine::ode::{self, Options, Termination, A, B, BHAT, C};

// ---------------------------------------------------------------- integrator

/// A rooted tree as its list of subtrees.
#[derive(Clone, Debug)]
struct Tree(Vec<Tree>);

impl Tree {
    fn order(&self) -> usize {
        1 + self.0.iter().map(Tree::order).sum::<usize>()
    }
    fn gamma(&self) -> f64 {
        self.order() as f64 * self.0.iter().map(Tree::gamma).product::<f64>()
    }
    /// Stage vector g_i(t) = prod over subtrees u of sum_j a_ij g_j(u).
    fn weights(&self) -> [f64; 7] {
        let mut v = [1.0; 7];
        for u in &self.0 {
            let gu = u.weights();
            for (i, vi) in v.iter_mut().enumerate() {
                *vi *= (0..6).map(|j| A[i][j] * gu[j]).sum::<f64>();
            }
        }
        v
    }
}

/// All rooted trees with n nodes (each once), as multisets of smaller trees.
fn trees(n: usize) -> Vec<Tree> {
    let mut by_order: Vec<Vec<Tree>> = vec![vec![], vec![Tree(vec![])]];
    for k in 2..=n {
        let mut out = Vec::new();
        fn rec(
            rem: usize,
            max: (usize, usize),
            cur: &mut Vec<Tree>,
            by: &[Vec<Tree>],
            out: &mut Vec<Tree>,
        ) {
            if rem == 0 {
                out.push(Tree(cur.clone()));
                return;
            }
            for size in (1..=rem.min(max.0)).rev() {
                for idx in 0..by[size].len() {
                    if (size, idx) > max {
                        continue;
                    }
                    cur.push(by[size][idx].clone());
                    rec(rem - size, (size, idx), cur, by, out);
                    cur.pop();
                }
            }
        }
        rec(
            k - 1,
            (k - 1, usize::MAX),
            &mut Vec::new(),
            &by_order,
            &mut out,
        );
        by_order.push(out);
    }
    by_order.swap_remove(n)
}

#[test]
fn dormand_prince_tableau_satisfies_its_order_conditions() {
    let counts: Vec<usize> = (1..=5).map(|n| trees(n).len()).collect();
    assert_eq!(counts, vec![1, 1, 2, 4, 9]);
    for (i, row) in A.iter().enumerate() {
        assert!((row.iter().sum::<f64>() - C[i]).abs() < 1e-15, "row {i}");
    }
    let phi = |b: &[f64; 7], t: &Tree| -> f64 {
        let g = t.weights();
        (0..7).map(|i| b[i] * g[i]).sum()
    };
    for n in 1..=5 {
        for t in trees(n) {
            let r = phi(&B, &t) - 1.0 / t.gamma();
            assert!(r.abs() < 1e-14, "b, order {n}, {t:?}: {r:e}");
            if n <= 4 {
                let r = phi(&BHAT, &t) - 1.0 / t.gamma();
                assert!(r.abs() < 1e-14, "bhat, order {n}, {t:?}: {r:e}");
            }
        }
    }
    // the embedded solution is of order 4 only, so the error estimate is not identically zero
    let worst = trees(5)
        .iter()
        .map(|t| (phi(&BHAT, t) - 1.0 / t.gamma()).abs())
        .fold(0.0, f64::max);
    assert!(worst > 1e-4, "{worst}");
}

#[test]
fn integrator_is_accurate_on_known_solutions() {
    let o = Options::default(); // rtol 1e-12
    let never = |_: f64, _: &[f64; 2]| false;
    // harmonic oscillator over ten periods, forward
    let osc = |_t: f64, y: &[f64; 2]| [y[1], -y[0]];
    let t1 = 20.0 * std::f64::consts::PI;
    let tr = ode::integrate(&osc, 0.0, [1.0, 0.0], t1, &o, &never);
    assert_eq!(tr.termination, Termination::Reached);
    assert!((tr.last()[0] - 1.0).abs() < 1e-10 && tr.last()[1].abs() < 1e-10);
    // dense output between the steps, from partial steps
    for k in 0..200 {
        let t = t1 * (k as f64 + 0.37) / 200.0;
        let y = tr.eval(&osc, t).unwrap();
        assert!((y[0] - t.cos()).abs() < 1e-10, "t = {t}");
        assert!((y[1] + t.sin()).abs() < 1e-10, "t = {t}");
    }
    assert!(tr.eval(&osc, t1 + 1.0).is_none());
    // a crossing located to rounding: first zero of cos
    let (tz, _) = tr.crossing(&osc, &|_, y| y[0]).unwrap();
    assert!((tz - std::f64::consts::FRAC_PI_2).abs() < 1e-12, "{tz}");
    // backward integration of a nonlinear problem: y' = -2 t y^2, y = 1/(1 + t^2)
    let nl = |t: f64, y: &[f64; 1]| [-2.0 * t * y[0] * y[0]];
    let tr = ode::integrate(&nl, 3.0, [0.1], -4.0, &o, &|_, _| false);
    for t in [2.5, 0.0, -1.3, -4.0] {
        let y = tr.eval(&nl, t).unwrap()[0];
        assert!((y - 1.0 / (1.0 + t * t)).abs() < 1e-11, "t = {t}: {y}");
    }
    // a blow-up (y' = y^2, y = 1/(1 - t)) ends the integration before t = 1, not a panic
    let tr = ode::integrate(
        &|_t, y: &[f64; 1]| [y[0] * y[0]],
        0.0,
        [1.0],
        2.0,
        &o,
        &|_, _| false,
    );
    assert!(matches!(
        tr.termination,
        Termination::StepUnderflow | Termination::NonFinite | Termination::MaxSteps
    ));
    assert!(tr.end() < 1.0 && tr.end() > 0.999, "{}", tr.end());
    // a stop condition ends at the first accepted point where it holds
    let tr = ode::integrate(&osc, 0.0, [1.0, 0.0], t1, &o, &|_, y| y[0] < 0.0);
    assert_eq!(tr.termination, Termination::Stopped);
    assert!(tr.last()[0] < 0.0 && tr.end() < std::f64::consts::PI);
}

#[test]
fn a_final_step_clipped_to_rounding_is_not_an_underflow() {
    // y' = 1 from 0 with a first step of 1 towards t1 = 1 + 4 eps: the last step is clipped to
    // 4 eps, at the resolution of t. It ends the integration at t1 (it failed with
    // StepUnderflow when the underflow test also applied to the clipped final step).
    let o = Options {
        initial_step: Some(1.0),
        ..Options::default()
    };
    let t1 = 1.0 + 4.0 * f64::EPSILON;
    let tr = ode::integrate(&|_t, _y: &[f64; 1]| [1.0], 0.0, [0.0], t1, &o, &|_, _| {
        false
    });
    assert_eq!(tr.termination, Termination::Reached);
    assert_eq!(tr.end(), t1);
    assert!(
        (tr.last()[0] - t1).abs() <= 2.0 * f64::EPSILON,
        "{}",
        tr.last()[0]
    );
    // a genuine underflow (the blow-up of y' = y^2 at t = 1) is still one
    let tr = ode::integrate(
        &|_t, y: &[f64; 1]| [y[0] * y[0]],
        0.0,
        [1.0],
        1.0,
        &Options::default(),
        &|_, _| false,
    );
    assert_ne!(tr.termination, Termination::Reached);
}
