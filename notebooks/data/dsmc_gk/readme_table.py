"""Prints the Green-Kubo table of docs/dsmc.md (between <!-- data --> and <!-- /data -->) from the
committed runs in this folder: python3 notebooks/data/dsmc_gk/readme_table.py"""
import json
import math
from pathlib import Path

HERE = Path(__file__).resolve().parent
CODE = {"converged": "c", "asymptotic": "a", "extrapolated": "e"}


def pm(v, e):
    """v +- e with two significant digits of e."""
    if e <= 0 or not math.isfinite(e):
        return f"{v:.4f}"
    dec = max(0, 1 - int(math.floor(math.log10(e))))
    return f"{v:.{dec}f} ± {e:.{dec}f}"


def full(r, q):
    v = [x for x in r["spectral"]["verdicts"] if x["quantity"] == q][0]
    if v["value"] is None:
        return "none"
    val, err, st = v["value"], v["error"], CODE.get(v["status"], v["status"])
    if err > 1e-3 * max(abs(val), 1e-3):
        return f"{pm(val, err)} ({st})"
    return f"{val:.4f} ({st})"


print("| d | alpha | eta* DSMC | eta* full | kappa* DSMC | kappa* full | mu* DSMC | mu* full |")
print("|---|---|---|---|---|---|---|---|")
for d in (3, 2):
    for a in ("1.0", "0.9", "0.7", "0.5", "0.3", "0.2", "0.1"):
        f = HERE / f"gk_d{d}_a{a}.json"
        if not f.exists():
            print(f"| {d} | {a} | (run failed: see {f.stem}.err) |")
            continue
        r = json.loads(f.read_text())
        cells = []
        for q in ("eta", "kappa", "mu"):
            m = r[q]["estimate"]
            cells += [pm(m["value"], m["error"]), full(r, q)]
        print(f"| {d} | {a} | " + " | ".join(cells) + " |")
