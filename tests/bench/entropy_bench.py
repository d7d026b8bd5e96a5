#!/usr/bin/python3
"""Entropy-estimator benchmark: bias, RMSE and time vs N for gran::entropy (entropy_bench_run)
side by side with scipy (differential_entropy), R ks (kde + hpi/Hpi, leave-one-out) and FNN
(Kozachenko-Leonenko entropy, KL.divergence), all on the SAME seeded samples in the same run.

usage: entropy_bench.py BUILD_BIN_DIR [--quick] [--out DIR]
Samples: numpy PCG64, seed = 7000 + 1000*case + 10*rep + log10-ish(N); written as text.
"""
import argparse, math, os, subprocess, sys, tempfile, time
import numpy as np
from scipy import integrate
from scipy.stats import differential_entropy, norm

def h_gauss(S):
    d = S.shape[0]
    return 0.5 * d * math.log(2 * math.pi * math.e) + 0.5 * math.log(np.linalg.det(S))

def kl_gauss(m0, S0, m1, S1):
    S1i = np.linalg.inv(S1); dm = m1 - m0; d = S0.shape[0]
    return 0.5 * (np.trace(S1i @ S0) + dm @ S1i @ dm - d + math.log(np.linalg.det(S1) / np.linalg.det(S0)))

def equi(d, r):
    S = np.full((d, d), r); np.fill_diagonal(S, 1.0); return S

def bimodal_h():
    f = lambda x: 0.5 * norm.pdf(x, -2) + 0.5 * norm.pdf(x, 2)
    return integrate.quad(lambda x: -f(x) * math.log(f(x)) if f(x) > 0 else 0, -15, 15, limit=200)[0]

CASES = {
    # name: (kind, d, true value, sampler(rng, n) -> (p, q or None))
    "normal":      ("H", 1, 0.5 * math.log(2 * math.pi * math.e), lambda r, n: (r.standard_normal((n, 1)), None)),
    "uniform":     ("H", 1, 0.0, lambda r, n: (r.random((n, 1)), None)),
    "exponential": ("H", 1, 1.0, lambda r, n: (r.exponential(size=(n, 1)), None)),
    "bimodal":     ("H", 1, bimodal_h(), lambda r, n: ((r.standard_normal(n) + np.where(r.random(n) < 0.5, -2, 2)).reshape(n, 1), None)),
    "gauss2d":     ("H", 2, h_gauss(equi(2, .5)), lambda r, n: (r.multivariate_normal(np.zeros(2), equi(2, .5), n), None)),
    "gauss3d":     ("H", 3, h_gauss(equi(3, .5)), lambda r, n: (r.multivariate_normal(np.zeros(3), equi(3, .5), n), None)),
    "gauss4d":     ("H", 4, h_gauss(equi(4, .5)), lambda r, n: (r.multivariate_normal(np.zeros(4), equi(4, .5), n), None)),
    "kl1d":        ("KL", 1, kl_gauss(np.zeros(1), np.eye(1), np.ones(1), 4 * np.eye(1)),
                    lambda r, n: (r.standard_normal((n, 1)), 1 + 2 * r.standard_normal((n, 1)))),
    "kl2d":        ("KL", 2, kl_gauss(np.zeros(2), equi(2, .5), 0.5 * np.ones(2), 2 * np.eye(2)),
                    lambda r, n: (r.multivariate_normal(np.zeros(2), equi(2, .5), n),
                                  r.multivariate_normal(0.5 * np.ones(2), 2 * np.eye(2), n))),
}

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bindir"); ap.add_argument("--quick", action="store_true"); ap.add_argument("--out", default=None)
    a = ap.parse_args()
    plan = [(500, 12), (2000, 6), (10000, 3), (50000, 2)] if not a.quick else [(500, 6), (5000, 2)]
    work = a.out or tempfile.mkdtemp(prefix="entropy_bench_")
    os.makedirs(f"{work}/data", exist_ok=True)
    manifest = []
    for ci, (name, (kind, d, truth, gen)) in enumerate(CASES.items()):
        for n, reps in plan:
            for rep in range(reps):
                rng = np.random.default_rng(7000 + 1000 * ci + 10 * rep + int(math.log10(n) * 3))
                p, q = gen(rng, n)
                pf = f"{work}/data/{name}_N{n}_r{rep}_p.txt"; np.savetxt(pf, p, fmt="%.17g")
                qf = "-"
                if q is not None:
                    qf = f"{work}/data/{name}_N{n}_r{rep}_q.txt"; np.savetxt(qf, q, fmt="%.17g")
                manifest.append((name, n, rep, pf, qf))
    with open(f"{work}/manifest.txt", "w") as f:
        for m in manifest: f.write(" ".join(map(str, m)) + "\n")
    rows = []  # tool, method, case, N, rep, estimate, time_ms
    # --- gran (C++)
    t0 = time.time()
    out = subprocess.run([f"{a.bindir}/entropy_bench_run", f"{work}/manifest.txt"], capture_output=True, text=True, check=True).stdout
    for line in out.splitlines()[1:]:
        t, m, c, n, r, e, ms = line.split(","); rows.append((t, m, c, int(n), int(r), float(e), float(ms)))
    print(f"# gran: {time.time()-t0:.1f} s wall", file=sys.stderr)
    # --- scipy (1-D entropy only)
    t0 = time.time()
    for (name, n, rep, pf, qf) in manifest:
        kind, d = CASES[name][0], CASES[name][1]
        if kind != "H" or d != 1: continue
        x = np.loadtxt(pf)
        for meth in ("vasicek", "ebrahimi", "correa"):
            s = time.perf_counter(); h = differential_entropy(x, method=meth); ms = 1e3 * (time.perf_counter() - s)
            rows.append(("scipy", meth, name, n, rep, float(h), ms))
    print(f"# scipy: {time.time()-t0:.1f} s wall", file=sys.stderr)
    # --- R ks + FNN
    t0 = time.time()
    from collections import Counter
    fails = Counter()
    rscript = os.path.join(os.path.dirname(os.path.abspath(__file__)), "entropy_bench.R")
    out = subprocess.run(["Rscript", rscript, f"{work}/manifest.txt"], capture_output=True, text=True)
    if out.returncode != 0: print(out.stderr, file=sys.stderr)
    for line in out.stdout.splitlines():
        if not line or line.startswith("tool") or line.startswith("#"): continue
        t, m, c, n, r, e, ms = line.split(",")
        if e in ("NA", "NaN", "Inf", "-Inf"): fails[(c, int(n), t, m)] += 1; continue
        rows.append((t, m, c, int(n), int(r), float(e), float(ms)))
    print(f"# R: {time.time()-t0:.1f} s wall", file=sys.stderr)
    with open(f"{work}/raw.csv", "w") as f:
        f.write("tool,method,case,N,rep,estimate,time_ms\n")
        for r in rows: f.write(",".join(map(str, r)) + "\n")
    # --- table
    from collections import defaultdict
    agg = defaultdict(list)
    for t, m, c, n, r, e, ms in rows: agg[(c, n, t, m)].append((e, ms))
    print("| case | N | reps | tool | method | bias | RMSE | median ms | failed |")
    print("|---|---:|---:|---|---|---:|---:|---:|---:|")
    summary = []
    for name in CASES:
        truth = CASES[name][2]
        for n, reps in plan:
            keys = sorted(k for k in agg if k[0] == name and k[1] == n)
            best = {}
            for k in keys:
                v = agg[k]; err = np.array([e - truth for e, _ in v]); ms = float(np.median([m for _, m in v]))
                bias, rmse = float(err.mean()), float(np.sqrt((err ** 2).mean()))
                print(f"| {name} | {n} | {len(v)} | {k[2]} | {k[3]} | {bias:+.4f} | {rmse:.4f} | {ms:.2f} | {fails.get(k, 0)} |")
                grp = "gran" if k[2] == "gran" else "peer"
                if grp not in best or rmse < best[grp][0]: best[grp] = (rmse, f"{k[2]}:{k[3]}", ms)
            if "gran" in best and "peer" in best:
                summary.append((name, n, best["gran"], best["peer"]))
    print("\n| case | N | best gran (RMSE, ms) | best peer (RMSE, ms) | RMSE ratio gran/peer |")
    print("|---|---:|---|---|---:|")
    for name, n, g, p in summary:
        print(f"| {name} | {n} | {g[1]} {g[0]:.4f}, {g[2]:.1f} | {p[1]} {p[0]:.4f}, {p[2]:.1f} | {g[0]/p[0]:.2f} |")
    print(f"\n# raw rows: {work}/raw.csv", file=sys.stderr)

if __name__ == "__main__":
    main()
