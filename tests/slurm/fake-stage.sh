#!/usr/bin/env bash
# One heavy stage of the stand-in study (tests/slurm/fake-study.mk): writes a deterministic output
# from its inputs, plus a "provenance" part that differs on every run (time, host, job), as the
# real tools' provenance does. HDF5 via h5import (hdf5-tools), JSON via printf.
# Usage: fake-stage.sh STAGE SPECIMEN OUTPUT [INPUT...]     (SPECIMEN "-" for fan-in stages)
set -euo pipefail
stage=$1 specimen=$2 out=$3; shift 3
sleep "${FAKE_SLEEP:-0.3}"
if [ -n "${FAKE_FAIL:-}" ] && [[ "$out" == *"$FAKE_FAIL"* ]]; then
  echo "fake-$stage: $out: simulated divergence of specimen $specimen (FAIL=$FAKE_FAIL)" >&2
  exit 1
fi
# Deterministic content: a checksum chain of the stage, the specimen and the inputs' content.
seed=$(printf '%s %s' "$stage" "$specimen" | cksum | cut -d' ' -f1)
for f in "$@"; do
  case "$f" in
    *.h5) seed=$(h5dump -d /results/values "$f" | grep -A1 DATA | cksum | cut -d' ' -f1)-$seed ;;
    *) seed=$(sed 's/.*"results"//' "$f" | cksum | cut -d' ' -f1)-$seed ;;
  esac
done
vals=$(printf '%s' "$seed" | cksum | awk '{n=$1; for(i=0;i<8;i++){n=(n*1103515245+12345)%2147483648; printf "%d ", n%1000}}')
prov="$(date +%s%N) ${SLURM_JOB_ID:-nojob} ${SLURM_STEP_ID:-nostep} $$"
tmp=$(mktemp -d "${out%/*}/.tmp.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
trap 'exit 143' TERM INT   # so the EXIT trap also runs when Slurm cancels the step
case "$out" in
  *.h5)
    echo "$vals" >"$tmp/v.txt"
    printf 'PATH results/values\nINPUT-CLASS TEXTIN\nRANK 1\nDIMENSION-SIZES 8\nOUTPUT-CLASS IN\nOUTPUT-SIZE 32\n' >"$tmp/v.cfg"
    echo "$((10#$(date +%N)))" >"$tmp/p.txt"   # differs on every run
    printf 'PATH provenance\nINPUT-CLASS TEXTIN\nRANK 1\nDIMENSION-SIZES 1\nOUTPUT-CLASS IN\nOUTPUT-SIZE 32\n' >"$tmp/p.cfg"
    h5import "$tmp/v.txt" -c "$tmp/v.cfg" "$tmp/p.txt" -c "$tmp/p.cfg" -o "$tmp/out.h5" >/dev/null
    mv "$tmp/out.h5" "$out" ;;
  *.json)
    printf '{"schema": "fake-%s/1", "provenance": ["%s"], "parameters": {"output": "%s"}, "results": {"specimen": "%s", "values": [%s]}}\n' \
      "$stage" "$prov" "$out" "$specimen" "$(echo $vals | tr ' ' ',')" >"$tmp/out.json"
    mv "$tmp/out.json" "$out" ;;
  *) echo "fake-stage: unknown output type $out" >&2; exit 2 ;;
esac
