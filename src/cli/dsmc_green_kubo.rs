//! `sonine dsmc green-kubo`: Green-Kubo time correlation functions measured in the DSMC of the
//! cooling state, the coefficients kappa*, mu*, eta* from their integrals, next to the full
//! operator around the measured a2, a3 and the first and modified Sonine closed forms
//! (library: [`sonine::dsmc::green_kubo`]).

use super::format::{num, pm, with_err, NO_VALUE};
use clap::Args;
use sonine::dsmc::green_kubo::{compare, run, Comparison, GreenKuboConfig};
use sonine::error::Result;
use sonine::transport::Quantity;
use std::fmt::Write;

/// Arguments of `dsmc green-kubo`.
#[derive(Args, Debug, Clone)]
pub struct DsmcGreenKuboArgs {
    /// Spatial dimension (2 or 3).
    #[arg(long, default_value_t = 3)]
    dim: usize,
    /// Coefficient of normal restitution, in (0, 1].
    #[arg(long, default_value_t = super::common::DEFAULT_ALPHA, allow_negative_numbers = true)]
    alpha: f64,
    /// Particles per replica.
    #[arg(long, default_value_t = GreenKuboConfig::default().particles)]
    particles: usize,
    /// Independent replicas (error bars from their spread; at least 2) [default: 256 at d = 2,
    /// 128 at d = 3].
    #[arg(long)]
    replicas: Option<usize>,
    /// Measured collisions per particle in each replica (after the burn-in) [default: 8000 at
    /// d = 2, 6000 at d = 3].
    #[arg(long, allow_negative_numbers = true)]
    time: Option<f64>,
    /// Correlation window in collisions per particle (the tail beyond it comes from the
    /// spectral decay rate).
    #[arg(long, default_value_t = GreenKuboConfig::default().window, allow_negative_numbers = true)]
    window: f64,
    /// Burn-in collisions per particle from the initial Maxwellian.
    #[arg(long, default_value_t = GreenKuboConfig::default().burn_in, allow_negative_numbers = true)]
    burn_in: f64,
    /// Random seed (same seed, same numbers, whatever the thread count).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Collision model: `hard-spheres` or `maxwell` (the inelastic Maxwell model, held against
    /// its exact closed forms instead of the hard-sphere operator).
    #[arg(long, default_value = "hard-spheres", value_parser = super::common::kernel)]
    model: sonine::collision::Kernel,
    /// JSON output (curves, coefficients, spectral values and closed forms).
    #[arg(long)]
    json: bool,
    /// No progress bar and no wall-time line on stderr.
    #[arg(long)]
    quiet: bool,
}

/// Run `dsmc green-kubo`.
pub fn run_green_kubo(a: &DsmcGreenKuboArgs) -> Result<String> {
    let base = GreenKuboConfig::for_dim(a.dim);
    let cfg = GreenKuboConfig {
        alpha: a.alpha,
        particles: a.particles,
        replicas: a.replicas.unwrap_or(base.replicas),
        collisions: a.time.unwrap_or(base.collisions),
        window: a.window,
        burn_in: a.burn_in,
        seed: a.seed,
        model: a.model,
        ..base
    };
    cfg.validate()?;
    let pb = super::common::progress(cfg.replicas, a.quiet, "dsmc green-kubo replicas");
    let start = std::time::Instant::now();
    let r = run(&cfg, &|k| pb.set_position(k as u64))?;
    let wall = start.elapsed().as_secs_f64();
    pb.finish_and_clear();
    if !a.quiet {
        eprintln!(
            "dsmc green-kubo: {} s wall time, {} collisions/s",
            num(wall, 3),
            num(r.accepted as f64 / wall.max(1e-9), 3)
        );
    }
    let c = compare(r)?;
    if a.json {
        return super::common::to_json(&c);
    }
    Ok(table(&c))
}

fn table(c: &Comparison) -> String {
    if let Some(m) = &c.maxwell {
        return table_maxwell(c, m);
    }
    let r = &c.run;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "DSMC Green-Kubo, d = {}, alpha = {}: {} replicas x {} particles, {} collisions per particle each",
        r.config.d, r.config.alpha, r.config.replicas, r.config.particles, r.config.collisions
    );
    let _ = writeln!(
        s,
        "measured a2 = {}, a3 = {}, zeta0 = {}, nu = {}; window s_w = {} ({} collisions)",
        pm(&r.a2),
        pm(&r.a3),
        pm(&r.zeta0),
        pm(&r.nu),
        num(*r.s.last().unwrap_or(&0.0), 4),
        r.config.window
    );
    let _ = writeln!(
        s,
        "{:<6} {:>22} {:>10} {:>10} {:>22} {:>12} {:>12}",
        "", "DSMC", "tail", "tail bound", "full operator", "1st Sonine", "mod. Sonine"
    );
    let full = |q: Quantity| {
        c.spectral
            .full
            .get(&q)
            .map(|v| match (v.value, v.error) {
                (Some(x), Some(e)) => format!("{} {}", with_err(x, e), v.status.as_str()),
                _ => format!("{NO_VALUE} ({})", v.status.as_str()),
            })
            .unwrap_or_else(|| NO_VALUE.to_string())
    };
    if let Some(e) = &c.spectral.full_error {
        let _ = writeln!(
            s,
            "full operator around the measured moments: {NO_VALUE} ({e})"
        );
    }
    let no = |x: &Option<sonine::dsmc::green_kubo::GreenKuboValue>| x.clone();
    let (kappa, mu) = match (no(&c.kappa), no(&c.mu)) {
        (Some(k), Some(m)) => (k, m),
        _ => {
            let _ = writeln!(s, "kappa*, mu*: {NO_VALUE}");
            return s;
        }
    };
    for (name, m, q, fs, ms) in [
        (
            "eta*",
            &c.eta,
            Quantity::Eta,
            c.first_sonine.eta_star,
            c.modified_sonine.eta_star,
        ),
        (
            "kappa*",
            &kappa,
            Quantity::Kappa,
            c.first_sonine.kappa_star,
            c.modified_sonine.kappa_star,
        ),
        (
            "mu*",
            &mu,
            Quantity::Mu,
            c.first_sonine.mu_star,
            c.modified_sonine.mu_star,
        ),
    ] {
        let _ = writeln!(
            s,
            "{:<6} {:>22} {:>10} {:>10} {:>22} {:>12} {:>12}",
            name,
            m.reported
                .as_ref()
                .map_or_else(|| pm(&m.estimate), |r| with_err(r.value, r.total)),
            num(m.tail.value, 3),
            num(m.tail_bound, 2),
            full(q),
            num(fs, 6),
            num(ms, 6)
        );
    }
    let _ = writeln!(
        s,
        "DSMC +- is the total: the tail bound, the finite-size bound (C/n |value|, C = 5 eta, 8 kappa, mu) and 2 standard errors of the replica mean. Full operator: around the measured a2, a3, +- its total (truncation, reference with their errors propagated, rounding)"
    );
    s.push_str(&equal_time_and_verdict(c));
    s
}

/// The Maxwell model's table: the DSMC coefficients next to the exact closed forms (the
/// hard-sphere operator does not apply); "none" with the reason where a coefficient does not
/// exist.
fn table_maxwell(c: &Comparison, m: &sonine::references::maxwell::MaxwellClosedForms) -> String {
    let r = &c.run;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "DSMC Green-Kubo, inelastic Maxwell model, d = {}, alpha = {}: {} replicas x {} particles, {} collisions per particle each",
        r.config.d, r.config.alpha, r.config.replicas, r.config.particles, r.config.collisions
    );
    let _ = writeln!(
        s,
        "measured a2 = {} (exact {}), zeta0 = {} (exact {}), nu = {}; window s_w = {} ({} collisions)",
        pm(&r.a2),
        num(m.a2, 6),
        pm(&r.zeta0),
        num(m.zeta0, 6),
        pm(&r.nu),
        num(*r.s.last().unwrap_or(&0.0), 4),
        r.config.window
    );
    let _ = writeln!(
        s,
        "{:<6} {:>22} {:>10} {:>12} {:>22}",
        "", "DSMC", "tail", "exact (IMM)", "exact x C(0)/identity"
    );
    let reason = m.no_value_reason.clone().unwrap_or_default();
    for (k, (name, v, exact)) in [
        ("eta*", Some(&c.eta), Some(m.eta_star)),
        ("kappa*", c.kappa.as_ref(), m.kappa_star),
        ("mu*", c.mu.as_ref(), m.mu_star),
    ]
    .into_iter()
    .enumerate()
    {
        match (v, exact) {
            (Some(v), Some(x)) => {
                // eta, kappa: the integrand is one exponential from C(0), so the simulated
                // value is the exact one scaled by C(0)/identity
                let scaled = if k < 2 {
                    let e = &r.equal_time[k];
                    num(x * e.correlation.value / e.identity.value, 6)
                } else {
                    "-".to_string()
                };
                let _ = writeln!(
                    s,
                    "{:<6} {:>22} {:>10} {:>12} {:>22}",
                    name,
                    v.reported
                        .as_ref()
                        .map_or_else(|| pm(&v.estimate), |r| with_err(r.value, r.total)),
                    num(v.tail.value, 3),
                    num(x, 6),
                    scaled
                );
            }
            _ => {
                let _ = writeln!(s, "{name:<6} {NO_VALUE} ({reason})");
            }
        }
    }
    let _ = writeln!(
        s,
        "DSMC +- is the total: the tail bound, the finite-size bound (C/n |value|) and 2 standard errors. Exact: references::maxwell (Santos' reduced units)"
    );
    s.push_str(&equal_time_and_verdict(c));
    s
}

/// The lines both tables end with: the tail note, the s = 0 identities and the verdict.
fn equal_time_and_verdict(c: &Comparison) -> String {
    let r = &c.run;
    let mut s = String::new();
    let _ = writeln!(s, "tail: {}", c.tail_note);
    let _ = writeln!(
        s,
        "s = 0: correlation <A B>/n, one-particle moment, exact identity of the source"
    );
    for (name, e) in ["F  (eta)", "K3 (kappa)", "K1 (mu)"]
        .iter()
        .zip(&r.equal_time)
    {
        let _ = writeln!(
            s,
            "  {:<10} {:>20} {:>20} {:>20}",
            name,
            pm(&e.correlation),
            pm(&e.one_particle),
            pm(&e.identity)
        );
    }
    if c.verdict.ok {
        let _ = writeln!(s, "verdict: ok");
    } else {
        for f in &c.verdict.flags {
            let _ = writeln!(s, "verdict: {f}");
        }
    }
    s
}
