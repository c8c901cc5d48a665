#!/usr/bin/env python3
"""Galerkin sequences for the tail-coverage test (tests/extrapolation.rs).

Runs the release CLI `sonine converge --json` (reference sonine1) for d = 2 (N = 2..48) and
d = 3 (N = 2..32; one theta: its N = 32 assembly takes about 20 s per block) at ten alphas in [0.1, 0.9] and the basis scales theta of CASES, and writes one CSV
row per (d, alpha, theta, N) with the raw values and the spectral diagnostics the verdict engine
reads (plateau margins, worst eigenvalue condition numbers). These are raw Galerkin values of
exact assemblies, not verdicts. Usage (from the repository root, after
`cargo build --release --bin sonine`):

    RAYON_NUM_THREADS=1 nice -n 10 python3 tests/data/make_tail_coverage.py [BINARY [CASES [ALPHAS]]] > tests/data/tail_coverage.csv
"""
import json
import subprocess
import sys

ALPHAS = [0.1, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]
# cases 0-2 make tests/data/tail_coverage.csv; case 3 (d = 3, alpha = 0.5 only, N <= 48 at the
# scales of the default study) makes tests/data/alpha_half_d3.csv:
#     python3 tests/data/make_tail_coverage.py ./target/release/sonine 3 0.5 > tests/data/alpha_half_d3.csv
CASES = [(2, 48, "3,4"), (2, 48, "6"), (3, 32, "6"), (3, 48, "1.5,2,3")]


def num(x):
    return "" if x is None else repr(float(x))


# optional second argument: comma list of CASES indices to run (the committed file is all of
# them, in order; they were run as separate processes and concatenated)
pick = [int(i) for i in sys.argv[2].split(",")] if len(sys.argv) > 2 else [0, 1, 2]
if pick[0] in (0, 3):
    print("d,alpha,theta,n,kappa,mu,eta,margin_kappa,margin_mu,margin_eta,cond_l1,cond_l2")
# optional third argument: comma list of alphas (default ALPHAS)
alphas = [float(x) for x in sys.argv[3].split(",")] if len(sys.argv) > 3 else ALPHAS
for d, nmax, thetas in [CASES[i] for i in pick]:
    for a in alphas:
        out = subprocess.run(
            [sys.argv[1] if len(sys.argv) > 1 else "./target/release/sonine", "converge", "--dim", str(d), "--alpha", str(a),
             "--basis", f"2:{nmax}", "--theta", thetas, "--json", "--quiet"],
            check=True, capture_output=True, text=True).stdout
        for r in json.loads(out)["rows"]:
            m, g = r["margins"], r["diagnostics"]
            print(",".join([str(d), repr(a), repr(r["theta"]), str(r["n"]), num(r["kappa"]),
                            num(r["mu"]), num(r["eta"]), num(m["kappa"]), num(m["mu"]),
                            num(m["eta"]), num(g["worst_condition_l1"]),
                            num(g["worst_condition_l2"])]))
        sys.stdout.flush()
        print(f"d={d} alpha={a} done", file=sys.stderr)
