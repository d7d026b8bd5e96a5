#!/usr/bin/env python3
"""Assert that every study table (TABLES_DIR/*.csv) is what pandas.read_csv(f) and R read.csv(f)
load as numbers: one header row, no comment or blank lines, the same number of fields in every
row, and every column numeric except the named text columns; and that tables/README.md documents
every file and column. Uses the csv module only (pandas is not a dependency).
Usage: check_tables.py TABLES_DIR [EXPECTED_FILE...]   exit 1 with the reasons on a failure."""
import csv, glob, math, os, re, sys

TEXT = {"density", "phase", "quantity", "estimator", "measure", "path", "status"}


def number(s):
    """A field pandas and R both read as a number (empty = missing, inf = infinity)."""
    if s == "":
        return True
    try:
        float(s)
        return True
    except ValueError:
        return False


def check(path, readme):
    errs = []
    name = os.path.basename(path)
    with open(path, newline="") as f:
        text = f.read()
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    if not lines:
        return [f"{name}: empty"]
    for i, l in enumerate(lines, 1):
        if l.startswith("#"):
            errs.append(f"{name}:{i}: comment line")
        if l.strip() == "":
            errs.append(f"{name}:{i}: blank line")
    rows = list(csv.reader(lines))
    header, body = rows[0], rows[1:]
    if not body:
        errs.append(f"{name}: no data rows")
    # the README's row of this file (by name, or by pattern such as density_*.csv) names every column
    pattern = name.split("_")[0] + "_*.csv"
    doc = [l for l in readme.split("\n") if l.startswith("| ") and (f"| {name} |" in l or f"| {pattern} |" in l)]
    if not doc:
        errs.append(f"{name}: no row in README.md")
    for h in header:
        if not re.fullmatch(r"[a-z][a-z0-9_]*", h):
            errs.append(f"{name}: header field {h!r} is not a column name")
        elif doc and not re.search(rf"\b{h}\b", doc[0]):
            errs.append(f"{name}: column {h} not described in README.md")
    for i, r in enumerate(body, 2):
        if r == header:
            errs.append(f"{name}:{i}: repeated header")
        if len(r) != len(header):
            errs.append(f"{name}:{i}: {len(r)} fields, header has {len(header)}")
    for c, h in enumerate(header):
        col = [r[c] for r in body if len(r) == len(header)]
        if h in TEXT:
            if any(v == "" for v in col):
                errs.append(f"{name}: text column {h} has empty fields")
            continue
        bad = [v for v in col if not number(v)]
        if bad:
            errs.append(f"{name}: column {h} not numeric ({len(bad)} fields, e.g. {bad[0]!r})")
        elif not any(v != "" and math.isfinite(float(v)) for v in col):
            errs.append(f"{name}: column {h} has no finite number")
    return errs[:10]


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    readme_path = os.path.join(d, "README.md")
    readme = open(readme_path).read() if os.path.exists(readme_path) else ""
    errs = [] if readme else [f"{readme_path}: missing"]
    files = sorted(glob.glob(os.path.join(d, "*.csv")))
    for want in sys.argv[2:]:
        if os.path.join(d, want) not in files:
            errs.append(f"{want}: missing")
    for f in files:
        errs += check(f, readme)
    if errs:
        print("\n".join("check_tables: " + e for e in errs))
        sys.exit(1)
    print(f"check_tables: {len(files)} tables, one header row each, numeric columns numeric")


main()
