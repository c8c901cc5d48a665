"""Regenerates the tables of docs/results.md from the binary's JSON.

For d = 2 and 3 it runs `sonine transport --dim D --alpha 0.1:1:0.1 --json` (the default study
around the default reference) and writes, between the markers `<!-- results:begin -->` and
`<!-- results:end -->` of docs/results.md:
  - kappa*, mu*, eta* with their total bar and label, the reference used, its zeta0 and a2;
  - the reference part of each bar;
  - the closed forms first Sonine (S1), modified Sonine (mS), single eigenvalue (SE) and
    mean free path (MFP).

Usage (from the repository root, after `cargo build --release`):
    python3 docs/make_results.py target/release/sonine
Each call of the binary takes a few seconds to half a minute.
"""
import json
import math
import pathlib
import subprocess
import sys

EXE = sys.argv[1] if len(sys.argv) > 1 else "target/release/sonine"
DOC = pathlib.Path(__file__).with_name("results.md")
BEGIN, END = "<!-- results:begin -->", "<!-- results:end -->"
CODE = {"converged": "C", "extrapolated": "E", "asymptotic": "A", "statistical": "S",
        "unconverged": "U", "no_plateau": "P", "broken_down": "B"}


def fmt(v, e):
    """value +- bar with the value rounded to the bar's second significant digit"""
    if v is None:
        return None
    digs = max(1, int(-math.floor(math.log10(e))) + 1) if e and e > 0 else 6
    digs = min(digs, 6)
    return f"{v:.{digs}f} ± {e:.1e}"


def short(ref):
    if ref.startswith("moments:"):
        return f"moments a2..a{len(ref.split(',')) + 1}"
    return ref


def cf(x):
    return "-" if x is None else f"{x:.4f}"


def tables(d):
    rows = json.loads(subprocess.run(
        [EXE, "transport", "--dim", str(d), "--alpha", "0.1:1:0.1", "--json", "--quiet"],
        capture_output=True, text=True, check=True).stdout)
    name = "disks" if d == 2 else "spheres"
    out = [f"### d = {d} ({name}): full operator", "",
           "| alpha | reference | zeta0 | a2 | kappa* | mu* | eta* |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        cells = [f"{r['alpha']:.1f}", short(r["reference"]), f"{r['zeta0']:.6f}", f"{r['a2']:.6f}"]
        for q in ("kappa", "mu", "eta"):
            c = r["coefficients"][q]
            s = fmt(c["value"], c["error"])
            lab = CODE.get(c["status"], c["status"])
            cells.append(f"{s} {lab}" if s else f"none {lab}")
        out.append("| " + " | ".join(cells) + " |")
    out += ["", f"### d = {d}: reference part of the bar (included in the totals above)", "",
            "| alpha | kappa* | mu* | eta* |", "|---|---|---|---|"]
    for r in rows:
        cells = [f"{r['alpha']:.1f}"]
        for q in ("kappa", "mu", "eta"):
            x = r.get(f"{q}_star_ref_err")
            cells.append("-" if x is None else f"{x:.1e}")
        out.append("| " + " | ".join(cells) + " |")
    out += ["", f"### d = {d}: closed forms", "",
            "| alpha | kappa* S1 | mS | SE | MFP | mu* S1 | mS | SE | MFP | eta* S1 | mS |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ap = r["approximations"]
        cells = [f"{r['alpha']:.1f}"]
        for q in ("kappa", "mu"):
            for k in ("first_sonine", "modified_sonine", "single_eigenvalue", "mean_free_path"):
                cells.append(cf(ap[k].get(q + "_star")))
        for k in ("first_sonine", "modified_sonine"):
            cells.append(cf(ap[k].get("eta_star")))
        out.append("| " + " | ".join(cells) + " |")
    out.append("")
    return out


def main():
    body = [BEGIN,
            "<!-- made by `python3 docs/make_results.py target/release/sonine`; do not edit by hand -->", ""]
    for d in (2, 3):
        body += tables(d)
    body.append(END)
    text = DOC.read_text()
    i, j = text.index(BEGIN), text.index(END) + len(END)
    DOC.write_text(text[:i] + "\n".join(body) + text[j:])


if __name__ == "__main__":
    main()
