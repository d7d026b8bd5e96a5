# Stand-in for the study Makefile: the same interface (knobs OUT, SCALE, SPECIMENS, JOBS, RUN; target
# study) and the same file layout, written in seconds by tests/slurm/fake-stage.sh instead of the
# tools. tests/slurm/test_slurm.sh uses it (--study fake) where the real tools are not wanted.
#   make -f tests/slurm/fake-study.mk study OUT=dir [SPECIMENS=n] [RUN=prefix] [FAIL=loose/traj-002]
# Per specimen K of each density D: D/assembly-K.h5 -> D/traj-K.h5 -> D/voids-K.h5 -> D/micro-K.h5,
# pooled D/entropy.json (all heavy, prefixed with $(RUN)); stationarity.json and report.md with
# figures/ (light, no prefix), as in the study Makefile. Outputs are deterministic except their
# provenance (HDF5 /provenance, JSON "provenance"), which differs on every run.
# FAIL=<string>: the heavy stage whose output path contains it fails (as a diverging simulation).
SHELL := bash
.SHELLFLAGS := -euo pipefail -c
.DELETE_ON_ERROR:
.SECONDARY:
.SUFFIXES:
MAKEFLAGS += --no-builtin-rules

SCALE     ?= tiny
OUT       ?= results
SPECIMENS ?= 2
JOBS      ?= 2
RUN       ?=
FAIL      ?=
SLEEP     ?= 0.2
STAGE     := $(dir $(lastword $(MAKEFILE_LIST)))fake-stage.sh
export FAKE_FAIL := $(FAIL)
export FAKE_SLEEP := $(SLEEP)

DENSITIES := dense loose
IDS       := $(shell seq -f '%03g' 1 $(SPECIMENS))
TRAJ       = $(foreach k,$(IDS),$(OUT)/$(1)/traj-$(k).h5)
MICRO      = $(foreach k,$(IDS),$(OUT)/$(1)/micro-$(k).h5)

.PHONY: study help
study: $(OUT)/report.md
	@echo "study: report in $(OUT)/report.md (stand-in study)"
help:
	@echo "make -f $(lastword $(MAKEFILE_LIST)) study OUT=dir SPECIMENS=n RUN=prefix FAIL=substring"

define density_rules
$(OUT)/$(1)/assembly-%.h5: $(STAGE)
	@mkdir -p $$(@D)
	$(RUN) bash $(STAGE) gen-assembly $(1)-$$* $$@
$(OUT)/$(1)/traj-%.h5: $(OUT)/$(1)/assembly-%.h5
	$(RUN) bash $(STAGE) biaxial-load $(1)-$$* $$@ $$<
$(OUT)/$(1)/voids-%.h5: $(OUT)/$(1)/traj-%.h5
	$(RUN) bash $(STAGE) topo-voids $(1)-$$* $$@ $$<
$(OUT)/$(1)/micro-%.h5: $(OUT)/$(1)/traj-%.h5 $(OUT)/$(1)/voids-%.h5
	$(RUN) bash $(STAGE) extract-micro $(1)-$$* $$@ $$^
$(OUT)/$(1)/entropy.json: $(call MICRO,$(1))
	$(RUN) bash $(STAGE) entropy-estimate $(1) $$@ $$^
endef
$(foreach d,$(DENSITIES),$(eval $(call density_rules,$(d))))

$(OUT)/stationarity.json: $(call TRAJ,dense) $(call TRAJ,loose) $(OUT)/dense/entropy.json $(OUT)/loose/entropy.json
	bash $(STAGE) stationarity-test - $@ $^

$(OUT)/report.md: $(OUT)/stationarity.json $(call MICRO,dense) $(call MICRO,loose)
	@mkdir -p $(OUT)/figures
	printf '<svg xmlns="http://www.w3.org/2000/svg"><text>%s</text></svg>\n' \
	  "$$(grep -o '"values": \[[^]]*\]' $<)" >$(OUT)/figures/ratio.svg
	printf '# Stand-in report\n\nmade %s\n\n![ratio](figures/ratio.svg)\n' "$$(date)" >$@.tmp && mv $@.tmp $@
