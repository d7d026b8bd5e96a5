#!/usr/bin/python3
"""Entropy-estimator benchmark: bias, RMSE and time vs N for gran::entropy (entropy_bench_run)
side by side with scipy (differential_entropy), R ks (kde + hpi/Hpi, leave-one-out) and FNN
(Kozachenko-Leonenko entropy, KL.divergence), all on the SAME seeded samples in the same run.

usage: entropy_bench.py BUILD_BIN_DIR [--quick] [--out DIR] [--plan N:REPS,...] [--cases a,b]
       entropy_bench.py --tabulate DIR   (tables again from DIR/raw.csv and DIR/*manifest.txt)
       entropy_bench.py --nsb-check      (prints the independent NSB reference values of the tests)
Samples: numpy PCG64, seed = 7000 + 1000*case + 10*rep + log10-ish(N); written as text.
Discrete cases (zipf20, unif20: K = 20 states, values 1..K): seed [91, case, N, rep]; gran runs
plug-in / Miller-Madow / Chao-Shen / NSB(K = 20); the only peer is scipy.stats.entropy on the
counts (plug-in): scipy, ks and FNN offer no Miller-Madow, coverage or NSB estimator.
"""
import argparse, math, os, subprocess, sys, tempfile, time
import numpy as np
from scipy import integrate
from scipy.stats import differential_entropy, norm, entropy as scipy_entropy
from scipy.special import digamma, polygamma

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
    # appended last so that the seeds (1000 * case index) of the cases above stay as they were
    "cauchy":      ("H", 1, math.log(4 * math.pi), lambda r, n: (r.standard_cauchy((n, 1)), None)),
}

def zipf(K):
    w = 1.0 / np.arange(1, K + 1); return w / w.sum()

DISCRETE = {  # name: (alphabet size K, probabilities of the states 1..K)
    "zipf20": (20, zipf(20)),
    "unif20": (20, np.full(20, 1 / 20)),
}

def nsb_reference(counts, K):
    """NSB posterior mean (Nemenman, Shafee & Bialek 2002), written independently of the C++:
    scipy quad in t = ln a over 80 pieces, evidence from exact log-sums sum_j ln(a + j)."""
    n = [c for c in counts if c > 0]; N = sum(n); K0 = K - len(n)
    lgd = lambda x, m: math.fsum(math.log(x + j) for j in range(int(m)))
    def logf(t):
        a = math.exp(t)
        dxi = K * polygamma(1, K * a + 1) - polygamma(1, a + 1) if a < 1e6 else (K - 1) / (2 * K * a * a)
        return -lgd(K * a, N) + sum(lgd(a, c) for c in n) + math.log(dxi) + t
    def eh(t):
        a = math.exp(t); Ap = N + K * a
        return sum((c + a) / Ap * (digamma(Ap + 1) - digamma(c + a + 1)) for c in n) + K0 * a / Ap * (digamma(Ap + 1) - digamma(a + 1))
    ts = np.linspace(-math.log(K) - 40, math.log(N + 1) + 40, 81); mx = max(logf(t) for t in np.linspace(ts[0], ts[-1], 2001))
    f = lambda t: math.exp(logf(t) - mx)
    Z = sum(integrate.quad(f, ts[i], ts[i + 1], epsabs=1e-17, epsrel=1e-13, limit=200)[0] for i in range(80))
    S = sum(integrate.quad(lambda t: f(t) * eh(t), ts[i], ts[i + 1], epsabs=1e-17, epsrel=1e-13, limit=200)[0] for i in range(80))
    return S / Z

SHORT = {  # (tool, method) -> column of the per-family table
    ("gran", "binning_fd_mm"): "bin", ("gran", "kde_loo_plugin"): "kde", ("gran", "m_spacing"): "spac",
    ("gran", "voronoi"): "vor", ("gran", "knn_kl_k1"): "knn1", ("gran", "knn_wkv_k1"): "knn1",
    ("gran", "knn_kl_k4"): "knn4", ("gran", "knn_wkv_k4"): "knn4",
    ("ks", "kde_loo_hpi"): "ks", ("FNN", "entropy_k1"): "FNN1", ("FNN", "KL.divergence_k1"): "FNN1",
    ("FNN", "entropy_k4"): "FNN4", ("FNN", "KL.divergence_k4"): "FNN4",
    ("scipy", "vasicek"): "vas", ("scipy", "ebrahimi"): "ebr", ("scipy", "correa"): "cor",
    ("gran", "plugin"): "plugin", ("gran", "miller_madow"): "MM", ("gran", "chao_shen"): "CS", ("gran", "nsb"): "NSB",
    ("scipy", "plugin"): "scipy plug-in",
}
COLS = ["bin", "kde", "spac", "vor", "knn1", "knn4", "ks", "FNN1", "FNN4", "vas", "ebr", "cor"]
DCOLS = ["plugin", "MM", "CS", "NSB", "scipy plug-in"]

def ratio_ci(gv, pv, truth, B=2000):
    """Paired bootstrap (replicates resampled jointly) of RMSE(gran)/RMSE(peer): percentile 95 %."""
    ge = {r: e - truth for e, _, r in gv}; pe = {r: e - truth for e, _, r in pv}
    reps = sorted(set(ge) & set(pe))
    if len(reps) < 2: return (float("nan"), float("nan"))
    g = np.array([ge[r] for r in reps]); p = np.array([pe[r] for r in reps])
    if not (np.all(np.isfinite(g)) and np.all(np.isfinite(p))): return (float("nan"), float("nan"))
    idx = np.random.default_rng(1).integers(0, len(reps), (B, len(reps)))
    rg = np.sqrt((g[idx] ** 2).mean(1)); rp = np.sqrt((p[idx] ** 2).mean(1))
    q = np.quantile(rg / np.maximum(rp, 1e-300), [0.025, 0.975])
    return (float(q[0]), float(q[1]))

_SD1 = {}
def floor_of(name, n):
    """sd of ln f(X) (H) or the two-sample efficient-KL sd, by numeric integration or a 4e6-point
    Monte Carlo with a fixed seed; divided by sqrt(N)."""
    if name not in _SD1:
        if name in DISCRETE:
            K, prob = DISCRETE[name]; lp = np.log(prob); _SD1[name] = math.sqrt(max(0.0, float((prob * lp ** 2).sum() - (prob * lp).sum() ** 2)))
        elif name == "normal": _SD1[name] = math.sqrt(0.5)
        elif name == "uniform": _SD1[name] = 0.0
        elif name == "exponential": _SD1[name] = 1.0
        elif name == "cauchy": _SD1[name] = math.pi / math.sqrt(3)  # Var ln(1 + x^2) = pi^2 / 3
        elif name.startswith("gauss"): _SD1[name] = math.sqrt(CASES[name][1] / 2)
        elif name == "bimodal":
            f = lambda x: 0.5 * norm.pdf(x, -2) + 0.5 * norm.pdf(x, 2)
            m1 = integrate.quad(lambda x: f(x) * math.log(f(x)), -15, 15, limit=200)[0]
            m2 = integrate.quad(lambda x: f(x) * math.log(f(x)) ** 2, -15, 15, limit=200)[0]
            _SD1[name] = math.sqrt(m2 - m1 * m1)
        elif name in ("kl1d", "kl2d"):
            from scipy.stats import multivariate_normal as mvn
            r = np.random.default_rng(5); d = CASES[name][1]
            if d == 1: P, Q = mvn(np.zeros(1), np.eye(1)), mvn(np.ones(1), 4 * np.eye(1))
            else: P, Q = mvn(np.zeros(2), equi(2, .5)), mvn(0.5 * np.ones(2), 2 * np.eye(2))
            xp = P.rvs(4000000, random_state=r).reshape(-1, d); xq = Q.rvs(4000000, random_state=r).reshape(-1, d)
            lp = P.logpdf(xp) - Q.logpdf(xp); rq = np.exp(P.logpdf(xq) - Q.logpdf(xq))
            _SD1[name] = (float(lp.var()), float(rq.var()))  # n = m = N
        else: _SD1[name] = float("nan")
    v = _SD1[name]
    return math.sqrt((v[0] + v[1]) / n) if isinstance(v, tuple) else v / math.sqrt(n)

def parse_plan(text):
    return [tuple(int(v) for v in item.split(":")) for item in text.split(",")]

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bindir", nargs="?"); ap.add_argument("--quick", action="store_true"); ap.add_argument("--out", default=None)
    ap.add_argument("--plan", default=None, help="continuous cases: N:REPS,... (default 500:20,2000:12,10000:10,50000:10)")
    ap.add_argument("--dplan", default=None, help="discrete cases: N:REPS,... (default 50:200,200:100,1000:50,5000:20)")
    ap.add_argument("--cases", default=None, help="comma list of case names (default: all)")
    ap.add_argument("--nsb-check", action="store_true")
    ap.add_argument("--tabulate", default=None, metavar="DIR", help="only print the tables of an earlier run's DIR")
    a = ap.parse_args()
    if a.tabulate:
        tabulate(a.tabulate); return
    if a.nsb_check:
        for counts, K in [([3, 1], 2), ([5, 3, 2, 1, 1], 10), ([10] * 10, 10), ([40, 30, 20, 5, 3, 1, 1], 12), ([100], 10), ([1], 10)]:
            print(counts, K, repr(nsb_reference(counts, K)))
        return
    plan = [(500, 20), (2000, 12), (10000, 10), (50000, 10)] if not a.quick else [(500, 6), (5000, 2)]
    dplan = [(50, 200), (200, 100), (1000, 50), (5000, 20)] if not a.quick else [(50, 50), (1000, 10)]
    if a.plan: plan = parse_plan(a.plan)
    if a.dplan: dplan = parse_plan(a.dplan)
    sel = set(a.cases.split(",")) if a.cases else None
    work = a.out or tempfile.mkdtemp(prefix="entropy_bench_")
    os.makedirs(f"{work}/data", exist_ok=True)
    manifest, dmanifest = [], []
    for ci, (name, (K, prob)) in enumerate(DISCRETE.items()):
        if sel is not None and name not in sel: continue
        for n, reps in dplan:
            for rep in range(reps):
                rng = np.random.default_rng([91, ci, n, rep])
                x = rng.choice(K, size=n, p=prob) + 1
                pf = f"{work}/data/{name}_N{n}_r{rep}.txt"; np.savetxt(pf, x, fmt="%d")
                dmanifest.append((name, n, rep, pf, K))
    for ci, (name, (kind, d, truth, gen)) in enumerate(CASES.items()):
        if sel is not None and name not in sel: continue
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
    with open(f"{work}/discrete_manifest.txt", "w") as f:
        for m in dmanifest: f.write(" ".join(map(str, m)) + "\n")
    rows = []  # tool, method, case, N, rep, estimate, time_ms
    # --- gran (C++)
    t0 = time.time()
    out = subprocess.run([f"{a.bindir}/entropy_bench_run", f"{work}/manifest.txt", f"{work}/discrete_manifest.txt"], capture_output=True, text=True, check=True).stdout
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
    for (name, n, rep, pf, K) in dmanifest:
        x = np.loadtxt(pf, dtype=int).reshape(-1)
        s = time.perf_counter(); h = float(scipy_entropy(np.bincount(x))); ms = 1e3 * (time.perf_counter() - s)
        rows.append(("scipy", "plugin", name, n, rep, h, ms))
    print(f"# scipy: {time.time()-t0:.1f} s wall", file=sys.stderr)
    # --- R ks + FNN
    t0 = time.time()
    from collections import Counter
    fails = Counter()
    rscript = os.path.join(os.path.dirname(os.path.abspath(__file__)), "entropy_bench.R")
    out = subprocess.run(["Rscript", rscript, f"{work}/manifest.txt"], capture_output=True, text=True) if manifest else None
    if out is not None and out.returncode != 0: print(out.stderr, file=sys.stderr)
    for line in (out.stdout.splitlines() if out is not None else []):
        if not line or line.startswith("tool") or line.startswith("#"): continue
        t, m, c, n, r, e, ms = line.split(",")
        if e in ("NA", "NaN", "Inf", "-Inf"): fails[(c, int(n), t, m)] += 1; continue
        rows.append((t, m, c, int(n), int(r), float(e), float(ms)))
    print(f"# R: {time.time()-t0:.1f} s wall", file=sys.stderr)
    with open(f"{work}/raw.csv", "w") as f:
        f.write("tool,method,case,N,rep,estimate,time_ms\n")
        for r in rows: f.write(",".join(map(str, r)) + "\n")
    tabulate(work)
    print(f"\n# raw rows: {work}/raw.csv", file=sys.stderr)

def tabulate(work):
    """Tables from WORK/raw.csv and the manifests.  A method that failed (no finite value) on any
    replicate of a cell is not eligible as that cell's best: its RMSE is undefined there.  The
    best peer over the methods that succeeded on at least half the replicates (RMSE over their
    successes) is shown beside it when it is lower, and counted separately."""
    from collections import defaultdict
    expected = defaultdict(int)
    for fn in ("manifest.txt", "discrete_manifest.txt"):
        if os.path.exists(f"{work}/{fn}"):
            for line in open(f"{work}/{fn}"):
                it = line.split()
                if it: expected[(it[0], int(it[1]))] += 1
    agg = defaultdict(list)
    for line in list(open(f"{work}/raw.csv"))[1:]:
        t, m, c, n, r, e, ms = line.strip().split(",")
        agg[(c, int(n), t, m)].append((float(e), float(ms), int(r)))
    truth_of = {name: CASES[name][2] for name in CASES}
    for name, (K, prob) in DISCRETE.items(): truth_of[name] = float(-(prob * np.log(prob)).sum())
    order = [(nm, n) for nm in list(DISCRETE) + list(CASES) for n in sorted({k[1] for k in expected if k[0] == nm})]
    print("| case | N | reps | tool | method | bias | RMSE | median ms | failed |")
    print("|---|---:|---:|---|---|---:|---:|---:|---:|")
    summary, stats = [], {}
    for name, n in order:
        truth, R = truth_of[name], expected[(name, n)]
        keys = sorted(k for k in agg if k[0] == name and k[1] == n)
        if not keys: continue
        best, part = {}, {}
        for k in keys:
            v = agg[k]; err = np.array([e - truth for e, _, _ in v]); ms = float(np.median([m for _, m, _ in v]))
            bias, rmse = float(err.mean()), float(np.sqrt((err ** 2).mean()))
            ok_n = int(np.isfinite(err).sum())
            stats[k] = (rmse, ms, ok_n, R, int(np.isinf(err).sum()))
            print(f"| {name} | {n} | {len(v)} | {k[2]} | {k[3]} | {bias:+.4f} | {rmse:.4f} | {ms:.2f} | {R - ok_n} |")
            grp = "gran" if k[2] == "gran" else "peer"
            entry = (rmse, f"{k[2]}:{k[3]}", ms, k, ok_n)
            if ok_n == R and (grp not in best or rmse < best[grp][0]): best[grp] = entry
            if 2 * ok_n >= R and ok_n < R and (grp not in part or rmse < part[grp][0]): part[grp] = entry
        if "gran" in best and "peer" in best:
            pp = part.get("peer") if "peer" in part and part["peer"][0] < best["peer"][0] else None
            summary.append((name, n, R, best["gran"], best["peer"], ratio_ci(agg[best["gran"][3]], agg[best["peer"][3]], truth), pp))
    def cell(rmse, ms, ok_n, R, n_inf):
        if n_inf == R: return "inf (flagged)"  # KL = +inf reported with its flag (empty q bins)
        if ok_n == 0: return "-"
        t = f"{rmse:.4f} ({ms:.0f})" if ms >= 1 else f"{rmse:.4f} ({ms:.1f})"
        return t if ok_n == R else t + f" {ok_n}/{R}"
    for title, cols, names in (("discrete", DCOLS, DISCRETE), ("continuous", COLS, CASES)):
        if not any(k[0] in names for k in stats): continue
        print(f"\nRMSE (median ms) per family, {title} cases; '-' = not run or all replicates failed; k/R = succeeded on k of R\n")
        print("| case | N | reps | " + " | ".join(cols) + " |")
        print("|---|---:|---:|" + "---|" * len(cols))
        for name, n in order:
            if name not in names: continue
            here = {SHORT.get((k[2], k[3]), k[3]): stats[k] for k in stats if k[0] == name and k[1] == n}
            if not here: continue
            print(f"| {name} | {n} | {expected[(name, n)]} | " + " | ".join(cell(*here[c]) if c in here else "-" for c in cols) + " |")
    print("\nfloor = sd of an efficient estimator, sqrt(Var ln f(X) / N) (KL: sqrt(Var_p ln(p/q) / n + Var_q(p/q) / m));"
          " best = lowest RMSE among methods that succeeded on every replicate; ratio CI: paired bootstrap over the"
          " replicates (2000 resamples, seed 1); last column: a peer that failed on some replicates but has a lower RMSE"
          " on the rest\n")
    print("| case | N | reps | floor | best gran (RMSE, ms) | best peer (RMSE, ms) | RMSE ratio gran/peer [95% CI] | partial peer |")
    print("|---|---:|---:|---:|---|---|---:|---|")
    ok = noise = ok_part = 0
    for name, n, R, g, p, ci, pp in summary:
        ratio = g[0] / p[0] if p[0] > 0 else float("nan")
        ok += ratio <= 1.0
        noise += ratio > 1.0 and ci[0] <= 1.0
        ok_part += ratio <= 1.0 and (pp is None or g[0] <= pp[0])
        fl = floor_of(name, n)
        ptxt = f"{pp[1]} {pp[0]:.4f} ({pp[4]}/{R})" if pp else ""
        print(f"| {name} | {n} | {R} | {fl:.4f} | {g[1]} {g[0]:.4f}, {g[2]:.1f} | {p[1]} {p[0]:.4f}, {p[2]:.1f} | {ratio:.2f} [{ci[0]:.2f}, {ci[1]:.2f}] | {ptxt} |")
    print(f"\n# best gran <= best peer RMSE in {ok} of {len(summary)} (case, N) cells ({ok_part} also <= every partial-success peer);"
          f" of the {len(summary) - ok} others, {noise} have a ratio CI reaching 1")
    equal_time(summary, agg, stats, truth_of)
    family_vs_peer(order, agg, stats, truth_of, expected)

# "No slower" below means a median time at most the peer's, or both under this (timer and call
# overhead: the peers' times include the Python/R call, ours the in-process call).
FAST_MS = 0.1

def paired_rmse(gv, pv, truth):
    """RMSEs of two methods over the replicates both succeeded on (a partial peer is compared on
    its successes only), with the paired-bootstrap ratio CI."""
    ge = {r: e - truth for e, _, r in gv}; pe = {r: e - truth for e, _, r in pv}
    reps = [r for r in sorted(set(ge) & set(pe)) if np.isfinite(ge[r]) and np.isfinite(pe[r])]
    if not reps: return None
    g = np.array([ge[r] for r in reps]); q = np.array([pe[r] for r in reps])
    return float(np.sqrt((g ** 2).mean())), float(np.sqrt((q ** 2).mean())), len(reps), ratio_ci(gv, pv, truth)

def equal_time(summary, agg, stats, truth_of):
    """Accuracy at equal time: per cell, gran's best method that is no slower than the best peer."""
    print("\nAt equal time: gran's lowest-RMSE method (all replicates succeeded) whose median time is at most the best"
          f" peer's (or both < {FAST_MS} ms), against the best peer of the cell\n")
    print("| case | N | best peer (RMSE, ms) | best gran no slower (RMSE, ms) | RMSE ratio [95% CI] |")
    print("|---|---:|---|---|---:|")
    ok = noise = 0
    for name, n, R, g, p, ci, pp in summary:
        pms = p[2]
        cand = [(stats[k][0], k) for k in stats if k[0] == name and k[1] == n and k[2] == "gran"
                and stats[k][2] == R and stats[k][1] <= max(pms, FAST_MS)]
        if not cand:
            print(f"| {name} | {n} | {p[1]} {p[0]:.4f}, {pms:.1f} | none | - |"); continue
        rm, k = min(cand)
        ratio = rm / p[0] if p[0] > 0 else float("nan")
        c = ratio_ci(agg[k], agg[p[3]], truth_of[name])
        ok += ratio <= 1.0 + 1e-6; noise += ratio > 1.0 + 1e-6 and c[0] <= 1.0 + 1e-6
        print(f"| {name} | {n} | {p[1]} {p[0]:.4f}, {pms:.1f} | {k[3]} {rm:.4f}, {stats[k][1]:.1f} | {ratio:.2f} [{c[0]:.2f}, {c[1]:.2f}] |")
    print(f"\n# at equal time: gran <= best peer RMSE in {ok} of {len(summary)} cells; of the others {noise} have a ratio CI reaching 1")

# each gran family against the peer running the same family (same k for the kNN pairs)
FAMILY_PEERS = [
    ("kde", [("gran", "kde_loo_plugin")], [("ks", "kde_loo_hpi")]),
    ("spacing", [("gran", "m_spacing")], [("scipy", "vasicek"), ("scipy", "ebrahimi"), ("scipy", "correa")]),
    ("knn k=1", [("gran", "knn_kl_k1"), ("gran", "knn_wkv_k1")], [("FNN", "entropy_k1"), ("FNN", "KL.divergence_k1")]),
    ("knn k=4", [("gran", "knn_kl_k4"), ("gran", "knn_wkv_k4")], [("FNN", "entropy_k4"), ("FNN", "KL.divergence_k4")]),
    ("plug-in", [("gran", "plugin")], [("scipy", "plugin")]),
]

def family_vs_peer(order, agg, stats, truth_of, expected):
    """Family by family: our estimator against the peer implementation of the same family (the best
    scipy spacing variant of the cell for m-spacing), RMSE ratio on the common replicates and
    median-time ratio."""
    print("\nFamily against its peer implementation: RMSE ratio gran/peer [95% CI] on the replicates both succeeded on,"
          " and time ratio gran/peer (median ms); '-' = not run\n")
    names = [f for f, _, _ in FAMILY_PEERS]
    print("| case | N | " + " | ".join(names) + " |")
    print("|---|---:|" + "---|" * len(names))
    tally = {f: [0, 0, 0, 0] for f in names}  # cells, rmse <= 1 (or CI reaching 1), time no slower, both
    for name, n in order:
        cells = []
        for fam, gk, pk in FAMILY_PEERS:
            g = next((k for k in ((name, n) + m for m in gk) if k in agg), None)
            peers = [k for k in ((name, n) + m for m in pk) if k in agg and stats[k][2] > 0]
            if g is None or not peers or stats[g][2] == 0: cells.append("-"); continue
            pr = min(peers, key=lambda k: stats[k][0] if stats[k][2] == stats[k][3] else float("inf"))
            pr_ = paired_rmse(agg[g], agg[pr], truth_of[name])
            if pr_ is None: cells.append("-"); continue
            rg, rp, nrep, c = pr_
            ratio = rg / rp if rp > 0 else (1.0 if rg == 0 else float("inf"))
            gms, pms = stats[g][1], stats[pr][1]
            tr = gms / pms if pms > 0 else float("inf")
            fast = gms <= max(pms, FAST_MS)
            good = ratio <= 1.0 + 1e-6 or (np.isfinite(c[0]) and c[0] <= 1.0 + 1e-6)  # same estimator: equal to rounding
            t = tally[fam]; t[0] += 1; t[1] += good; t[2] += fast; t[3] += good and fast
            part = f" ({nrep}/{stats[g][3]})" if nrep < stats[g][3] else ""
            cis = f" [{c[0]:.2f}, {c[1]:.2f}]" if np.isfinite(c[0]) else ""
            cells.append(f"{ratio:.2f}{cis}, {tr:.2f}x{part}")
        if any(c != "-" for c in cells):
            print(f"| {name} | {n} | " + " | ".join(cells) + " |")
    print()
    for fam in names:
        c, g, f, b = tally[fam]
        if c: print(f"# {fam}: {c} cells; RMSE ratio <= 1 or its CI reaching 1 in {g}; no slower in {f}; both in {b}")

if __name__ == "__main__":
    main()
