//! Helpers shared by the integration tests (`mod common;` in each file): here the runners of
//! the binaries, in the submodules the pieces shared by the files of one concern. Not every test
//! file uses every helper.
#![allow(dead_code)]

pub mod cli;
pub mod double_double;
pub mod extended;
pub mod extended_measure;
pub mod profile;

use std::ffi::OsStr;
use std::process::Command;

/// The `sonine` binary of this build.
pub const SONINE: &str = env!("CARGO_BIN_EXE_sonine");
/// The `spectrum` binary of this build.
pub const SPECTRUM: &str = env!("CARGO_BIN_EXE_spectrum");

/// Runs `bin` with `args` and extra environment variables: (exit code, stdout, stderr); the exit
/// code is -1 when the process was killed by a signal.
pub fn run_env(bin: &str, args: &[&str], env: &[(&str, &OsStr)]) -> (i32, String, String) {
    let mut cmd = Command::new(bin);
    cmd.args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// [`run_env`] without extra environment.
pub fn run(bin: &str, args: &[&str]) -> (i32, String, String) {
    run_env(bin, args, &[])
}

/// [`run`] of the `sonine` binary.
pub fn run_sonine(args: &[&str]) -> (i32, String, String) {
    run(SONINE, args)
}

/// The stdout of a successful `sonine` run (panics with its stderr otherwise).
pub fn sonine_ok(args: &[&str], env: &[(&str, &OsStr)]) -> String {
    let (code, out, err) = run_env(SONINE, args, env);
    assert_eq!(code, 0, "{args:?}: {err}");
    out
}

/// A refused run: non-zero exit, nothing on stdout, exactly one `error: ` line on stderr and no
/// panic.
pub fn assert_one_line_error(bin: &str, args: &[&str]) {
    let (code, out, err) = run(bin, args);
    assert_ne!(code, 0, "{args:?} should fail");
    assert!(out.is_empty(), "{args:?}: stdout {out}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: stderr {err:?}"
    );
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
}
