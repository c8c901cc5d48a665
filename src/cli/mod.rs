//! Command-line front end of the `sonine` and `spectrum` binaries, compiled once into the library
//! behind the `cli` feature (the binaries in `src/bin/` are thin entry points): parsing with clap,
//! one file per subcommand calling the library, shared formatting in [`format`], and wall-clock
//! timing ([`benchmark`], the only place that reads a clock). Nothing in the library's physics
//! modules depends on this module. Every failure is one line on stderr and exit status 2.
#![allow(missing_docs)]

mod bench_accuracy;
pub mod benchmark;
mod common;
mod converge;
mod dsmc;
mod dsmc_green_kubo;
mod dsmc_response;
mod format;
mod hcs;
mod modes;
mod profile;
mod spectrum;
mod transport;

use bench_accuracy::{run_bench_accuracy, BenchAccuracyArgs};
use clap::{CommandFactory, Parser, Subcommand};
use converge::{run_converge, ConvergeArgs};
use dsmc::{run_dsmc, DsmcArgs};
use hcs::{run_hcs, HcsArgs};
use modes::{run_modes, ModesArgs};
use profile::{run_profile, ProfileArgs};
use sonine::error::Result;
use spectrum::{run_spectrum, SpectrumArgs};
use transport::{run_transport, TransportArgs};

/// Top-level CLI of `sonine`.
#[derive(Parser, Debug)]
#[command(
    name = "sonine",
    version,
    about = "Linearized inelastic Boltzmann equation around the HCS: spectrum, transport coefficients, vibrated-gas profiles, finite-k modes and DSMC"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Eigenvalues (and optionally eigenvectors, matrices) of the Galerkin blocks.
    Spectrum(SpectrumArgs),
    /// Transport coefficients kappa*, mu*, eta* from the full operator, next to every closed-form approximation.
    Transport(TransportArgs),
    /// Convergence study in the basis size N (and scale theta) with verdicts per quantity.
    Converge(ConvergeArgs),
    /// Run time against error: Gauss and Monte Carlo engines against a high-accuracy Gauss reference.
    BenchAccuracy(BenchAccuracyArgs),
    /// Self-consistent homogeneous cooling state in K Sonine terms, with the convergence-in-K table.
    Hcs(HcsArgs),
    /// Steady Navier-Stokes profile of the open vibrated gas (temperature minimum, density maximum) with full-operator or closed-form coefficients.
    Profile(ProfileArgs),
    /// Hydrodynamic modes at finite wavenumber (Lambda - i k c_z): dispersion relations, critical wavenumbers, Navier-Stokes comparison.
    Modes(ModesArgs),
    /// Particle simulations (DSMC) of the cooling state and of the open vibrated gas.
    Dsmc(DsmcArgs),
}

/// Print the error as one line and return exit status 2. A clap error renders as several lines
/// (the message, a blank line, `  tip: a similar argument exists: '--alpha'`, the usage): the
/// message, the possible values and every `tip:` line are kept, joined on one line; the usage is
/// dropped.
fn fail(e: impl std::fmt::Display) -> i32 {
    eprintln!("error: {}", one_line(&e.to_string()));
    2
}

/// The first line of a message followed by its `tip:` and `[possible values: ..]` lines,
/// `first ([possible values: ..]; tip: ...)`. A first line that ends in `:` introduces a list
/// (clap's "the following required arguments were not provided:" and its indented `--flag`
/// lines up to the blank line): the list is kept on that line, `first: --a, --b`.
fn one_line(msg: &str) -> String {
    let mut raw = msg.lines().map(str::trim).skip_while(|l| l.is_empty());
    let mut first = raw.next().unwrap_or("unknown error").to_string();
    if first.ends_with(':') {
        let items: Vec<&str> = raw.by_ref().take_while(|l| !l.is_empty()).collect();
        if !items.is_empty() {
            first = format!("{first} {}", items.join(", "));
        }
    }
    let lines = raw.filter(|l| !l.is_empty());
    let tips: Vec<&str> = lines
        .filter(|l| l.starts_with("tip:") || l.starts_with("[possible values:"))
        .collect();
    if tips.is_empty() {
        first
    } else {
        format!("{first} ({})", tips.join("; "))
    }
}

/// Let every option that takes a value accept a negative number as that value (`--theta -1`
/// reaches the range check instead of being read as an unknown flag `-1`), in the command and
/// all its subcommands. Only tokens that look like numbers are affected (`--theta --json` still
/// reports the missing value), except for comma lists, whose values may start with a hyphen
/// (`--auto-thetas -1,2` reaches the check of its first element).
fn negative_numbers(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|a| {
        if !a.get_action().takes_values() {
            a
        } else if a.get_value_delimiter().is_some() {
            a.allow_hyphen_values(true)
        } else {
            a.allow_negative_numbers(true)
        }
    })
    .mut_subcommands(negative_numbers)
}

fn parse_or_exit<T: Parser>(
    args: impl IntoIterator<Item = std::ffi::OsString>,
) -> std::result::Result<T, i32> {
    let parsed = negative_numbers(T::command())
        .try_get_matches_from(args)
        .and_then(|m| T::from_arg_matches(&m));
    match parsed {
        Ok(c) => Ok(c),
        Err(e) => match e.kind() {
            clap::error::ErrorKind::DisplayHelp
            | clap::error::ErrorKind::DisplayVersion
            | clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                let _ = e.print();
                Err(0)
            }
            _ => Err(fail(e.to_string().trim_start_matches("error: "))),
        },
    }
}

fn emit(r: Result<String>) -> i32 {
    use std::io::Write;
    match r {
        Ok(s) => {
            // a closed pipe (`sonine ... | head`) is not an error worth a panic
            let mut out = std::io::stdout().lock();
            let _ = writeln!(out, "{s}").and_then(|_| out.flush());
            0
        }
        Err(e) => fail(e),
    }
}

/// Run one parsed subcommand: its output (table, CSV or JSON) as a string.
fn dispatch(cli: &Cli) -> Result<String> {
    faer::set_global_parallelism(faer::Par::Seq);
    match &cli.command {
        Command::Spectrum(a) => run_spectrum(a),
        Command::Hcs(a) => run_hcs(a),
        Command::Transport(a) => run_transport(a),
        Command::Converge(a) => run_converge(a),
        Command::BenchAccuracy(a) => run_bench_accuracy(a),
        Command::Profile(a) => run_profile(a),
        Command::Modes(a) => run_modes(
            a,
            &sonine::collision::gauss::GaussEngine::with_interaction(
                a.model.interaction(a.common.dim)?,
            ),
        ),
        Command::Dsmc(a) => run_dsmc(a),
    }
}

/// Entry point of the `sonine` binary; returns the process exit status.
pub fn main_sonine(args: impl IntoIterator<Item = std::ffi::OsString>) -> i32 {
    let cli: Cli = match parse_or_exit(args) {
        Ok(c) => c,
        Err(code) => return code,
    };
    emit(dispatch(&cli))
}

/// Why an in-process run ([`run_in_process`]) gave no output.
#[derive(Debug, Clone, PartialEq)]
pub enum RunError {
    /// The arguments were refused (clap) or a parameter is out of range: bad input. The message
    /// is the one line the binary prints after `error: `.
    Input(String),
    /// The computation itself failed (no convergence, no certified value, no steady profile,
    /// a linear-algebra failure), with the library's message.
    Computation(String),
}

/// Run `sonine ARGS...` inside the calling process and return what the binary would print on
/// stdout (the Python bindings' route, so that they share the command line's defaults,
/// refusals, verdicts and serialisation: the same inputs give the same bytes). `args` excludes
/// the program name. `--help` and `--version` are input errors here (there is no terminal).
pub fn run_in_process<I, S>(args: I) -> std::result::Result<String, RunError>
where
    I: IntoIterator<Item = S>,
    S: Into<std::ffi::OsString>,
{
    let argv =
        std::iter::once(std::ffi::OsString::from("sonine")).chain(args.into_iter().map(Into::into));
    let cli = negative_numbers(Cli::command())
        .try_get_matches_from(argv)
        .and_then(|m| <Cli as clap::FromArgMatches>::from_arg_matches(&m))
        .map_err(|e| RunError::Input(one_line(e.to_string().trim_start_matches("error: "))))?;
    dispatch(&cli).map_err(|e| {
        let msg = one_line(&e.to_string());
        if e.is_input() {
            RunError::Input(msg)
        } else {
            RunError::Computation(msg)
        }
    })
}

/// Standalone `spectrum` binary: same arguments as `sonine spectrum`.
#[derive(Parser, Debug)]
#[command(
    name = "spectrum",
    version,
    about = "Eigenvalues of the Galerkin blocks of the linearized HCS operator"
)]
struct SpectrumCli {
    #[command(flatten)]
    args: SpectrumArgs,
}

/// Entry point of the `spectrum` binary; returns the process exit status.
pub fn main_spectrum(args: impl IntoIterator<Item = std::ffi::OsString>) -> i32 {
    let cli: SpectrumCli = match parse_or_exit(args) {
        Ok(c) => c,
        Err(code) => return code,
    };
    faer::set_global_parallelism(faer::Par::Seq);
    emit(run_spectrum(&cli.args))
}
