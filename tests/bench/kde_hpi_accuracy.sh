#!/bin/bash
# Entropy accuracy of the two multi-D KDE bandwidths (not in ctest): ks' unconstrained Hpi
# (entropy-estimate --kde-hpi) against the default sphered plug-in H = h^2 S, on seeded samples of
# known entropy; bias and RMSE in nats over SAMPLES samples per cell. Prints a Markdown table
# (the one in libcore/entropy/ESTIMATORS.md, "Unconstrained Hpi").
#   usage: tests/bench/kde_hpi_accuracy.sh [BUILD_DIR] [SAMPLES=20]
# Cases (true entropies, nats): N(0, I_d), d = 2, 3, 4: d/2 ln(2 pi e); Laplace(1) x Gumbel(1)
# rotated by 30 degrees: (1 + ln 2) + (1 + Euler's gamma); the same x logistic(1), rotated by a
# seeded orthogonal matrix: + 2 (a rotation leaves the entropy unchanged). Needs python3-numpy.
set -euo pipefail
B=${1:-build}
S=${2:-20}
tool="$B/bin/entropy-estimate"
[ -x "$tool" ] || cmake --build "$B" --target entropy-estimate -j2 > /dev/null
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
/usr/bin/python3 - "$tool" "$S" "$W" <<'EOF'
import json, math, subprocess, sys
import numpy as np
tool, S, W = sys.argv[1], int(sys.argv[2]), sys.argv[3]
g = 0.5772156649015329

def gauss(d):
    return (lambda r, n: r.standard_normal((n, d))), d / 2 * math.log(2 * math.pi * math.e)

def rot2(x):
    c, s = math.cos(math.pi / 6), math.sin(math.pi / 6)
    return x @ np.array([[c, -s], [s, c]]).T

Q3 = np.linalg.qr(np.random.default_rng(12345).standard_normal((3, 3)))[0]
cases = [
    ("Gaussian d = 2",) + gauss(2),
    ("Gaussian d = 3",) + gauss(3),
    ("Gaussian d = 4",) + gauss(4),
    ("rotated Laplace x Gumbel (d = 2)",
     lambda r, n: rot2(np.column_stack([r.laplace(size=n), r.gumbel(size=n)])),
     (1 + math.log(2)) + (1 + g)),
    ("rotated Laplace x Gumbel x logistic (d = 3)",
     lambda r, n: np.column_stack([r.laplace(size=n), r.gumbel(size=n), r.logistic(size=n)]) @ Q3.T,
     (1 + math.log(2)) + (1 + g) + 2),
]

def H(path, hpi):
    cmd = [tool, "-q", "--samples", path, "--estimators", "kde", "--bootstrap", "0"]
    if hpi:
        cmd.append("--kde-hpi")
    rec = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)["results"][0]
    if rec["H"] is None:
        sys.exit(f"kde_hpi_accuracy: {path}: no H ({rec.get('error')})")
    return rec["H"]

print(f"| case | N | Hpi bias / RMSE | sphered H = h^2 S (default) bias / RMSE |  ({S} samples per cell, nats)")
print("|---|---|---|---|")
for ci, (name, draw, truth) in enumerate(cases):
    for n in (1000, 3000):
        err = {False: [], True: []}
        for s in range(S):
            x = draw(np.random.default_rng(1000 * ci + 10 * n + s), n)
            path = f"{W}/x.txt"
            np.savetxt(path, x)
            for hpi in (True, False):
                err[hpi].append(H(path, hpi) - truth)
        cell = lambda e: f"{np.mean(e):+.3f} / {math.sqrt(np.mean(np.square(e))):.3f}"
        print(f"| {name} | {n} | {cell(err[True])} | {cell(err[False])} |", flush=True)
EOF
