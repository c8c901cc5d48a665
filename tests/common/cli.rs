//! Helpers of the command-line contract tests (`tests/cli_*.rs`).

use super::{assert_one_line_error, run, SONINE};

/// One JSON value from a successful run.
pub fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = run(SONINE, args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}: {out}"))
}

/// The stderr line of a refused run (exactly one line, exit status non-zero).
pub fn refusal(args: &[&str]) -> String {
    assert_one_line_error(SONINE, args);
    run(SONINE, args).2
}
