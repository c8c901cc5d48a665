"""Prints the replica-size table of docs/dsmc.md ("Pair correlations of the heat flux at weak
dissipation", between <!-- scan --> and <!-- /scan -->) from the committed runs in this folder:
python3 notebooks/data/dsmc_gk/size_scan/table.py"""
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent


def pct(x, e):
    return f"{100 * x:+.2f} ± {100 * abs(e):.2f}"


runs = []
for f in HERE.glob("*.json"):
    kind, d, a, n = f.stem.split("_")
    runs.append(((int(d[1:]), float(a[1:]), kind == "scan", int(n[1:])), kind, f))
for (d, a, _, n), kind, f in sorted(runs, key=lambda r: (r[0][0], -r[0][1], r[0][2], r[0][3])):
    r = json.loads(f.read_text())
    k3 = r["run"]["equal_time"][1]
    idn = k3["identity"]["value"]
    full = {v["quantity"]: v["value"] for v in r["spectral"]["verdicts"]}
    cells = [
        pct(k3["correlation"]["value"] / idn - 1, k3["correlation"]["error"] / idn),
        pct(k3["one_particle"]["value"] / idn - 1, k3["one_particle"]["error"] / idn),
        pct(k3["difference"]["value"] / idn, k3["difference"]["error"] / idn),
    ]
    for q in ("kappa", "eta"):
        m = r[q]["estimate"]
        cells.append(pct(m["value"] / full[q] - 1, m["error"] / full[q]))
    tag = f"{n} (512 rep.)" if kind == "deep" else str(n)
    print(f"| {d} | {a} | {tag} | " + " | ".join(cells) + " |")
