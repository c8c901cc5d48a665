"""Checks that every relative link and image in README.md and docs/*.md resolves to a file,
and that every #anchor into a Markdown file names one of its headings.
Usage (from the repository root): python3 docs/check_links.py"""
import pathlib
import re
import sys

root = pathlib.Path(__file__).resolve().parent.parent
files = [root / "README.md"] + sorted((root / "docs").glob("*.md"))


def anchors(path):
    out = set()
    fence = False
    for line in path.read_text().split("\n"):
        if line.startswith("```"):
            fence = not fence
        if not fence and line.startswith("#"):
            h = line.lstrip("#").strip().lower()
            h = re.sub(r"[^\w\- ]", "", h).replace(" ", "-")
            out.add(h)
    return out


bad = 0
for f in files:
    text = re.sub(r"```.*?```", "", f.read_text(), flags=re.S)
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"[a-z]+://", target) or target.startswith("mailto:"):
            continue
        if not re.search(r"[./#]", target):  # not a link: math such as J[f](c1)
            continue
        path, _, anchor = target.partition("#")
        dest = (f.parent / path).resolve() if path else f
        if not dest.exists():
            print(f"{f.relative_to(root)}: missing {target}")
            bad += 1
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            print(f"{f.relative_to(root)}: no heading for {target}")
            bad += 1
print(f"{len(files)} files, {bad} broken links")
sys.exit(1 if bad else 0)
