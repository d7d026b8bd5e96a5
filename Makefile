# The study (study.md), composed from the tools. `make help` lists targets and knobs.
# Pattern rules over seeds; tool binaries are prerequisites, so a rebuilt tool redoes what it
# made; an interrupted specimen resumes from its biaxial-load checkpoint; heavy recipes carry a
# $(RUN) prefix so one Slurm allocation runs `make -j $SLURM_NTASKS RUN="srun -n1 -c1 --exact"`.
SHELL := bash
.SHELLFLAGS := -euo pipefail -c
.DELETE_ON_ERROR:
.SUFFIXES:
MAKEFLAGS += --no-builtin-rules

# ---------------------------------------------------------------- knobs
SCALE     ?= small
BUILD     ?= build
JOBS      ?= $(shell nproc)
OUT       ?= results
RUN       ?=
# parallel by default (one recipe per core); an explicit -j on the command line wins
# (top level only: a sub-make, e.g. finite-size's, shares its parent's job slots)
ifeq ($(MAKELEVEL),0)
ifeq ($(filter -j%,$(MAKEFLAGS)),)
  MAKEFLAGS += -j$(JOBS)
endif
endif
# scale presets (any knob can still be set on the command line)
ifeq ($(SCALE),tiny)
  SPECIMENS ?= 2
  N         ?= 200
  EMAX      ?= 6
  EREV      ?= 4
  INERTIAL  ?= 1e-2
  KAPPA     ?= 1e3
  FORWARD_STRAINS ?= 0,0.5,1,2,3,4,5,6
  REVERSE_STRAINS ?= 5.9,5.5,5,4.5,4
  CS_FORWARD ?= 5:6
  CS_REVERSE ?= 4:5
  INTERVALS  ?= 4:5 5:6
  ENSEMBLE_STRAIN ?= 5
  TIME_WINDOW ?= 4:6
  SERIES_EVERY ?= 50
  DENSITY_STRAINS ?= 0 1 3 6
else ifeq ($(SCALE),small)
  SPECIMENS ?= 2
  N         ?= 676
  # a PREVIEW rate: the bulk curves are quasi-static from I = 1e-3, the micro-structure only at
  # the full scale's rate (README "Speed against error of the micro-structure"); the report says so
  INERTIAL  ?= 1e-3
  # all six families: 136 core-s for both densities, 68 % of the study (tests/bench/study_bench.sh;
  # Voronoi ~54 %, KDE ~25 %, kNN ~12 %; libcore/entropy/ESTIMATORS.md "Study mode")
  ESTIMATORS ?= plugin,binning,kde,spacing,voronoi,knn
  # finite size at the preview rate measures the rate, not the size (a 10,816-disk cell is further
  # from quasi-static than a 676-disk one at the same I); at 1e-4 they agree (README "Finite size")
  FS_INERTIAL ?= 1e-4
else ifeq ($(SCALE),full)
  SPECIMENS ?= 50
  N         ?= 676
  # the micro-structure's rate at every snapshot by the rate schedule: I = 3e-5 (the slowest rate
  # measured: faster ones move 2M'/N', voids and contacts by more than the specimen noise) over the
  # last SLOW_STRAIN % before each snapshot, I = 1e-3 (where the bulk curves are quasi-static)
  # between; the network at a snapshot is then that of 3e-5 throughout (tests/bench/
  # micro_speed_error.sh, README "the rate schedule") for ~10x less loading. A time step of 0.14
  # t_crit changes none of the micro statistics and is 1.4x cheaper.
  INERTIAL  ?= 1e-3
  SLOW_INERTIAL ?= 3e-5
  SLOW_STRAIN ?= 0.3
  DT_FRACTION ?= 0.14
  # a cluster-scale run (measured: 7,200 core-s of per-specimen stages, about 12,000 of entropy, ~2.7 h on 2 cores; README
  # "The whole study"): the entropy stage in 26 x 4 recipes per
  # density, which cuts its critical path about 4x for 7 % more CPU (README, cluster section)
  ENTROPY_SNAPSHOT_BLOCKS ?= 4
  # all six families: the Voronoi family at the full pooled N in 1-D to 4-D (a 10,816-disk
  # snapshot, ~32 specimens' rows: 20 s for all 23 records; libcore/entropy/ESTIMATORS.md
  # "Voronoi at full scale")
  ESTIMATORS ?= plugin,binning,kde,spacing,voronoi,knn
else
  $(error SCALE must be tiny, small or full)
endif
EMAX      ?= 30
EREV      ?= 1
DT_FRACTION ?= 0.1
KAPPA     ?= 1e4
CS_FORWARD ?= 25:30
CS_REVERSE ?= 1:5
INTERVALS  ?= 20:25 25:30
ENSEMBLE_STRAIN ?= 25
TIME_WINDOW ?= 20:30
SEED_BASE ?= 1000
SERIES_EVERY ?= 1000
DENSITY_STRAINS ?= 0 2 10 30
# the rate schedule (empty: one rate, INERTIAL, throughout; SCALE=full sets it)
SLOW_INERTIAL ?=
SLOW_STRAIN ?=
# the pooled entropy stage in this many pieces per density, each its own recipe (so -j and RUN
# spread them like the specimens), merged into entropy.json; piece K estimates the quantities K,
# K+N, K+2N ... of the selection. 26 = one quantity per piece (21 quantities + 5 joints).
ENTROPY_PIECES ?= 26
# ... and each piece in this many blocks of contiguous snapshots (1: whole; e.g. 4 at full scale
# on a large allocation, where one quantity's 43 snapshots are the longest recipe)
ENTROPY_SNAPSHOT_BLOCKS ?= 1
# empty = the tools' defaults (study.md snapshot strains)
FORWARD_STRAINS ?=
REVERSE_STRAINS ?=
ESTIMATORS ?= plugin,binning,kde,spacing,knn

BIN      := $(BUILD)/bin
TOOLS    := gen-assembly biaxial-load topo-voids extract-micro entropy-estimate stationarity-test draw-assembly study-report
DENSITIES := dense loose
IDS      := $(shell seq -f '%03g' 1 $(SPECIMENS))
# last piece first: make starts prerequisites in their order, and with one quantity per piece the
# last ones are the costly joints, so the longest recipes start first (the merge takes any order)
PIECES   := $(foreach k,$(shell seq $(ENTROPY_PIECES) -1 1),$(foreach j,$(shell seq 1 $(ENTROPY_SNAPSHOT_BLOCKS)),$(k).$(j)))
SPLIT    := $(ENTROPY_PIECES)x$(ENTROPY_SNAPSHOT_BLOCKS)
# every specimen has its own seed: dense 1000+k, loose 2000+k (SEED_BASE 1000)
seed_of   = $(shell expr $(SEED_BASE) \* $(if $(filter dense,$(1)),1,2) + $(2))
# the rate schedule (biaxial-load --slow-inertial-number/--slow-strain): both knobs or neither
schedule_opts = $(if $(SLOW_INERTIAL),--slow-inertial-number $(SLOW_INERTIAL) --slow-strain $(SLOW_STRAIN))
strain_opts = $(if $(FORWARD_STRAINS),--snapshots-forward $(subst $(comma), ,$(FORWARD_STRAINS))) $(if $(REVERSE_STRAINS),--snapshots-reverse $(subst $(comma), ,$(REVERSE_STRAINS)))
comma := ,

.PHONY: help study build test deps bench tools clean-study figures check-sanitize fuzz golden-update
.DEFAULT_GOAL := help

help:
	@echo "The critical-state entropy study (study.md); outputs in OUT=$(OUT)/"
	@echo
	@echo "targets:"
	@echo "  make study        run the whole study: specimens, loading, voids, micro, entropy, tests, figures, report"
	@echo "  make test         build and run the test suite (ctest)"
	@echo "  make build        configure and build into BUILD=$(BUILD)/ (installs missing Debian packages)"
	@echo "  make bench        benchmarks in tests/bench (installs the peers: LAMMPS, scipy, R ks);"
	@echo "                    BENCH_DATA=DIR adds verdicts.sh and hcs_null_coverage.sh on a study output"
	@echo "  make check-sanitize  the test suite built with ASan + UBSan (build-sanitize/)"
	@echo "  make golden-update   rewrite tests/golden's digests (GOLDEN=dem|downstream) after an intended output change"
	@echo "  make fuzz         libFuzzer runs of the file readers (clang, build-fuzz/; tests/fuzz/run.sh)"
	@echo "  make crosscheck   CROSSCHECK=K dense + K loose specimens through biaxial-load and LAMMPS, paired"
	@echo "                    differences with 95 % CIs (OUT/crosscheck/; README \"Cross-check against LAMMPS\")"
	@echo "  make finite-size  the study at FS_SIZES (N:K per density) with FS_ESTIMATORS at FS_INERTIAL; OUT/finite-size/"
	@echo "                    (README \"Finite size\")"
	@echo "  make clean-study  remove OUT=$(OUT)/"
	@echo
	@echo "knobs (current value):"
	@echo "  SCALE=$(SCALE)   tiny (CI smoke test) | small (default, about 2 min on 2 cores) | full (50 + 50 specimens, about 3 h on 2 cores)"
	@echo "  SPECIMENS=$(SPECIMENS) per density   N=$(N) disks   INERTIAL=$(INERTIAL)   KAPPA=$(KAPPA)   DT_FRACTION=$(DT_FRACTION)"
	@echo "  SLOW_INERTIAL=$(SLOW_INERTIAL) over the last SLOW_STRAIN=$(SLOW_STRAIN) % before each snapshot (rate schedule; empty = none)"
	@echo "  EMAX=$(EMAX) % forward   EREV=$(EREV) % end of reversal   SEED_BASE=$(SEED_BASE)"
	@echo "  JOBS=$(JOBS)   RUN='$(RUN)' (prefix of heavy recipes, e.g. RUN=\"srun -n1 -c1 --exact\")"
	@echo "  ESTIMATORS=$(ESTIMATORS)"
	@echo "  ENTROPY_PIECES=$(ENTROPY_PIECES) x ENTROPY_SNAPSHOT_BLOCKS=$(ENTROPY_SNAPSHOT_BLOCKS) entropy recipes per density (piece K: quantities K, K+N, ...; merged)"
	@echo "  CROSSCHECK=$(CROSSCHECK) specimens per density   XC_WINDOW=$(XC_WINDOW) XC_REVERSE=$(XC_REVERSE) (eps11 %, forward/reverse means)"

# ---------------------------------------------------------------- build and tests
deps:
	@scripts/deps.sh study

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@# (MAKEFLAGS= : cmake's own make takes -j from here, not this make's job slots, and does not
	@# warn; a failed build fails the target: only grep's "no line left" is ignored)
	@MAKEFLAGS= cmake --build $(BUILD) -j $(JOBS) -- --no-print-directory | { grep -v -e '^\[ *[0-9]*%\] Built target' || true; }

test: build
	@scripts/deps.sh test
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 900

# The golden digests (tests/golden/README.md): rewrite them from this build's tools after an
# intended change of outputs; the commit that does it states the reason. GOLDEN=dem or downstream.
GOLDEN ?= downstream dem
golden-update: build
	@for g in $(GOLDEN); do bash tests/golden/run.sh update $$g $(BIN) || exit 1; done
	@git --no-pager diff --stat -- tests/golden/ || true

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer, in its own build directory
# (a finding aborts the test with exit 86, cmake/sanitizer_defaults.cpp); a failed build stops here.
SANITIZE_BUILD ?= build-sanitize
check-sanitize: deps
	@scripts/deps.sh test
	@cmake -S . -B $(SANITIZE_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRAN_SANITIZE=ON >/dev/null
	@MAKEFLAGS= cmake --build $(SANITIZE_BUILD) -j $(JOBS) -- --no-print-directory | { grep -v -e '^\[ *[0-9]*%\] Built target' || true; }
	@cd $(SANITIZE_BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 2700

# libFuzzer runs of the readers (tests/fuzz/run.sh: clang, build-fuzz/, a stated number of
# executions per target). Not part of `make test`.
FUZZ_RUNS_HDF5 ?= 20000
FUZZ_RUNS_TEXT ?= 100000
fuzz:
	@scripts/deps.sh fuzz
	@FUZZ_JOBS=$(JOBS) bash tests/fuzz/run.sh $(FUZZ_RUNS_HDF5) $(FUZZ_RUNS_TEXT)

bench: build
	@scripts/deps.sh bench
	@# every benchmark takes the build directory; study_timed_run.sh is study_bench.sh's RUN prefix, not a
	@# benchmark; verdicts.sh and hcs_null_coverage.sh read a study's output (verdicts.sh needs >= 8 + 8
	@# specimens), so they run only on BENCH_DATA=DIR and are reported as skipped otherwise; a failing
	@# benchmark does not stop the others, but makes the target fail, naming it
	@fail=; for b in tests/bench/*.sh; do n=$$(basename $$b); \
	  case $$n in \
	    study_timed_run.sh) continue ;; \
	    verdicts.sh|hcs_null_coverage.sh) \
	      if [ -z "$(BENCH_DATA)" ]; then echo "== $$b: skipped (needs a study output: make study SPECIMENS=8 OUT=DIR, then make bench BENCH_DATA=DIR)"; continue; fi; \
	      echo "== $$b"; bash "$$b" "$(BUILD)" "$(BENCH_DATA)" || fail="$$fail $$n" ;; \
	    *) echo "== $$b"; bash "$$b" "$(BUILD)" || fail="$$fail $$n" ;; \
	  esac; done; \
	if [ -n "$$fail" ]; then echo "bench: failed:$$fail" >&2; exit 1; fi

# Binaries are remade by `build`; the empty recipe lets make re-read their timestamps, so results
# are redone only when a tool really changed.
$(addprefix $(BIN)/,$(TOOLS)): build ;

# ---------------------------------------------------------------- the study
SPECIMEN_FILES = $(foreach d,$(DENSITIES),$(foreach k,$(IDS),$(OUT)/$(d)/micro-$(k).h5))

study: $(OUT)/report.md
	@echo "study: report in $(OUT)/report.md, figures in $(OUT)/figures/"

define density_rules
# The long steps (preparation, loading) print their progress: one line per stage and per minute
# (GRAN_PROGRESS_INTERVAL), each naming the file it makes, so make -j and Slurm logs stay short
# and attributable; the quick steps run -q.
# specimen preparation (study.md 1)
$(OUT)/$(1)/assembly-%.h5: $(BIN)/gen-assembly
	@mkdir -p $$(@D)
	$(RUN) $(BIN)/gen-assembly --preset $(1) --seed $$(call seed_of,$(1),$$*) -n $(N) --kappa $(KAPPA) -o $$@

# biaxial loading and reversal (study.md 2); --resume continues from a checkpoint if present
$(OUT)/$(1)/traj-%.h5: $(OUT)/$(1)/assembly-%.h5 $(BIN)/biaxial-load
	$(RUN) $(BIN)/biaxial-load $$< -o $$@ --resume --inertial-number $(INERTIAL) --kappa $(KAPPA) \
	  --dt-fraction $(DT_FRACTION) $(schedule_opts) --eps-max $(EMAX) --eps-end $(EREV) --series-every $(SERIES_EVERY) \
	  $(strain_opts)

# topology and voids (study.md 3)
$(OUT)/$(1)/voids-%.h5: $(OUT)/$(1)/traj-%.h5 $(BIN)/topo-voids
	$(RUN) $(BIN)/topo-voids -q $$< -o $$@

# the twenty micro quantities (study.md 4)
$(OUT)/$(1)/micro-%.h5: $(OUT)/$(1)/traj-%.h5 $(OUT)/$(1)/voids-%.h5 $(BIN)/extract-micro
	$(RUN) $(BIN)/extract-micro -q $$< $$(word 2,$$^) -o $$@

# entropies pooled over all specimens of the density (study.md 5), in the study's shared boxes;
# CIs resample whole specimens (>= 6; fewer: rows, flagged), ESTIMATORS.md "Study mode". Fanned
# out: piece K of N is its own recipe, the merge refuses pieces that do not fit together and
# writes what one process over all quantities writes (README "Running on a cluster"); file K.J:
# quantities piece K, snapshot block J
$(OUT)/$(1)/entropy-pieces/%-of-$(SPLIT).json: $(foreach k,$(IDS),$(OUT)/$(1)/micro-$(k).h5) $(OUT)/boxes.json $(BIN)/entropy-estimate
	@mkdir -p $$(@D)
	$(RUN) $(BIN)/entropy-estimate -q --study $$(filter %.h5,$$^) --estimators $(ESTIMATORS) \
	  --boxes $(OUT)/boxes.json --cs-forward $(CS_FORWARD) --cs-reverse $(CS_REVERSE) \
	  --piece $$(basename $$*)/$(ENTROPY_PIECES) --piece-snapshots $$(subst .,,$$(suffix $$*))/$(ENTROPY_SNAPSHOT_BLOCKS) -o $$@

$(OUT)/$(1)/entropy.json: $(foreach k,$(PIECES),$(OUT)/$(1)/entropy-pieces/$(k)-of-$(SPLIT).json) $(BIN)/entropy-estimate
	$(BIN)/entropy-estimate -q --merge $$(filter %.json,$$^) -o $$@ --csv $(OUT)/$(1)/entropy.csv
endef
$(foreach d,$(DENSITIES),$(eval $(call density_rules,$(d))))

TRAJ = $(foreach k,$(IDS),$(OUT)/$(1)/traj-$(k).h5)

# Keep the pattern rules' in-between files (assemblies, voids), which nothing names explicitly, but
# ONLY those: a blanket .SECONDARY also makes the micro files secondary, and make then does not
# build a missing secondary file only to update a target that looks up to date, so raising
# SPECIMENS in an existing OUT left entropy.json pooled over the old specimens.
.SECONDARY: $(foreach d,$(DENSITIES),$(foreach k,$(IDS),$(OUT)/$(d)/assembly-$(k).h5 $(OUT)/$(d)/voids-$(k).h5))

# each quantity's phase-space box Omega, chosen once from all snapshots of both densities and
# fixed for the whole study, so H^u is defined and comparable along the path (ESTIMATORS.md)
$(OUT)/boxes.json: $(SPECIMEN_FILES) $(BIN)/entropy-estimate
	$(RUN) $(BIN)/entropy-estimate -q --boxes-from $(SPECIMEN_FILES) -o $@

# stationarity, ergodicity, convergence (study.md 6)
# dense vs loose also on the snapshots' own bulk measures (the micro files): under a rate schedule the
# series' coordination and fabric are the base rate's, the snapshots' the slow rate's
MICRO = $(foreach k,$(IDS),$(OUT)/$(1)/micro-$(k).h5)
$(OUT)/stationarity.json: $(call TRAJ,dense) $(call TRAJ,loose) $(call MICRO,dense) $(call MICRO,loose) $(OUT)/dense/entropy.json $(OUT)/loose/entropy.json $(BIN)/stationarity-test
	$(BIN)/stationarity-test -q --dense $(call TRAJ,dense) --loose $(call TRAJ,loose) \
	  --dense-micro $(call MICRO,dense) --loose-micro $(call MICRO,loose) \
	  --entropy dense=$(OUT)/dense/entropy.json loose=$(OUT)/loose/entropy.json \
	  --intervals $(INTERVALS) --ensemble-strain $(ENSEMBLE_STRAIN) --time-window $(TIME_WINDOW) \
	  --forward-window $(CS_FORWARD) --reverse-window $(CS_REVERSE) -o $@

# figures and report (study.md 7)
$(OUT)/report.md: $(OUT)/stationarity.json $(SPECIMEN_FILES) $(BIN)/study-report $(BIN)/draw-assembly scripts/figures.sh
	@mkdir -p $(OUT)/figures
	$(BIN)/draw-assembly -q $(OUT)/dense/traj-$(firstword $(IDS)).h5 --frame -1 \
	  --voids $(OUT)/dense/voids-$(firstword $(IDS)).h5 -o $(OUT)/figures/assembly_dense.svg
	$(BIN)/study-report -q --dense $(call TRAJ,dense) --loose $(call TRAJ,loose) \
	  --dense-micro $(foreach k,$(IDS),$(OUT)/dense/micro-$(k).h5) --loose-micro $(foreach k,$(IDS),$(OUT)/loose/micro-$(k).h5) \
	  --entropy $(OUT)/dense/entropy.json $(OUT)/loose/entropy.json --stationarity $(OUT)/stationarity.json \
	  --density-strains $(DENSITY_STRAINS) --out-dir $(OUT)
	bash scripts/figures.sh $(OUT)

# ---------------------------------------------------------------- cross-check against LAMMPS (issue 18)
# The study's specimens (same gen-assembly command and seeds, so specimen k is the study's k) loaded
# by biaxial-load exactly as the study does, and by LAMMPS from the export of the same isotropic
# state (gen-assembly --lammps-data) with the aligned deck tests/crosscheck/in.biax.crosscheck
# (time step, rate, servo, damping, contact law read from the toolkit's trajectory by
# tests/bench/crosscheck.py); then paired differences over specimens. Outputs in OUT/crosscheck/.
CROSSCHECK ?= 3
XC_WINDOW  ?= 20:30
XC_REVERSE ?= $(CS_REVERSE)
XC_OUT     := $(OUT)/crosscheck
XC_IDS     := $(shell seq -f '%03g' 1 $(CROSSCHECK))
XC_DECK    := tests/crosscheck/in.biax.crosscheck
XC_PAIR    := tests/bench/crosscheck.py
PYTHON     ?= /usr/bin/python3
# (Debian's python: python3-h5py and python3-scipy live there, not in a virtualenv's)

.PHONY: crosscheck crosscheck-deps
crosscheck-deps:
	@command -v lmp >/dev/null || scripts/deps.sh bench

define crosscheck_rules
$(XC_OUT)/$(1)/assembly-%.h5: $(BIN)/gen-assembly
	@mkdir -p $$(@D)
	$(RUN) $(BIN)/gen-assembly -q --preset $(1) --seed $$(call seed_of,$(1),$$*) -n $(N) --kappa $(KAPPA) -o $$@ \
	  --lammps-data $$(@:.h5=.data)

$(XC_OUT)/$(1)/traj-%.h5: $(XC_OUT)/$(1)/assembly-%.h5 $(BIN)/biaxial-load
	$(RUN) $(BIN)/biaxial-load -q $$< -o $$@ --resume --inertial-number $(INERTIAL) --kappa $(KAPPA) \
	  --eps-max $(EMAX) --eps-end $(EREV) --series-every $(SERIES_EVERY) $(strain_opts)

$(XC_OUT)/$(1)/lammps-%.log: $(XC_OUT)/$(1)/traj-%.h5 $(XC_DECK) $(XC_PAIR) | crosscheck-deps
	$(RUN) $(PYTHON) $(XC_PAIR) lammps $$< $(XC_OUT)/$(1)/assembly-$$*.data $$@ --deck $(XC_DECK)
endef
$(foreach d,$(DENSITIES),$(eval $(call crosscheck_rules,$(d))))

XC_PAIRS = $(foreach k,$(XC_IDS),$(XC_OUT)/$(1)/traj-$(k).h5 $(XC_OUT)/$(1)/lammps-$(k).log)
.SECONDARY: $(foreach d,$(DENSITIES),$(foreach k,$(XC_IDS),$(XC_OUT)/$(d)/assembly-$(k).h5))

$(XC_OUT)/crosscheck.json: $(call XC_PAIRS,dense) $(call XC_PAIRS,loose) $(XC_PAIR)
	$(PYTHON) $(XC_PAIR) pair --dense $(call XC_PAIRS,dense) --loose $(call XC_PAIRS,loose) \
	  --window $(XC_WINDOW) --reverse-window $(XC_REVERSE) --json $@ --csv $(XC_OUT)/crosscheck.csv \
	  --table $(XC_OUT)/crosscheck.md > /dev/null

crosscheck: $(XC_OUT)/crosscheck.json
	@cat $(XC_OUT)/crosscheck.md
	@echo "crosscheck: $(CROSSCHECK) + $(CROSSCHECK) specimens; table, CSV and JSON (with units) in $(XC_OUT)/"

# ---------------------------------------------------------------- finite size (issue 18)
# The study's protocol at several system sizes N (FS_SIZES = N:K, K >= 2 specimens per density,
# as stationarity-test needs 2; fewer at larger N so each size pools a similar number of
# particles), each a study output of its own in
# OUT/finite-size/N<n>/ up to stationarity.json (the report is not drawn), with every recipe timed
# (study_timed_run.sh, for the cost per particle-step); then tests/bench/finite_size.py compares the
# sizes: critical-state q/p and e, rattler fraction, 2M'/N', KL of critical-state distributions
# against the smallest N, the strain at which H^cs reaches 0, ns per particle-step. At SCALE=full
# the sizes run the study's rate schedule (SLOW_INERTIAL, SLOW_STRAIN, DT_FRACTION of the preset).
FS_SIZES      ?= 676:16 2704:4 10816:2
FS_ESTIMATORS ?= knn
FS_INERTIAL   ?= $(INERTIAL)
FS_OUT        := $(OUT)/finite-size
.PHONY: finite-size
finite-size: build
	@for s in $(FS_SIZES); do n=$${s%%:*}; k=$${s##*:}; d=$(FS_OUT)/N$$n; mkdir -p $$d; \
	  echo "finite-size: N = $$n, $$k + $$k specimens, I = $(FS_INERTIAL)$(if $(SLOW_INERTIAL), with $(SLOW_INERTIAL) over the last $(SLOW_STRAIN) % before each snapshot), estimators $(FS_ESTIMATORS) -> $$d/"; \
	  STUDY_TIMES=$$(cd $$d && pwd)/times.txt $(MAKE) --no-print-directory -o build -o deps OUT=$$d N=$$n SPECIMENS=$$k \
	    INERTIAL=$(FS_INERTIAL) ESTIMATORS=$(FS_ESTIMATORS) RUN="bash tests/bench/study_timed_run.sh" $$d/stationarity.json || exit 1; \
	done
	$(PYTHON) tests/bench/finite_size.py $(FS_OUT) $(FS_SIZES) --window $(TIME_WINDOW) --json $(FS_OUT)/finite_size.json \
	  --table $(FS_OUT)/finite_size.md --svg $(FS_OUT)/finite_size.svg
	@echo "finite-size: table, JSON and figure in $(FS_OUT)/"

clean-study:
	rm -rf $(OUT)
