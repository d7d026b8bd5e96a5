#!/bin/bash
# Proof that the DEM rewrite (Highway SIMD pass, no -march=native, no FMA contraction) changes
# only round-off (issue 13's allowed exception): two binary sets run on the SAME input assemblies
# (made once, by the OLD gen-assembly, so a change of gen-assembly's random draws cannot enter).
#  (a) round-off: one dense specimen loaded to eps11 = 2 % by both, snapshots from the first
#      steps on (eps11 = 0.0001 % is about 2 steps); the largest |x_new - x_old| (unwrapped, over
#      all disks) per snapshot, in d_small: it grows from round-off at the chaotic rate of a
#      dense granular packing.
#  (b) statistics: NS dense + NS loose specimens at the study's default settings (676 disks,
#      kappa 1e4, I = 1e-3, forward to 30 %, back to 1 %), topo-voids and extract-micro of each;
#      per specimen peak q/p (the largest bulk-series sample, and the peak of its 11-sample running
#      mean, 1.7 % eps11, which a single spike does not set), mean q/p and e over eps11 in [20, 30] % of the forward phase (bulk
#      series), mean coordination (rattler-free) and rattler fraction over the forward snapshots in
#      [20, 30] % (micro/bulk); paired differences new - old over the specimens with 95 % t CIs.
#   usage: tests/bench/dem_rewrite_proof.sh OLD_BIN_DIR NEW_BIN_DIR [NS=4] [WORK_DIR]
# WORK_DIR is kept (outputs already there are reused); default: a temporary folder.
set -euo pipefail
OLD=${1:?usage: dem_rewrite_proof.sh OLD_BIN_DIR NEW_BIN_DIR [NS] [WORK_DIR]}
NEW=${2:?usage: dem_rewrite_proof.sh OLD_BIN_DIR NEW_BIN_DIR [NS] [WORK_DIR]}
NS=${3:-4}
if [ -n "${4:-}" ]; then W=$4; mkdir -p "$W"; else W=$(mktemp -d); trap 'rm -rf "$W"' EXIT; fi
PY=/usr/bin/python3  # Debian's python: python3-h5py, numpy and scipy live there
"$PY" -c 'import h5py, numpy, scipy' 2>/dev/null || { echo "dem_rewrite_proof.sh: needs python3-h5py, numpy, scipy (scripts/deps.sh bench)" >&2; exit 1; }
LOAD=(--inertial-number 1e-3 --kappa 1e4 --eps-max 30 --eps-end 1 --series-every 1000)
run() {  # run BIN_DIR TAG ASSEMBLY NAME: trajectory, voids, micro (skipped when present)
  local B=$1 tag=$2 a=$3 name=$4
  local t=$W/$tag/traj-$name.h5 v=$W/$tag/voids-$name.h5 m=$W/$tag/micro-$name.h5
  mkdir -p "$W/$tag"
  [ -f "$t" ] || "$B/biaxial-load" -q "$a" -o "$t" "${LOAD[@]}"
  [ -f "$v" ] || "$B/topo-voids" -q "$t" -o "$v"
  [ -f "$m" ] || "$B/extract-micro" -q "$t" "$v" -o "$m"
}
for preset in dense loose; do
  base=$([ $preset = dense ] && echo 1000 || echo 2000)
  for k in $(seq "$NS"); do
    a=$W/assembly-$preset-$k.h5
    [ -f "$a" ] || "$OLD/gen-assembly" -q --preset $preset --seed $((base + k)) -n 676 --kappa 1e4 -o "$a"
  done
done
# (a) round-off over a short run
SNAP=(0 0.0001 0.0003 0.001 0.003 0.01 0.03 0.1 0.3 1 2)
for tag in old new; do
  B=$([ $tag = old ] && echo "$OLD" || echo "$NEW")
  t=$W/$tag/short.h5
  mkdir -p "$W/$tag"
  [ -f "$t" ] || "$B/biaxial-load" -q "$W/assembly-dense-1.h5" -o "$t" --inertial-number 1e-3 --kappa 1e4 \
    --eps-max 2 --no-reverse --snapshots-forward "${SNAP[@]}" --movement-increment 0 --series-every 100000
done
# (b) the specimens
for preset in dense loose; do
  for k in $(seq "$NS"); do
    run "$OLD" old "$W/assembly-$preset-$k.h5" $preset-$k
    run "$NEW" new "$W/assembly-$preset-$k.h5" $preset-$k
  done
done
"$PY" - "$W" "$NS" <<'PY'
import sys, h5py, numpy as np
from scipy import stats
W, NS = sys.argv[1], int(sys.argv[2])

def unwrapped(f, t):
    x = f['particles/all/position/value'][t]
    im = f['particles/all/image/value'][t]
    e = f['particles/all/box/edges/value'][t]
    H = np.diag(e) if e.ndim == 1 else e
    return x + im @ H.T

print("(a) round-off: dense specimen 1, eps11 0 -> 2 %, both binaries from the same assembly")
print("| snapshot eps11 (%) | step | max |x_new - x_old| (d_small) | max |v_new - v_old| |")
print("|---|---|---|---|")
with h5py.File(f"{W}/old/short.h5") as fo, h5py.File(f"{W}/new/short.h5") as fn:
    T = fo['particles/all/position/value'].shape[0]
    assert fn['particles/all/position/value'].shape[0] == T, "different snapshot counts"
    for t in range(T):
        dx = np.abs(unwrapped(fn, t) - unwrapped(fo, t)).max()
        dv = np.abs(fn['particles/all/velocity/value'][t] - fo['particles/all/velocity/value'][t]).max()
        eps = 100 * fo['frames/strain'][t][0]
        print(f"| {eps:.4f} | {fo['particles/all/position/step'][t]} | {dx:.2e} | {dv:.2e} |")

def specimen(path_t, path_m):
    with h5py.File(path_t) as f:
        s = f['observables/stress/value'][...]
        eps = f['observables/strain/value'][...][:, 0]
        ph = f['observables/phase/value'][...]
        e = f['observables/void_ratio/value'][...]
        fs = f['frames/strain'][...][:, 0]
        fph = f['frames/phase'][...]
    p = 0.5 * (s[:, 0, 0] + s[:, 1, 1])
    qp = (s[:, 0, 0] - s[:, 1, 1]) / p
    fw = ph == 1
    win = fw & (eps >= 0.2) & (eps <= 0.3)
    with h5py.File(path_m) as g:
        z = g['micro/bulk/coordination_rattler_free'][...]
        rat = g['micro/bulk/rattler_fraction'][...]
    fwin = (fph == 1) & (fs >= 0.2 - 1e-9) & (fs <= 0.3 + 1e-9)
    smooth = np.convolve(qp[fw], np.ones(11) / 11, mode="valid")
    return {"peak q/p": qp[fw].max(), "peak q/p (running mean)": smooth.max(), "q/p 20-30 %": qp[win].mean(), "e 20-30 %": e[win].mean(),
            "coordination 20-30 %": z[fwin].mean(), "rattler fraction 20-30 %": rat[fwin].mean()}

print()
print(f"(b) paired over specimens (new - old), {NS} dense + {NS} loose, 676 disks, study defaults")
print("| quantity | specimens | mean old | mean new | mean diff | 95 % CI of diff | sd diff | t-test p |")
print("|---|---|---|---|---|---|---|---|")
rows = {}
for preset in ("dense", "loose"):
    for k in range(1, NS + 1):
        o = specimen(f"{W}/old/traj-{preset}-{k}.h5", f"{W}/old/micro-{preset}-{k}.h5")
        n = specimen(f"{W}/new/traj-{preset}-{k}.h5", f"{W}/new/micro-{preset}-{k}.h5")
        for q in o:
            rows.setdefault((preset, q), []).append((o[q], n[q]))
            rows.setdefault(("all", q), []).append((o[q], n[q]))
for group in ("dense", "loose", "all"):
    for q in ("peak q/p", "peak q/p (running mean)", "q/p 20-30 %", "e 20-30 %", "coordination 20-30 %", "rattler fraction 20-30 %"):
        a = np.array(rows[(group, q)])
        d = a[:, 1] - a[:, 0]
        m, sd, n = d.mean(), d.std(ddof=1), len(d)
        h = stats.t.ppf(0.975, n - 1) * sd / np.sqrt(n)
        pval = stats.ttest_rel(a[:, 1], a[:, 0]).pvalue if sd > 0 else 1.0
        print(f"| {q} ({group}) | {n} | {a[:, 0].mean():.4f} | {a[:, 1].mean():.4f} | {m:+.4f} | [{m - h:+.4f}, {m + h:+.4f}] | {sd:.4f} | {pval:.2f} |")
print()
print("per specimen (old / new):")
for (group, q), v in rows.items():
    if group != "all":
        print(f"  {group:5s} {q:28s} " + "  ".join(f"{o:.4f}/{n:.4f}" for o, n in v))
PY
echo
echo "command: tests/bench/dem_rewrite_proof.sh OLD_BIN NEW_BIN $NS"
