//! The cooling state's Sonine coefficients a_2..a_6 and cooling rate zeta0 as measured by DSMC:
//! a committed table (`tests/data/hcs_moments/hcs_moments_d{2,3}.csv`, made by
//! [`TABLE_COMMAND`]) interpolated in alpha with its error.
//!
//! The true homogeneous cooling state chi(c) (scaled units, int chi = 1, <c^2> = d/2) has the
//! Sonine coefficients a_k = <S_k(c^2)>/N_k, S_k = L_k^(d/2-1) and
//! N_k = Gamma(k + d/2)/(k! Gamma(d/2)) (`crate::dsmc::hcs::sonine_norm`): the coefficients of
//! M (1 + sum_k a_k S_k) that reproduce chi's moments <c^(2j)>, j <= k. Every moment of the
//! exponentially tailed cooling state exists, so these are well defined at any alpha, also
//! where the Sonine series of chi is only asymptotic and the self-consistent Galerkin HCS
//! ([`crate::hcs`]) does not settle in K (strong dissipation). The table is the default
//! reference state there.
//!
//! Table: alpha = 0.05, 0.10, ..., 1.00 for d = 2 and 3; every node one sequential DSMC run
//! (`sonine dsmc hcs`, 320000 particles in 8 independent cells, 50 collisions per particle of
//! burn-in, 300..800 measured, fixed seeds) with one standard error per value, the larger of
//! the block-average error and the error from the spread of the cells. Not in the bars: the
//! O(1/N) bias of a Kac system of N particles per cell, measured at d = 3, alpha = 0.3 as about
//! -1.5/N in a2 and +2.3/N in a3 (cells of 1000 and 4000 against 40000), so about -4e-5 and
//! +6e-5 here, a third of the bars or less.
//!
//! Interpolation: for alpha between two nodes, the local cubic through the four nearest nodes
//! (Lagrange form, y(alpha) = sum_j w_j(alpha) y_j) is the value; its statistical error is
//! sqrt(sum_j w_j^2 err_j^2) (independent runs at the nodes); its interpolation error is
//! |cubic - quadratic|, the quadratic through the three nearest nodes; the reported error is
//! sqrt(statistical^2 + interpolation^2). Near the ends of the grid the four (three) nodes
//! are the four (three) nearest inside it. At a node every interpolant reproduces the node,
//! so the node's value and error are returned unchanged. The difference of the interpolants
//! also carries the nodes' noise, so the interpolation error is an overestimate where the
//! data are noisy (a5, a6 at strong dissipation).

use crate::error::{Result, SonineError};
use crate::model::check_dim;
use crate::uncertainty::Statistic;
use std::sync::OnceLock;

/// The command that regenerates the table (run from the repository root after
/// `cargo build --release --bins`; 25 to 30 minutes on 2 cores shared with other work).
pub const TABLE_COMMAND: &str = "sh tests/data/hcs_moments/make_table.sh";

/// Number of tabulated Sonine coefficients: a_2..a_6.
pub const MOMENT_COUNT: usize = 5;

const CSV_D2: &str = include_str!("../tests/data/hcs_moments/hcs_moments_d2.csv");
const CSV_D3: &str = include_str!("../tests/data/hcs_moments/hcs_moments_d3.csv");

/// The cooling state's measured Sonine coefficients and cooling rate at (d, alpha), with one
/// standard error each (statistical and interpolation errors combined, module docs).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MeasuredMoments {
    /// Dimension (2 or 3).
    pub d: usize,
    /// Coefficient of normal restitution.
    pub alpha: f64,
    /// a_2..a_6 (index k - 2), a_k = <S_k(c^2)>/N_k, dimensionless.
    pub a: Vec<f64>,
    /// One standard error of each a_k, interpolation error included.
    pub err: Vec<f64>,
    /// Cooling rate zeta0 = -d ln T/dt in units v0/l (v0 = sqrt(2T/m), l the mean free path
    /// of the seed's scaled units).
    pub zeta0: f64,
    /// One standard error of zeta0 (0 at alpha = 1, where zeta0 = 0 exactly).
    pub zeta0_err: f64,
}

impl MeasuredMoments {
    /// a_k (k = 2..=6) as an [`Statistic`] with its standard error; None for other k.
    pub fn coefficient(&self, k: usize) -> Option<Statistic> {
        (2..2 + MOMENT_COUNT)
            .contains(&k)
            .then(|| Statistic::new(self.a[k - 2], self.err[k - 2]))
    }
}

/// One row of the table.
#[derive(Clone, Debug)]
struct Node {
    alpha: f64,
    /// a2..a6 then zeta0
    y: [f64; MOMENT_COUNT + 1],
    err: [f64; MOMENT_COUNT + 1],
}

/// Parse a table: header then rows alpha, a2, a2_err, ..., a6, a6_err, zeta0, zeta0_err,
/// particles, collisions, seed; alpha strictly increasing.
fn parse(text: &str) -> std::result::Result<Vec<Node>, String> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next().ok_or("empty table")?;
    let cols: Vec<&str> = header.split(',').collect();
    let want = 1 + 2 * (MOMENT_COUNT + 1) + 3;
    if cols.len() != want || cols[0] != "alpha" || cols[1] != "a2" || cols[11] != "zeta0" {
        return Err(format!("unexpected header {header:?}"));
    }
    let mut nodes: Vec<Node> = Vec::new();
    for line in lines {
        let f: Vec<f64> = line
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| format!("row {line:?}: {e}"))?;
        if f.len() != want {
            return Err(format!("row {line:?} has {} columns, not {want}", f.len()));
        }
        let mut y = [0.0; MOMENT_COUNT + 1];
        let mut err = [0.0; MOMENT_COUNT + 1];
        for j in 0..=MOMENT_COUNT {
            y[j] = f[1 + 2 * j];
            err[j] = f[2 + 2 * j];
        }
        if err.iter().any(|e| !(e.is_finite() && *e >= 0.0)) {
            return Err(format!("row {line:?}: error bars must be finite and >= 0"));
        }
        if let Some(last) = nodes.last() {
            if f[0] <= last.alpha {
                return Err(format!("alpha not increasing at {}", f[0]));
            }
        }
        nodes.push(Node {
            alpha: f[0],
            y,
            err,
        });
    }
    if nodes.len() < 4 {
        return Err(format!("{} rows: at least 4 are needed", nodes.len()));
    }
    Ok(nodes)
}

fn table(d: usize) -> Result<&'static [Node]> {
    static T2: OnceLock<std::result::Result<Vec<Node>, String>> = OnceLock::new();
    static T3: OnceLock<std::result::Result<Vec<Node>, String>> = OnceLock::new();
    let (cell, text) = match check_dim(d)? {
        2 => (&T2, CSV_D2),
        _ => (&T3, CSV_D3),
    };
    cell.get_or_init(|| parse(text))
        .as_deref()
        .map_err(|e| SonineError::InvalidParameter(format!("HCS moment table d = {d}: {e}")))
}

/// Range [alpha_min, alpha_max] of the table for dimension d (the first and last node:
/// 0.05 and 1.0 for the committed tables). Panics only if d is not 2 or 3 or the embedded
/// table is malformed (both excluded by the unit tests); [`measured_moments`] reports errors.
pub fn alpha_range(d: usize) -> (f64, f64) {
    let t = table(d).expect("dimension 2 or 3 with a valid embedded table");
    (t[0].alpha, t[t.len() - 1].alpha)
}

/// Lagrange weights of the polynomial through the nodes `xs` at x.
fn weights(xs: &[f64], x: f64) -> Vec<f64> {
    (0..xs.len())
        .map(|j| {
            xs.iter()
                .enumerate()
                .filter(|&(m, _)| m != j)
                .map(|(_, &xm)| (x - xm) / (xs[j] - xm))
                .product()
        })
        .collect()
}

/// Indices of the `m` nodes nearest to x (a contiguous window, kept inside the table).
fn window(t: &[Node], x: f64, m: usize) -> std::ops::Range<usize> {
    let n = t.len();
    // start from the nearest node and grow towards the nearer neighbour
    let dist = |i: usize| (t[i].alpha - x).abs();
    let nearest = (1..n).fold(0, |b, i| if dist(i) < dist(b) { i } else { b });
    let (mut lo, mut hi) = (nearest, nearest + 1); // window [lo, hi)
    while hi - lo < m.min(n) {
        let grow_left = match (lo > 0, hi < n) {
            (true, true) => dist(lo - 1) <= dist(hi),
            (left, _) => left,
        };
        if grow_left {
            lo -= 1;
        } else {
            hi += 1;
        }
    }
    lo..hi
}

/// Values and errors (a2..a6, zeta0) at x inside the nodes' range (module docs).
fn interpolate(t: &[Node], x: f64) -> ([f64; MOMENT_COUNT + 1], [f64; MOMENT_COUNT + 1]) {
    if let Some(node) = t.iter().find(|n| n.alpha == x) {
        return (node.y, node.err);
    }
    let mut y = [0.0; MOMENT_COUNT + 1];
    let mut e = [0.0; MOMENT_COUNT + 1];
    let w4 = window(t, x, 4);
    let w3 = window(t, x, 3);
    let xs4: Vec<f64> = t[w4.clone()].iter().map(|n| n.alpha).collect();
    let xs3: Vec<f64> = t[w3.clone()].iter().map(|n| n.alpha).collect();
    let (c4, c3) = (weights(&xs4, x), weights(&xs3, x));
    for q in 0..=MOMENT_COUNT {
        let cubic: f64 = t[w4.clone()].iter().zip(&c4).map(|(n, w)| w * n.y[q]).sum();
        let quad: f64 = t[w3.clone()].iter().zip(&c3).map(|(n, w)| w * n.y[q]).sum();
        let stat2: f64 = t[w4.clone()]
            .iter()
            .zip(&c4)
            .map(|(n, w)| (w * n.err[q]).powi(2))
            .sum();
        y[q] = cubic;
        e[q] = (stat2 + (cubic - quad).powi(2)).sqrt();
    }
    (y, e)
}

/// The cooling state's Sonine coefficients a_2..a_6 (dimensionless) and cooling rate zeta0
/// (units v0/l) at (d, alpha), interpolated in the committed DSMC table with one standard
/// error each: local cubic through the four nearest nodes, error
/// sqrt(sum_j w_j^2 err_j^2 + (cubic - quadratic)^2) (module docs). At a node the node's
/// values and errors are returned. Errors: d not 2 or 3 (`InvalidDimension`); alpha outside
/// [`alpha_range`] (`InvalidParameter`).
pub fn measured_moments(d: usize, alpha: f64) -> Result<MeasuredMoments> {
    let t = table(d)?;
    let (lo, hi) = (t[0].alpha, t[t.len() - 1].alpha);
    // the grid is printed with two decimals: accept rounding-level excursions at the ends
    let tol = 1e-12;
    if !(alpha.is_finite() && alpha >= lo - tol && alpha <= hi + tol) {
        return Err(SonineError::InvalidParameter(format!(
            "alpha = {alpha} outside the measured HCS moment table of d = {d}: [{lo}, {hi}]"
        )));
    }
    let (y, e) = interpolate(t, alpha.clamp(lo, hi));
    Ok(MeasuredMoments {
        d,
        alpha,
        a: y[..MOMENT_COUNT].to_vec(),
        err: e[..MOMENT_COUNT].to_vec(),
        zeta0: y[MOMENT_COUNT],
        zeta0_err: e[MOMENT_COUNT],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_parse_and_cover_the_grid() {
        for d in [2, 3] {
            let t = table(d).unwrap();
            assert_eq!(t.len(), 20, "d = {d}");
            for (i, n) in t.iter().enumerate() {
                assert!((n.alpha - 0.05 * (i + 1) as f64).abs() < 1e-12);
                assert!(n.err[..MOMENT_COUNT].iter().all(|&e| e > 0.0));
            }
            let (lo, hi) = alpha_range(d);
            assert!((lo - 0.05).abs() < 1e-12 && hi == 1.0);
        }
    }

    #[test]
    fn a_node_returns_the_node() {
        for d in [2, 3] {
            for n in table(d).unwrap() {
                let m = measured_moments(d, n.alpha).unwrap();
                assert_eq!(m.a, n.y[..MOMENT_COUNT].to_vec());
                assert_eq!(m.err, n.err[..MOMENT_COUNT].to_vec());
                assert_eq!((m.zeta0, m.zeta0_err), (n.y[5], n.err[5]));
            }
        }
        // 0.1 + 0.2 is not 0.3: a rounding-level miss of a node gives the node to rounding
        let m = measured_moments(3, 0.1 + 0.2).unwrap();
        let n = measured_moments(3, 0.3).unwrap();
        for k in 0..MOMENT_COUNT {
            assert!((m.a[k] - n.a[k]).abs() < 1e-9 * (1.0 + n.a[k].abs()));
        }
    }

    #[test]
    fn between_nodes_the_value_lies_within_the_neighbours_bars() {
        // halfway between two nodes the value lies in the range of the two nodes' values,
        // widened by two combined standard errors (node and interpolant): the cubic may leave
        // the nodes' range only near an extremum (a2 of d = 2 has its minimum near 0.87)
        let mut worst: f64 = 0.0;
        for d in [2, 3] {
            let t = table(d).unwrap();
            for i in 0..t.len() - 1 {
                let x = 0.5 * (t[i].alpha + t[i + 1].alpha);
                let m = measured_moments(d, x).unwrap();
                for q in 0..=MOMENT_COUNT {
                    let (v, ev) = if q < MOMENT_COUNT {
                        (m.a[q], m.err[q])
                    } else {
                        (m.zeta0, m.zeta0_err)
                    };
                    let (y0, y1) = (t[i].y[q], t[i + 1].y[q]);
                    let bar = t[i].err[q].max(t[i + 1].err[q]);
                    let out = (y0.min(y1) - v).max(v - y0.max(y1)).max(0.0);
                    let comb = (bar * bar + ev * ev).sqrt();
                    assert!(ev.is_finite() && ev >= 0.5 * t[i].err[q].min(t[i + 1].err[q]));
                    if comb > 0.0 {
                        worst = worst.max(out / comb);
                    }
                    assert!(
                        out <= 2.0 * comb,
                        "d = {d}, alpha = {x}, q = {q}: {v} +- {ev} outside [{y0}, {y1}] +- {bar}"
                    );
                }
            }
        }
        eprintln!("largest excursion outside the neighbours: {worst:.2} combined bars");
    }

    #[test]
    fn leave_one_out_is_covered_by_the_interpolation_error() {
        // the error model tested on the data: drop an interior node, interpolate it from the
        // others (grid twice as coarse there, so a harder test than the table's own use) and
        // compare within 3 combined standard errors
        let (mut checks, mut misses, mut worst) = (0, 0, 0.0_f64);
        for d in [2, 3] {
            let t = table(d).unwrap();
            for i in 1..t.len() - 1 {
                let rest: Vec<Node> = t
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, n)| n.clone())
                    .collect();
                let (y, e) = interpolate(&rest, t[i].alpha);
                for q in 0..=MOMENT_COUNT {
                    let comb = (e[q].powi(2) + t[i].err[q].powi(2)).sqrt();
                    if comb == 0.0 {
                        continue;
                    }
                    let s = (y[q] - t[i].y[q]).abs() / comb;
                    worst = worst.max(s);
                    checks += 1;
                    if s > 3.0 {
                        misses += 1;
                        eprintln!("d = {d}, alpha = {}, q = {q}: {s:.2} bars", t[i].alpha);
                    }
                }
            }
        }
        eprintln!("leave-one-out: {misses} of {checks} beyond 3 bars, worst {worst:.2}");
        assert!(checks > 200);
        assert!(misses <= 2, "{misses} of {checks} beyond 3 bars");
    }

    #[test]
    fn elastic_coefficients_vanish() {
        for d in [2, 3] {
            let m = measured_moments(d, 1.0).unwrap();
            for k in 0..MOMENT_COUNT {
                assert!(
                    m.a[k].abs() <= 4.0 * m.err[k],
                    "d = {d}: a{} = {}",
                    k + 2,
                    m.a[k]
                );
                assert!(m.err[k] < 1e-3, "d = {d}: a{} bar {}", k + 2, m.err[k]);
            }
            assert_eq!((m.zeta0, m.zeta0_err), (0.0, 0.0));
            let c = m.coefficient(2).unwrap();
            assert_eq!(c.value, m.a[0]);
            assert!(m.coefficient(7).is_none() && m.coefficient(1).is_none());
        }
    }

    #[test]
    fn out_of_range_is_an_error() {
        for d in [2, 3] {
            for a in [0.0, 0.01, 0.049, 1.0001, f64::NAN, -1.0] {
                match measured_moments(d, a) {
                    Err(SonineError::InvalidParameter(msg)) => {
                        assert!(msg.contains("[0.05, 1]"), "{msg}");
                        assert!(!msg.contains('\n'));
                    }
                    other => panic!("alpha = {a}: {other:?}"),
                }
            }
        }
        assert_eq!(
            measured_moments(4, 0.5).unwrap_err(),
            SonineError::InvalidDimension(4)
        );
    }
}
