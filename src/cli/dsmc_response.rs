//! `sonine dsmc response`: the Boltzmann eta*, kappa*, mu* by DSMC linear response from
//! molecularly chaotic initial states, next to the full operator (default reference and the
//! simulation's measured moments), first and modified Sonine (library:
//! [`sonine::dsmc::response`]).

use super::format::{num, pm, with_err, NO_VALUE};
use clap::Args;
use serde::Serialize;
use sonine::dsmc::green_kubo::{self, GreenKuboConfig};
use sonine::dsmc::response::{measure, ResponseComparison, ResponseConfig, ResponseValue};
use sonine::error::Result;
use sonine::transport::Quantity;
use std::fmt::Write;

/// Arguments of `dsmc response`.
#[derive(Args, Debug, Clone)]
pub struct DsmcResponseArgs {
    /// Spatial dimension (2 or 3).
    #[arg(long, default_value_t = 3)]
    dim: usize,
    /// Coefficient of normal restitution, in (0, 1].
    #[arg(long, default_value_t = super::common::DEFAULT_ALPHA, allow_negative_numbers = true)]
    alpha: f64,
    /// Particles per replica.
    #[arg(long, default_value_t = ResponseConfig::for_dim(3).particles)]
    particles: usize,
    /// Independent replicas (error bars from their spread; at least 2).
    #[arg(long)]
    replicas: Option<usize>,
    /// Map amplitude eps (> 0; the branches run at +-eps and +-2 eps).
    #[arg(long, default_value_t = ResponseConfig::for_dim(3).amplitude, allow_negative_numbers = true)]
    amplitude: f64,
    /// Window s_max of the curves in units l/v0 [default: 4 at d = 2, 2 at d = 3].
    #[arg(long, allow_negative_numbers = true)]
    time: Option<f64>,
    /// Sample step in units l/v0 [default: the window / 40].
    #[arg(long, allow_negative_numbers = true)]
    step: Option<f64>,
    /// Pool size (particles of the HCS run the initial states are drawn from).
    #[arg(long, default_value_t = ResponseConfig::for_dim(3).pool)]
    pool: usize,
    /// Random seed (same seed, same numbers, whatever the thread count).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Skip the full operator at the default reference (the transport report's study).
    #[arg(long)]
    no_default_reference: bool,
    /// Collision model: `hard-spheres` or `maxwell` (the inelastic Maxwell model, held against
    /// its exact closed forms instead of the hard-sphere operator).
    #[arg(long, default_value = "hard-spheres", value_parser = super::common::kernel)]
    model: sonine::collision::Kernel,
    /// Also run the n-particle Green-Kubo scene (`sonine dsmc green-kubo`) at the same
    /// dimension, alpha, particles and seed, and print its eta*, kappa*, mu* next to the
    /// response (JSON key `green_kubo`: that scene's whole output). Costly: at the Green-Kubo
    /// defaults (128 replicas x 6000 collisions per particle at d = 3, 256 x 8000 at d = 2) about
    /// ten times a default response run.
    #[arg(long)]
    green_kubo: bool,
    /// Replicas of the Green-Kubo run [default: the green-kubo scene's].
    #[arg(long, requires = "green_kubo")]
    green_kubo_replicas: Option<usize>,
    /// Measured collisions per particle of each Green-Kubo replica [default: the green-kubo
    /// scene's].
    #[arg(long, requires = "green_kubo", allow_negative_numbers = true)]
    green_kubo_time: Option<f64>,
    /// JSON output (curves, coefficients, spectral values, verdict).
    #[arg(long)]
    json: bool,
    /// No progress bar and no wall-time line on stderr.
    #[arg(long)]
    quiet: bool,
}

/// Run `dsmc response`.
pub fn run_response(a: &DsmcResponseArgs) -> Result<String> {
    let base = ResponseConfig::for_dim(a.dim);
    let time = a.time.unwrap_or(base.time);
    let cfg = ResponseConfig {
        alpha: a.alpha,
        particles: a.particles,
        replicas: a.replicas.unwrap_or(base.replicas),
        amplitude: a.amplitude,
        time,
        step: a.step.unwrap_or(time / 40.0),
        pool: a.pool,
        seed: a.seed,
        model: a.model,
        ..base
    };
    cfg.validate()?;
    // the Green-Kubo run at the same n, validated before anything runs
    let gk_cfg = if a.green_kubo {
        let gk = GreenKuboConfig::for_dim(a.dim);
        let g = GreenKuboConfig {
            alpha: a.alpha,
            particles: a.particles,
            replicas: a.green_kubo_replicas.unwrap_or(gk.replicas),
            collisions: a.green_kubo_time.unwrap_or(gk.collisions),
            seed: a.seed,
            model: a.model,
            ..gk
        };
        g.validate()?;
        Some(g)
    } else {
        None
    };
    let pb = super::common::progress(cfg.replicas, a.quiet, "dsmc response replicas");
    let start = std::time::Instant::now();
    let c = measure(&cfg, !a.no_default_reference, &|k| {
        pb.set_position(k as u64)
    })?;
    let wall = start.elapsed().as_secs_f64();
    pb.finish_and_clear();
    if !a.quiet {
        eprintln!(
            "dsmc response: {} s wall time, {} collisions/s",
            num(wall, 3),
            num(c.run.accepted as f64 / wall.max(1e-9), 3)
        );
    }
    let gk = match gk_cfg {
        Some(g) => {
            let pb = super::common::progress(g.replicas, a.quiet, "dsmc green-kubo replicas");
            let start = std::time::Instant::now();
            let r = green_kubo::run(&g, &|k| pb.set_position(k as u64))?;
            pb.finish_and_clear();
            if !a.quiet {
                eprintln!(
                    "dsmc green-kubo (same n): {} s wall time",
                    num(start.elapsed().as_secs_f64(), 3)
                );
            }
            Some(green_kubo::compare(r)?)
        }
        None => None,
    };
    let out = ResponseOut {
        response: &c,
        green_kubo: gk.as_ref(),
    };
    if a.json {
        return super::common::to_json(&out);
    }
    Ok(table(&out))
}

/// The response output, and the n-particle Green-Kubo run at the same n when asked
/// (`--green-kubo`; absent from the JSON otherwise, which is then the response's alone).
#[derive(Serialize)]
struct ResponseOut<'a> {
    #[serde(flatten)]
    response: &'a ResponseComparison,
    #[serde(skip_serializing_if = "Option::is_none")]
    green_kubo: Option<&'a green_kubo::Comparison>,
}

/// The Green-Kubo value with its printed total bar (or one standard error without it).
fn gk_reported(m: &green_kubo::GreenKuboValue) -> String {
    m.reported
        .as_ref()
        .map_or_else(|| pm(&m.estimate), |r| with_err(r.value, r.total))
}

fn reported(m: &ResponseValue) -> String {
    m.reported
        .as_ref()
        .map_or_else(|| pm(&m.estimate), |r| with_err(r.value, r.total))
}

fn table(out: &ResponseOut) -> String {
    let c = out.response;
    if let Some(m) = &c.maxwell {
        return table_maxwell(c, m);
    }
    let r = &c.run;
    let cfg = &r.config;
    let mut s = String::new();
    let (kappa, mu) = match (&c.kappa, &c.mu) {
        (Some(k), Some(m)) => (k, m),
        _ => {
            let _ = writeln!(s, "kappa*, mu*: {NO_VALUE}");
            return s;
        }
    };
    let _ = writeln!(
        s,
        "DSMC linear response, d = {}, alpha = {}: {} replicas x {} particles from a pool of {}, eps = {} (branches +-eps, +-2 eps), window s_max = {}",
        cfg.d, cfg.alpha, cfg.replicas, cfg.particles, cfg.pool, cfg.amplitude, cfg.time
    );
    let _ = writeln!(
        s,
        "pool: a2 = {}, a3 = {}, zeta0 = {}, nu = {} ({} epochs)",
        pm(&r.pool.a2),
        pm(&r.pool.a3),
        pm(&r.pool.zeta0),
        pm(&r.pool.nu),
        r.pool.epochs
    );
    let _ = write!(
        s,
        "{:<6} {:>22} {:>10} {:>6} {:>10} {:>22} {:>22} {:>10} {:>10}",
        "",
        "response",
        "1 stderr",
        "s_w",
        "tail",
        "full (default ref.)",
        "full (pool moments)",
        "1st Son.",
        "mod. Son."
    );
    let gk_col = |x: String| match out.green_kubo {
        Some(_) => format!(" {x:>22}\n"),
        None => "\n".into(),
    };
    s.push_str(&gk_col("Green-Kubo (same n)".into()));
    let full_pool = |q: Quantity| {
        c.spectral
            .verdicts
            .iter()
            .find(|v| v.quantity == q)
            .map(|v| match (v.value, v.error) {
                (Some(x), Some(e)) => format!("{} {}", with_err(x, e), v.status.as_str()),
                _ => format!("{NO_VALUE} ({})", v.status.as_str()),
            })
            .unwrap_or_else(|| NO_VALUE.to_string())
    };
    let full_def = |k: usize| match &c.full_default {
        Some(f) => match (f[k].value, f[k].error) {
            (Some(x), Some(e)) => format!("{} {}", with_err(x, e), f[k].status),
            (Some(x), None) => format!("{} {}", num(x, 6), f[k].status),
            _ => format!("{NO_VALUE} ({})", f[k].status),
        },
        None => "not asked".to_string(),
    };
    for (k, (name, m, q, fs, ms)) in [
        (
            "eta*",
            &c.eta,
            Quantity::Eta,
            c.first_sonine.eta_star,
            c.modified_sonine.eta_star,
        ),
        (
            "kappa*",
            kappa,
            Quantity::Kappa,
            c.first_sonine.kappa_star,
            c.modified_sonine.kappa_star,
        ),
        (
            "mu*",
            mu,
            Quantity::Mu,
            c.first_sonine.mu_star,
            c.modified_sonine.mu_star,
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let _ = write!(
            s,
            "{:<6} {:>22} {:>10} {:>6} {:>10} {:>22} {:>22} {:>10} {:>10}",
            name,
            reported(m),
            num(m.estimate.stderr().unwrap_or(f64::NAN), 2),
            num(m.s_w, 3),
            num(m.tail.value, 3),
            full_def(k),
            full_pool(q),
            num(fs, 6),
            num(ms, 6)
        );
        let g = out
            .green_kubo
            .and_then(|g| [Some(&g.eta), g.kappa.as_ref(), g.mu.as_ref()][k].map(gk_reported))
            .unwrap_or_default();
        s.push_str(&gk_col(g));
    }
    let _ = writeln!(
        s,
        "response +- is the total: tail bound + finite-size bound (C/n, C = 5 eta, 8 kappa, mu) + 2 standard errors"
    );
    if let Some(g) = out.green_kubo {
        let gc = &g.run.config;
        let _ = writeln!(
            s,
            "Green-Kubo (same n): the n-particle collective correlations of `dsmc green-kubo`, {} replicas x {} particles, {} collisions per particle, +- its total (tail bound + finite-size bound + 2 standard errors); verdict: {}",
            gc.replicas,
            gc.particles,
            gc.collisions,
            if g.verdict.ok { "ok".to_string() } else { g.verdict.flags.join("; ") }
        );
    }
    let _ = writeln!(s, "tail: {}", c.tail_note);
    let _ = writeln!(
        s,
        "truncation study (window integral + spectral tail at s_w), eps dependence, decay rates:"
    );
    for (name, m) in [("eta*", &c.eta), ("kappa*", kappa), ("mu*", mu)] {
        let w: Vec<String> = m
            .windows
            .iter()
            .map(|w| format!("s_w {}: {}", num(w.s_w, 3), pm(&w.estimate)))
            .collect();
        let rate = match &m.measured_rate {
            Some(r) => format!(
                "measured {} (s = {}..{})",
                pm(&r.rate),
                num(r.from, 3),
                num(r.to, 3)
            ),
            None => "not measured".into(),
        };
        let _ = writeln!(
            s,
            "  {:<6} {}; at eps {}, at 2 eps {}; rate: spectral {}, {}",
            name,
            w.join(", "),
            pm(&m.at_eps),
            pm(&m.at_2eps),
            num(m.spectral_rate, 4),
            rate
        );
    }
    let _ = writeln!(
        s,
        "s = 0 identities (extrapolated curve, exact value at the drawn a2):"
    );
    for (name, id) in ["F(0)", "K3(0)", "K1(0)"].iter().zip(&c.identities) {
        let _ = writeln!(
            s,
            "  {:<6} {:>20} {:>20}   difference {}",
            name,
            pm(&id.value),
            pm(&id.exact),
            pm(&id.difference)
        );
    }
    write_tail(&mut s, c);
    s
}

/// The s = 0 identities, the chaos check and the verdict (both tables).
fn write_tail(s: &mut String, c: &ResponseComparison) {
    let r = &c.run;
    let i = &r.initial;
    let _ = writeln!(
        s,
        "drawn states (chaos check): shear distinct/self = {} / {}, heat-flux distinct/self = {} / {}",
        pm(&i.shear_distinct),
        pm(&i.shear_self),
        pm(&i.heat_distinct),
        pm(&i.heat_self)
    );
    if c.verdict.ok {
        let _ = writeln!(s, "verdict: ok");
    } else {
        for f in &c.verdict.flags {
            let _ = writeln!(s, "verdict: {f}");
        }
    }
}

/// The Maxwell model's table: the response coefficients next to the exact closed forms (the
/// hard-sphere operator does not apply); "none" with the reason where a coefficient does not
/// exist.
fn table_maxwell(
    c: &ResponseComparison,
    m: &sonine::references::maxwell::MaxwellClosedForms,
) -> String {
    let r = &c.run;
    let cfg = &r.config;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "DSMC linear response, inelastic Maxwell model, d = {}, alpha = {}: {} replicas x {} particles from a pool of {}, eps = {}, window s_max = {}",
        cfg.d, cfg.alpha, cfg.replicas, cfg.particles, cfg.pool, cfg.amplitude, cfg.time
    );
    let _ = writeln!(
        s,
        "pool: a2 = {} (exact {}), a3 = {}, zeta0 = {} (exact {}), nu = {} ({} epochs)",
        pm(&r.pool.a2),
        num(m.a2, 6),
        pm(&r.pool.a3),
        pm(&r.pool.zeta0),
        num(m.zeta0, 6),
        pm(&r.pool.nu),
        r.pool.epochs
    );
    let _ = writeln!(
        s,
        "{:<6} {:>22} {:>10} {:>6} {:>10} {:>12} {:>10}",
        "", "response", "1 stderr", "s_w", "tail", "exact (IMM)", "(x-ex)/se"
    );
    let reason = m.no_value_reason.clone().unwrap_or_default();
    for (name, v, exact) in [
        ("eta*", Some(&c.eta), Some(m.eta_star)),
        ("kappa*", c.kappa.as_ref(), m.kappa_star),
        ("mu*", c.mu.as_ref(), m.mu_star),
    ] {
        match (v, exact) {
            (Some(v), Some(x)) => {
                let se = v.estimate.stderr().unwrap_or(f64::NAN);
                let _ = writeln!(
                    s,
                    "{:<6} {:>22} {:>10} {:>6} {:>10} {:>12} {:>10}",
                    name,
                    reported(v),
                    num(se, 2),
                    num(v.s_w, 3),
                    num(v.tail.value, 3),
                    num(x, 6),
                    num((v.estimate.value - x) / se, 2)
                );
            }
            _ => {
                let _ = writeln!(s, "{name:<6} {NO_VALUE} ({reason})");
            }
        }
    }
    let _ = writeln!(
        s,
        "response +- is the total: tail bound + finite-size bound (C/n) + 2 standard errors. Exact: references::maxwell (Santos' reduced units)"
    );
    let _ = writeln!(s, "tail: {}", c.tail_note);
    write_tail(&mut s, c);
    s
}
