#!/usr/bin/python3
"""Cross-check of the toolkit's DEM against LAMMPS on identical specimens (issue 18; `make crosscheck`).

  crosscheck.py lammps TRAJ DATA LOG [--deck DECK] [--lmp LMP] [--set VAR=VALUE ...]
      Runs LAMMPS (tests/crosscheck/in.biax.crosscheck) on DATA, the LAMMPS export of the specimen
      that biaxial-load loaded into TRAJ, with everything the deck can align read from TRAJ's
      /parameters/biaxial-load: time step, strain rate (the deck's I uses d = 1, so it gets
      I / d_mean), servo gain alpha / (kappa dt), damping, kn, kt, mu, p0, eps_max, eps_end,
      sampling interval. LOG (the LAMMPS log) is written atomically. --set overrides one deck
      variable (a deliberate misalignment, for checking that the comparison can fail).
  crosscheck.py pair --dense TRAJ LOG [TRAJ LOG ...] --loose ... [--window 20:30]
                [--reverse-window 1:5] [--json OUT] [--csv OUT] [--table OUT] [--allow-mismatch]
      Per specimen and engine: peak q/p and its strain, q/p, e and Z averaged over the forward
      window, q/p over the reverse window, mean p over the run, the isotropic-start s11 and Z;
      then paired differences (toolkit - LAMMPS) with 95 % CIs over specimens (Student t, K-1 df).
      Prints a Markdown table; --json/--csv write it with units. Each LOG must have been run with
      the deck variables its TRAJ gives (recorded by `lammps` in the log), else pair refuses it;
      --allow-mismatch pairs it anyway, naming the differences in the JSON (sensitivity checks).

Definitions (study.md): p = (s11 + s22)/2 and q = s11 - s22 of the contact stress (LAMMPS: compute
pressure NULL virial, compression positive), eps11 = (L1_0 - L1)/L1_0 in %, e = A/A_solid - 1,
Z = 2C/N over ALL particles (touching pairs; LAMMPS: compute contact/atom summed / N).
Exit: 0 ok, 1 data error (`crosscheck.py: FILE: what`), 2 usage.
"""
import argparse, json, math, os, shutil, subprocess, sys, tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from benchlib import atomic_write, t975  # noqa: E402

PROG = "crosscheck.py"
HERE = os.path.dirname(os.path.abspath(__file__))
DECK = os.path.join(HERE, "..", "crosscheck", "in.biax.crosscheck")


class DataError(Exception):
    pass


class UsageError(Exception):
    pass


def fail(path, what):
    raise DataError(f"{path}: {what}")


# ---------------------------------------------------------------- reading the two engines
def toolkit_params(traj):
    try:
        with h5py.File(traj, "r") as f:
            par = json.loads(f["parameters/biaxial-load"][()])
            radius = f["particles/all/radius"][()]
    except (OSError, KeyError) as e:
        fail(traj, f"not a biaxial-load trajectory ({e})")
    return par, radius


def toolkit_series(traj):
    """Bulk series of biaxial-load (every series-every steps), columns as lammps_series."""
    par, radius = toolkit_params(traj)
    try:
        with h5py.File(traj, "r") as f:
            o = f["observables"]
            s = o["stress/value"][()]
            out = {
                "step": o["stress/step"][()].astype(np.int64),
                "phase": o["phase/value"][()].astype(int),
                "s11": s[:, 0, 0], "s22": s[:, 1, 1], "s12": s[:, 0, 1],
                "eps11": 100 * o["strain/value"][()][:, 0],
                "e": o["void_ratio/value"][()],
                "Z": o["coordination/value"][()],
            }
    except KeyError as e:
        fail(traj, f"missing bulk series ({e})")
    return out, par, radius


def lammps_series(log, n, a_solid, nth):
    """Thermo blocks of in.biax.crosscheck: run 1 forward, run 2 reverse (its first line repeats
    the last step of run 1). Keeps the steps that are multiples of nth, as the toolkit samples."""
    try:
        lines = open(log).read().splitlines()
    except OSError as e:
        fail(log, f"cannot read ({e.strerror})")
    want = ["Step", "Lx", "Ly", "c_pr[1]", "c_pr[2]", "c_pr[4]", "c_cns"]
    blocks, cur, cols = [], None, None
    for ln in lines:
        w = ln.split()
        if w and w[0] == "Step":
            if any(c not in w for c in want):
                fail(log, "thermo header lacks one of " + " ".join(want) + " (not a log of in.biax.crosscheck?)")
            cols, cur = {c: w.index(c) for c in want}, []
            blocks.append(cur)
        elif w and w[0] == "Loop":
            cur = None
        elif cur is not None and w:
            try:
                cur.append([float(w[cols[c]]) for c in want])
            except (ValueError, IndexError):
                fail(log, f"bad thermo line: {ln.strip()[:80]}")
    if not blocks or not blocks[0]:
        fail(log, "no thermo output (LAMMPS did not run?)")
    if "Total wall time" not in "\n".join(lines[-5:]):
        fail(log, "the run did not finish (no 'Total wall time' line)")
    rows, phase = [], []
    for b, blk in enumerate(blocks[:2]):
        for k, r in enumerate(blk):
            if b == 1 and k == 0:
                continue  # repeats the last line of the forward run
            rows.append(r)
            phase.append(1 + b)
    a = np.array(rows)
    keep = (a[:, 0].astype(np.int64) % nth) == 0
    a, phase = a[keep], np.array(phase)[keep]
    lx0 = a[0, 1]
    area = a[:, 1] * a[:, 2]
    return {
        "step": a[:, 0].astype(np.int64), "phase": phase,
        "s11": a[:, 3], "s22": a[:, 4], "s12": a[:, 5],
        "eps11": 100 * (lx0 - a[:, 1]) / lx0,
        "e": area / a_solid - 1, "Z": a[:, 6] / n,
        "Lx0": lx0, "Ly0": a[0, 2],
    }


# ---------------------------------------------------------------- running LAMMPS
def deck_variables(traj):
    """The deck's -var values aligned with the toolkit's run in TRAJ (see the deck's header)."""
    par, radius = toolkit_params(traj)
    need = ["dt", "strain_rate", "inertial-number", "kappa", "servo-alpha", "damping", "kn", "kt", "mu",
            "p0", "eps-max", "eps-end", "no-reverse", "series-every", "normal-damping-ratio", "presettle_steps"]
    miss = [k for k in need if k not in par]
    if miss:
        fail(traj, "parameters/biaxial-load lacks " + ", ".join(miss))
    if par["normal-damping-ratio"] != 0:
        fail(traj, "normal dashpot in the toolkit run: the deck has none (gran/hooke/history gamma_n = 0)")
    if par["presettle_steps"] != 0:
        fail(traj, f"biaxial-load pre-settled the specimen ({par['presettle_steps']} steps): the exported "
                   "data file is not the state it loaded")
    d_mean = float(np.mean(2 * radius))
    # the toolkit: rate = I sqrt(p0/rho) / d_mean (libcore/dem/biaxial.cpp); the deck: I sqrt(P0), d = 1
    i_deck = par["inertial-number"] / d_mean
    rate = i_deck * math.sqrt(par["p0"])
    if abs(rate / par["strain_rate"] - 1) > 1e-9:
        fail(traj, f"strain rate {par['strain_rate']} is not I sqrt(p0)/d_mean = {rate}")
    emax = par["eps-max"] / 100
    erev = emax if par["no-reverse"] else par["eps-end"] / 100
    v = {
        "dt": par["dt"], "I": i_deck, "P0": par["p0"],
        "g": par["servo-alpha"] / (par["kappa"] * par["dt"]),  # alpha (p/p0-1)/(kappa dt), biaxial.hpp
        "gv": par["damping"], "kn": par["kn"], "kt": par["kt"], "mu": par["mu"],
        "emax": emax, "erev": erev, "nth": par["series-every"],
    }
    return v, d_mean


def run_lammps(args):
    v, _ = deck_variables(args.traj)
    for kv in args.set:
        k, sep, x = kv.partition("=")
        if not sep or k not in v:
            raise UsageError(f"--set {kv}: not VAR=VALUE with VAR one of " + " ".join(v))
        v[k] = x
    lmp = shutil.which(args.lmp)
    if not lmp:
        raise DataError(f"{args.lmp}: LAMMPS not on PATH (scripts/deps.sh bench installs Debian's lammps)")
    if not os.path.isfile(args.data):
        fail(args.data, "no such file")
    cmd = [lmp, "-in", os.path.abspath(args.deck), "-var", "data", os.path.abspath(args.data)]
    for k, x in v.items():
        cmd += ["-var", k, repr(x) if isinstance(x, float) else str(x)]
    out_dir = os.path.dirname(os.path.abspath(args.log))
    fd, tmp = tempfile.mkstemp(prefix=".lammps-", suffix=".log", dir=out_dir)
    os.close(fd)
    try:
        r = subprocess.run(cmd + ["-log", tmp, "-screen", "none", "-nocite"], cwd=out_dir,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if r.returncode != 0:
            tail = open(tmp).read().splitlines()[-5:] if os.path.exists(tmp) else []
            raise DataError(f"{args.data}: LAMMPS failed (exit {r.returncode}): " + " | ".join(tail + r.stdout.splitlines()[-3:]))
        with open(tmp, "a") as f:  # the exact command, for the record
            f.write("# crosscheck.py: " + " ".join(cmd) + "\n")
        os.replace(tmp, args.log)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def recorded_variables(log):
    """The -var values `lammps` recorded in the last line of LOG."""
    try:
        last = [ln for ln in open(log).read().splitlines() if ln.startswith("# crosscheck.py: ")]
    except OSError as e:
        fail(log, f"cannot read ({e.strerror})")
    if not last:
        fail(log, "not a log of `crosscheck.py lammps` (no recorded command)")
    w = last[-1].split()
    return {w[k + 1]: w[k + 2] for k in range(len(w) - 2) if w[k] == "-var"}


def mismatches(traj, log):
    want, _ = deck_variables(traj)
    got = recorded_variables(log)
    out = []
    for k, x in want.items():
        if k not in got:
            out.append(f"{k} not set")
            continue
        try:
            same = abs(float(got[k]) - float(x)) <= 1e-12 * max(1.0, abs(float(x)))
        except ValueError:
            same = False
        if not same:
            out.append(f"{k} = {got[k]} (the trajectory's run: {x!r})")
    return out


# ---------------------------------------------------------------- metrics and pairing
METRICS = [  # key, label, unit
    ("peak_qp", "peak q/p (forward)", "1"),
    ("eps_peak", "eps11 at peak q/p", "%"),
    ("qp_window", "q/p, forward window", "1"),
    ("e_window", "e, forward window", "1"),
    ("Z_window", "Z = 2C/N, forward window", "contacts/particle"),
    ("qp_reverse", "q/p, reverse window", "1"),
    ("p_held", "mean p/p0 - 1 over the run", "%"),
    ("s11_start", "s11 at the isotropic start", "p0"),
    ("Z_start", "Z = 2C/N at the isotropic start", "contacts/particle"),
]


def window(spec):
    try:
        lo, hi = (float(x) for x in spec.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{spec}' is not LO:HI (percent of eps11)")
    if not lo < hi:
        raise argparse.ArgumentTypeError(f"'{spec}': LO must be below HI")
    return lo, hi


def metrics(s, p0, win, rwin):
    p = 0.5 * (s["s11"] + s["s22"])
    qp = (s["s11"] - s["s22"]) / p
    fwd, rev = s["phase"] == 1, s["phase"] == 2
    inw = fwd & (s["eps11"] >= win[0]) & (s["eps11"] <= win[1])
    inr = rev & (s["eps11"] >= rwin[0]) & (s["eps11"] <= rwin[1])
    mean = lambda x, m: float(np.mean(x[m])) if m.any() else None
    k = int(np.argmax(np.where(fwd, qp, -np.inf)))
    run = s["step"] > 0
    return {
        "peak_qp": float(qp[k]), "eps_peak": float(s["eps11"][k]),
        "qp_window": mean(qp, inw), "e_window": mean(s["e"], inw), "Z_window": mean(s["Z"], inw),
        "qp_reverse": mean(qp, inr),
        "p_held": 100 * (float(np.mean(p[run])) / p0 - 1),
        "s11_start": float(s["s11"][0]), "Z_start": float(s["Z"][0]),
        "samples": {"window": int(inw.sum()), "reverse": int(inr.sum())},
    }


def summarise(xs):
    xs = [x for x in xs if x is not None]
    if not xs:
        return None, None
    a = np.array(xs)
    return float(a.mean()), (float(a.std(ddof=1)) if len(a) > 1 else None)


def pair(args):
    rows, specimens = [], []
    for density, items in (("dense", args.dense), ("loose", args.loose)):
        if not items:
            continue
        if len(items) % 2:
            raise UsageError(f"--{density}: give TRAJ LOG pairs ({len(items)} paths)")
        per = []
        for traj, log in zip(items[0::2], items[1::2]):
            ts, par, radius = toolkit_series(traj)
            mis = mismatches(traj, log)
            if mis and not args.allow_mismatch:
                fail(log, "LAMMPS ran with other parameters than " + traj + ": " + "; ".join(mis) +
                     " (rerun `crosscheck.py lammps`, or --allow-mismatch)")
            a_solid = float(np.sum(np.pi * radius ** 2))
            ls = lammps_series(log, len(radius), a_solid, int(par["series-every"]))
            if abs(ls["Lx0"] / par["initial_edges"][0] - 1) > 1e-9 or abs(ls["Ly0"] / par["initial_edges"][1] - 1) > 1e-9:
                fail(log, f"box {ls['Lx0']} x {ls['Ly0']} is not the toolkit's {par['initial_edges']}: not the same specimen")
            mt, ml = metrics(ts, par["p0"], args.window, args.reverse_window), metrics(ls, par["p0"], args.window, args.reverse_window)
            per.append((mt, ml))
            specimens.append({"density": density, "trajectory": traj, "lammps_log": log, "toolkit": mt, "lammps": ml,
                              "parameter_mismatches": mis,
                              "start_stress_max_abs_difference": float(max(abs(ts[c][0] - ls[c][0]) for c in ("s11", "s22", "s12")))})
        for key, label, unit in METRICS:
            t = [m[0][key] for m in per]
            l = [m[1][key] for m in per]
            d = [a - b for a, b in zip(t, l) if a is not None and b is not None]
            tm, tsd = summarise(t)
            lm, lsd = summarise(l)
            dm, dsd = summarise(d)
            ci = t975(len(d) - 1) * dsd / math.sqrt(len(d)) if dsd is not None else None
            rows.append({"density": density, "quantity": key, "label": label, "unit": unit, "specimens": len(d),
                         "toolkit_mean": tm, "toolkit_sd": tsd, "lammps_mean": lm, "lammps_sd": lsd,
                         "difference_mean": dm, "difference_sd": dsd, "difference_ci95": ci})
    if not rows:
        raise UsageError("pair: no specimens (--dense/--loose)")
    wl = f"{args.window[0]:g}-{args.window[1]:g} %"
    rl = f"{args.reverse_window[0]:g}-{args.reverse_window[1]:g} %"
    table = render(rows, wl, rl)
    sys.stdout.write(table)
    doc = {"schema": "crosscheck/1",
           "parameters": {"forward_window_percent": list(args.window), "reverse_window_percent": list(args.reverse_window),
                          "difference": "toolkit - LAMMPS, paired by specimen",
                          "ci": "95 %, Student t with K-1 df over specimens (null for K = 1)",
                          "definitions": "p = (s11+s22)/2, q = s11-s22 (contact stress, compression positive); eps11 = (L1_0-L1)/L1_0; "
                                         "e = A/A_solid - 1; Z = 2C/N over all particles; p_held = mean of p/p0 - 1 over every sample after the start"},
           "results": {"rows": rows, "specimens": specimens}}
    if args.json:
        atomic_write(args.json, json.dumps(doc, indent=1) + "\n")
    if args.csv:
        keys = ["density", "quantity", "label", "unit", "specimens", "toolkit_mean", "toolkit_sd", "lammps_mean", "lammps_sd",
                "difference_mean", "difference_sd", "difference_ci95"]
        txt = ",".join(keys) + "\n" + "".join(",".join("" if r[k] is None else (f"{r[k]:.9g}" if isinstance(r[k], float) else str(r[k]))
                                                       for k in keys) + "\n" for r in rows)
        atomic_write(args.csv, txt)
    if args.table:
        atomic_write(args.table, table)


def fmt(x, sd=None):
    if x is None:
        return "-"
    s = f"{x:.4g}" if abs(x) >= 1e-3 or x == 0 else f"{x:.2e}"
    return s + (f" ({sd:.2g})" if sd is not None else "")


def render(rows, wl, rl):
    out = ["| density | quantity | unit | K | toolkit mean (sd) | LAMMPS mean (sd) | difference toolkit - LAMMPS | 95 % CI (+-) |",
           "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        label = r["label"].replace("forward window", f"forward {wl}").replace("reverse window", f"reverse {rl}")
        out.append(f"| {r['density']} | {label} | {r['unit']} | {r['specimens']} | {fmt(r['toolkit_mean'], r['toolkit_sd'])} | "
                   f"{fmt(r['lammps_mean'], r['lammps_sd'])} | {fmt(r['difference_mean'])} | {fmt(r['difference_ci95'])} |")
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("lammps", help="run the aligned LAMMPS deck on a specimen")
    a.add_argument("traj"); a.add_argument("data"); a.add_argument("log")
    a.add_argument("--deck", default=DECK); a.add_argument("--lmp", default="lmp")
    a.add_argument("--set", action="append", default=[], metavar="VAR=VALUE")
    b = sub.add_parser("pair", help="paired differences over specimens")
    b.add_argument("--dense", nargs="+", default=[]); b.add_argument("--loose", nargs="+", default=[])
    b.add_argument("--window", type=window, default=(20.0, 30.0))
    b.add_argument("--reverse-window", type=window, default=(1.0, 5.0))
    b.add_argument("--json"); b.add_argument("--csv"); b.add_argument("--table")
    b.add_argument("--allow-mismatch", action="store_true")
    args = ap.parse_args()
    try:
        run_lammps(args) if args.cmd == "lammps" else pair(args)
    except DataError as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return 1
    except UsageError as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
