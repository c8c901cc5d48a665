"""Reruns every worked command of README.md and checks that the output shown is what it prints.

Each ```text block of the README that starts with `$ command` is run through the shell with the
release binaries first on PATH; the lines shown must be the start of its output (the README may
leave off the trailing notes). Usage (from the repository root, after `cargo build --release`):
    python3 docs/check_readme.py [target/release]"""
import difflib
import os
import pathlib
import re
import subprocess
import sys

root = pathlib.Path(__file__).resolve().parent.parent
bindir = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else root / "target" / "release").resolve()
env = dict(os.environ, PATH=f"{bindir}{os.pathsep}{os.environ['PATH']}")
bad = 0
for block in re.findall(r"```text\n(.*?)```", (root / "README.md").read_text(), re.S):
    lines = block.rstrip("\n").split("\n")
    if not lines[0].startswith("$ "):
        continue
    cmd = lines[0][2:]
    out = subprocess.run(cmd, shell=True, capture_output=True, text=True, env=env).stdout.rstrip("\n")
    want = "\n".join(lines[1:])
    ok = out.startswith(want)
    print(("ok   " if ok else "FAIL ") + cmd)
    if not ok:
        bad += 1
        print("\n".join(difflib.unified_diff(want.split("\n"), out.split("\n"), "README", "output", lineterm="")))
sys.exit(1 if bad else 0)
