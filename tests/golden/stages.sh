# The golden runs' commands, sourced by run.sh (one place, so the checked-in fixture, the DEM
# list and the downstream list are made by the same commands). Every command runs in the
# current folder with relative paths, so the paths the tools record are the same on every run.
# BIN is the folder of the tool binaries.

# The DEM stages at the tiny study's settings (Makefile SCALE=tiny) with 100 disks and six
# snapshots (eps11 0, 4, 5, 6 % forward; 5, 4 % reversed): two specimens per density, seeds as
# the study's (dense 1000+k, loose 2000+k). Writes {dense,loose}/{assembly,traj}-00k.h5 and the
# XDMF sidecars. The checked-in fixture/ is this output of the tools of commit da0dc40.
GOLDEN_SPECIMENS=(dense/001 dense/002 loose/001 loose/002)
dem_stage() {  # [SPECIMEN...] (default all four)
  local s d k seed
  for s in "${@:-${GOLDEN_SPECIMENS[@]}}"; do
    d=${s%/*} k=${s#*/}
    seed=$(( $([ "$d" = dense ] && echo 1000 || echo 2000) + 10#$k ))
    mkdir -p "$d"
    "$BIN/gen-assembly" -q --preset "$d" --seed "$seed" -n 100 --kappa 1e3 -o "$d/assembly-$k.h5"
    "$BIN/biaxial-load" -q "$d/assembly-$k.h5" -o "$d/traj-$k.h5" --inertial-number 1e-2 --kappa 1e3 \
      --eps-max 6 --eps-end 4 --series-every 50 --snapshots-forward 0 4 5 6 --snapshots-reverse 5 4
  done
}

# Everything downstream of the trajectories, on {dense,loose}/traj-00{1,2}.h5 in the current
# folder (the fixture's copy): voids, micro, boxes, the study's entropies (the tiny study's five
# families), a plain-sample estimate with all six families and a q^cs reference, stationarity,
# the report's tables and the assembly picture.
downstream_stage() {
  local d k
  for d in dense loose; do
    for k in 001 002; do
      "$BIN/topo-voids" -q "$d/traj-$k.h5" -o "$d/voids-$k.h5"
      "$BIN/extract-micro" -q "$d/traj-$k.h5" "$d/voids-$k.h5" -o "$d/micro-$k.h5"
    done
  done
  "$BIN/entropy-estimate" -q --boxes-from dense/micro-001.h5 dense/micro-002.h5 loose/micro-001.h5 loose/micro-002.h5 -o boxes.json
  for d in dense loose; do
    "$BIN/entropy-estimate" -q --study "$d/micro-001.h5" "$d/micro-002.h5" --estimators plugin,binning,kde,spacing,knn \
      --boxes boxes.json --cs-forward 5:6 --cs-reverse 4:5 -o "$d/entropy.json" --csv "$d/entropy.csv"
  done
  "$BIN/entropy-estimate" -q --samples dense/micro-001.h5:/micro/particles/stress_pressure \
    --reference loose/micro-001.h5:/micro/particles/stress_pressure --box 0:20 --bounded 0 \
    --estimators plugin,binning,kde,spacing,voronoi,knn -o plain.json --csv plain.csv
  "$BIN/stationarity-test" -q --dense dense/traj-001.h5 dense/traj-002.h5 --loose loose/traj-001.h5 loose/traj-002.h5 \
    --dense-micro dense/micro-001.h5 dense/micro-002.h5 --loose-micro loose/micro-001.h5 loose/micro-002.h5 \
    --entropy dense=dense/entropy.json loose=loose/entropy.json --intervals 4:5 5:6 --ensemble-strain 5 \
    --time-window 4:6 --forward-window 5:6 --reverse-window 4:5 -o stationarity.json
  mkdir -p report
  "$BIN/study-report" -q --dense dense/traj-001.h5 dense/traj-002.h5 --loose loose/traj-001.h5 loose/traj-002.h5 \
    --dense-micro dense/micro-001.h5 dense/micro-002.h5 --loose-micro loose/micro-001.h5 loose/micro-002.h5 \
    --entropy dense/entropy.json loose/entropy.json --stationarity stationarity.json \
    --density-strains 0 1 3 6 --out-dir report
  "$BIN/draw-assembly" -q dense/traj-001.h5 --frame -1 --voids dense/voids-001.h5 -o report/assembly_dense.svg
}
