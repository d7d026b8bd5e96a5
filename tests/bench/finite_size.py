#!/usr/bin/python3
"""Finite size (issue 18; `make finite-size`): the study's bulk and micro statistics at several N.

  finite_size.py FS_DIR N:K [N:K ...] [--json OUT] [--table OUT] [--svg OUT] [--window 20:30]

FS_DIR/N<n>/ is a study output (the Makefile's study rules with N=n, SPECIMENS=K): dense/ and
loose/ with traj-*.h5, micro-*.h5, and stationarity.json; FS_DIR/N<n>/times.txt holds
"<stage> <wall s> <cpu s> <target>" per recipe (tests/bench/study_timed_run.sh).

Per size and density, over the forward window eps11 in [20, 30] % (study.md 2.3):
  q/p and e   window means of biaxial-load's bulk series, per specimen; mean over specimens with
              a 95 % Student-t CI (none with one specimen).
  rattler fraction, 2M'/N'   window means over the snapshots (extract-micro), same CIs.
  KL          of the pooled critical-state distributions of a few quantities against the
              SMALLEST size (micro_speed_error.py's binned KL), with that size's own noise floor
              from splitting its specimens in halves (KL between halves: mean and 95th percentile).
              The KL of two samples depends on their sizes, so the test sample is subsampled to the
              half-pool size of the noise floor.
  H^cs = 0    the strain at which H^cs first reaches 0 for good (stationarity-test's entropy_zero,
              forward phase), per quantity and estimator family, with its bracket.
  cost        biaxial-load CPU s / (N x steps): ns per particle-step, and core-s per stage.
"""
import argparse, json, math, os, sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from benchlib import atomic_write, h5_input, t975  # noqa: E402
from micro_speed_error import QUANTITIES, bins_for, kl_binned, load  # noqa: E402

PROG = "finite_size.py"


def mean_ci(v):
    v = np.asarray(v, float)
    if len(v) < 2:
        return float(v.mean()), None
    return float(v.mean()), float(t975(len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v)))


def series_window(traj, lo, hi):
    with h5_input(traj, PROG, "biaxial-load trajectory") as f:
        o = f["observables"]
        s = o["stress/value"][()]
        eps = o["strain/value"][()][:, 0]
        ph = o["phase/value"][()].astype(int)
        e = o["void_ratio/value"][()]
        steps = int(o["stress/step"][()][-1])
    p = 0.5 * (s[:, 0, 0] + s[:, 1, 1])
    q = s[:, 0, 0] - s[:, 1, 1]
    w = (ph == 1) & (eps >= lo) & (eps <= hi)
    if not w.any():
        raise SystemExit(f"{PROG}: {traj}: no forward samples with eps11 in [{lo}, {hi}]")
    return float(np.mean(q[w] / p[w])), float(np.mean(e[w])), steps


def kl_against(base, tests, disc, rng, reps=20):
    """KL of pooled samples `tests` against a reference given as per-specimen arrays `base`, and
    the reference's own noise floor: the KL between random halves of the reference's specimens
    (mean, 95th percentile; None with one specimen). The KL of two samples depends on their sizes,
    so each test is subsampled to the half-pool size and compared with a random half (mean over
    `reps` draws). Returns ([KL per test], null mean, null p95)."""
    kb = len(base)
    ref_all = np.concatenate(base)
    edges = bins_for(ref_all, disc)
    null = []
    for _ in range(reps if kb >= 2 else 0):
        perm = rng.permutation(kb)
        A, B = perm[: kb // 2], perm[kb // 2:]
        null.append(kl_binned(np.concatenate([base[i] for i in A]), np.concatenate([base[i] for i in B]), edges, disc))
    half_size = len(ref_all) // 2
    out = []
    for test in tests:
        vals = []
        for _ in range(reps):
            sub = rng.choice(test, size=min(half_size, len(test)), replace=False)
            B = rng.permutation(kb)[: max(1, kb - kb // 2)]
            vals.append(kl_binned(sub, np.concatenate([base[i] for i in B]), edges, disc))
        out.append(float(np.mean(vals)))
    return out, (float(np.mean(null)) if null else None), (float(np.percentile(null, 95)) if null else None)


def main():
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("dir")
    ap.add_argument("sizes", nargs="+")
    ap.add_argument("--json")
    ap.add_argument("--table")
    ap.add_argument("--svg")
    ap.add_argument("--window", default="20:30")
    a = ap.parse_args()
    lo, hi = (float(x) / 100 for x in a.window.split(":"))
    sizes = []
    for s in a.sizes:
        try:
            n, k = (int(x) for x in s.split(":"))
        except ValueError:
            raise SystemExit(f"{PROG}: size '{s}' is not N:K")
        sizes.append((n, k))
    res = {"window_eps11_percent": [100 * lo, 100 * hi], "sizes": []}
    pools = {}
    for n, k in sizes:
        d = os.path.join(a.dir, f"N{n}")
        rec = {"N": n, "specimens_per_density": k, "densities": {}}
        for dens in ("dense", "loose"):
            qp, e, rat, z, steps = [], [], [], [], []
            samples = {lab: [] for lab, *_ in QUANTITIES}
            for i in range(1, k + 1):
                traj = os.path.join(d, dens, f"traj-{i:03d}.h5")
                micro = os.path.join(d, dens, f"micro-{i:03d}.h5")
                a_qp, a_e, st = series_window(traj, lo, hi)
                sc, smp, _ = load(micro, lo - 0.005, hi + 0.005)
                qp.append(a_qp); e.append(a_e); steps.append(st)
                rat.append(sc["rattler fraction"]); z.append(sc["2M'/N'"])
                for lab in samples:
                    samples[lab].append(smp[lab])
            pools[n, dens] = samples
            rec["densities"][dens] = {
                "q_over_p": mean_ci(qp), "void_ratio": mean_ci(e), "rattler_fraction": mean_ci(rat),
                "coordination_rattler_free": mean_ci(z), "steps_mean": float(np.mean(steps)),
                "particles_pooled": n * k,
            }
        # cost per particle-step from the timed recipes
        times = os.path.join(d, "times.txt")
        cpu = {}
        if os.path.exists(times):
            for line in open(times):
                w = line.split()
                try:
                    cpu.setdefault(w[0], []).append(float(w[2]))
                except (IndexError, ValueError):
                    continue  # a line of a failed recipe from an older study_timed_run.sh
        rec["core_s"] = {st: float(sum(v)) for st, v in cpu.items()}
        if "biaxial-load" in cpu:
            tot_steps = sum(rec["densities"][x]["steps_mean"] * k for x in ("dense", "loose"))
            rec["ns_per_particle_step"] = 1e9 * sum(cpu["biaxial-load"]) / (n * tot_steps)
        # H^cs reaches zero (forward), from stationarity-test
        st = os.path.join(d, "stationarity.json")
        zero = []
        if os.path.exists(st):
            for z in json.load(open(st))["results"].get("entropy_zero", []):
                if z.get("phase") == 1:
                    r = z["reach"]
                    zero.append({"density": z["density"], "estimator": z["estimator"], "quantity": z["quantity"],
                                 "strain": r.get("strain"), "bracket": r.get("bracket")})
        rec["hcs_zero_forward"] = zero
        res["sizes"].append(rec)

    # KL of each size's pooled distributions against the smallest size, with its split noise
    n0 = sizes[0][0]
    rng = np.random.default_rng(12345)  # subsampling only; fixed so the table is reproducible
    kl = []
    for dens in ("dense", "loose"):
        base = pools[n0, dens]
        for lab, _, _, disc in QUANTITIES:
            vals, null_mean, null_p95 = kl_against(base[lab], [np.concatenate(pools[n, dens][lab]) for n, _ in sizes[1:]],
                                                   disc, rng)
            for (n, _), v in zip(sizes[1:], vals):
                kl.append({"density": dens, "quantity": lab, "N": n, "against_N": n0, "kl": v,
                           "null_mean": null_mean, "null_p95": null_p95})
    res["kl_against_smallest"] = kl

    lines = []
    fmt = lambda mc, f="{:.4f}": (f.format(mc[0]) + (f" +- {mc[1]:.4f}" if mc[1] is not None else " (1 specimen)"))
    lines.append(f"Finite size: forward window eps11 {100 * lo:g}-{100 * hi:g} %, means over specimens with 95 % CIs.")
    lines.append("")
    lines.append("| N | density | specimens | q/p | e | rattler fraction | 2M'/N' | ns per particle-step | core-s (all stages) |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for rec in res["sizes"]:
        for dens, v in rec["densities"].items():
            ns = rec.get("ns_per_particle_step")
            lines.append(f"| {rec['N']} | {dens} | {rec['specimens_per_density']} | {fmt(v['q_over_p'])} | {fmt(v['void_ratio'])} | "
                         f"{fmt(v['rattler_fraction'])} | {fmt(v['coordination_rattler_free'], '{:.3f}')} | "
                         f"{'%.1f' % ns if ns else '-'} | {sum(rec['core_s'].values()):.0f} |")
    lines.append("")
    lines.append(f"KL (nats) of the pooled critical-state distributions against N = {n0}, and N = {n0}'s own split noise (mean / p95):")
    lines.append("")
    lines.append("| density | quantity | " + " | ".join(f"N = {n}" for n, _ in sizes[1:]) + " | noise N = %d |" % n0)
    lines.append("|---|---|" + "---|" * (len(sizes) - 1) + "---|")
    for dens in ("dense", "loose"):
        for lab, *_ in QUANTITIES:
            rows = [r for r in kl if r["density"] == dens and r["quantity"] == lab]
            if not rows:
                continue
            cells = [f"{r['kl']:.3g}{' **' if r['null_p95'] is not None and r['kl'] > r['null_p95'] else ''}" for r in rows]
            nm = rows[0]
            lines.append(f"| {dens} | {lab} | " + " | ".join(cells) +
                         (f" | {nm['null_mean']:.3g} / {nm['null_p95']:.3g} |" if nm["null_mean"] is not None else " | - |"))
    lines.append("")
    lines.append("** = above the noise floor's 95th percentile.")
    lines.append("")
    lines.append("Strain (eps11 %) at which H^cs reaches 0 for good, forward (stationarity-test; - = not reached):")
    lines.append("")
    quants = sorted({(z["estimator"], z["quantity"]) for rec in res["sizes"] for z in rec["hcs_zero_forward"]})
    lines.append("| estimator | quantity | density | " + " | ".join(f"N = {rec['N']}" for rec in res["sizes"]) + " |")
    lines.append("|---|---|---|" + "---|" * len(res["sizes"]))
    for est, qn in quants:
        for dens in ("dense", "loose"):
            cells = []
            for rec in res["sizes"]:
                z = [x for x in rec["hcs_zero_forward"] if x["estimator"] == est and x["quantity"] == qn and x["density"] == dens]
                cells.append(f"{100 * z[0]['strain']:.1f}" if z and z[0]["strain"] is not None else "-")
            lines.append(f"| {est} | {qn} | {dens} | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    for path, body in ((a.table, text), (a.json, json.dumps(res, indent=1))):
        if path:
            atomic_write(path, body)
    if a.svg:
        draw(res, a.svg)


def draw(res, svg):
    import shutil, subprocess, tempfile
    if not shutil.which("gnuplot"):
        return
    with tempfile.TemporaryDirectory() as d:
        cols = [("q_over_p", "q/p"), ("void_ratio", "e"), ("rattler_fraction", "rattler fraction"),
                ("coordination_rattler_free", "2M'/N'")]
        for dens in ("dense", "loose"):
            with open(os.path.join(d, dens), "w") as fh:
                for rec in res["sizes"]:
                    v = rec["densities"][dens]
                    fh.write(f"{rec['N']} " + " ".join(f"{v[c][0]:.6g} {(v[c][1] or 0):.6g}" for c, _ in cols) + "\n")
        cost = os.path.join(d, "cost")
        with open(cost, "w") as fh:
            for rec in res["sizes"]:
                if rec.get("ns_per_particle_step"):
                    fh.write(f"{rec['N']} {rec['ns_per_particle_step']:.6g}\n")
        sc = [f"set terminal svg size 1100,620 font 'sans,11'; set output '{svg}'",
              "set multiplot layout 2,3 title 'Finite size: critical state (eps11 20-30 %), 95 % CIs over specimens'",
              "set logscale x; set xtics (676, 2704, 10816); set grid; set xlabel 'N (disks)'; set offsets graph 0.05, graph 0.05"]
        for i, (c, lab) in enumerate(cols):
            sc.append(f"set ylabel \"{lab}\"")
            sc.append(f"plot '{d}/dense' u 1:{2 + 2 * i}:{3 + 2 * i} w yerrorlines pt 7 t 'dense', "
                      f"'{d}/loose' u 1:{2 + 2 * i}:{3 + 2 * i} w yerrorlines pt 5 t 'loose'")
        sc.append("set ylabel 'ns per particle-step (biaxial-load, 1 core)'; set yrange [0:*]")
        sc.append(f"plot '{cost}' u 1:2 w lp pt 7 notitle")
        sc.append("unset multiplot")
        subprocess.run(["gnuplot"], input="\n".join(sc).encode(), check=True)


if __name__ == "__main__":
    main()
