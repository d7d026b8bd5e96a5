#!/usr/bin/env bash
# The XDMF sidecars of a trajectory load in real readers: meshio's TimeSeriesReader (python3-meshio)
# and ParaView's three XDMF readers (XDMFReader, Xdmf3ReaderS, Xdmf3ReaderT through pvbatch), each
# giving every frame with the positions, velocity and species of the H5MD file and the cell outline;
# the strain sidecar's time axis is the loading-path strain. A reader that is not installed is
# skipped with its reason (exit 77 when none is).
# Usage: test_xdmf.sh BIN_DIR
set -uo pipefail
B=$1
PY=/usr/bin/python3  # Debian's python: python3-meshio and python3-h5py live there
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$B/gen-assembly" -q -n 60 --seed 3 -o "$W/a.h5" || fail "gen-assembly"
"$B/biaxial-load" -q "$W/a.h5" -o "$W/t.h5" -I 1e-2 --eps-max 1 --eps-end 0.5 \
  --snapshots-forward 0,0.5,1 --snapshots-reverse 0.75,0.5 --series-every 20 || fail "biaxial-load"
[ -s "$W/t.h5.xdmf" ] && [ -s "$W/t.h5.strain.xdmf" ] || fail "sidecars not written"
grep -q HyperSlab "$W/t.h5.xdmf" && fail "sidecar uses HyperSlab items (Xdmf3 readers crash on them)"
ran=0
if $PY -c 'import meshio, h5py' 2>/dev/null; then
  $PY - "$W" <<'PY' || fail "meshio"
import sys, numpy as np, h5py, meshio
w = sys.argv[1]
f = h5py.File(w + "/t.h5", "r")
pos = f["/particles/all/position/value"][()]
vel = f["/particles/all/velocity/value"][()]
time = f["/particles/all/position/time"][()]
eps = 100 * f["/frames/strain"][()][:, 0]
T, N, _ = pos.shape
# hand-computed loading-path strain: forward 0 -> 1 %, then back: 1 + (1 - eps11)
path = np.concatenate([[eps[0]], eps[0] + np.cumsum(np.abs(np.diff(eps)))])
assert np.all(np.diff(path) > 0), path
assert abs(path[-1] - (2 * eps[:3].max() - eps[-1])) < 1e-9, (path, eps)
for name, axis in (("t.h5.xdmf", time), ("t.h5.strain.xdmf", path)):
    with meshio.xdmf.TimeSeriesReader(w + "/" + name) as r:
        points, cells = r.read_points_cells()
        assert r.num_steps == T, (r.num_steps, T)
        assert points.shape == (N, 2) and np.array_equal(points, pos[0])
        assert cells[0].type == "vertex" and len(cells[0].data) == N
        for k in range(T):
            t, pd, _ = r.read_data(k)
            assert abs(t - axis[k]) <= 1e-12 * max(1, abs(axis[k])), (name, k, t, axis[k])
            assert np.array_equal(pd["position"], pos[k]) and np.array_equal(pd["velocity"], vel[k])
            assert np.array_equal(pd["species"], f["/particles/all/species"][()])
            assert np.array_equal(pd["radius"], f["/particles/all/radius"][()])
print(f"meshio: {T} frames of {N} disks in both sidecars, path strain {path.round(4).tolist()}")
PY
  ran=$((ran + 1))
else
  echo "SKIP meshio: python3-meshio or python3-h5py not installed (scripts/deps.sh test installs them)"
fi
PV=$(command -v pvbatch || ls /usr/bin/pvbatch3* 2>/dev/null | head -1)
if [ -n "$PV" ] && [ -x "$PV" ]; then
  # expected values of the last frame, from the H5MD file
  $PY - "$W" >"$W/expect.txt" <<'PY' || fail "h5py for the ParaView check"
import sys, h5py
f = h5py.File(sys.argv[1] + "/t.h5", "r")
x = f["/particles/all/position/value"][-1]
v = f["/particles/all/velocity/value"][-1]
L = f["/particles/all/box/edges/value"][-1]
print(len(f["/particles/all/position/time"]), repr(float(x[7, 0])), repr(float(x[7, 1])), repr(float(v[7, 1])), repr(float(L[0])), repr(float(L[1])))
PY
  cat >"$W/pv.py" <<'PY'
import sys
from paraview.simple import XDMFReader, Xdmf3ReaderS, Xdmf3ReaderT
from paraview import servermanager
def check(xdmf, which, T, x, y, vy, L1, L2):
  r = XDMFReader(FileNames=[xdmf]) if which == "XDMFReader" else {"Xdmf3ReaderS": Xdmf3ReaderS, "Xdmf3ReaderT": Xdmf3ReaderT}[which](FileName=[xdmf])
  r.UpdatePipelineInformation()
  ts = list(r.TimestepValues)
  assert len(ts) == T, (which, len(ts), T)
  r.UpdatePipeline(ts[-1])
  d = servermanager.Fetch(r)
  blocks = [d.GetBlock(i) for i in range(d.GetNumberOfBlocks())] if d.IsA("vtkMultiBlockDataSet") else [d]
  # flatten nested composite datasets (each reader nests the grids its own way)
  flat = []
  while blocks:
      b = blocks.pop(0)
      if b is None: continue
      if b.IsA("vtkMultiBlockDataSet"): blocks += [b.GetBlock(i) for i in range(b.GetNumberOfBlocks())]
      elif b.IsA("vtkMultiPieceDataSet"): blocks += [b.GetPiece(i) for i in range(b.GetNumberOfPieces())]
      else: flat.append(b)
  # Xdmf3ReaderS appends both grids into one dataset (64 points), the others give two blocks
  assert sum(b.GetNumberOfPoints() for b in flat) == 64, (which, [b.GetNumberOfPoints() for b in flat])
  found_particle = found_corner = False
  for b in flat:
      pd = b.GetPointData()
      for i in range(b.GetNumberOfPoints()):
          q = b.GetPoint(i)
          if abs(q[0] - L1) < 1e-12 and abs(q[1] - L2) < 1e-12: found_corner = True
          if abs(q[0] - x) < 1e-12 and abs(q[1] - y) < 1e-12:
              for name in ("radius", "species", "velocity", "angular_velocity"):
                  assert pd.GetArray(name) is not None, (which, name)
              assert abs(pd.GetArray("velocity").GetTuple(i)[1] - vy) < 1e-12, which
              found_particle = True
  assert found_particle and found_corner, (which, found_particle, found_corner)
  print(f"{xdmf.rsplit('/', 1)[-1]}: {which}: {len(ts)} time steps, last frame: particle 7 and the cell corner match the H5MD file")

# one pvbatch process for all (its start-up dominates): both sidecars, the three readers
T, x, y, vy, L1, L2 = int(sys.argv[2]), *map(float, sys.argv[3:])
for xdmf in (sys.argv[1] + "/t.h5.xdmf", sys.argv[1] + "/t.h5.strain.xdmf"):
    for which in ("XDMFReader", "Xdmf3ReaderS", "Xdmf3ReaderT"):
        check(xdmf, which, T, x, y, vy, L1, L2)
PY
  # absolute paths: Xdmf3 resolves the HDF5 file against the XDMF file's folder
  timeout 180 "$PV" "$W/pv.py" "$W" $(cat "$W/expect.txt") >"$W/pv.out" 2>&1 \
    || { tail -5 "$W/pv.out"; fail "ParaView"; }
  grep -E ': (XDMFReader|Xdmf3Reader[ST]): ' "$W/pv.out"
  ran=$((ran + 1))
else
  echo "SKIP ParaView: pvbatch not installed (Debian paraview + python3-paraview, ~550 MB: not in deps.sh)"
fi
[ $ran -gt 0 ] || { echo "SKIP: no XDMF reader installed"; exit 77; }
echo "ok: XDMF sidecars load in $ran reader families"
