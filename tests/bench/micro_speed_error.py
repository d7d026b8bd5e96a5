#!/usr/bin/python3
"""Micro-structure speed against error (issue 15): the analysis of tests/bench/micro_speed_error.sh.

  micro_speed_error.py WORK K SETTINGS [--json OUT] [--svg OUT] [--lo 0.195] [--hi 0.305]

WORK holds dense1..K and loose1..K, each with <tag>.micro.h5 (extract-micro), <tag>.traj.h5
(biaxial-load) and <tag>.time (CPU user, system s, peak RSS kB) per setting; SETTINGS is the
'|'-separated list whose LAST entry is the reference. All statistics are over the snapshots with
eps11 in [lo, hi] (the critical state, 20-30 %), forward phase.

Scalars per specimen (window means over the snapshots): rattler fraction, 2M'/N' (non-rattler
coordination), non-rattlers, voids and contacts per snapshot, q/p, e. Error of a setting = the
paired difference setting - reference on the same specimen (2K pairs, dense and loose pooled),
mean with its 95 % Student-t CI; 'noise' = the specimen-to-specimen sd of the reference's window
means. A scalar is 'inside the noise' when |mean error| <= that sd (issue 15's rule: the error
is smaller than what separates two specimens at the reference); the paired CI excluding 0 is
reported too ('detected': a real bias, which a study pooling K specimens resolves once it
exceeds about sd / sqrt(K)).
The dense-loose e_cs gap = mean e(dense) - mean e(loose) per setting, with a Welch 95 % CI.

Distributions: the critical-state samples of a quantity pooled over snapshots and specimens.
KL(P_setting || P_ref) in nats on fixed bins (integers for void valence; otherwise 40 equal
bins over the reference's 0.5-99.5 % range plus two tail bins; +0.5 pseudo-counts). Finite
samples make even identical distributions show KL > 0, so each is judged against the noise floor
from splitting the specimens: for every split of the 2K specimens into halves A | B (balanced in
dense/loose), null = KL(ref_A || ref_B) and test = KL(setting_A || ref_B); reported: mean test,
mean null and the null's 95th percentile. A setting is 'inside the noise' for a quantity when its
mean test KL is at most the null's 95th percentile.
"""
import argparse, itertools, json, math, os, sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from benchlib import atomic_write, h5_input, t975  # noqa: E402

PROG = "micro_speed_error.py"
QUANTITIES = [  # (label, group, dataset, discrete)
    ("particle stress deviator", "particles", "stress_deviator", False),
    ("contact orientation", "contacts", "orientation", False),
    ("contact normal force", "contacts", "normal_force", False),
    ("void valence", "voids", "valence", True),
    ("local void ratio", "voids", "void_ratio", False),
]
# movement quantities (per unit strain, over the increment after each snapshot): compared when every
# run of the analysis recorded movements (micro_speed_error.sh with MOVEMENTS=1)
MOVEMENT_QUANTITIES = [
    ("particle spin", "particles", "spin", False),
    ("particle fluctuation velocity x", "particles", "velocity_x", False),
    ("void dilation", "voids", "dilation", False),
    ("contact slip rate", "contacts", "slip_rate", False),
]
SCALARS = ["rattler fraction", "2M'/N'", "non-rattlers", "voids", "contacts", "q/p", "e"]
def tag(setting):
    return setting.replace("=", "_").replace(",", "_")


def load(path, lo, hi):
    """Window snapshots of one micro file: per-snapshot scalars and pooled samples."""
    with h5_input(path, PROG, "extract-micro output") as f:
        m = f["micro"]
        eps = m["strain"][:, 0]
        phase = m["phase"][:]
        sel = np.where((eps >= lo) & (eps <= hi) & (phase == 1))[0]
        if len(sel) == 0:
            raise SystemExit(f"{PROG}: {path}: no forward snapshot with eps11 in [{lo}, {hi}]")
        b = m["bulk"]
        count = lambda g: np.diff(m[g]["offset"][:])[sel]
        sc = {
            "rattler fraction": b["rattler_fraction"][:][sel],
            "2M'/N'": b["coordination_rattler_free"][:][sel],
            "non-rattlers": count("particles"),
            "voids": count("voids"),
            "contacts": count("contacts"),
            "q/p": b["q_over_p"][:][sel],
            "e": b["void_ratio"][:][sel],
        }
        samples = {}
        moving = "has_movements" in m and bool(np.all(m["has_movements"][:][sel]))
        for label, g, ds, _ in QUANTITIES + (MOVEMENT_QUANTITIES if moving else []):
            off = m[g]["offset"][:]
            data = m[g][ds][:]
            samples[label] = np.concatenate([data[off[i]:off[i + 1]] for i in sel])
    return {k: float(np.mean(v)) for k, v in sc.items()}, samples, len(sel)


def read_time(path):
    """CPU s (user + system, summed over resumed pieces) and peak RSS kB from /usr/bin/time -a lines."""
    cpu, rss = 0.0, 0.0
    with open(path) as fh:
        for line in fh:
            w = line.split()
            try:
                u, s, m = (float(x) for x in w)
            except ValueError:
                continue  # "Command exited with non-zero status" of an interrupted piece
            cpu += u + s
            rss = max(rss, m)
    return cpu, rss


def kl_binned(p_samples, q_samples, edges, discrete):
    if discrete:
        p = np.bincount(p_samples.astype(int), minlength=len(edges))[:len(edges)]
        q = np.bincount(q_samples.astype(int), minlength=len(edges))[:len(edges)]
    else:
        p = np.histogram(p_samples, edges)[0]
        q = np.histogram(q_samples, edges)[0]
    p = p + 0.5
    q = q + 0.5
    p = p / p.sum()
    q = q / q.sum()
    return float(np.sum(p * np.log(p / q)))


def bins_for(ref_samples, discrete):
    if discrete:
        return np.arange(int(ref_samples.max()) + 40)  # valences; tail counted via minlength cut
    lo, hi = np.percentile(ref_samples, [0.5, 99.5])
    return np.concatenate([[-np.inf], np.linspace(lo, hi, 41), [np.inf]])


def main():
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("work")
    ap.add_argument("k", type=int)
    ap.add_argument("settings")
    ap.add_argument("--json")
    ap.add_argument("--svg")
    ap.add_argument("--schedule-svg", help="errors of the rate-schedule settings (slow=I:PERCENT) against their slow strain")
    ap.add_argument("--lo", type=float, default=0.195)
    ap.add_argument("--hi", type=float, default=0.305)
    a = ap.parse_args()
    settings = a.settings.split("|")
    ref = settings[-1]
    specimens = [f"dense{s}" for s in range(1, a.k + 1)] + [f"loose{s}" for s in range(1, a.k + 1)]
    # what is there: a setting is analysed on the specimens that have it AND the reference
    data = {}
    for st in settings:
        for sp in specimens:
            mf = os.path.join(a.work, sp, tag(st) + ".micro.h5")
            if os.path.exists(mf):
                sc, smp, ns = load(mf, a.lo, a.hi)
                cpu, rss = read_time(os.path.join(a.work, sp, tag(st) + ".time"))
                data[st, sp] = dict(scalars=sc, samples=smp, snapshots=ns, cpu=cpu, rss_mb=rss / 1024)
    have_ref = [sp for sp in specimens if (ref, sp) in data]
    if not have_ref:
        raise SystemExit(f"{PROG}: {a.work}: no reference run ({ref}) finished yet")
    out = {"reference": ref, "window_eps11": [a.lo, a.hi], "settings": []}
    moving = all(all(label in d["samples"] for label, *_ in MOVEMENT_QUANTITIES) for d in data.values())
    quantities = QUANTITIES + (MOVEMENT_QUANTITIES if moving else [])

    for st in settings:
        sps = [sp for sp in have_ref if (st, sp) in data]
        if not sps:
            continue
        n = len(sps)
        cpu = np.mean([data[st, sp]["cpu"] for sp in sps])
        rec = {"setting": st, "specimens": sps, "cpu_s_per_specimen": cpu, "scalars": {}, "kl": {}}
        for q in SCALARS:
            d = np.array([data[st, sp]["scalars"][q] - data[ref, sp]["scalars"][q] for sp in sps])
            refv = np.array([data[ref, sp]["scalars"][q] for sp in sps])
            mean = float(d.mean())
            half = float(t975(n - 1) * d.std(ddof=1) / math.sqrt(n)) if n > 1 else float("nan")
            rec["scalars"][q] = {"value": float(np.mean([data[st, sp]["scalars"][q] for sp in sps])),
                                 "error": mean, "ci95": half, "noise_sd": float(refv.std(ddof=1)) if n > 1 else None,
                                 # inside the specimen-to-specimen noise of the reference (the rule)
                                 "inside": bool(n > 1 and abs(mean) <= refv.std(ddof=1)),
                                 # detected by the paired comparison (the CI excludes 0)
                                 "detected": bool(n > 1 and abs(mean) > half)}
        # dense - loose e_cs gap (Welch)
        ed = np.array([data[st, sp]["scalars"]["e"] for sp in sps if sp.startswith("dense")])
        el = np.array([data[st, sp]["scalars"]["e"] for sp in sps if sp.startswith("loose")])
        if len(ed) > 1 and len(el) > 1:
            g = float(ed.mean() - el.mean())
            se = math.sqrt(ed.var(ddof=1) / len(ed) + el.var(ddof=1) / len(el))
            rec["e_gap_dense_loose"] = {"gap": g, "ci95": 1.96 * se if min(len(ed), len(el)) > 15 else t975(min(len(ed), len(el)) - 1) * se}
        # KL against the reference with the split noise floor
        dense = [sp for sp in sps if sp.startswith("dense")]
        loose = [sp for sp in sps if sp.startswith("loose")]
        splits = []  # none when a density has fewer than 2 specimens (no halves to compare)
        for da in (itertools.combinations(dense, len(dense) // 2) if min(len(dense), len(loose)) >= 2 else []):
            for la in itertools.combinations(loose, len(loose) // 2):
                A = list(da) + list(la)
                B = [sp for sp in sps if sp not in A]
                splits.append((A, B))
        for label, _, _, disc in quantities:
            allref = np.concatenate([data[ref, sp]["samples"][label] for sp in sps])
            edges = bins_for(allref, disc)
            pool = lambda s, group: np.concatenate([data[s, sp]["samples"][label] for sp in group])
            full = kl_binned(pool(st, sps), allref, edges, disc) if st != ref else 0.0
            test, null = [], []
            for A, B in splits:
                rb = pool(ref, B)
                test.append(kl_binned(pool(st, A), rb, edges, disc))
                null.append(kl_binned(pool(ref, A), rb, edges, disc))
            if splits:
                rec["kl"][label] = {"kl_full": full, "kl_split_mean": float(np.mean(test)),
                                    "null_mean": float(np.mean(null)), "null_p95": float(np.percentile(null, 95)),
                                    "inside": bool(np.mean(test) <= np.percentile(null, 95))}
        out["settings"].append(rec)

    # ---- tables
    print(f"Micro-structure speed against error: reference {ref}; window eps11 {a.lo:g}-{a.hi:g} "
          f"(forward); paired differences setting - reference on the same specimens, mean +- 95 % CI.")
    print()
    print("| setting | specimens | CPU s / specimen (forward 30 %) | " + " | ".join(f"{q}" for q in SCALARS) + " | e dense - loose |")
    print("|---|---|---|" + "---|" * len(SCALARS) + "---|")
    for rec in out["settings"]:
        cells = []
        for q in SCALARS:
            r = rec["scalars"][q]
            if rec["setting"] == ref:
                cells.append(f"{r['value']:.4g} (sd {r['noise_sd']:.2g})" if r["noise_sd"] is not None else f"{r['value']:.4g}")
            else:
                mark = ("" if r["inside"] else " **") + (" †" if r["detected"] else "")
                cells.append(f"{r['error']:+.3g} +- {r['ci95']:.2g}{mark}")
        gp = rec.get("e_gap_dense_loose")
        cells.append(f"{gp['gap']:+.4f} +- {gp['ci95']:.4f}" if gp else "-")
        print(f"| {rec['setting']} | {len(rec['specimens'])} | {rec['cpu_s_per_specimen']:.1f} | " + " | ".join(cells) + " |")
    print()
    print("Reference row: values (specimen-to-specimen sd of the window means). ** = |error| above that sd "
          "(outside the specimen noise: the rule); † = the paired 95 % CI excludes 0 (a bias the paired "
          "comparison detects, smaller than one specimen's noise when not also **).")
    print()
    print("KL(P_setting || P_ref) of the pooled critical-state distributions, nats, on halves of the "
          "specimens (mean over splits) against the reference's split noise (null mean / 95th percentile); "
          "** = above the null's 95th percentile.")
    print()
    print("| setting | " + " | ".join(q[0] for q in quantities) + " |")
    print("|---|" + "---|" * len(quantities))
    for rec in out["settings"]:
        cells = []
        for label, *_ in quantities:
            k = rec["kl"].get(label)
            if not k:
                cells.append("-")
            elif rec["setting"] == ref:
                cells.append(f"null {k['null_mean']:.2g} / p95 {k['null_p95']:.2g}")
            else:
                cells.append(f"{k['kl_split_mean']:.2g}{'' if k['inside'] else ' **'}")
        print(f"| {rec['setting']} | " + " | ".join(cells) + " |")
    # How far is the reference from the I -> 0 limit? Granular rheology is regular in I near the
    # quasi-static limit (mu(I) = mu_s + b I, Z(I) = Z_c - c I: da Cruz et al. 2005, PRE 72 021309),
    # so the mean errors of the plain-I settings are fitted as error(I) = a (I - I_ref) (least
    # squares through the reference), and a I_ref = f(I_ref) - f(0) estimates the reference's own
    # bias against the limit; f(I) - f(0) = error(I) + a I_ref.
    plain = [r for r in out["settings"] if r["setting"] != ref and set(k.split("=")[0] for k in r["setting"].split(",")) == {"I"}]
    iref = float(ref.split("=")[1]) if ref.startswith("I=") and "," not in ref else None
    if iref and plain:
        print()
        print("Linear in I through the reference (error = a (I - I_ref), the plain-I settings with I <= 3e-4): "
              "the reference's own bias a I_ref against the I -> 0 limit, and the fitted error of each setting "
              "against that limit, in units of the reference's specimen sd.")
        print()
        print("| statistic | slope a | fit points | residual of the reference (I -> 0) | " +
              " | ".join(f"{r['setting']} vs I -> 0" for r in plain) + " |")
        print("|---|---|---|---|" + "---|" * len(plain))
        out["extrapolation"] = {}
        for q in SCALARS:
            pts = [(float(r["setting"].split("=")[1]) - iref, r["scalars"][q]["error"]) for r in plain
                   if float(r["setting"].split("=")[1]) <= 3e-4 * (1 + 1e-9)]
            if not pts:
                continue
            slope = sum(x * y for x, y in pts) / sum(x * x for x, _ in pts)
            sd = out["settings"][-1]["scalars"][q]["noise_sd"] or float("nan")
            resid = slope * iref
            cells = [f"{(r['scalars'][q]['error'] + resid) / sd:+.2f} sd" for r in plain]
            out["extrapolation"][q] = {"slope": slope, "reference_residual": resid, "points": len(pts)}
            print(f"| {q} | {slope:.4g} | {len(pts)} | {resid:+.3g} ({resid / sd:+.2f} sd) | " + " | ".join(cells) + " |")
    if a.json:
        atomic_write(a.json, json.dumps(out, indent=1))
    if a.svg:
        draw(out, ref, a.svg)
    if a.schedule_svg:
        draw_schedule(out, ref, a.schedule_svg)


# the scalars both figures draw, in legend order
DRAWN = ["rattler fraction", "2M'/N'", "voids", "contacts", "q/p", "e"]


def gnuplot_svg(svg, title, rows, body):
    """Write rows (lists of numbers, optionally a quoted label last) to a temporary data file and
    run gnuplot: a 900x480 SVG with `title`, then body(dat), the plot commands over that file.
    Nothing is drawn without gnuplot."""
    import shutil, subprocess, tempfile
    if not shutil.which("gnuplot"):
        return
    with tempfile.TemporaryDirectory() as d:
        dat = os.path.join(d, "plot.dat")
        with open(dat, "w") as fh:
            for row in rows:
                fh.write(" ".join(x if isinstance(x, str) else f"{x:.6g}" for x in row) + "\n")
        script = (f"set terminal svg size 900,480 font 'sans,12'; set output '{svg}'\n"
                  f"set title '{title}'\nset grid; set key top right\n" + body(dat))
        subprocess.run(["gnuplot"], input=script.encode(), check=True)


def draw(out, ref, svg):
    """Error against cost: |paired error| / reference sd for four micro statistics and q/p."""
    # settings with a comparison to draw (one specimen per density has no specimen sd)
    recs = [r for r in out["settings"] if r["setting"] != ref and r["scalars"]["2M'/N'"]["noise_sd"]]
    if not recs:
        return
    refcost = [r for r in out["settings"] if r["setting"] == ref][0]["cpu_s_per_specimen"]
    recs.sort(key=lambda r: r["cpu_s_per_specimen"])
    rows = []
    for r in recs:
        row = [r["cpu_s_per_specimen"]]
        for q in DRAWN:
            s = r["scalars"][q]
            row += [abs(s["error"]) / s["noise_sd"] if s["noise_sd"] else float("nan"), s["ci95"] / s["noise_sd"] if s["noise_sd"] else float("nan")]
        rows.append(row + [f'"{r["setting"]}"'])
    xmax = 2 * max([refcost] + [r["cpu_s_per_specimen"] for r in recs])

    def body(dat):
        plot = ", ".join(f"'{dat}' u 1:{2 + 2 * i} w lp pt 7 t \"{q}\"" for i, q in enumerate(DRAWN))
        return ("set logscale xy; set xlabel 'CPU s per specimen (forward to 30 %)'; set yrange [0.02:50]\n"
                f"set arrow from {refcost:.3g}, graph 0 to {refcost:.3g}, graph 1 nohead dt 3 lc rgb 'gray40'\n"
                f"set label 2 'reference {ref}' at {refcost:.3g}, 0.03 rotate by 90 offset -1,0\n"
                f"set xrange [*:{xmax:.3g}]\n"
                "set ylabel '|paired error| / specimen-to-specimen sd of the reference'\n"
                f"plot {plot}, 1 w l dt 2 lc rgb 'black' t 'specimen noise (the rule: below)', "
                f"'{dat}' u 1:(0.03):(strcol({2 + 2 * len(DRAWN)})) w labels rotate by 60 left notitle\n")
    gnuplot_svg(svg, f"Micro-structure error against cost (reference {ref}, same specimens)", rows, body)


def slow_strain_of(setting):
    """PERCENT of a 'slow=I:PERCENT' key, else None."""
    for kv in setting.split(","):
        if kv.startswith("slow="):
            return float(kv.split(":")[1])
    return None


def draw_schedule(out, ref, svg):
    """|paired error| / reference sd of the schedule settings against their slow strain (log x), and
    the largest KL / its null p95 over the compared distributions."""
    recs = sorted((r for r in out["settings"] if slow_strain_of(r["setting"]) and r["scalars"]["2M'/N'"]["noise_sd"]),
                  key=lambda r: slow_strain_of(r["setting"]))
    if not recs:
        return
    rows = []
    for r in recs:
        row = [slow_strain_of(r["setting"])]
        row += [abs(r["scalars"][q]["error"]) / r["scalars"][q]["noise_sd"] for q in DRAWN]
        row.append(max(k["kl_split_mean"] / k["null_p95"] for k in r["kl"].values()) if r["kl"] else float("nan"))
        rows.append(row)

    def body(dat):
        plot = ", ".join(f"'{dat}' u 1:{2 + i} w lp pt 7 t \"{q}\"" for i, q in enumerate(DRAWN))
        plot += f", '{dat}' u 1:{2 + len(DRAWN)} w lp pt 5 dt 4 lc rgb 'black' t 'largest KL / its noise p95'"
        return ("set logscale xy; set xlabel 'eps11 loaded slowly before each snapshot (%)'; set yrange [0.01:50]\n"
                "set ylabel '|paired error| / specimen sd of the reference'\n"
                f"plot {plot}, 1 w l dt 2 lc rgb 'gray30' t 'specimen noise (the rule: below)'\n")
    gnuplot_svg(svg, f"Rate schedule: error at the snapshots against the slow stretch (reference {ref} throughout)", rows, body)


if __name__ == "__main__":
    main()
