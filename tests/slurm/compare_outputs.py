#!/usr/bin/env python3
"""Compare two study output folders: same set of files; every HDF5 file equal by
`h5diff --exclude-path /provenance`; every JSON file equal after dropping its top-level
"provenance" key. Other files (figures, reports, and provenance.json, which is the study's
provenance itself: argv paths, hosts, times) must exist in both; they are not compared (they may
embed dates). Exit 0 equal, 1 different (each difference printed), 2 usage.
Usage: compare_outputs.py REF OTHER [--ignore GLOB ...] [--drop-key KEY ...]
  --ignore GLOB   leave out files whose relative path matches GLOB
  --drop-key KEY  also drop KEY at any depth of the JSON files (e.g. a timing that is not
                  reproducible); default: nothing but the top-level "provenance" is dropped"""
import fnmatch, json, os, subprocess, sys


def files(root, ignore):
    out = set()
    for d, _, names in os.walk(root):
        for n in names:
            rel = os.path.relpath(os.path.join(d, n), root)
            if not any(fnmatch.fnmatch(rel, g) for g in ignore):
                out.add(rel)
    return out


def strip(x, keys):
    if isinstance(x, dict):
        return {k: strip(v, keys) for k, v in x.items() if k not in keys}
    if isinstance(x, list):
        return [strip(v, keys) for v in x]
    return x


def main(argv):
    args, ignore, drop = [], [], []
    it = iter(argv)
    for a in it:
        if a == "--ignore":
            ignore.append(next(it))
        elif a == "--drop-key":
            drop.append(next(it))
        else:
            args.append(a)
    if len(args) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    ref, other = args
    fa, fb = files(ref, ignore), files(other, ignore)
    bad = []
    for rel in sorted(fa - fb):
        bad.append(f"only in {ref}: {rel}")
    for rel in sorted(fb - fa):
        bad.append(f"only in {other}: {rel}")
    n_h5 = n_json = n_other = 0
    for rel in sorted(fa & fb):
        a, b = os.path.join(ref, rel), os.path.join(other, rel)
        if rel.endswith(".h5"):
            n_h5 += 1
            r = subprocess.run(["h5diff", "--exclude-path", "/provenance", a, b],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            if r.returncode != 0:
                bad.append(f"HDF5 differs: {rel}\n{r.stdout[-2000:]}")
        elif rel.endswith(".json") and os.path.basename(rel) != "provenance.json":
            n_json += 1
            try:
                with open(a) as fa_, open(b) as fb_:
                    ja, jb = json.load(fa_), json.load(fb_)
            except (OSError, ValueError) as e:
                bad.append(f"JSON unreadable: {rel}: {e}")
                continue
            if isinstance(ja, dict):
                ja.pop("provenance", None)
            if isinstance(jb, dict):
                jb.pop("provenance", None)
            if drop:
                ja, jb = strip(ja, drop), strip(jb, drop)
            if ja != jb:
                bad.append(f"JSON differs (provenance excluded): {rel}")
        else:
            n_other += 1
    for line in bad:
        print("compare_outputs:", line)
    print(f"compare_outputs: {n_h5} HDF5 and {n_json} JSON files compared, "
          f"{n_other} other files present in both; {len(bad)} difference(s)")
    if n_h5 + n_json == 0:
        print("compare_outputs: nothing compared (no HDF5 or JSON output)")
        return 1
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
