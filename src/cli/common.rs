//! Options and parsers shared by several subcommands.

use clap::Args;
use sonine::collision::{gauss::GaussEngine, CollisionEngine};
use sonine::error::{Result, SonineError};
use sonine::model::reference::ReferenceState;

/// Options shared by the physics subcommands.
#[derive(Args, Debug, Clone)]
pub struct Common {
    /// Spatial dimension (2 = disks, 3 = spheres).
    #[arg(long, default_value_t = 3)]
    pub dim: usize,
    /// Basis scale theta (trial Gaussian exp(-c^2/theta)).
    #[arg(long, default_value_t = 1.0)]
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
    /// Collision engine selection.
    #[command(flatten)]
    pub engine: EngineArgs,
}

/// Collision-integral engine selection.
#[derive(Args, Debug, Clone)]
pub struct EngineArgs {
    /// Collision engine: `gauss` (exact quadrature) or `montecarlo`.
    #[arg(long, default_value = "gauss")]
    pub engine: String,
    /// Monte Carlo: samples per block (over all batches).
    #[arg(long, default_value_t = 1_000_000)]
    pub samples: u64,
    /// Monte Carlo: random seed (same seed, same numbers).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Monte Carlo: independent batches B for the error bars (one standard error s/sqrt(B) of
    /// the batch mean; its coverage is Student's t with B - 1 degrees of freedom).
    #[arg(long, default_value_t = 8)]
    pub batches: usize,
}

impl EngineArgs {
    pub fn is_mc(&self) -> Result<bool> {
        match self.engine.as_str() {
            "gauss" => Ok(false),
            "montecarlo" => {
                if self.samples < 2 || self.batches < 2 {
                    return Err(SonineError::InvalidParameter(
                        "--samples and --batches must be at least 2".into(),
                    ));
                }
                Ok(true)
            }
            e => Err(SonineError::InvalidParameter(format!(
                "unknown engine `{e}` (use gauss or montecarlo)"
            ))),
        }
    }

    /// The engine for batch b (Monte Carlo: samples/batches each, seed derived from --seed and b);
    /// `whole` uses all samples in one engine.
    pub fn make(&self, b: usize, whole: bool) -> Result<Box<dyn CollisionEngine>> {
        Ok(if self.is_mc()? {
            let samples = if whole {
                self.samples
            } else {
                (self.samples / self.batches as u64).max(2)
            };
            Box::new(sonine::collision::montecarlo::MonteCarloEngine {
                samples,
                seed: self.seed.wrapping_mul(1_000_003).wrapping_add(b as u64),
            })
        } else {
            Box::new(GaussEngine::default())
        })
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
    if lo == 0 || hi < lo {
        return Err(bad());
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

/// clap value parser of `--reference`: the library's [`sonine::model::reference::ReferenceSpec`].
pub fn reference_spec(s: &str) -> Result<sonine::model::reference::ReferenceSpec> {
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

/// Write records with the csv crate (quoting fields that need it); `header` first.
pub fn to_csv(header: &[&str], records: &[Vec<String>]) -> Result<String> {
    let err = |e: &dyn std::fmt::Display| SonineError::InvalidParameter(format!("csv: {e}"));
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).map_err(|e| err(&e))?;
    for r in records {
        w.write_record(r).map_err(|e| err(&e))?;
    }
    let bytes = w.into_inner().map_err(|e| err(&e))?;
    String::from_utf8(bytes).map_err(|e| err(&e))
}
