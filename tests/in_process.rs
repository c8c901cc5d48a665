//! Kind: agreement of two routes. `sonine::cli::run_in_process` (the Python bindings' route)
//! prints the same bytes as the binary, and sorts its failures into bad input and failed
//! computations as the Python package maps them to ValueError and RuntimeError.

mod common;
use common::{run, SONINE};
use sonine::cli::{run_in_process, RunError};

#[test]
fn in_process_output_is_the_binarys_stdout() {
    for args in [
        &[
            "transport",
            "--dim",
            "2",
            "--alpha",
            "0.6,0.9",
            "--json",
            "--quiet",
        ][..],
        &["transport", "--alpha", "0.7"],
        &["spectrum", "--basis", "4", "--csv"],
        &["hcs", "--terms", "4", "--json"],
        &["profile", "--points", "5", "--json"],
    ] {
        let (code, out, _) = run(SONINE, args);
        assert_eq!(code, 0, "{args:?}");
        let got = run_in_process(args.iter().copied()).unwrap();
        assert_eq!(format!("{got}\n"), out, "{args:?}");
    }
}

#[test]
fn failures_are_sorted_into_input_and_computation() {
    for args in [
        &["transport", "--alpha", "1.5"][..],
        &["transport", "--thta", "2"],
        &["transport", "--samples", "100"],
        &["--help"],
    ] {
        match run_in_process(args.iter().copied()) {
            Err(RunError::Input(m)) => assert!(!m.contains('\n') && !m.is_empty(), "{m}"),
            other => panic!("{args:?}: {other:?}"),
        }
    }
    // first Sonine at d = 2, alpha = 0.2 gives mu*/(kappa* - mu*) >= 4: no steady profile, the
    // computation, not the input, failed
    match run_in_process([
        "profile",
        "--dim",
        "2",
        "--alpha",
        "0.2",
        "--coefficients",
        "first_sonine",
    ]) {
        Err(RunError::Computation(m)) => assert!(m.contains("no steady profile"), "{m}"),
        other => panic!("{other:?}"),
    }
}
