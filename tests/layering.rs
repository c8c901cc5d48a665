//! Kind: structural test of the source tree (no numerics).
//!
//! The module layering stays free of circles: every library module's `crate::` references
//! (outside comments) form an acyclic graph, the model layer uses only the numerics below it,
//! and the collision engines use only the model layer. The command line (src/cli/, src/bin/) is
//! not part of the library and is not scanned.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Top-level module of a source file: src/x.rs and src/x/... -> "x".
fn module_of(path: &Path, src: &Path) -> Option<String> {
    let rel = path.strip_prefix(src).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?.to_string();
    let name = first.trim_end_matches(".rs").to_string();
    (!["lib", "main", "cli", "bin"].contains(&name.as_str())).then_some(name)
}

fn files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// module -> set of modules it references through `crate::name`.
fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut all = Vec::new();
    files(&src, &mut all);
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for p in all {
        let Some(m) = module_of(&p, &src) else {
            continue;
        };
        let text = std::fs::read_to_string(&p).unwrap();
        let deps = g.entry(m.clone()).or_default();
        for line in text.lines() {
            let code = line.split("//").next().unwrap_or("");
            let mut rest = code;
            while let Some(i) = rest.find("crate::") {
                rest = &rest[i + 7..];
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() && name != m && name.chars().next().unwrap().is_lowercase() {
                    deps.insert(name);
                }
            }
            // `use crate::{a, b}` form
            if let Some(i) = code.find("crate::{") {
                let inner = &code[i + 8..];
                for part in inner.split([',', '}']) {
                    let name: String = part
                        .trim()
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if !name.is_empty() && name != m {
                        deps.insert(name);
                    }
                }
            }
        }
    }
    g
}

#[test]
fn no_module_imports_a_module_that_imports_it_back() {
    let g = graph();
    assert!(g.contains_key("model") && g.contains_key("collision"));
    // depth-first search for a cycle
    fn visit(
        m: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) {
        if done.contains(m) {
            return;
        }
        if let Some(i) = stack.iter().position(|s| s == m) {
            panic!("import cycle: {} -> {m}", stack[i..].join(" -> "));
        }
        stack.push(m.to_string());
        for d in g.get(m).into_iter().flatten() {
            visit(d, g, stack, done);
        }
        stack.pop();
        done.insert(m.to_string());
    }
    let mut done = BTreeSet::new();
    for m in g.keys() {
        visit(m, &g, &mut Vec::new(), &mut done);
    }
}

#[test]
fn bottom_layers_use_only_what_is_below_them() {
    let g = graph();
    let allowed = |m: &str| -> Vec<&str> {
        match m {
            "error" => vec![],
            "quadrature" => vec!["error"],
            "model" => vec!["error", "quadrature"],
            "collision" => vec!["error", "quadrature", "model"],
            // quadrature: the mu average of the IMM moment rates (references::maxwell)
            "references" => vec!["error", "quadrature", "model"],
            "hcs_moments" => vec!["error", "model", "uncertainty"],
            _ => unreachable!(),
        }
    };
    for m in [
        "error",
        "quadrature",
        "model",
        "collision",
        "references",
        "hcs_moments",
    ] {
        for d in &g[m] {
            assert!(
                allowed(m).contains(&d.as_str()),
                "module {m} must not use {d} (allowed: {:?})",
                allowed(m)
            );
        }
    }
}

#[test]
fn the_scanner_sees_imports() {
    // the scan is not vacuous: known edges are found
    let g = graph();
    assert!(g["collision"].contains("model"));
    assert!(g["hcs"].contains("collision"));
    assert!(g["transport"].contains("spectrum"));
}

#[test]
fn applications_stand_on_the_coefficients_not_on_each_other() {
    // profile and dsmc take certified coefficients from `coefficients`; the simulator does not
    // depend on the Navier-Stokes profile module, and no library module uses the command line
    let g = graph();
    assert!(g["profile"].contains("coefficients"));
    assert!(g["dsmc"].contains("coefficients"));
    assert!(
        !g["profile"].contains("dsmc"),
        "profile must not use dsmc: {:?}",
        g["profile"]
    );
    assert!(
        !g["dsmc"].contains("profile"),
        "dsmc must not use profile: {:?}",
        g["dsmc"]
    );
    for (m, deps) in &g {
        assert!(
            !deps.contains("cli"),
            "library module {m} uses the command line"
        );
    }
    assert!(
        !g.contains_key("benchmark"),
        "wall-clock timing belongs to the CLI"
    );
}

#[test]
fn the_library_does_physics_not_timing() {
    // issue 19 item 3: no library module reads the wall clock (the CLI and benches time runs,
    // and a result never carries a wall time, so the same inputs give the same bytes)
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut all = Vec::new();
    files(&src, &mut all);
    let mut seen = 0;
    for p in all {
        if module_of(&p, &src).is_none() {
            continue;
        }
        seen += 1;
        let text = std::fs::read_to_string(&p).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            assert!(
                !code.contains("Instant") && !code.contains("SystemTime"),
                "{}:{} reads the wall clock: {line}",
                p.display(),
                i + 1
            );
        }
    }
    assert!(seen > 20, "the scanner saw only {seen} library files");
}

/// Issue 25, item 1: the command line decides no study, reference or cache route; it parses
/// arguments into the library's requests and serialises the library's reports. No file of
/// src/cli/ names the pieces the library composes a transport report from.
#[test]
fn the_command_line_holds_no_study_logic() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("src")
        .join("cli");
    let forbidden = [
        "auto_pooled",
        "convergence::auto(",
        "ComponentPool",
        "TableStore::new",
        "tabulation::",
        "reference_parts",
        "reference::best",
        "TABLE_SWEEP_MIN",
    ];
    let mut all = Vec::new();
    files(&dir, &mut all);
    assert!(all.len() > 5);
    for p in all {
        let text = std::fs::read_to_string(&p).unwrap();
        for line in text.lines() {
            let code = line.split("//").next().unwrap_or("");
            for f in forbidden {
                assert!(!code.contains(f), "{}: `{f}` in `{line}`", p.display());
            }
        }
    }
}
