#!/usr/bin/python3
"""Rate against system size (issue 18): is the quasi-static limit reached at the same inertial
number for every N?

  rate_size.py SIZE [SIZE ...] --settings 'I=1e-3,dt=0.14|I=1e-4,dt=0.14|...' [--json OUT] [--svg OUT]

SIZE = N:WORK:K, WORK laid out as tests/bench/micro_speed_error.sh leaves it (dense1..K and
loose1..K, each with <tag>.micro.h5, <tag>.traj.h5 and <tag>.time per setting; forward to 30 %).
A setting is reported at a size when every one of its 2K specimens has it. Window: forward
snapshots and bulk-series rows with eps11 in [lo, hi] (default 19.5-30.5 %).

Per (N, setting), means over the 2K specimens (dense and loose pooled) with 95 % Student-t CIs:
rattler fraction and 2M'/N' (extract-micro), the engine's own coordination 2M/N of all
particles and the kinetic energy of the fluctuations per particle, KE / (N p0 d_mean^2)
(translational and rotational, biaxial-load's bulk series), q/p and e, and the cost
(biaxial-load CPU-s per specimen, ns per particle-step). Then, at every setting the first SIZE
shares with a larger one, the KL of the larger size's pooled critical-state distributions (particle
stress deviator, contact orientation and normal force, void valence, local void ratio; dense and
loose pooled) against the first size's, next to the first size's own half-to-half noise floor
(finite_size.py's kl_against: binned, subsampled to the half-pool size).
"""
import argparse, json, os, sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from benchlib import atomic_write, h5_input  # noqa: E402
from finite_size import kl_against, mean_ci  # noqa: E402
from micro_speed_error import QUANTITIES, load, read_time, tag  # noqa: E402

PROG = "rate_size.py"
COLUMNS = ["rattler fraction", "2M'/N'", "Z (all)", "KE/(N p0 d^2)", "q/p", "e"]


def bulk(path, lo, hi):
    """Window means of the engine's coordination and kinetic energy; steps and particle count."""
    with h5_input(path, PROG, "biaxial-load trajectory") as f:
        o = f["observables"]
        eps = o["strain/value"][:, 0]
        ph = o["phase/value"][:]
        w = (eps >= lo) & (eps <= hi) & (ph == ph[0])
        if not w.any():
            raise SystemExit(f"{PROG}: {path}: no bulk-series row with eps11 in [{lo}, {hi}]")
        par = json.loads(f["parameters/biaxial-load"][()])
        n = f["particles/all/radius"].shape[0]
        d_mean = 2.0 * float(np.mean(f["particles/all/radius"][:]))
        ke = float(np.mean(o["kinetic_energy/value"][:][w]))
        return {"Z (all)": float(np.mean(o["coordination/value"][:][w])),
                "KE/(N p0 d^2)": ke / (n * par["p0"] * d_mean * d_mean)}, n, int(par["steps"])


def main():
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("sizes", nargs="+", help="N:WORK:K")
    ap.add_argument("--settings", required=True)
    ap.add_argument("--json")
    ap.add_argument("--svg")
    ap.add_argument("--lo", type=float, default=0.195)
    ap.add_argument("--hi", type=float, default=0.305)
    a = ap.parse_args()
    settings = a.settings.split("|")
    rows, pools = [], {}
    for spec in a.sizes:
        try:
            n_s, work, k_s = spec.rsplit(":", 2)
            n_nominal, k = int(n_s), int(k_s)
        except ValueError:
            raise SystemExit(f"{PROG}: {spec}: expected N:WORK:K")
        dirs = [os.path.join(work, f"{p}{s}") for p in ("dense", "loose") for s in range(1, k + 1)]
        for st in settings:
            t = tag(st)
            if not all(os.path.exists(os.path.join(d, t + ".micro.h5")) for d in dirs):
                continue
            per = {c: [] for c in COLUMNS}
            cpu, nps, samples = [], [], []
            for d in dirs:
                sc, smp, _ = load(os.path.join(d, t + ".micro.h5"), a.lo, a.hi)
                samples.append(smp)
                bk, n, steps = bulk(os.path.join(d, t + ".traj.h5"), a.lo, a.hi)
                sc.update(bk)
                for c in COLUMNS:
                    per[c].append(sc[c])
                c_s, _ = read_time(os.path.join(d, t + ".time"))
                cpu.append(c_s)
                nps.append(1e9 * c_s / (n * steps))
            pools[n, st] = samples
            rows.append({"N": n, "setting": st, "specimens": len(dirs),
                         "cpu_s_per_specimen": float(np.mean(cpu)), "ns_per_particle_step": float(np.mean(nps)),
                         **{c: mean_ci(per[c]) for c in COLUMNS}})
    if not rows:
        raise SystemExit(f"{PROG}: no size has all its specimens at any of the settings")
    fmt = lambda m: f"{m[0]:.4g}" + ("" if m[1] is None else f" +- {m[1]:.2g}")
    print(f"Rate against size: forward window eps11 {a.lo:g}-{a.hi:g}, means over the specimens "
          "(dense and loose pooled) with 95 % CIs.\n")
    print("| N | setting | specimens | " + " | ".join(COLUMNS) + " | CPU-s per specimen (forward 30 %) | ns per particle-step |")
    print("|---" * (len(COLUMNS) + 5) + "|")
    for r in rows:
        print(f"| {r['N']} | {r['setting']} | {r['specimens']} | " + " | ".join(fmt(r[c]) for c in COLUMNS)
              + f" | {r['cpu_s_per_specimen']:.0f} | {r['ns_per_particle_step']:.1f} |")
    kl = []
    rng = np.random.default_rng(12345)  # subsampling only; fixed so the table is reproducible
    n0 = rows[0]["N"]
    for st in settings:
        larger = sorted(n for (n, s2) in pools if s2 == st and n != n0)
        if (n0, st) not in pools or not larger:
            continue
        for lab, _, _, disc in QUANTITIES:
            vals, null_mean, null_p95 = kl_against([smp[lab] for smp in pools[n0, st]],
                                                   [np.concatenate([smp[lab] for smp in pools[n, st]]) for n in larger],
                                                   disc, rng)
            for n, v in zip(larger, vals):
                kl.append({"setting": st, "N": n, "against_N": n0, "quantity": lab, "kl": v,
                           "null_mean": null_mean, "null_p95": null_p95})
    if kl:
        print(f"\nKL (nats) of the pooled critical-state distributions against N = {n0} at the same setting, "
              f"and N = {n0}'s own half-to-half noise (mean / 95th percentile); ** = above the 95th percentile:\n")
        labs = [q[0] for q in QUANTITIES]
        print("| setting | N | " + " | ".join(labs) + " |")
        print("|---" * (len(labs) + 2) + "|")
        for st in settings:
            for n in sorted({r["N"] for r in kl if r["setting"] == st}):
                cells = []
                for lab in labs:
                    r = next(r for r in kl if r["setting"] == st and r["N"] == n and r["quantity"] == lab)
                    flag = " **" if r["null_p95"] is not None and r["kl"] > r["null_p95"] else ""
                    cells.append(f"{r['kl']:.3g}{flag} ({r['null_mean']:.2g} / {r['null_p95']:.2g})"
                                 if r["null_p95"] is not None else f"{r['kl']:.3g}")
                print(f"| {st} | {n} | " + " | ".join(cells) + " |")
    if a.json:
        atomic_write(a.json, json.dumps({"window": [a.lo, a.hi], "rows": rows, "kl_against_smallest": kl}, indent=1) + "\n")
    if a.svg:
        plot(rows, a.svg)


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    inertial = lambda st: float(dict(kv.split("=") for kv in st.split(","))["I"])
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    for j, c in enumerate(["rattler fraction", "2M'/N'", "KE/(N p0 d^2)"]):
        for n in sorted({r["N"] for r in rows}):
            rs = sorted((r for r in rows if r["N"] == n), key=lambda r: inertial(r["setting"]))
            x = [inertial(r["setting"]) for r in rs]
            y = [r[c][0] for r in rs]
            e = [r[c][1] or 0 for r in rs]
            ax[j].errorbar(x, y, yerr=e, marker="o", capsize=3, label=f"N = {n}")
        ax[j].set_xscale("log")
        if c.startswith("KE"):
            ax[j].set_yscale("log")
        ax[j].set_xlabel("inertial number I")
        ax[j].set_title(c + " (eps11 20-30 %)", fontsize=10)
        ax[j].grid(alpha=0.3)
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    tmp = path + ".tmp"
    fig.savefig(tmp, format="svg")
    os.replace(tmp, path)


if __name__ == "__main__":
    main()
