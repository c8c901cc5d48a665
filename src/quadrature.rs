//! TEMPORARY Golub-Welsch rules (to be replaced by the Newton-polished module).
use crate::error::Result;
#[derive(Clone, Debug, PartialEq)]
pub struct GaussRule {
    pub nodes: Vec<f64>,
    pub weights: Vec<f64>,
}
pub const MAX_NODES: usize = 400;
fn gw(alpha: &[f64], beta: &[f64], mu0: f64) -> GaussRule {
    let n = alpha.len();
    let mut m = faer::Mat::<f64>::zeros(n, n);
    for i in 0..n {
        m[(i, i)] = alpha[i];
        if i + 1 < n {
            m[(i, i + 1)] = beta[i + 1].sqrt();
            m[(i + 1, i)] = beta[i + 1].sqrt();
        }
    }
    let e = m.self_adjoint_eigen(faer::Side::Lower).unwrap();
    let mut v: Vec<(f64, f64)> = (0..n)
        .map(|i| (e.S()[i], mu0 * e.U()[(0, i)].powi(2)))
        .collect();
    v.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    GaussRule {
        nodes: v.iter().map(|x| x.0).collect(),
        weights: v.iter().map(|x| x.1).collect(),
    }
}
pub fn gauss_hermite(n: usize) -> Result<GaussRule> {
    let a = vec![0.0; n];
    let b: Vec<f64> = (0..n).map(|k| k as f64 / 2.0).collect();
    Ok(gw(&a, &b, std::f64::consts::PI.sqrt()))
}
pub fn gauss_legendre(n: usize) -> Result<GaussRule> {
    let a = vec![0.0; n];
    let b: Vec<f64> = (0..n)
        .map(|k| {
            let k = k as f64;
            k * k / (4.0 * k * k - 1.0)
        })
        .collect();
    Ok(gw(&a, &b, 2.0))
}
pub fn gauss_laguerre(n: usize, al: f64) -> Result<GaussRule> {
    let a: Vec<f64> = (0..n).map(|k| 2.0 * k as f64 + al + 1.0).collect();
    let b: Vec<f64> = (0..n).map(|k| k as f64 * (k as f64 + al)).collect();
    Ok(gw(&a, &b, libm::tgamma(al + 1.0)))
}
