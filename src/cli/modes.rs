//! `sonine modes`: hydrodynamic modes at finite wavenumber (the spectrum of Lambda - i k c_z),
//! critical wavenumbers, k^2 coefficients and the Navier-Stokes comparison.

use super::common::*;
use super::format::{csv_num, csv_opt, num, with_err, NO_VALUE};
use clap::Args;
use serde::Serialize;
use sonine::collision::{require_exact, CollisionEngine};
use sonine::error::{Result, SonineError};
use sonine::modes::run::{BranchReport, Critical, K2Coefficient};
use sonine::modes::study::{ModesQuantity, StudiedValue};
use sonine::modes::{self, BranchName, FollowOptions, ModesStudyRequest};

/// Arguments of `modes`.
#[derive(Args, Debug, Clone)]
pub struct ModesArgs {
    #[command(flatten)]
    pub common: Common,
    /// Coefficient of normal restitution, in (0, 1].
    #[arg(long, default_value_t = DEFAULT_ALPHA)]
    alpha: f64,
    /// Wavenumbers in units of 1/l: `k0:k1:dk` (k1 included) or `k1,k2,...` [default:
    /// 0:K:0.05, K the smallest multiple of 0.5 that is >= 1.5 and >= 1.2 x the largest critical
    /// wavenumber reported, kinetic or NS, so that the grid covers them].
    #[arg(long, allow_hyphen_values = true)]
    k: Option<String>,
    /// Radial functions per angular momentum, N.
    #[arg(long, default_value_t = 8)]
    basis: usize,
    /// Largest angular momentum L of the truncation (l = m..L).
    #[arg(long, default_value_t = 8)]
    lmax: usize,
    /// Convergence study: the quantities on N = max(2, N-4)..N and L = max(2, L-4)..L, with
    /// error bars and verdicts.
    #[arg(long)]
    study: bool,
    /// CSV on stdout (one line per branch and k) instead of a table.
    #[arg(long, conflicts_with = "json")]
    csv: bool,
    /// Collision model: `hard-spheres` or `maxwell` (the inelastic Maxwell model, linearised
    /// around its exact a2 and zeta0, docs/theory.md section 13).
    #[arg(long, default_value = "hard-spheres", value_parser = super::common::kernel)]
    pub model: sonine::collision::Kernel,
}

/// The default k grid: 0:K:0.05 with K the smallest multiple of 0.5 that is >= 1.5 and
/// >= 1.2 k_max, k_max the largest critical wavenumber in `critical` (kinetic or NS).
fn default_ks(critical: &Critical) -> Result<Vec<f64>> {
    let kmax = [critical.shear, critical.longitudinal]
        .iter()
        .flat_map(|c| [c.kinetic, c.ns])
        .flatten()
        .fold(0.0_f64, f64::max);
    let top = ((1.2 * kmax / 0.5).ceil() * 0.5).max(1.5);
    parse_ks(&format!("0:{top}:0.05"))
}

/// Parse `k0:k1:dk` or a comma list into non-negative wavenumbers.
pub fn parse_ks(s: &str) -> Result<Vec<f64>> {
    let v = super::common::parse_grid(s, "--k", 10_001)?;
    for &k in &v {
        modes::check_k(k)?;
    }
    Ok(v)
}

#[derive(Serialize)]
struct Transport {
    kappa: f64,
    mu: f64,
    eta: f64,
}

#[derive(Serialize)]
struct ModesOut {
    dim: usize,
    alpha: f64,
    basis: usize,
    lmax: usize,
    theta: f64,
    reference: String,
    zeta0: f64,
    ns_input: Option<Transport>,
    branches: Vec<BranchReport>,
    critical: Critical,
    k2_coefficients: Vec<K2Coefficient>,
    burnett_cooling: Option<f64>,
    burnett_cooling_err: Option<f64>,
    study: Option<Vec<StudiedValue>>,
}

pub fn run_modes(a: &ModesArgs, engine: &dyn CollisionEngine) -> Result<String> {
    let c = &a.common;
    require_exact(engine, "following hydrodynamic branches in k")?;
    let ks = a.k.as_deref().map(parse_ks).transpose()?;
    modes::run::check_request(a.basis, a.lmax, ks.as_deref().unwrap_or(&[]))?;
    let reference = super::common::model_reference(a.model, &c.reference, c.dim, a.alpha)?;
    let pb = progress(if a.study { 2 } else { 1 }, c.quiet, "modes");
    let follow = FollowOptions::default();
    let asm = sonine::collision::assemble(
        &modes::run::assembly_request(&reference, a.basis, a.lmax, c.theta),
        engine,
    )?;
    let ks = match ks {
        Some(ks) => ks,
        None => {
            default_ks(&modes::from_assembly(&asm, &reference, a.lmax, &[0.0], &follow)?.critical)?
        }
    };
    let mut r = modes::from_assembly(&asm, &reference, a.lmax, &ks, &follow)?;
    pb.inc(1);
    let study = if a.study {
        let s = modes::study(
            &ModesStudyRequest {
                reference,
                basis: (a.basis.saturating_sub(4).max(2), a.basis),
                lmax: (a.lmax.saturating_sub(4).max(2), a.lmax),
                theta: c.theta,
                follow: FollowOptions::default(),
            },
            engine,
        )?;
        let err = |q: ModesQuantity| s.get(q).and_then(|v| v.verdict.error);
        r.critical.shear.kinetic_err = err(ModesQuantity::CriticalShear);
        r.critical.longitudinal.kinetic_err = err(ModesQuantity::CriticalLongitudinal);
        for k2 in r.k2_coefficients.iter_mut() {
            if let Some(b) = branch_by_name(k2.branch) {
                k2.kinetic_err = err(ModesQuantity::K2(b));
            }
        }
        r.burnett_cooling_err = err(ModesQuantity::BurnettCooling);
        pb.inc(1);
        Some(s.values)
    } else {
        None
    };
    pb.finish_and_clear();
    let out = ModesOut {
        dim: r.d,
        alpha: r.alpha,
        basis: r.basis,
        lmax: r.lmax,
        theta: r.theta,
        reference: super::common::reference_label(a.model, &c.reference),
        zeta0: r.zeta0,
        ns_input: r.ns_input.map(|t| Transport {
            kappa: t.kappa,
            mu: t.mu,
            eta: t.eta,
        }),
        branches: r.branches,
        critical: r.critical,
        k2_coefficients: r.k2_coefficients,
        burnett_cooling: r.burnett_cooling,
        burnett_cooling_err: r.burnett_cooling_err,
        study,
    };
    if c.json {
        return serde_json::to_string_pretty(&out)
            .map_err(|e| SonineError::InvalidParameter(e.to_string()));
    }
    if a.csv {
        return Ok(csv(&out));
    }
    Ok(table(&out))
}

fn branch_by_name(name: &str) -> Option<BranchName> {
    [
        BranchName::Density,
        BranchName::Temperature,
        BranchName::Momentum,
        BranchName::Shear,
        BranchName::Heat,
        BranchName::SoundPlus,
        BranchName::SoundMinus,
    ]
    .into_iter()
    .find(|b| b.name() == name)
}

fn csv(r: &ModesOut) -> String {
    let mut s = String::from("branch,sector,k,re,im,ns_re,ns_im\n");
    for b in &r.branches {
        for (i, k) in b.k.iter().enumerate() {
            let Some(v) = b.eigenvalues[i] else { continue };
            let ns = b.ns[i];
            s.push_str(&format!(
                "{},{},{},{},{},{},{}\n",
                b.name,
                b.sector.name(),
                csv_num(*k),
                csv_num(v[0]),
                csv_num(v[1]),
                csv_opt(ns.map(|x| x[0])),
                csv_opt(ns.map(|x| x[1])),
            ));
        }
    }
    s.pop();
    s
}

fn complex(v: Option<[f64; 2]>) -> String {
    match v {
        Some([re, im]) => {
            let im = if im.abs() < 1e-13 { 0.0 } else { im };
            format!(
                "{:.7}{}{:.7}i",
                re,
                if im < 0.0 { "-" } else { "+" },
                im.abs()
            )
        }
        None => NO_VALUE.into(),
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map(|x| num(x, digits)).unwrap_or_else(|| NO_VALUE.into())
}

fn table(r: &ModesOut) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# d = {}, alpha = {}, N = {}, L = {}, theta = {}, reference = {}, zeta0 = {}",
        r.dim,
        r.alpha,
        r.basis,
        r.lmax,
        r.theta,
        r.reference,
        num(r.zeta0, 10)
    );
    match &r.ns_input {
        Some(t) => {
            let _ = writeln!(
                s,
                "# NS pencil input (Green-Kubo of this operator at N = {}, no bar; certified values: sonine transport): kappa~ = {}, mu~ = {}, eta~ = {}",
                r.basis,
                num(t.kappa, 8),
                num(t.mu, 8),
                num(t.eta, 8)
            );
        }
        None => {
            let _ = writeln!(s, "# Green-Kubo coefficients: {NO_VALUE} (no plateau)");
        }
    }
    let _ = writeln!(s, "\n## critical wavenumbers (units 1/l)");
    let _ = writeln!(
        s,
        "{:<14} {:>26} {:>14} {:>12}",
        "sector", "kinetic", "NS", "2 pi/k_kin"
    );
    for (name, cv) in [
        ("shear", r.critical.shear),
        ("longitudinal", r.critical.longitudinal),
    ] {
        let kin = match (cv.kinetic, cv.kinetic_err) {
            (Some(k), Some(e)) => with_err(k, e),
            (Some(k), None) => num(k, 10),
            _ => NO_VALUE.into(),
        };
        let len = cv.kinetic.map(|k| num(2.0 * std::f64::consts::PI / k, 6));
        let _ = writeln!(
            s,
            "{name:<14} {kin:>26} {:>14} {:>12}",
            opt(cv.ns, 10),
            len.unwrap_or_else(|| NO_VALUE.into())
        );
    }
    let _ = writeln!(
        s,
        "\n## small-k expansion lambda = lambda0 + i c k + lambda2 k^2"
    );
    let _ = writeln!(
        s,
        "{:<12} {:>13} {:>10} {:>26} {:>14} {:>12}",
        "branch", "lambda0", "c", "lambda2 kinetic", "lambda2 NS", "kin - NS"
    );
    for k2 in &r.k2_coefficients {
        let kin = match k2.kinetic_err {
            Some(e) => with_err(k2.kinetic, e),
            None => num(k2.kinetic, 10),
        };
        let _ = writeln!(
            s,
            "{:<12} {:>13} {:>10} {kin:>26} {:>14} {:>12}",
            k2.branch,
            num(k2.lambda0, 8),
            num(k2.first_order, 6),
            opt(k2.ns, 10),
            opt(k2.difference, 3)
        );
    }
    let gap = match (r.burnett_cooling, r.burnett_cooling_err) {
        (Some(g), Some(e)) => with_err(g, e),
        (Some(g), None) => num(g, 6),
        _ => NO_VALUE.into(),
    };
    let _ = writeln!(
        s,
        "Burnett cooling coefficient (temperature branch gap): {gap}"
    );
    for (sector, names) in [
        (
            "longitudinal",
            &["density", "temperature", "momentum", "sound+", "heat"][..],
        ),
        ("shear", &["shear"][..]),
    ] {
        let bs: Vec<&BranchReport> = names
            .iter()
            .filter_map(|n| {
                r.branches
                    .iter()
                    .find(|b| b.name == *n && b.sector.name() == sector)
            })
            .collect();
        if bs.is_empty() {
            continue;
        }
        let note = if sector == "longitudinal" {
            "; sound- is the conjugate of sound+"
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "\n## {sector} branches (kinetic{note}; NS values in --json)"
        );
        let mut head = format!("{:>8}", "k");
        for b in &bs {
            let _ = write!(head, " {:>21}", b.name);
        }
        let _ = writeln!(s, "{head}");
        for (i, k) in bs[0].k.iter().enumerate() {
            let mut line = format!("{:>8}", num(*k, 4));
            for b in &bs {
                let _ = write!(line, " {:>21}", complex(b.eigenvalues[i]));
            }
            let _ = writeln!(s, "{line}");
        }
        for b in &bs {
            if let Some(kl) = b.lost_at {
                let _ = writeln!(s, "{}: lost after k = {}", b.name, num(kl, 9));
            }
            if b.born_at > 0.0 {
                let _ = writeln!(s, "{}: born at k = {}", b.name, num(b.born_at, 9));
            }
        }
    }
    if let Some(st) = &r.study_table() {
        s.push_str(st);
    }
    s.trim_end().to_string()
}

impl ModesOut {
    fn study_table(&self) -> Option<String> {
        use std::fmt::Write;
        let st = self.study.as_ref()?;
        let mut s = String::new();
        let _ = writeln!(s, "\n## convergence study");
        let _ = writeln!(s, "{:<34} {:<12} {:>28}", "quantity", "verdict", "value");
        for v in st.iter().map(|v| &v.verdict) {
            let val = match (v.value, v.error) {
                (Some(x), Some(e)) => with_err(x, e),
                _ => NO_VALUE.into(),
            };
            let _ = writeln!(s, "{:<34} {:<12} {:>28}", v.quantity, v.status, val);
        }
        Some(s)
    }
}
