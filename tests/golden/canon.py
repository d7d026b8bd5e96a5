#!/usr/bin/python3
"""Canonical content of the toolkit's outputs, without what legitimately differs between two
runs of the same tools on the same inputs (data-model.md "Provenance"): the provenance chain
(tool version, argv, input checksums, start/finish time, host) and, in HDF5, the creator's
version attribute (/h5md/creator@version = git describe).  Paths of the output tree are
replaced by <OUT> (--root R, repeatable), so trees made in different folders compare equal.

usage: canon.py json-diff OLD.json NEW.json [--old-root R]... [--new-root R]... [--all]
           exit 0 equal, 1 different (the first difference on stdout; --all: every one)
       canon.py text-diff OLD NEW [--old-root R]... [--new-root R]...   (line-wise, same exits)
       canon.py h5-text FILE [--root R]...      h5dump text of FILE without the provenance
       canon.py digest DIR FILE...              one line per object: FILE[:OBJECT] sha256[:16]
Only the standard library and h5dump (hdf5-tools); JSON numbers are compared as parsed values
(int and float kept apart), NaN/inf are written as null by the tools (data-model.md "JSON").
"""
import base64, hashlib, json, os, re, subprocess, sys

EXCLUDED_JSON_KEYS = {"provenance"}          # the chain, at any depth (data-model.md)
EXCLUDED_H5 = [("DATASET", ("provenance",)),  # /provenance: the chain as a JSON string
               ("ATTRIBUTE", ("h5md", "creator", "version"))]  # git describe of the writer


def _roots(values):
    """Longest first, so that /a/b is replaced before /a."""
    out = set()
    for r in values:
        out.add(r.rstrip("/"))
        out.add(os.path.realpath(r))
    return sorted((r for r in out if r), key=len, reverse=True)


# Figures made before scripts/figures.sh ran gnuplot inside its mktemp folder carry that folder's
# random name in each curve's SVG <title>: masked, so such old outputs still compare
_MKTEMP = re.compile(r"/tmp/tmp\.[A-Za-z0-9]{10}")
# report.html carries the figures as base64 SVG: decoded, so the same replacements apply
_SVG_URI = re.compile(r"data:image/svg\+xml;base64,([A-Za-z0-9+/=]+)")


def _norm(s, roots):
    s = _SVG_URI.sub(lambda m: "data:image/svg+xml,\n" + base64.b64decode(m.group(1)).decode("utf-8", "replace"), s)
    for r in roots:
        s = s.replace(r, "<OUT>")
    return _MKTEMP.sub("<TMP>", s)


def is_provenance_file(path):
    """provenance.json (study-report) is the study's whole chain: nothing in it to compare."""
    return os.path.basename(path) == "provenance.json"


def canon_json(obj, roots):
    if isinstance(obj, dict):
        return {_norm(k, roots): canon_json(v, roots) for k, v in obj.items() if k not in EXCLUDED_JSON_KEYS}
    if isinstance(obj, list):
        return [canon_json(v, roots) for v in obj]
    if isinstance(obj, str):
        return _norm(obj, roots)
    return obj


def _show(v):
    t = json.dumps(v, sort_keys=True)
    return t if len(t) <= 80 else t[:77] + "..."


def first_json_difference(a, b, path=""):
    """Path and both values of the first difference, or None; int/float/bool are kept apart."""
    if type(a) is not type(b):
        return f"{path or '/'}: {_show(a)} ({type(a).__name__}) vs {_show(b)} ({type(b).__name__})"
    if isinstance(a, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a: return f"{path}/{k}: only in new"
            if k not in b: return f"{path}/{k}: only in old"
            d = first_json_difference(a[k], b[k], f"{path}/{k}")
            if d: return d
        return None
    if isinstance(a, list):
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_json_difference(x, y, f"{path}[{i}]")
            if d: return d
        if len(a) != len(b): return f"{path or '/'}: {len(a)} elements vs {len(b)}"
        return None
    return None if a == b else f"{path or '/'}: {_show(a)} vs {_show(b)}"


def all_json_differences(a, b, path="", out=None):
    """Every differing leaf path (canon.py json-diff --all)."""
    out = [] if out is None else out
    if type(a) is not type(b) or not isinstance(a, (dict, list)):
        if type(a) is not type(b) or a != b: out.append(first_json_difference(a, b, path))
    elif isinstance(a, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b: out.append(f"{path}/{k}: only in {'new' if k not in a else 'old'}")
            else: all_json_differences(a[k], b[k], f"{path}/{k}", out)
    else:
        for i, (x, y) in enumerate(zip(a, b)): all_json_differences(x, y, f"{path}[{i}]", out)
        if len(a) != len(b): out.append(f"{path or '/'}: {len(a)} elements vs {len(b)}")
    return out


def load_json(path):
    with open(path) as f:
        return json.load(f)


_STRING_LAYOUT = re.compile(r"^\s*(STRSIZE|STRPAD|CSET|CTYPE) ")
_MAXDIMS = re.compile(r"(DATASPACE\s+SIMPLE \{ \([^)]*\)) / \([^)]*\) \}")


def h5_text(path, roots=()):
    """h5dump (every float with 17 significant digits) minus the excluded blocks, paths of the
    tree replaced (STRSIZE dropped: it says how long a replaced path string was)."""
    r = subprocess.run(["h5dump", "-m", "%.17g", path], capture_output=True, text=True, errors="replace")
    if r.returncode != 0:
        raise RuntimeError(f"h5dump {path}: {r.stderr.strip()[:200]}")
    lines = r.stdout.splitlines()[1:]  # the first line names the file
    out, stack, skip_until = [], [], None
    opener = re.compile(r'^(\s*)(GROUP|DATASET|ATTRIBUTE|DATATYPE) "([^"]*)" \{\s*$')
    for line in lines:
        if skip_until is not None:
            if line == skip_until: skip_until = None
            continue
        m = opener.match(line)
        if m:
            kind, name = m.group(2), m.group(3)
            here = tuple(stack + [name]) if name != "/" else ()
            if any(kind == k and here == p for k, p in EXCLUDED_H5):
                skip_until = m.group(1) + "}"
                continue
            if name != "/": stack.append(name)
            out.append(line)
            continue
        if line.strip() == "}" and stack and _closes(line, len(stack)):
            stack.pop()
        out.append(line)
    # what h5diff does not compare either: the storage of strings (size, padding, character set)
    # and a dataset's maximum dimensions (chunked/extendable or not); current shapes stay
    text = "\n".join(_MAXDIMS.sub(r"\1 }", l) for l in out if not _STRING_LAYOUT.match(l))
    return _norm(text, _roots(roots))


def _closes(line, depth):
    """h5dump indents 3 spaces a level; the root group '/' is level 0, its members level 1."""
    return len(line) - len(line.lstrip()) == 3 * depth


def h5_objects(text):
    """Split h5_text into (object path, its text): each dataset whole, each group's own lines
    (attributes, hard links) apart from its members'."""
    objs, stack, buf = {}, [], {}
    opener = re.compile(r'^(\s*)(GROUP|DATASET) "([^"]*)" \{')
    for line in text.splitlines():
        m = opener.match(line)
        if m and not line.rstrip().endswith("}"):
            name = m.group(3)
            stack.append(name if name != "/" else "")
            key = "/".join(stack) or "/"
            buf.setdefault(key, []).append(line.strip())
            continue
        key = "/".join(stack) or "/"
        buf.setdefault(key, []).append(line.strip())
        if line.strip() == "}" and stack and len(line) - len(line.lstrip()) == 3 * (len(stack) - 1):
            stack.pop()
    for k, v in buf.items():
        objs[k] = "\n".join(v)
    return objs


def sha(text):
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def digest_lines(base, rel):
    """Digest lines of one output file (path rel under base): per HDF5 object, per JSON
    top-level key (and per key of results when it is an object), else the whole file."""
    path = os.path.join(base, rel)
    roots = [base]
    if rel.endswith(".h5"):
        return [f"{rel}:{k} {sha(v)}" for k, v in sorted(h5_objects(h5_text(path, roots)).items())]
    if is_provenance_file(rel):
        return []
    if rel.endswith(".json"):
        d = canon_json(load_json(path), _roots(roots))
        if not isinstance(d, dict):
            return [f"{rel} {sha(json.dumps(d, sort_keys=True))}"]
        lines = []
        for k in sorted(d):
            v = d[k]
            if k == "results" and isinstance(v, dict):
                lines += [f"{rel}:results/{s} {sha(json.dumps(v[s], sort_keys=True))}" for s in sorted(v)]
            else:
                lines.append(f"{rel}:{k} {sha(json.dumps(v, sort_keys=True))}")
        return lines
    with open(path, "rb") as f:
        data = f.read()
    try:
        return [f"{rel} {sha(_norm(data.decode(), _roots(roots)))}"]
    except UnicodeDecodeError:
        return [f"{rel} {hashlib.sha256(data).hexdigest()[:16]}"]


def _split_roots(argv):
    files, old, new, roots = [], [], [], []
    it = iter(argv)
    for a in it:
        if a == "--all": continue
        if a == "--old-root": old.append(next(it))
        elif a == "--new-root": new.append(next(it))
        elif a == "--root": roots.append(next(it))
        else: files.append(a)
    return files, old, new, roots


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr); return 2
    cmd, rest = argv[1], argv[2:]
    files, old, new, roots = _split_roots(rest)
    if cmd == "json-diff" and len(files) == 2:
        if is_provenance_file(files[0]) and is_provenance_file(files[1]):
            return 0
        try:
            a = canon_json(load_json(files[0]), _roots(old))
            b = canon_json(load_json(files[1]), _roots(new))
        except (OSError, ValueError) as e:
            print(f"unreadable JSON: {e}"); return 1
        if "--all" in argv:
            d = all_json_differences(a, b)
            if d: print("\n".join(d)); return 1
            return 0
        d = first_json_difference(a, b)
        if d: print(d); return 1
        return 0
    if cmd == "text-diff" and len(files) == 2:
        with open(files[0], errors="replace") as f: a = _norm(f.read(), _roots(old)).splitlines()
        with open(files[1], errors="replace") as f: b = _norm(f.read(), _roots(new)).splitlines()
        for i, (x, y) in enumerate(zip(a, b)):
            if x != y:
                print(f"line {i + 1}: {x[:60]!r} vs {y[:60]!r}"); return 1
        if len(a) != len(b):
            print(f"{len(a)} lines vs {len(b)}"); return 1
        return 0
    if cmd == "h5-text" and len(files) == 1:
        print(h5_text(files[0], roots)); return 0
    if cmd == "digest" and len(files) >= 2:
        for rel in files[1:]:
            print("\n".join(digest_lines(files[0], rel)))
        return 0
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
