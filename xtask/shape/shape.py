#!/usr/bin/env python3
"""The shape of the hand-written code (issue 9's measures), outside the product.

For every `.rs` file under the crates' `src/` folders (codegen, occupant-gen,
occupant-runtime, occupant-py, xtask, tests; generated kernels excepted; in-file tests included):
lines per file, the longest files, and every function longer than 80 lines (from the
line of `fn` to its closing brace).

    python3 xtask/shape/shape.py [--limit 80]
"""
import argparse
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
SRC_DIRS = ["codegen/src", "crates/occupant-gen/src", "crates/occupant-runtime/src",
            "crates/occupant-py/src", "xtask/src", "tests/src"]
GENERATED = re.compile(r"crates/occupant-runtime/src/kernels/")
FN = re.compile(r"^\s*(pub(\([^)]*\))?\s+)?(const\s+)?(unsafe\s+)?fn\s+(\w+)")


def strip_strings(line):
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])'", "''", line)
    return line.split("//")[0]


def functions(lines):
    """(name, first line, length) of every fn with a body."""
    out = []
    for i, line in enumerate(lines):
        m = FN.match(line)
        if not m:
            continue
        depth, opened = 0, False
        for j in range(i, len(lines)):
            s = strip_strings(lines[j])
            if not opened and ";" in s and "{" not in s:
                break  # a declaration without a body
            for ch in s:
                if ch == "{":
                    depth += 1
                    opened = True
                elif ch == "}":
                    depth -= 1
            if opened and depth == 0:
                out.append((m.group(5), i + 1, j - i + 1))
                break
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--limit", type=int, default=80)
    args = ap.parse_args()
    files = []
    for d in SRC_DIRS:
        for p in sorted((ROOT / d).rglob("*.rs")):
            rel = p.relative_to(ROOT).as_posix()
            if GENERATED.search(rel):
                continue
            files.append((rel, p.read_text().splitlines()))
    long_fns = []
    for rel, lines in files:
        for name, first, n in functions(lines):
            if n > args.limit:
                long_fns.append((n, rel, first, name))
    by_crate = {}
    for rel, lines in files:
        crate = rel.split("/src")[0]
        by_crate[crate] = by_crate.get(crate, 0) + len(lines)
    print("hand-written lines by crate (src/ only, in-file tests included):")
    for crate, n in sorted(by_crate.items()):
        print(f"  {crate:32} {n:6}")
    print("longest files:")
    for rel, lines in sorted(files, key=lambda f: -len(f[1]))[:8]:
        print(f"  {len(lines):6}  {rel}")
    print(f"functions over {args.limit} lines: {len(long_fns)}")
    for n, rel, first, name in sorted(long_fns, reverse=True):
        print(f"  {n:5}  {rel}:{first} {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
