//! Error bars of time-series averages: integrated autocorrelation time, block averages and the
//! jackknife over blocks.
//!
//! For a stationary series x_1..x_n with normalised autocorrelation rho(t), the variance of the
//! mean is var(x) 2 tau_int / n with tau_int = 1/2 + sum_{t >= 1} rho(t). tau_int is estimated
//! with Sokal's self-consistent window (sum up to the first lag M >= 6 tau_int). Blocks of
//! length B = ceil(10 tau_int) (in samples) have means whose correlation with the next block is
//! about tau_int / B <= 0.1, so the naive standard error of the block means,
//! sqrt(var(block means) / n_blocks), is the error bar of the mean. At least [`MIN_BLOCKS`]
//! blocks are kept; a run too short for that is flagged. Results are
//! [`crate::uncertainty::Statistic`]s (value and one standard error), and a run's [`SimulationCheck`] lists
//! whatever it reports without a bar.

use crate::uncertainty::Statistic;
use serde::Serialize;

/// Fewest blocks an error bar is computed from.
pub const MIN_BLOCKS: usize = 10;

/// Block length in units of the integrated autocorrelation time.
pub const BLOCK_TAUS: f64 = 10.0;

/// Integrated autocorrelation time tau_int = 1/2 + sum_{t=1}^{M} rho(t) in samples, with the
/// smallest window M >= 6 tau_int (Sokal). Returns 1/2 for a constant or very short series.
pub fn tau_int(x: &[f64]) -> f64 {
    let n = x.len();
    if n < 4 {
        return 0.5;
    }
    let m = x.iter().sum::<f64>() / n as f64;
    let var = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / n as f64;
    if var <= 0.0 || !var.is_finite() {
        return 0.5;
    }
    let mut tau = 0.5;
    for t in 1..n / 2 {
        let c: f64 = (0..n - t).map(|i| (x[i] - m) * (x[i + t] - m)).sum::<f64>();
        tau += c / (n as f64 * var);
        if t as f64 >= 6.0 * tau {
            break;
        }
    }
    tau.max(0.5)
}

/// How a series of `n` samples is cut into blocks.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Blocking {
    /// Samples per block.
    pub block_len: usize,
    /// Number of complete blocks used (trailing samples beyond them are dropped).
    pub blocks: usize,
    /// Largest integrated autocorrelation time (samples) of the observables that set the block.
    pub tau_int: f64,
    /// True when the run was too short for blocks of ten autocorrelation times and at least
    /// [`MIN_BLOCKS`] blocks: the blocks are then shorter and the error bars less reliable.
    pub short: bool,
}

impl Blocking {
    /// Block length ceil(BLOCK_TAUS * tau) for a series of n samples, shortened (and flagged)
    /// if fewer than MIN_BLOCKS blocks would remain.
    pub fn choose(n: usize, tau: f64) -> Self {
        let want = (BLOCK_TAUS * tau).ceil().max(1.0) as usize;
        let (block_len, short) = if n / want >= MIN_BLOCKS {
            (want, false)
        } else {
            ((n / MIN_BLOCKS).max(1), true)
        };
        Blocking {
            block_len,
            blocks: n / block_len,
            tau_int: tau,
            short,
        }
    }

    /// Block means of a series.
    pub fn means(&self, x: &[f64]) -> Vec<f64> {
        (0..self.blocks)
            .map(|b| {
                let s = &x[b * self.block_len..(b + 1) * self.block_len];
                s.iter().sum::<f64>() / s.len() as f64
            })
            .collect()
    }
}

/// Mean and standard error sqrt(var / n) of independent samples (block means, runs); no error
/// bar (`error: None`) with fewer than two samples or a non-finite spread.
pub fn mean_err(x: &[f64]) -> Statistic {
    let n = x.len();
    let m = x.iter().sum::<f64>() / n.max(1) as f64;
    let err = if n >= 2 {
        let v = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1) as f64;
        Some((v / n as f64).sqrt()).filter(|e| e.is_finite())
    } else {
        None
    };
    Statistic {
        value: m,
        error: err.and_then(crate::uncertainty::StdError::new),
    }
}

/// What a simulation says about its own numbers: `ok` when there is no flag, and one sentence
/// per problem otherwise (a statistic without an error bar, too few blocks of ten
/// autocorrelation times, a quantity that could not be measured). A number without its bar is
/// never reported silently: it is listed here.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimulationCheck {
    /// True when `flags` is empty.
    pub ok: bool,
    /// The problems found, one sentence each.
    pub flags: Vec<String>,
}

impl Default for SimulationCheck {
    fn default() -> Self {
        Self::new()
    }
}

impl SimulationCheck {
    /// No flag yet.
    pub fn new() -> Self {
        SimulationCheck {
            ok: true,
            flags: Vec::new(),
        }
    }

    /// Add a flag.
    pub fn flag(&mut self, reason: impl Into<String>) {
        self.ok = false;
        self.flags.push(reason.into());
    }

    /// Flag `name` when its value is not finite or it has no error bar.
    pub fn require_bar(&mut self, name: &str, e: &Statistic) {
        if !e.value.is_finite() {
            self.flag(format!("{name} could not be measured (not a number)"));
        } else if e.error.is_none() {
            self.flag(format!("{name} has no error bar"));
        }
    }
}

/// Jackknife over blocks: `f` maps summed block data to estimates; returns, for every output
/// component, the estimate from all blocks and the jackknife standard error
/// sqrt((B-1)/B sum_b (f_(-b) - f_(.))^2). `blocks` are additive data (sums, including the
/// sample counts `f` normalises by), `total` their sum, and `sub(total, b)` removes one block.
pub fn jackknife<T: Clone>(
    total: &T,
    blocks: &[T],
    sub: &dyn Fn(&T, &T) -> T,
    f: &dyn Fn(&T) -> Vec<f64>,
) -> Vec<Statistic> {
    let full = f(total);
    let nb = blocks.len();
    if nb < 2 {
        return full.into_iter().map(Statistic::without_bar).collect();
    }
    let loo: Vec<Vec<f64>> = blocks.iter().map(|b| f(&sub(total, b))).collect();
    (0..full.len())
        .map(|k| {
            let vals: Vec<f64> = loo.iter().map(|v| v[k]).collect();
            let m = vals.iter().sum::<f64>() / nb as f64;
            let s = vals.iter().map(|v| (v - m) * (v - m)).sum::<f64>();
            let err = ((nb - 1) as f64 / nb as f64 * s).sqrt();
            Statistic {
                value: full[k],
                error: crate::uncertainty::StdError::new(err),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dsmc::streams;

    /// AR(1) series x_t = r x_{t-1} + e_t has tau_int = (1 + r)/(2 (1 - r)); the block error
    /// equals the exact sqrt(var 2 tau / n) within its own statistical accuracy.
    #[test]
    fn ar1_tau_and_block_error() {
        let r = 0.8;
        let exact_tau = (1.0 + r) / (2.0 * (1.0 - r)); // 4.5
        let mut rng = streams(11, 1).pop().unwrap();
        let n = 200_000;
        let mut x = Vec::with_capacity(n);
        let mut v = 0.0;
        for _ in 0..n {
            v = r * v + rng.normal_pair().0;
            x.push(v);
        }
        let tau = tau_int(&x);
        assert!((tau - exact_tau).abs() < 0.1 * exact_tau, "tau {tau}");
        let b = Blocking::choose(n, tau);
        assert!(!b.short && b.block_len >= 45);
        let e = mean_err(&b.means(&x));
        let var = 1.0 / (1.0 - r * r);
        let exact = (var * 2.0 * exact_tau / n as f64).sqrt();
        let got = e.stderr().unwrap();
        assert!((got - exact).abs() < 0.15 * exact, "{got} vs {exact}");
    }

    #[test]
    fn jackknife_of_a_mean_is_the_standard_error() {
        let xs = [1.0, 2.0, 4.0, 7.0];
        // additive data: (sum, count)
        let blocks: Vec<[f64; 2]> = xs.iter().map(|&x| [x, 1.0]).collect();
        let total = [xs.iter().sum::<f64>(), 4.0];
        let j = jackknife(&total, &blocks, &|t, b| [t[0] - b[0], t[1] - b[1]], &|t| {
            vec![t[0] / t[1]]
        });
        let e = mean_err(&xs);
        assert!((j[0].value - e.value).abs() < 1e-14);
        assert!((j[0].stderr().unwrap() - e.stderr().unwrap()).abs() < 1e-14);
    }
}
