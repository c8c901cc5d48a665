#!/usr/bin/env python3
"""The table of `sonine dsmc response` in docs/dsmc.md (notebooks/data/dsmc_response/make_data.sh) next to the
n-particle Green-Kubo runs (notebooks/data/dsmc_gk) and the full operator around the pool's measured
moments. Run from the repository root: python3 notebooks/data/dsmc_response/readme_table.py"""
import json, os, re

R = "notebooks/data/dsmc_response"
G = "notebooks/data/dsmc_gk"


def fmt(x, e):
    if e is None or not e > 0:
        return f"{x:.4f}"
    k = min(5, max(0, -int(__import__("math").floor(__import__("math").log10(e))) + 1))
    return f"{x:.{k}f} ± {e:.{k}f}"


def load(f):
    try:
        return json.load(open(f))
    except (OSError, ValueError):
        return None


def full(doc, q):
    for v in doc["spectral"]["verdicts"]:
        if v["quantity"] == q:
            return v["value"], v["error"], v["status"][0]
    return None, None, "-"


rows = []
for d in (3, 2):
    for a in ("1.0", "0.9", "0.7", "0.5", "0.3", "0.2", "0.1"):
        f = f"{R}/resp_d{d}_a{a}.json"
        doc = load(f)
        if doc is None:
            continue
        wall = ""
        log = f"{R}/resp_d{d}_a{a}.log"
        if os.path.exists(log):
            m = re.search(r"([0-9.e+]+) s wall time", open(log).read())
            wall = f"{float(m.group(1)):.0f} s" if m else ""
        gk = None
        gf = f"{G}/gk_d{d}_a{a}.json"
        if os.path.exists(gf):
            gk = json.load(open(gf))
        cells = [str(d), a]
        for q in ("eta", "kappa", "mu"):
            r = doc[q]
            tot = r["reported"]["total"] if r.get("reported") else None
            se = r["estimate"]["error"]
            fv, fe, fs = full(doc, q)
            g = ""
            if gk is not None:
                ge = gk[q]["estimate"]
                g = fmt(ge["value"], ge["error"])
            dist = ""
            if fv is not None and tot:
                dist = f"{abs(r['estimate']['value'] - fv) / (tot + (fe or 0)):.2f}"
            cells += [
                fmt(r["estimate"]["value"], se) + (f" [{tot:.4f}]" if tot else ""),
                g,
                (fmt(fv, fe) + f" ({fs})") if fv is not None else "none",
                dist,
            ]
        cells.append(wall)
        rows.append(cells)

head = ["d", "alpha"]
for q in ("eta*", "kappa*", "mu*"):
    head += [f"{q} response", f"{q} GK", f"{q} full", "dist"]
head.append("wall")
print("| " + " | ".join(head) + " |")
print("|" + "---|" * len(head))
for r in rows:
    print("| " + " | ".join(r) + " |")

# the Green-Kubo departure against the static correlation of the n-particle state
print()
print("| d | alpha | eta* GK / response | F(0)/self (GK) | kappa* GK / response | K3(0)/one-particle (GK) |")
print("|---|---|---|---|---|---|")
for d in (3, 2):
    for a in ("1.0", "0.9", "0.7", "0.5", "0.3", "0.2", "0.1"):
        f, gf = f"{R}/resp_d{d}_a{a}.json", f"{G}/gk_d{d}_a{a}.json"
        doc, gk = load(f), load(gf)
        if doc is None or gk is None:
            continue
        out = [str(d), a]
        for q, k in (("eta", 0), ("kappa", 1)):
            r, g = doc[q]["estimate"], gk[q]["estimate"]
            ratio = g["value"] / r["value"]
            rel = ((g["error"] / g["value"]) ** 2 + (r["error"] / r["value"]) ** 2) ** 0.5 * ratio
            et = gk["run"]["equal_time"][k]
            c, s = et["correlation"], et["one_particle"]
            fr = c["value"] / s["value"]
            fe = abs(fr) * ((c["error"] / c["value"]) ** 2 + (s["error"] / s["value"]) ** 2) ** 0.5
            out += [fmt(ratio, rel), fmt(fr, fe)]
        print("| " + " | ".join(out) + " |")
