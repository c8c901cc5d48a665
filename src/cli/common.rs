//! Options and parsers shared by several subcommands.

use clap::{Args, ValueEnum};
use sonine::collision::montecarlo::MonteCarloEngine;
use sonine::error::{Result, SonineError};
use sonine::model::reference::ReferenceState;

/// Default coefficient of normal restitution of every subcommand that takes `--alpha`
/// (`spectrum`, `transport`, `converge`, `hcs`, `modes`): a moderately inelastic gas, where the
/// first-Sonine reference is accurate (|a2| ~ 0.013 at d = 3), every coefficient is certified
/// by the default `transport` study and the default `modes` grid covers both critical
/// wavenumbers. The vibrated-gas scenes (`profile`, `dsmc`) choose their own alpha with the
/// scene (docs/profile.md, docs/dsmc.md).
pub const DEFAULT_ALPHA: f64 = 0.8;
/// [`DEFAULT_ALPHA`] as the text clap parses for list-valued `--alpha` options.
pub const DEFAULT_ALPHA_STR: &str = "0.8";
/// Default basis scale theta of the single-theta calculations (`spectrum`, `hcs`, `modes`,
/// `transport --basis N`): the trial Gaussian exp(-c^2) of the reference state.
pub const DEFAULT_THETA: f64 = 1.0;

/// Default basis scales of the convergence studies, `transport --basis auto` and `converge`:
/// those of the library's automatic study, [`sonine::convergence::AutoOptions`] (1, 1.5, 2).
pub fn default_thetas() -> Vec<f64> {
    sonine::convergence::AutoOptions::default().thetas
}

/// Options shared by `modes` (exact Gauss engine only).
#[derive(Args, Debug, Clone)]
pub struct Common {
    /// Spatial dimension (2 = disks, 3 = spheres).
    #[arg(long, default_value_t = 3)]
    pub dim: usize,
    /// Basis scale theta (trial Gaussian exp(-c^2/theta)).
    #[arg(long, default_value_t = DEFAULT_THETA)]
    pub theta: f64,
    /// Reference state: `sonine1` (the seed's first-Sonine chi) or `hcs:K` (self-consistent HCS with K Sonine terms).
    #[arg(long, default_value = "sonine1")]
    pub reference: String,
    /// Machine-readable JSON on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// No progress output on stderr.
    #[arg(long)]
    pub quiet: bool,
}

/// Collision engine of the subcommands that accept a statistical one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum EngineChoice {
    /// Exact Gauss quadrature.
    Gauss,
    /// Monte Carlo sampling; values with batch error bars.
    Montecarlo,
}

/// Monte Carlo samples per block over all batches, when `--samples` is not given.
pub const DEFAULT_SAMPLES: u64 = 1_000_000;
/// Monte Carlo batches, when `--batches` is not given.
pub const DEFAULT_BATCHES: usize = 8;
/// Monte Carlo seed, when `--seed` is not given.
pub const DEFAULT_SEED: u64 = 1;

/// Collision-engine selection: `--engine` and the Monte Carlo options, which are refused with
/// the Gauss engine.
#[derive(Args, Debug, Clone)]
pub struct EngineArgs {
    /// Collision engine.
    #[arg(long, value_enum, default_value_t = EngineChoice::Gauss)]
    pub engine: EngineChoice,
    /// Monte Carlo only: samples per block, over all batches [default: 1000000].
    #[arg(long)]
    pub samples: Option<u64>,
    /// Monte Carlo only: independent batches B for the error bars (one standard error s/sqrt(B)
    /// of the batch mean; its coverage is Student's t with B - 1 degrees of freedom)
    /// [default: 8].
    #[arg(long)]
    pub batches: Option<usize>,
    /// Monte Carlo only: random seed; the same seed gives the same numbers [default: 1].
    #[arg(long)]
    pub seed: Option<u64>,
}

/// Validated Monte Carlo settings (the `monte_carlo` object of the JSON outputs).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct MonteCarloSettings {
    /// Samples per block over all batches.
    pub samples: u64,
    /// Independent batches B.
    pub batches: usize,
    /// Samples of one batch, samples / B.
    pub samples_per_batch: u64,
    /// Seed of batch 0 (batch b uses [`MonteCarloEngine::batch`]).
    pub seed: u64,
}

impl MonteCarloSettings {
    /// The engine of batch b: samples/B samples and a seed derived from `seed` and b.
    pub fn batch(&self, b: usize) -> MonteCarloEngine {
        MonteCarloEngine::batch(self.samples, self.batches, self.seed, b)
    }
}

impl EngineArgs {
    /// None for the Gauss engine (an error if a Monte Carlo option was given with it), else the
    /// validated settings: at least 2 batches and 2 samples per batch.
    pub fn monte_carlo(&self) -> Result<Option<MonteCarloSettings>> {
        if self.engine == EngineChoice::Gauss {
            for (given, name) in [
                (self.samples.is_some(), "--samples"),
                (self.batches.is_some(), "--batches"),
                (self.seed.is_some(), "--seed"),
            ] {
                if given {
                    return Err(SonineError::InvalidParameter(format!(
                        "{name} applies only to --engine montecarlo"
                    )));
                }
            }
            return Ok(None);
        }
        let samples = self.samples.unwrap_or(DEFAULT_SAMPLES);
        let batches = self.batches.unwrap_or(DEFAULT_BATCHES);
        if batches < 2 {
            return Err(SonineError::InvalidParameter(format!(
                "--batches must be at least 2 for an error bar, got {batches}"
            )));
        }
        if samples < 2 * batches as u64 {
            return Err(SonineError::InvalidParameter(format!(
                "--samples must be at least 2 x --batches = {}, got {samples}",
                2 * batches
            )));
        }
        Ok(Some(MonteCarloSettings {
            samples,
            batches,
            samples_per_batch: samples / batches as u64,
            seed: self.seed.unwrap_or(DEFAULT_SEED),
        }))
    }
}

/// Parse `sonine1` / `hcs:K` into a reference state.
pub fn parse_reference(spec: &str, d: usize, alpha: f64) -> Result<ReferenceState> {
    sonine::hcs::reference_state(
        &spec.parse::<sonine::model::reference::ReferenceSpec>()?,
        d,
        alpha,
    )
}

/// The reference's name in the output: `--reference` for hard spheres, `maxwell-exact` (the
/// model's closed-form a2 and zeta0) for the Maxwell model.
pub fn reference_label(model: sonine::collision::Kernel, spec: &str) -> String {
    match model {
        sonine::collision::Kernel::HardSpheres => spec.to_string(),
        sonine::collision::Kernel::Maxwell => "maxwell-exact".to_string(),
    }
}

/// The reference state of `--reference` under `--model`: hard spheres parse it
/// ([`parse_reference`]); the inelastic Maxwell model linearises around its exact a2 and zeta0
/// (docs/theory.md section 13) and accepts only the default `sonine1` spelling of the flag.
pub fn model_reference(
    model: sonine::collision::Kernel,
    spec: &str,
    d: usize,
    alpha: f64,
) -> Result<ReferenceState> {
    match model {
        sonine::collision::Kernel::HardSpheres => parse_reference(spec, d, alpha),
        sonine::collision::Kernel::Maxwell => {
            if spec != "sonine1" {
                return Err(SonineError::InvalidParameter(
                    "--model maxwell linearises around its exact a2 and zeta0 (docs/theory.md section 13): leave --reference at its default".into(),
                ));
            }
            Ok(sonine::report::reference::maxwell(d, alpha)?.state)
        }
    }
}

/// Parse a grid specification: a number, a comma list or `start:stop:step` (stop included, at
/// most `max_points` points; values rounded to 1e-12 so that 0.1 steps land on decimals).
/// `what` names the option in errors.
pub fn parse_grid(s: &str, what: &str, max_points: usize) -> Result<Vec<f64>> {
    let bad = || SonineError::InvalidParameter(format!("cannot parse {what} `{s}`"));
    let num = |t: &str| t.trim().parse::<f64>().map_err(|_| bad());
    let v: Vec<f64> = if s.contains(':') {
        let p: Vec<&str> = s.split(':').collect();
        if p.len() != 3 {
            return Err(bad());
        }
        let (a, b, h) = (num(p[0])?, num(p[1])?, num(p[2])?);
        let ok = h > 0.0 && h.is_finite() && b >= a && a.is_finite() && b.is_finite();
        if !ok {
            return Err(SonineError::InvalidParameter(format!(
                "{what} range `{s}` needs start <= stop and step > 0"
            )));
        }
        let n = ((b - a) / h + 1e-9).floor() as usize;
        if n >= max_points {
            return Err(SonineError::InvalidParameter(format!(
                "{what} range has too many points (at most {max_points})"
            )));
        }
        (0..=n)
            .map(|i| ((a + i as f64 * h) * 1e12).round() / 1e12)
            .collect()
    } else {
        s.split(',').map(num).collect::<Result<_>>()?
    };
    if v.is_empty() {
        return Err(bad());
    }
    Ok(v)
}

/// Parse an alpha specification: `0.8`, `0.5,0.7,0.9` or `0.1:1.0:0.05` (stop included).
pub fn parse_alphas(s: &str) -> Result<Vec<f64>> {
    let v = parse_grid(s, "alpha", 100_001)?;
    for &a in &v {
        sonine::model::check_alpha(a)?;
    }
    Ok(v)
}

/// Parse `s_max:n` into a grid of n points on [0, s_max].
pub fn parse_curves(s: &str) -> Result<Vec<f64>> {
    let bad = || SonineError::InvalidParameter(format!("--curves expects s_max:n, got `{s}`"));
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let smax: f64 = a.trim().parse().map_err(|_| bad())?;
    let n: usize = b.trim().parse().map_err(|_| bad())?;
    if !(smax > 0.0 && smax <= 1e6 && (2..=100_000).contains(&n)) {
        return Err(SonineError::InvalidParameter(format!(
            "--curves expects s_max:n with 0 < s_max <= 1e6 and 2 <= n <= 100000, got `{s}`"
        )));
    }
    Ok((0..n).map(|i| smax * (i as f64 / (n - 1) as f64)).collect())
}

pub fn progress(n: usize, quiet: bool, what: &str) -> indicatif::ProgressBar {
    if quiet || n < 2 {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(n as u64);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    pb.set_message(what.to_string());
    pb
}

/// Parse `min:max` (inclusive) for basis ranges.
pub fn parse_basis_range(s: &str) -> Result<(usize, usize)> {
    let bad = || SonineError::InvalidParameter(format!("--basis expects min:max, got `{s}`"));
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let lo: usize = a.trim().parse().map_err(|_| bad())?;
    let hi: usize = b.trim().parse().map_err(|_| bad())?;
    if lo == 0 {
        return Err(SonineError::InvalidParameter(format!(
            "--basis `{s}`: min must be at least 1"
        )));
    }
    if hi < lo {
        return Err(SonineError::InvalidParameter(format!(
            "--basis `{s}`: min > max ({lo} > {hi})"
        )));
    }
    if hi > sonine::model::basis::MAX_BASIS {
        return Err(SonineError::InvalidBasis {
            got: hi,
            max: sonine::model::basis::MAX_BASIS,
        });
    }
    Ok((lo, hi))
}

/// A list of alpha values (`--alpha`); an alias so clap takes it as one value, parsed by
/// [`alpha_list`].
pub type AlphaList = Vec<f64>;

/// clap value parser of `--alpha`: `0.8`, `0.5,0.7,0.9` or `0.1:1.0:0.05` (stop included).
pub fn alpha_list(s: &str) -> Result<AlphaList> {
    parse_alphas(s)
}

/// clap value parser of `--quantities`: the library's [`sonine::transport::Quantities`].
pub fn quantities(s: &str) -> Result<sonine::transport::Quantities> {
    s.parse()
}

/// clap value parser of `--reference` where the library's default is allowed: `best` or a
/// [`sonine::model::reference::ReferenceSpec`].
pub fn reference_choice(s: &str) -> Result<sonine::report::reference::ReferenceChoice> {
    s.parse()
}

/// A collision model name (`hard-spheres`, `maxwell`).
pub fn kernel(s: &str) -> Result<sonine::collision::Kernel> {
    s.parse()
}

/// A basis choice: a convergence study (`auto`) or a fixed number of radial functions N.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BasisChoice {
    /// Convergence study under the deterministic budget of the `--auto-*` options.
    Auto,
    /// N radial functions per block.
    Fixed(usize),
}

/// clap value parser of `--basis` for `transport`: `auto` or an integer in 1..=MAX_BASIS.
pub fn basis_choice(s: &str) -> Result<BasisChoice> {
    let t = s.trim();
    if t == "auto" {
        return Ok(BasisChoice::Auto);
    }
    let n: usize = t.parse().map_err(|_| {
        SonineError::InvalidParameter(format!("--basis expects an integer or `auto`, got `{s}`"))
    })?;
    sonine::model::basis::check_basis_size(n)?;
    Ok(BasisChoice::Fixed(n))
}

/// clap value parser of a basis range `min:max` (inclusive).
pub fn basis_range(s: &str) -> Result<(usize, usize)> {
    parse_basis_range(s)
}

/// clap value parser of a basis scale theta (validated by the library's rule).
pub fn theta(s: &str) -> Result<f64> {
    let t: f64 = s
        .trim()
        .parse()
        .map_err(|_| SonineError::InvalidParameter(format!("cannot parse theta `{s}`")))?;
    sonine::model::basis::check_theta(t)
}

/// clap value parser of the dimension d (2 or 3).
pub fn dim(s: &str) -> Result<usize> {
    let d: usize = s
        .trim()
        .parse()
        .map_err(|_| SonineError::InvalidParameter(format!("cannot parse dimension `{s}`")))?;
    sonine::model::check_dim(d)?;
    Ok(d)
}

/// Serialise to pretty JSON (the `--json` output of every subcommand).
pub fn to_json<T: serde::Serialize>(x: &T) -> Result<String> {
    serde_json::to_string_pretty(x).map_err(|e| SonineError::InvalidParameter(e.to_string()))
}

/// Write records with the csv crate (quoting fields that need it); `header` first, no final
/// newline.
pub fn to_csv(header: &[&str], records: &[Vec<String>]) -> Result<String> {
    let err = |e: &dyn std::fmt::Display| SonineError::InvalidParameter(format!("csv: {e}"));
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).map_err(|e| err(&e))?;
    for r in records {
        w.write_record(r).map_err(|e| err(&e))?;
    }
    let bytes = w.into_inner().map_err(|e| err(&e))?;
    // the caller prints the text with its own final newline
    String::from_utf8(bytes)
        .map(|t| t.trim_end_matches('\n').to_string())
        .map_err(|e| err(&e))
}
