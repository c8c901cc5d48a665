//! The binaries refuse bad input: one line on stderr and a non-zero exit, never a panic;
//! options a route does not honour are refused with a message naming them, negative numbers
//! reach the range checks, a mistyped flag gets a suggestion, and `--help` lists only what a
//! subcommand honours.
//!
//! Kind: contract tests of the command line; they judge behaviour, not numbers.

mod common;
use common::cli::refusal;
use common::{assert_one_line_error, run, SONINE, SPECTRUM};

#[test]
fn spectrum_rejects_bad_input() {
    for args in [
        &["--alpha", "0"][..],
        &["--alpha", "1.2"],
        &["--alpha", "-0.5"],
        &["--alpha", "nan"],
        &["--alpha", "x"],
        &["--dim", "4"],
        &["--dim", "1"],
        &["--basis", "0"],
        &["--basis", "100"],
        &["--blocks", "13"],
        &["--theta", "-1"],
        &["--reference", "bogus"],
        &["--no-such-flag"],
        // conflicting or inapplicable options
        &["--vectors", "--no-condition"],
        &["--samples", "1000"],
        &["--seed", "3"],
        &["--batches", "4"],
        &["--engine", "bogus"],
        &["--engine", "montecarlo", "--batches", "1"],
        &[
            "--engine",
            "montecarlo",
            "--samples",
            "15",
            "--batches",
            "8",
        ],
    ] {
        assert_one_line_error(SPECTRUM, args);
        let mut v = vec!["spectrum"];
        v.extend_from_slice(args);
        assert_one_line_error(SONINE, &v);
    }
}

#[test]
fn transport_hcs_converge_reject_bad_input() {
    for args in [
        &["transport", "--alpha", "1.5"][..],
        &["transport", "--alpha", "0.9:0.1:0.1"],
        &["transport", "--alpha", "0.1:0.9:0"],
        &["transport", "--basis", "abc"],
        &["transport", "--basis", "99"],
        &["transport", "--quantities", "kappa,zeta"],
        &["transport", "--curves", "10"],
        &["transport", "--curves", "1e308:3"],
        &["transport", "--basis", "1"],
        &["transport", "--theta", "0.25"],
        &["transport", "--basis", "8", "--theta", "0.25"],
        &["transport", "--csv", "--json"],
        &["transport", "--theta", "2"],
        &["transport", "--basis", "8", "--auto-max", "12"],
        &["transport", "--basis", "auto", "--curves", "10:5"],
        &["transport", "--engine", "montecarlo"],
        &[
            "transport",
            "--basis",
            "4",
            "--engine",
            "montecarlo",
            "--curves",
            "10:5",
        ],
        &["transport", "--auto-max", "1"],
        &["transport", "--auto-max", "49"],
        &["transport", "--reference", "hcs:x"],
        &["converge", "--csv", "--json"],
        &["converge", "--samples", "10"],
        &["converge", "--engine", "montecarlo"],
        &["transport", "--dim", "5"],
        &["hcs", "--terms", "1"],
        &["hcs", "--terms", "99"],
        &["hcs", "--alpha", "0"],
        &["converge", "--basis", "5:2"],
        &["converge", "--basis", "2:99"],
        &["converge", "--theta", "0"],
        &["nonsense"],
    ] {
        assert_one_line_error(SONINE, args);
    }
}

/// `--help` lists only what a subcommand honours.
#[test]
fn help_lists_only_honoured_options() {
    let (code, out, _) = run(SONINE, &["converge", "--help"]);
    assert_eq!(code, 0);
    for o in [
        "--engine",
        "--samples",
        "--seed",
        "--batches",
        "--time-budget",
    ] {
        assert!(!out.contains(o), "converge --help lists {o}");
    }
    let (_, out, _) = run(SONINE, &["transport", "--help"]);
    assert!(!out.contains("--time-budget"));
    assert!(out.contains("--auto-max") && out.contains("--engine"));
}

/// Options the chosen route does not honour are refused, each with a message naming it.
#[test]
fn nonsense_options_are_refused() {
    for (args, want) in [
        (
            &["transport", "--samples", "100"][..],
            "--samples applies only to --engine montecarlo",
        ),
        (
            &["transport", "--basis", "4", "--batches", "4"],
            "--batches applies only to --engine montecarlo",
        ),
        (
            &["transport", "--basis", "4", "--seed", "2"],
            "--seed applies only to --engine montecarlo",
        ),
        (
            &["transport", "--auto-first", "16", "--auto-max", "10"],
            "--auto-first (16) must not exceed --auto-max (10)",
        ),
        (
            &["transport", "--auto-first", "20"],
            "--auto-first (20) must not exceed --auto-max (16)",
        ),
        (
            &[
                "transport",
                "--basis",
                "4",
                "--engine",
                "montecarlo",
                "--samples",
                "10",
            ],
            "--samples must be at least 2 x --batches",
        ),
        (&["converge", "--basis", "5:3"], "min > max (5 > 3)"),
        (&["converge", "--basis", "0:3"], "min must be at least 1"),
        (
            &["modes", "--samples", "100"],
            "unexpected argument '--samples'",
        ),
        (&["spectrum", "--csv", "--vectors"], "cannot be used with"),
    ] {
        let err = refusal(args);
        assert!(err.contains(want), "{args:?}: {err}");
    }
}

/// Negative numbers parse without `=` and reach the range checks (before, `--theta -1` was
/// read as an unknown flag `-1`), for single values and for lists and grids.
#[test]
fn negative_numbers_reach_the_range_checks() {
    let theta = "basis scale theta must be finite and in [1, 8], got -1";
    let alpha = "alpha must lie in (0, 1], got -0.5";
    let k = "wavenumber k must be finite and >= 0";
    for (args, want) in [
        (&["spectrum", "--theta", "-1"][..], theta),
        (&["transport", "--basis", "4", "--theta", "-1"], theta),
        (&["transport", "--auto-thetas", "-1"], theta),
        (&["transport", "--auto-thetas", "-1,2"], theta),
        (&["converge", "--theta", "-1"], theta),
        (&["converge", "--theta", "-1,2"], theta),
        (&["hcs", "--theta", "-1"], theta),
        (&["modes", "--theta", "-1"], theta),
        (&["spectrum", "--alpha", "-0.5"], alpha),
        (&["converge", "--alpha", "-0.5"], alpha),
        (&["hcs", "--alpha", "-0.5"], alpha),
        (&["modes", "--alpha", "-0.5"], alpha),
        (
            &["transport", "--alpha", "-0.5:0.5:0.1"],
            "alpha must lie in (0, 1]",
        ),
        (&["modes", "--k", "-0.1:1:0.1"], k),
        (&["spectrum", "--k", "-1"], k),
        (
            &["spectrum", "--basis", "-3"],
            "invalid value '-3' for '--basis",
        ),
    ] {
        let err = refusal(args);
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!err.contains("unexpected argument"), "{args:?}: {err}");
    }
    // a missing value is still reported as missing, not taken from the next flag
    let err = refusal(&["spectrum", "--theta", "--json"]);
    assert!(err.contains("a value is required"), "{err}");
}

/// A mistyped flag keeps clap's suggestion on the one error line (before, only the first line
/// of clap's message was printed); an invalid choice lists the possible values.
#[test]
fn mistyped_flags_get_a_suggestion() {
    for (args, want) in [
        (
            &["spectrum", "--alpah", "0.5"][..],
            "tip: a similar argument exists: '--alpha'",
        ),
        (&["transport", "--quantitys", "mu"], "'--quantities'"),
        (&["converge", "--bass", "2:4"], "'--basis'"),
        (
            &["transport", "--engine", "gaus"],
            "[possible values: gauss, montecarlo]",
        ),
    ] {
        let err = refusal(args);
        assert!(err.contains(want), "{args:?}: {err}");
    }
    assert_one_line_error(SPECTRUM, &["--alpah", "0.5"]);
    assert!(run(SPECTRUM, &["--alpah", "0.5"]).2.contains("'--alpha'"));
}
