#!/usr/bin/env bash
# The study's verdicts on >= 8 + 8 specimens (issue 16), not in ctest. Prints four tables:
#   1. the frames that form q^cs (entropy-estimate's parameters.resolved.q_cs_frames),
#   2. the size of the 5 % stationarity test (equal window means) on the data split into halves
#      and on synthetic series with the measured autocorrelation, beside the verdicts themselves,
#   3. the H^cs null coverage per family and quantity (tests/bench/hcs_null_coverage.sh),
#   4. the strain at which H^cs reaches 0 per quantity and family, dense and loose.
# Usage: bash tests/bench/verdicts.sh [BUILD [DATA [OUT]]]
#   BUILD  build folder with bin/ (default: build)
#   DATA   study folder with {dense,loose}/{traj,micro}-NNN.h5 (default: results); only read
#   OUT    outputs (boxes.json, {dense,loose}/entropy-FAMILY.json, stationarity.json); default a new
#          folder under /tmp; JSONs already there are reused, so a rerun only prints
#   ESTIMATORS=plugin,binning,knn  families of the H^cs curves (the fast ones by default)
#   NULL_ESTIMATORS=$ESTIMATORS     families of the null coverage (tests/bench/hcs_null_coverage.sh)
#   MIN_SPECIMENS=8  fewer specimens per density is an error
#   ENTROPY_ARGS, STATIONARITY_ARGS  extra options (windows of another scale, e.g. SCALE=tiny:
#     ENTROPY_ARGS="--cs-forward 5:6 --cs-reverse 4:5" STATIONARITY_ARGS="--intervals 4:5 5:6
#     --ensemble-strain 5 --time-window 4:6 --forward-window 5:6 --reverse-window 4:5")
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:-build}" && pwd)
data=${2:-results}
out=${3:-$(mktemp -d /tmp/verdicts.XXXXXX)}
est=${ESTIMATORS:-plugin,binning,knn}
min=${MIN_SPECIMENS:-8}
bin=$build/bin
mkdir -p "$out/dense" "$out/loose"
for d in dense loose; do
  n_traj=$(ls "$data/$d"/traj-*.h5 2>/dev/null | wc -l)
  n_micro=$(ls "$data/$d"/micro-*.h5 2>/dev/null | wc -l)
  if [ "$n_traj" -lt "$min" ] || [ "$n_micro" -lt "$min" ]; then
    echo "verdicts.sh: $data/$d: $n_traj trajectories and $n_micro micro files, need >= $min of each" >&2
    exit 1
  fi
done
echo "verdicts: data $data, outputs $out, families $est" >&2
if [ ! -s "$out/boxes.json" ]; then
  "$bin/entropy-estimate" -q --boxes-from "$data"/dense/micro-*.h5 "$data"/loose/micro-*.h5 -o "$out/boxes.json"
fi
# one entropy table per density and family, so adding a family runs only that family
ent_args=()
for d in dense loose; do
  for fam in ${est//,/ }; do
    f=$out/$d/entropy-$fam.json
    if [ ! -s "$f" ]; then
      start=$(date +%s)
      "$bin/entropy-estimate" -q --study "$data/$d"/micro-*.h5 --estimators "$fam" --boxes "$out/boxes.json" \
        ${ENTROPY_ARGS:-} -o "$f"
      echo "verdicts: $d $fam entropy table $(( $(date +%s) - start )) s" >&2
    fi
    ent_args+=("$d=$f")
  done
done
null=$out/hcs_null_coverage.txt
if [ -s "$null" ] && ! grep -q "not measured" "$null"; then :  # reused
elif [ -f "$here/hcs_null_coverage.sh" ]; then
  start=$(date +%s)
  # interface: [BUILD_DIR] [STUDY_DIR] [ESTIMATORS] [WORK_DIR]; the same families as the curves
  bash "$here/hcs_null_coverage.sh" "$build" "$data" "${NULL_ESTIMATORS:-$est}" "$out/null" > "$null"
  echo "verdicts: null coverage $(( $(date +%s) - start )) s" >&2
else
  echo "(tests/bench/hcs_null_coverage.sh is not in this checkout: not measured)" > "$null"
fi
if [ ! -s "$out/stationarity.json" ] || [ -n "$(find "$out" -name 'entropy-*.json' -newer "$out/stationarity.json")" ]; then
  "$bin/stationarity-test" -q --dense "$data"/dense/traj-*.h5 --loose "$data"/loose/traj-*.h5 \
    --entropy "${ent_args[@]}" ${STATIONARITY_ARGS:-} \
    -o "$out/stationarity.json"
fi

python3 - "$out" "$null" <<'PY'
import json, sys
out, null = sys.argv[1], sys.argv[2]
st = json.load(open(f"{out}/stationarity.json"))["results"]
import glob
ent = {d: json.load(open(sorted(glob.glob(f"{out}/{d}/entropy-*.json"))[0])) for d in ("dense", "loose")}

def find(j, key):  # the first value stored under `key` anywhere in j
    if isinstance(j, dict):
        if key in j: return j[key]
        for v in j.values():
            r = find(v, key)
            if r is not None: return r
    if isinstance(j, list):
        for v in j:
            r = find(v, key)
            if r is not None: return r
    return None

def pct(x): return "n/a" if x is None else f"{100 * x:.4g}"
def frac(f):
    if not f or f.get("fraction") is None: return "n/a"
    lo, hi = f["fraction_ci"]
    return f"{f['rejected']}/{f['tests']} = {f['fraction']:.3f} [{lo:.3f}, {hi:.3f}]"

print("## 1. Frames of q^cs\n")
print("| density | phase | window (%) | specimens | frames per specimen | nominal strains (%) | recorded strains (%) | warning |")
print("|---|---|---|---|---|---|---|---|")
for d, e in ent.items():
    q = find(e.get("parameters", {}), "q_cs_frames")
    if q is None:
        print(f"| {d} | - | - | - | not recorded in this entropy-estimate output | | | |")
        continue
    for ph in ("forward", "reverse"):
        r = q.get(ph)
        if isinstance(r, list):  # older record: frame indices only
            print(f"| {d} | {ph} | | | {len(r)} frames {r} | | | |"); continue
        fr = r.get("frames", [])
        per = {}
        for f in fr: per.setdefault(f["specimen"], []).append(f)
        counts = sorted({len(v) for v in per.values()})
        first = per[min(per)] if per else []
        nom = ", ".join(f"{f['nominal_strain_pct']:g}" for f in first)
        rec = ", ".join(f"{f['recorded_strain_pct']:.6g}" for f in first)
        print(f"| {d} | {ph} | {r.get('window_pct')} | {len(per)} | {'/'.join(map(str, counts))} | {nom} | {rec} | {r.get('warning', '')} |")

print("\n## 2. Stationarity of q/p: verdicts and the size of the 5 % equal-means test\n")
print("| density | intervals (%) | n_eff per specimen: specimens / Sokal / batch means | p paired t (specimens) | p former (Welch, Sokal sizes) |")
print("|---|---|---|---|---|")
for d in ("dense", "loose"):
    s = st[d]["stationarity"]
    for t, (ia, ib) in zip(s["tests"], zip(s["intervals"], s["intervals"][1:])):
        k = ia["specimens"]
        ne = lambda i, key: "n/a" if i.get(key) is None else f"{i[key] / k:.3g}"
        neff = "; ".join(f"{pct(i['interval'][0])}-{pct(i['interval'][1])}: {ne(i, 'n_eff')} / {ne(i, 'n_eff_sokal')} / {ne(i, 'n_eff_batch_means')}" for i in (ia, ib))
        print(f"| {d} | {pct(ia['interval'][0])}-{pct(ia['interval'][1])} vs {pct(ib['interval'][0])}-{pct(ib['interval'][1])} | {neff} | "
              f"{t['mean']['p_value']:.3g} | {t['mean_p_sokal_welch']:.3g} |")
print()
print("| density | data: specimen halves, paired/Welch on specimens | former test | data: interval halves, paired | former test | "
      "synthetic AR(1) + offset, paired | former test | synthetic AR(1) only, paired | former test | mean CI misses (synthetic + offset): specimens / former |")
print("|---|---|---|---|---|---|---|---|---|---|")
for d in ("dense", "loose"):
    s = st[d]["stationarity"]
    z = s["size_split_data"]
    y = s["tests"][0].get("size_synthetic", {})
    o, a = y.get("ar1_plus_specimen_offset", {}), y.get("ar1_only", {})
    print(f"| {d} | {frac(z['specimen_halves'])} | {frac(z['specimen_halves']['sokal_welch'])} | {frac(z['strain_halves'])} | "
          f"{frac(z['strain_halves']['sokal_welch'])} | {frac(o)} | {frac(o.get('sokal_welch'))} | {frac(a)} | {frac(a.get('sokal_welch'))} | "
          f"{frac(o.get('mean_ci_miss'))} / {frac(o.get('mean_ci_miss_sokal'))} |")
for d in ("dense", "loose"):
    m = st[d]["stationarity"]["tests"][0].get("size_synthetic", {}).get("model")
    if m:
        print(f"\n{d} synthetic model (measured on eps11 {pct(m['measured_on'][0])}-{pct(m['measured_on'][1])} %): tau_int = {m['tau_int']:.3g} samples, "
              f"var_within = {m['var_within']:.3g}, var_between = {m['var_between']:.3g}, samples per window {m['samples_per_window']}, "
              f"{m['specimens']} specimens")

print("\n## 3. H^cs null coverage per family and quantity\n")
print(open(null).read().rstrip())

print("\n## 4. Strain (eps11 %) at which H^cs reaches 0: first snapshot of the final covering run (last excluding, first covering]\n")
rows = st.get("entropy_zero", [])
fams = []
for r in rows:
    if r["estimator"] not in fams: fams.append(r["estimator"])
def cells(key):
    cell = {}
    for r in rows:
        b = r.get(key)
        if b is None: continue
        if b["strain"] is None: c = "not reached"
        elif b["bracket"][0] is None: c = f"<= {pct(b['strain'])}"
        else: c = f"{pct(b['strain'])} ({pct(b['bracket'][0])}, {pct(b['bracket'][1])}]"
        if b.get("in_reference_window"): c += " ref"
        if b.get("reference_snapshots") and not b.get("reference_covered"):
            c += f" (biased: 0 of {b['reference_snapshots']} ref. CIs cover 0)"
        if b.get("snapshots_without_ci"): c += f" ({b['snapshots_without_ci']} w/o CI)"
        cell[(r["density"], r["quantity"], r["phase"], r["estimator"])] = c
    return cell
agree_all = {(a["density"], a["quantity"], a["phase"]): a for a in st.get("entropy_zero_agreement", [])}
qs = sorted({(r["quantity"], r["phase"]) for r in rows}, key=lambda x: (x[1], x[0]))
def ag(a):
    if a is None: return "n/a"
    if a["agree"] is None: return "n/a" + (f" (without {', '.join(a['incomplete'])})" if a.get("incomplete") else "")
    return (("yes" if a["agree"] else "no") + (f" {pct(a['strain_range'][0])}-{pct(a['strain_range'][1])}" if a.get("strain_range") else "")
            + (f" (without {', '.join(a['incomplete'])})" if a.get("incomplete") else ""))
def table(key, agree):
    cell = cells(key)
    hdr = "| quantity | phase | " + " | ".join(f"dense {f}" for f in fams) + " | dense agree | " + " | ".join(f"loose {f}" for f in fams) + " | loose agree |"
    print(hdr)
    print("|" + "---|" * (hdr.count("|") - 1))
    for q, ph in qs:
        line = f"| {q} | {'reverse' if ph == 2 else 'forward'} | "
        for d in ("dense", "loose"):
            line += " | ".join(cell.get((d, q, ph, f), "") for f in fams) + f" | {ag(agree.get((d, q, ph)))} | "
        print(line.rstrip())
table("reach", agree_all)
agree = agree_all
n_agree = sum(1 for a in agree.values() if a["agree"] is True)
n_has = sum(1 for a in agree.values() if a["agree"] is not None)
n_ref = sum(1 for r in rows if r["reach"].get("in_reference_window"))
n_reached = sum(1 for r in rows if r["reach"]["strain"] is not None)
print(f"\nFamilies agree on {n_agree} of {n_has} curves with >= 2 complete families (a family missing H^cs or its CI at more than "
      "half of the snapshots takes no part: 'without ...'). '<=': covered from the first snapshot with a CI on; 'ref': reached "
      "only inside the q^cs window, where p is part of q^cs (no evidence of convergence before it); 'w/o CI': snapshots skipped for "
      f"want of H^cs (e.g. KL = inf) or of its CI. {n_reached} of {len(rows)} curves reach 0, {n_ref} of them only in the q^cs window.")

print("\n## 4b. The same on the snapshots before the q^cs window only (forward: below 25 %; reverse: above 5 %)\n")
pre = {k: a.get("before_reference") for k, a in agree_all.items()}
table("reach_before_reference", pre)
pa = [a for a in pre.values() if a and a["agree"] is not None]
n_pre = sum(1 for r in rows if r.get("reach_before_reference") and r["reach_before_reference"]["strain"] is not None)
print(f"\nBefore the q^cs window: {n_pre} of {len(rows)} curves reach 0; families agree on {sum(1 for a in pa if a['agree'])} of {len(pa)} "
      "curves with >= 2 complete families.")
PY

