import json, subprocess, sys
exe = sys.argv[1]
def fmt(v, e, st):
    if v is None: return None
    import math
    digs = max(1, int(-math.floor(math.log10(e))) + 1) if e > 0 else 6
    digs = min(digs, 6)
    return f"{v:.{digs}f} ± {e:.1e}"
code = {"converged": "C", "extrapolated": "E", "asymptotic": "A", "unconverged": "U"}
for d in (2, 3):
    rows = json.loads(subprocess.run([exe, "transport", "--dim", str(d), "--alpha", "0.1:1:0.1", "--json", "--quiet"], capture_output=True, text=True, check=True).stdout)
    print(f"d = {d}:\n")
    print("| alpha | kappa* | ref | S1 | mS | mu* | ref | S1 | mS | eta* | ref | S1 | mS |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        ap = r["approximations"]
        cells = [f"{r['alpha']:.1f}"]
        for q in ("kappa", "mu", "eta"):
            v, e, st = r[f"{q}_star"], r[f"{q}_star_err"], r[f"{q}_status"]
            s = fmt(v, e, st)
            cells.append(f"{s} {code.get(st, st)}" if s else f"none ({st})")
            re_ = r.get(f"{q}_star_ref_err")
            cells.append(f"{re_:.1e}" if re_ is not None else "-")
            cells.append(f"{ap['first_sonine'][q+'_star']:.4f}")
            cells.append(f"{ap['modified_sonine'][q+'_star']:.4f}")
        print("| " + " | ".join(cells) + " |")
    print()
